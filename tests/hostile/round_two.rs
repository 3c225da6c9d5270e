//! Issue 25 ("hostile input, round two"): each test is a row of the table, run as the CLI runs it where the
//! row is a CLI case, with its own time and memory bound (the child's own peak RSS, read by `wait4`).

use std::ffi::{OsStr, OsString};
use std::io::Read;
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

use super::{FULLSCREEN_SHADER, Project, fails_with, root};

/// What a measured run of the CLI gave.
pub(super) struct Measured {
    pub(super) code: Option<i32>,
    signal: Option<i32>,
    pub(super) stdout: String,
    pub(super) stderr: String,
    /// The child's own peak resident set, bytes.
    max_rss: u64,
    elapsed: Duration,
}

impl Measured {
    /// Asserts the run ended by itself (no signal, no panic) within `time` and `memory` bytes.
    pub(super) fn within(&self, time: Duration, memory: u64) -> &Self {
        assert!(self.signal.is_none(), "killed by signal {:?}: {}", self.signal, self.stderr);
        assert!(!self.stderr.contains("panicked"), "{}", self.stderr);
        assert!(self.elapsed < time, "took {:?}, bound {time:?}: {}", self.elapsed, self.stderr);
        assert!(self.max_rss < memory, "peak RSS {} bytes, bound {memory}", self.max_rss);
        self
    }
}

/// Runs the CLI with `args`; `file_size_limit` sets `ulimit -f` (bytes) in the child. Killed past 60 s.
pub(super) fn measured(args: &[&OsStr], file_size_limit: Option<u64>) -> Measured {
    use std::os::unix::process::CommandExt;
    let mut command = Command::new(env!("CARGO_BIN_EXE_pipewright"));
    command.current_dir(root()).args(args).stdin(Stdio::null()).stdout(Stdio::piped()).stderr(Stdio::piped());
    if let Some(bytes) = file_size_limit {
        // SAFETY: only setrlimit runs between fork and exec (async-signal-safe).
        unsafe {
            command.pre_exec(move || {
                let limit = libc::rlimit { rlim_cur: bytes, rlim_max: bytes };
                if libc::setrlimit(libc::RLIMIT_FSIZE, &limit) != 0 {
                    return Err(std::io::Error::last_os_error());
                }
                Ok(())
            });
        }
    }
    let started = Instant::now();
    // Reaped by `wait4` below (which gives its rusage); `Child::wait` would find it gone.
    #[allow(clippy::zombie_processes)]
    let mut child = command.spawn().expect("start pipewright");
    let pid = i32::try_from(child.id()).expect("pid");
    let (out_reader, err_reader) =
        (read_all(child.stdout.take().expect("stdout")), read_all(child.stderr.take().expect("stderr")));
    let mut status = 0;
    // SAFETY: zeroed rusage is a valid value for wait4 to fill.
    let mut usage: libc::rusage = unsafe { std::mem::zeroed() };
    loop {
        // SAFETY: `pid` is our child; status and usage are valid, writable.
        let reaped = unsafe { libc::wait4(pid, &mut status, libc::WNOHANG, &mut usage) };
        assert!(reaped >= 0, "wait4: {}", std::io::Error::last_os_error());
        if reaped == pid {
            break;
        }
        if started.elapsed() > super::CASE_LIMIT {
            let _ = child.kill();
            let _ = child.wait();
            panic!("{args:?} did not finish within {:?}", super::CASE_LIMIT);
        }
        std::thread::sleep(Duration::from_millis(10));
    }
    let elapsed = started.elapsed();
    let (code, signal) = if libc::WIFEXITED(status) {
        (Some(libc::WEXITSTATUS(status)), None)
    } else {
        (None, libc::WIFSIGNALED(status).then(|| libc::WTERMSIG(status)))
    };
    Measured {
        code,
        signal,
        stdout: out_reader.join().expect("stdout"),
        stderr: err_reader.join().expect("stderr"),
        max_rss: u64::try_from(usage.ru_maxrss).unwrap_or(0) * 1024,
        elapsed,
    }
}

/// Reads a pipe to its end on a thread of its own (the child never blocks on a full pipe).
fn read_all(mut pipe: impl Read + Send + 'static) -> std::thread::JoinHandle<String> {
    std::thread::spawn(move || {
        let mut bytes = Vec::new();
        let _ = pipe.read_to_end(&mut bytes);
        String::from_utf8_lossy(&bytes).into_owned()
    })
}

pub(super) const CHECK_MEMORY: u64 = 512 << 20;
pub(super) const RENDER_MEMORY: u64 = 1 << 30;

pub(super) fn os(text: &str) -> &OsStr {
    OsStr::new(text)
}

/// Row 1: `check --json` on a pipeline whose path is not UTF-8 (it panicked in serde_json): the report is written,
/// with the path made lossy.
#[test]
fn check_json_on_a_non_utf8_path_reports_it_lossily() {
    use std::os::unix::ffi::OsStringExt;
    let project = Project::new();
    let name = OsString::from_vec(b"p\xff.ron".to_vec());
    let path = project.path("x").with_file_name(&name);
    std::fs::write(&path, Project::pipeline("shader.wgsl")).expect("write");
    let result = measured(&[os("check"), os("--json"), path.as_os_str()], None);
    result.within(Duration::from_secs(30), CHECK_MEMORY);
    assert_eq!(result.code, Some(0), "{}", result.stderr);
    let report: serde_json::Value = serde_json::from_str(&result.stdout).expect("valid JSON");
    let file = report[0]["file"].as_str().expect("the file is a string");
    assert!(file.ends_with("p\u{fffd}.ron") && report[0]["ok"] == true, "{report}");
}

/// Writes a chain `s.wgsl` → `f0.wgsl` → … → `f{depth-1}.wgsl` and a pipeline `chain.ron` over it.
fn include_chain(project: &Project, depth: usize) {
    for i in 0..depth {
        let next = if i + 1 < depth { format!("#include \"f{}.wgsl\"\n", i + 1) } else { String::new() };
        project.write(&format!("f{i}.wgsl"), &format!("{next}fn g{i}() -> f32 {{ return {i}.0; }}\n"));
    }
    project.write("s.wgsl", &format!("#include \"f0.wgsl\"\n{FULLSCREEN_SHADER}"));
    project.write("chain.ron", &Project::pipeline("s.wgsl"));
}

/// Row 3: includes cost time linear in their number and depth (each file expanded once; they were quadratic: a
/// chain of 3000 took 20 s and 2000 in one file 9 s), depth past `MAX_INCLUDE_DEPTH` and size past
/// `MAX_EXPANDED_BYTES` are errors at the directive.
#[test]
fn includes_are_linear_and_capped_at_their_directive() {
    use pipewright::shader::source::{MAX_EXPANDED_BYTES, MAX_INCLUDE_DEPTH};
    let sources = pipewright::diag::Sources::new();
    let project = Project::new();
    // 4000 includes in one file: `check` within 10 s (was past 30).
    let mut directives = String::new();
    for i in 0..4000 {
        project.write(&format!("n{i}.wgsl"), &format!("fn h{i}() -> f32 {{ return {i}.0; }}\n"));
        directives.push_str(&format!("#include \"n{i}.wgsl\"\n"));
    }
    project.write("flat.wgsl", &format!("{directives}{FULLSCREEN_SHADER}"));
    project.write("flat.ron", &Project::pipeline("flat.wgsl"));
    let result = measured(&[os("check"), project.path("flat.ron").as_os_str()], None);
    result.within(Duration::from_secs(10), CHECK_MEMORY);
    assert_eq!(result.code, Some(0), "{}", result.stderr);
    // A chain exactly as deep as the cap expands.
    include_chain(&project, MAX_INCLUDE_DEPTH);
    let started = Instant::now();
    pipewright::shader::expand(&sources, &project.path("s.wgsl"), None).expect("the cap's own depth expands");
    assert!(started.elapsed() < Duration::from_secs(5), "{:?}", started.elapsed());
    // A chain of 3000: refused at the directive one level too deep, at once.
    include_chain(&project, 3000);
    let result = measured(&[os("check"), project.path("chain.ron").as_os_str()], None);
    result.within(Duration::from_secs(10), CHECK_MEMORY);
    assert_eq!(result.code, Some(1), "{}", result.stderr);
    let expected = format!("#include nested more than {MAX_INCLUDE_DEPTH} deep (from s.wgsl)");
    assert!(result.stderr.contains(&expected), "{}", result.stderr);
    let at = format!("f{}.wgsl:1:1", MAX_INCLUDE_DEPTH - 1);
    assert!(result.stderr.contains(&at), "expected {at} in {}", result.stderr);
    // Three 6 MiB includes pass the 16 MiB total at the third directive (line 3).
    let big = "// padding padding padding padding padding padding padding padding padding padding\n".repeat(75_000);
    assert!(big.len() * 3 > MAX_EXPANDED_BYTES && big.len() * 2 < MAX_EXPANDED_BYTES);
    for name in ["b0", "b1", "b2"] {
        project.write(&format!("{name}.wgsl"), &big);
    }
    let path = project.write("big.wgsl", "#include \"b0.wgsl\"\n#include \"b1.wgsl\"\n#include \"b2.wgsl\"\n");
    let error = pipewright::shader::load_shader(&sources, &path, None).expect_err("past the total size");
    let text = error.into_report(&sources).render();
    assert!(text.contains(&format!("#include expands the shader past {MAX_EXPANDED_BYTES} bytes")), "{text}");
    assert!(text.contains("big.wgsl:3:1"), "{text}");
}

/// A GLSL fragment shader (from a Shadertoy port) passing a vector component as an `inout` argument: naga 30
/// validates it, then its SPIR-V backend panics ("Expression [N] is not cached!").
const INOUT_COMPONENT: &str = "#version 450
layout(location = 0) in vec2 uv;
layout(location = 0) out vec4 color;
float pMod1(inout float p, float size) {
    float halfsize = size * 0.5;
    float c = floor((p + halfsize) / size);
    p = mod(p + halfsize, size) - halfsize;
    return c;
}
void main() {
    vec3 q = vec3(uv, 1.0);
    float cell = pMod1(q.z, 2.5);
    color = vec4(q, cell);
}
";

/// Row 2: `check` runs the SPIR-V backend `render` runs, so the shader that made `render` panic is a `check` error
/// naming the backend, the entry point and the file; `render` fails the same way, writes nothing and does not panic.
#[test]
fn a_shader_the_spirv_backend_cannot_compile_fails_check_located() {
    let project = Project::new();
    project.write("toy.frag", INOUT_COMPONENT);
    project.write("toy.ron", &Project::pipeline("toy.frag"));
    let result = measured(&[os("check"), project.path("toy.ron").as_os_str()], None);
    result.within(Duration::from_secs(30), CHECK_MEMORY);
    assert_eq!(result.code, Some(1), "{}", result.stderr);
    // At the component passed (`q.z` on line 12), with the construct named in the help.
    for part in [
        "GLSL backend error: naga's SPIR-V backend cannot compile entry point `main`",
        "toy.frag:12:25",
        "cannot write this expression (`.z`)",
        "a vector component passed as an `inout` or `out` argument",
    ] {
        assert!(result.stderr.contains(part), "expected `{part}` in\n{}", result.stderr);
    }
    let out = project.path("toy.png");
    let result = measured(&[os("render"), project.path("toy.ron").as_os_str(), os("-o"), out.as_os_str()], None);
    result.within(Duration::from_secs(60), RENDER_MEMORY);
    assert_eq!(result.code, Some(1), "{}", result.stderr);
    assert!(result.stderr.contains("naga's SPIR-V backend cannot compile"), "{}", result.stderr);
    assert!(!out.exists(), "no image from a failed render");
}

/// Row 10: past `ulimit -f` a write over an existing file fails with EFBIG (SIGXFSZ is ignored), leaves the old file
/// whole and no temporary file; a stale temporary file of ours beside a target goes with the next write to it.
/// `reference` writes without a GPU (lavapipe's memory is file-backed, so `ulimit -f` would stop the driver first).
#[test]
fn failed_writes_leave_no_temporary_files() {
    let project = Project::new();
    let target = project.write("kept.bin", "old");
    // 64×36 texels of 16 bytes: 36,884 bytes, past the 16 KiB limit.
    let scene = project.path("scene.ron");
    let args = [os("reference"), scene.as_os_str(), os("-o"), target.as_os_str(), os("--size"), os("64x36")];
    let result = measured(&args, Some(16 << 10));
    result.within(Duration::from_secs(60), CHECK_MEMORY);
    assert_eq!(result.code, Some(1), "{}", result.stderr);
    assert!(result.stderr.contains("cannot write") && result.stderr.contains("File too large"), "{}", result.stderr);
    assert_eq!(std::fs::read(&target).expect("read"), b"old");
    let temps = |dir: &std::path::Path| -> Vec<String> {
        let names = std::fs::read_dir(dir).expect("list").flatten().map(|e| e.file_name().to_string_lossy().into());
        names.filter(|n: &String| n.ends_with(".tmp")).collect()
    };
    assert!(temps(project.dir.path()).is_empty(), "{:?}", temps(project.dir.path()));
    // Stale (an hour old) temp files of this target go; a fresh one (a write in progress) and another target's stay.
    let hour_ago = std::time::SystemTime::now() - Duration::from_secs(3600);
    for name in [".kept.bin.AbC123.tmp", ".other.bin.AbC123.tmp", ".kept.bin.Fresh1.tmp"] {
        let file = std::fs::File::create(project.path(name)).expect("create");
        if !name.contains("Fresh") {
            file.set_modified(hour_ago).expect("set mtime");
        }
    }
    pipewright::fsio::write_atomic(&target, b"new").expect("write");
    let mut left = temps(project.dir.path());
    left.sort();
    assert_eq!(left, [".kept.bin.Fresh1.tmp", ".other.bin.AbC123.tmp"]);
}

/// Row 11: a scene file given to `check` says that it looks like one and how to check it.
#[test]
fn a_scene_file_given_as_a_pipeline_says_so() {
    let project = Project::new();
    let stderr = fails_with(&["check", &project.arg("scene.ron")], "Unexpected field named `camera`");
    assert!(stderr.contains("this looks like a scene file (`camera`, `objects`), not a pipeline file"), "{stderr}");
    assert!(stderr.contains("`scene: File(\"scene.ron\")`") && stderr.contains("--scene scene.ron"), "{stderr}");
}

/// Row 4: a function-local or private array past `MAX_INVOCATION_VARIABLE_BYTES` (render grew past 2 GiB or ran for
/// minutes on `array<f32, 100000000>`) is a `check` error at its declaration; one at the cap passes.
#[test]
fn huge_function_and_private_arrays_are_refused_at_their_declaration() {
    let cap = pipewright::shader::memory::MAX_INVOCATION_VARIABLE_BYTES;
    let project = Project::new();
    let shader = |declaration: &str, local: bool| {
        let (global, body) = if local {
            (String::new(), format!("    {declaration}\n"))
        } else {
            (format!("{declaration}\n"), String::new())
        };
        format!(
            "{global}@fragment\nfn main(@location(0) uv: vec2<f32>) -> @location(0) vec4<f32> {{\n{body}    a[0] = uv.x;\n    \
             return vec4<f32>(a[0], uv, 1.0);\n}}\n"
        )
    };
    project.write("arr.ron", &Project::pipeline("arr.wgsl"));
    for (declaration, local, line) in [
        ("var a: array<f32, 100000000>;", true, 3),
        ("var a: array<f32, 1000000>;", true, 3),
        ("var<private> a: array<f32, 1000000>;", false, 1),
    ] {
        project.write("arr.wgsl", &shader(declaration, local));
        let result = measured(&[os("check"), project.path("arr.ron").as_os_str()], None);
        result.within(Duration::from_secs(30), CHECK_MEMORY);
        assert_eq!(result.code, Some(1), "{declaration}: {}", result.stderr);
        let kind = if local { "function-local" } else { "private" };
        let expected = format!("{kind} variable `a` needs");
        assert!(
            result.stderr.contains(&expected) && result.stderr.contains(&format!("more than the {cap}")),
            "{}",
            result.stderr
        );
        assert!(result.stderr.contains(&format!("arr.wgsl:{line}:")), "{declaration}: {}", result.stderr);
    }
    let at_cap = format!("var a: array<f32, {}>;", cap / 4);
    project.write("arr.wgsl", &shader(&at_cap, true));
    let result = measured(&[os("check"), project.path("arr.ron").as_os_str()], None);
    result.within(Duration::from_secs(30), CHECK_MEMORY);
    assert_eq!(result.code, Some(0), "{}", result.stderr);
}
