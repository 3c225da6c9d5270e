//! Hostile and accidental input (issue 15): every reproducer of the table, each ending in a clear error or a
//! success, in bounded time, with no panic and no signal. CLI cases run the real binary; none needs a GPU (the
//! commands stop before rendering), though `check` uses the adapter's limits when one is present.

use std::io::Read;
use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};
use std::time::{Duration, Instant};

use pipewright::diag::Sources;

fn root() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
}

/// Longest any case may take; a blocked FIFO read or a runaway read of `/dev/zero` would pass it.
const CASE_LIMIT: Duration = Duration::from_secs(60);

/// Runs the CLI with `args` in the crate root, killing it past [`CASE_LIMIT`] (then the test fails).
fn pipewright(args: &[&str], env: &[(&str, &str)]) -> Output {
    let mut command = Command::new(env!("CARGO_BIN_EXE_pipewright"));
    command.current_dir(root()).args(args).stdin(Stdio::null()).stdout(Stdio::piped()).stderr(Stdio::piped());
    command.env_remove("NO_COLOR");
    for (key, value) in env {
        command.env(key, value);
    }
    let mut child = command.spawn().expect("start pipewright");
    let started = Instant::now();
    let (mut out, mut err) = (child.stdout.take().expect("stdout"), child.stderr.take().expect("stderr"));
    let out_reader = std::thread::spawn(move || {
        let mut bytes = Vec::new();
        let _ = out.read_to_end(&mut bytes);
        bytes
    });
    let err_reader = std::thread::spawn(move || {
        let mut bytes = Vec::new();
        let _ = err.read_to_end(&mut bytes);
        bytes
    });
    let status = loop {
        if let Some(status) = child.try_wait().expect("wait") {
            break status;
        }
        if started.elapsed() > CASE_LIMIT {
            let _ = child.kill();
            panic!("{args:?} did not finish within {CASE_LIMIT:?}");
        }
        std::thread::sleep(Duration::from_millis(20));
    };
    Output { status, stdout: out_reader.join().expect("stdout"), stderr: err_reader.join().expect("stderr") }
}

/// Asserts a clean failure: exit code 1 (no signal, no panic) and `expected` in stderr; returns stderr.
fn fails_with(args: &[&str], expected: &str) -> String {
    let result = pipewright(args, &[]);
    let stderr = String::from_utf8_lossy(&result.stderr).into_owned();
    assert_eq!(result.status.code(), Some(1), "{args:?}: {stderr}");
    assert!(!stderr.contains("panicked"), "{args:?}: {stderr}");
    assert!(stderr.contains(expected), "{args:?}: expected `{expected}` in\n{stderr}");
    stderr
}

/// A scratch directory with a one-pass pipeline (`pipeline.ron` → `shader.wgsl`) and a scene pipeline
/// (`scene_pipeline.ron` → `scene.ron` → `gbuffer.wgsl`).
struct Project {
    dir: tempfile::TempDir,
}

const FULLSCREEN_SHADER: &str = "@fragment
fn main(@location(0) uv: vec2<f32>) -> @location(0) vec4<f32> {
    return vec4<f32>(uv, 0.0, 1.0);
}
";

const SCENE_SHADER: &str = "struct Frame { view_proj: mat4x4<f32> }
struct Object { model: mat4x4<f32>, base_color: vec4<f32> }
@group(0) @binding(0) var<uniform> frame: Frame;
@group(0) @binding(1) var<uniform> obj: Object;
@vertex
fn vs_main(@location(0) position: vec3<f32>) -> @builtin(position) vec4<f32> {
    return frame.view_proj * obj.model * vec4<f32>(position, 1.0);
}
@fragment
fn fs_main() -> @location(0) vec4<f32> {
    return obj.base_color;
}
";

impl Project {
    fn new() -> Self {
        let project = Self { dir: tempfile::tempdir().expect("temp dir") };
        project.write("shader.wgsl", FULLSCREEN_SHADER);
        project.write("gbuffer.wgsl", SCENE_SHADER);
        project.write("pipeline.ron", &Self::pipeline("shader.wgsl"));
        project.write("scene.ron", &Self::scene("Cuboid(size: (1.0, 1.0, 1.0))"));
        project.write("scene_pipeline.ron", &Self::scene_pipeline("File(\"scene.ron\")", "(0.0, 0.0, 0.0, 1.0)"));
        project
    }

    fn pipeline(shader: &str) -> String {
        format!(
            "(textures: {{ \"out\": (format: Rgba8Unorm) }}, passes: [Fullscreen(name: \"p\", shader: \"{shader}\", \
             writes: [\"out\"])], output: \"out\")\n"
        )
    }

    fn scene(mesh: &str) -> String {
        format!("(\n    camera: (eye: (0.0, 1.0, 3.0), target: (0.0, 0.0, 0.0)),\n    objects: [(mesh: {mesh})],\n)\n")
    }

    fn scene_pipeline(scene: &str, clear: &str) -> String {
        format!(
            "(\n    scene: {scene},\n    textures: {{ \"out\": (format: Rgba8Unorm), \"depth\": (format: \
             Depth32Float) }},\n    passes: [\n        Scene(name: \"draw\", shader: \"gbuffer.wgsl\", writes: \
             [\"out\"], depth: \"depth\", clear: {clear}),\n    ],\n    output: \"out\",\n)\n"
        )
    }

    fn path(&self, name: &str) -> PathBuf {
        self.dir.path().join(name)
    }

    fn arg(&self, name: &str) -> String {
        self.path(name).to_string_lossy().into_owned()
    }

    fn write(&self, name: &str, text: &str) -> PathBuf {
        let path = self.path(name);
        std::fs::write(&path, text).expect("write fixture");
        path
    }

    #[cfg(unix)]
    fn fifo(&self, name: &str) -> PathBuf {
        let path = self.path(name);
        let c_path = std::ffi::CString::new(path.to_string_lossy().as_bytes()).expect("path");
        // SAFETY: a valid NUL-terminated path; mkfifo only creates a file system node.
        let result = unsafe { libc::mkfifo(c_path.as_ptr(), 0o600) };
        assert_eq!(result, 0, "mkfifo {}", path.display());
        path
    }
}

/// The first `check --json` diagnostic of `pipeline`, with its location asserted present.
fn json_first(project: &Project, pipeline: &str) -> serde_json::Value {
    let result = pipewright(&["check", "--json", &project.arg(pipeline)], &[]);
    let stdout = String::from_utf8_lossy(&result.stdout);
    assert_eq!(result.status.code(), Some(1), "{stdout}\n{}", String::from_utf8_lossy(&result.stderr));
    let report: serde_json::Value = serde_json::from_str(&stdout).expect("valid JSON");
    let first = report[0]["diagnostics"][0].clone();
    assert!(first["file"].is_string() && first["line"].is_u64() && first["column"].is_u64(), "{first}");
    first
}

#[test]
fn deep_expressions_compile_or_fail_located_never_abort() {
    let sources = Sources::new();
    let project = Project::new();
    for (terms, ok) in [(20_000, true), (200_000, false)] {
        let sum = vec!["x"; terms].join(" + ");
        let text = format!("fn f(x: f32) -> f32 {{\n    return {sum};\n}}\n{FULLSCREEN_SHADER}");
        let path = project.write("deep.wgsl", &text);
        // A test thread has a 2 MiB stack: naga's own thread is what keeps this from overflowing.
        match pipewright::shader::load_shader(&sources, &path, None) {
            Ok(_) => assert!(ok, "{terms} terms compiled, expected the complexity limit"),
            Err(error) => {
                let text = error.into_report(&sources).render();
                assert!(!ok, "{terms} terms: {text}");
                assert!(text.contains("statement too complex"), "{text}");
                assert!(text.contains("deep.wgsl:2:"), "{text}");
            }
        }
    }
    project.write("pipeline.ron", &Project::pipeline("deep.wgsl"));
    let first = json_first(&project, "pipeline.ron");
    assert_eq!(first["line"], 2, "{first}");
}

#[cfg(unix)]
#[test]
fn devices_and_fifos_as_inputs_are_refused_at_once() {
    let project = Project::new();
    let fifo = project.fifo("pipe");
    let fifo = fifo.to_string_lossy().into_owned();
    for device in ["/dev/zero", "/dev/urandom", fifo.as_str()] {
        let what = if device == fifo { "a FIFO (named pipe)" } else { "a character device" };
        // The shader, an #include, `scene: File(..)`, `--scene`, an OBJ and an mtllib.
        project.write("p_shader.ron", &Project::pipeline(device));
        fails_with(&["check", &project.arg("p_shader.ron")], what);
        project.write("inc.wgsl", &format!("#include \"{device}\"\n{FULLSCREEN_SHADER}"));
        project.write("p_include.ron", &Project::pipeline("inc.wgsl"));
        let stderr = fails_with(&["check", &project.arg("p_include.ron")], what);
        assert!(stderr.contains("inc.wgsl:1:1"), "the #include line is named: {stderr}");
        project.write("p_scene.ron", &Project::scene_pipeline(&format!("File(\"{device}\")"), "(0.0, 0.0, 0.0, 1.0)"));
        fails_with(&["check", &project.arg("p_scene.ron")], what);
        let out = project.arg("out.png");
        fails_with(&["render", &project.arg("scene_pipeline.ron"), "-o", &out, "--scene", device], what);
        project.write("obj_scene.ron", &Project::scene(&format!("Obj(path: \"{device}\")")));
        project.write("p_obj.ron", &Project::scene_pipeline("File(\"obj_scene.ron\")", "(0.0, 0.0, 0.0, 1.0)"));
        fails_with(&["check", &project.arg("p_obj.ron")], what);
        project.write("m.obj", &format!("mtllib {device}\nv 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n"));
        project.write("mtl_scene.ron", &Project::scene("Obj(path: \"m.obj\")"));
        project.write("p_mtl.ron", &Project::scene_pipeline("File(\"mtl_scene.ron\")", "(0.0, 0.0, 0.0, 1.0)"));
        let result = pipewright(&["check", &project.arg("p_mtl.ron")], &[]);
        let stderr = String::from_utf8_lossy(&result.stderr);
        assert!(result.status.success(), "a broken mtllib only costs the colour: {stderr}");
        assert!(stderr.contains("m.obj:1: cannot read material library") && stderr.contains(what), "{stderr}");
    }
}

#[test]
fn oversized_obj_and_mtl_are_refused_by_their_caps() {
    let project = Project::new();
    // Sparse: 1 GiB long, nothing written.
    let big = std::fs::File::create(project.path("big.obj")).expect("create");
    big.set_len(1 << 30).expect("set_len");
    project.write("obj_scene.ron", &Project::scene("Obj(path: \"big.obj\")"));
    project.write("p.ron", &Project::scene_pipeline("File(\"obj_scene.ron\")", "(0.0, 0.0, 0.0, 1.0)"));
    fails_with(&["check", &project.arg("p.ron")], "an OBJ file may have at most 536870912 bytes");
    let big = std::fs::File::create(project.path("big.mtl")).expect("create");
    big.set_len(1 << 30).expect("set_len");
    let obj = pipewright::mesh::load_obj(
        &project.write("m.obj", "mtllib big.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n"),
        &pipewright::mesh::ObjOptions::default(),
    )
    .expect("the mesh loads without its materials");
    assert!(obj.warnings[0].message.contains("a material library may have at most 16777216 bytes"), "{obj:?}");
}

#[test]
fn meshes_past_the_buffer_limit_are_located_errors() {
    let project = Project::new();
    let scene = Project::scene("Plane(size: (1.0, 1.0), subdivisions: 3345)");
    project.write("scene.ron", &scene);
    let stderr = fails_with(&["check", &project.arg("scene_pipeline.ron")], "above the 268435456-byte buffer limit");
    assert!(stderr.contains("scene.ron:3:"), "at the object's mesh: {stderr}");
    // Just under the limit (3344² quads × 6 indices × 4 bytes < 256 MiB) is fine by the estimate.
    let limits = pipewright::limits::DeviceLimits::webgpu_default();
    let plane = pipewright::mesh::ProceduralMesh::Plane { size: [1.0, 1.0], subdivisions: 3344 };
    assert!(pipewright::scene::limits::check_procedural(&plane, &limits).is_ok());
}

#[test]
fn textures_past_the_device_limit_are_located_errors() {
    let project = Project::new();
    let pipeline = project.path("pipeline.ron");
    let loaded = pipewright::load(&pipeline).expect("loads");
    let mut options = pipewright::graph::CompileOptions::new(9000, 100);
    let text = loaded.compile(&options).expect_err("above WebGPU's 8192").to_string();
    assert!(text.contains("above 8192 pixels per side (the WebGPU default limits"), "{text}");
    assert!(text.contains("pipeline.ron:1:"), "{text}");
    options.limits.max_texture_side = 16384;
    options.limits.source = pipewright::limits::LimitsSource::Adapter("test adapter".into());
    loaded.compile(&options).expect("within an adapter's 16384");
}

#[test]
fn thousands_of_errors_print_a_bounded_report() {
    let project = Project::new();
    let members: Vec<String> = (0..2000).map(|i| format!("m{i}: f32")).collect();
    let shader = format!(
        "struct P {{ {} }}\n@group(0) @binding(0) var<uniform> params: P;\n@fragment\nfn main() -> @location(0) \
         vec4<f32> {{ return vec4<f32>(params.m0); }}\n",
        members.join(", ")
    );
    project.write("shader.wgsl", &shader);
    let started = Instant::now();
    let stderr = fails_with(&["check", &project.arg("pipeline.ron")], "… and 1,980 more not shown (1,980 errors");
    assert!(stderr.len() < 200_000, "{} bytes of diagnostics", stderr.len());
    // The struct line is shown once, not once per error.
    assert_eq!(stderr.matches("m1999: f32").count(), 1, "{}", &stderr[..2000.min(stderr.len())]);
    assert!(started.elapsed() < CASE_LIMIT);
}

#[test]
fn reference_writes_only_its_own_extension_and_never_an_input() {
    let project = Project::new();
    let scene = project.arg("scene.ron");
    let before = std::fs::read(&scene).expect("read");
    fails_with(&["reference", &scene, "-o", &scene], "the reference file must end in .bin or .exr or .npy");
    fails_with(
        &["reference", &scene, "-o", &project.arg("out.png")],
        "the reference file must end in .bin or .exr or .npy",
    );
    // A `.bin` whose preview would replace the scene's own `.png`-named input.
    let triangle = "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n";
    project.write("shot.png", triangle);
    project.write("shot_scene.ron", &Project::scene("Obj(path: \"shot.png\")"));
    fails_with(&["reference", &project.arg("shot_scene.ron"), "-o", &project.arg("shot.bin")], "is an input");
    assert_eq!(std::fs::read(&scene).expect("read"), before, "the scene is untouched");
    assert_eq!(std::fs::read(project.path("shot.png")).expect("read"), triangle.as_bytes());
    let result = pipewright(&["reference", &scene, "-o", &project.arg("r.bin"), "--radius", "NaN"], &[]);
    assert_eq!(result.status.code(), Some(2), "clap's usage error");
    assert!(String::from_utf8_lossy(&result.stderr).contains("the radius must be positive"));
}

/// Past `MAX_REFERENCE_TRIANGLES` (6,000,000) the tracer refuses before building anything (at up to 320 bytes a
/// triangle its scene would need 2.1 GiB here), naming the count, the limit, the bytes a triangle and the largest
/// object; nothing is written. Seven objects share one plane mesh, so the scene itself stays small.
#[test]
fn reference_refuses_a_scene_past_its_triangle_limit() {
    let project = Project::new();
    let tile = |i: usize| {
        format!(
            "(name: Some(\"tile{i}\"), mesh: Plane(size: (1.0, 1.0), subdivisions: 710), transform: (translation: ({i}.0, 0.0, 0.0)))"
        )
    };
    let objects: Vec<String> = (0..7).map(tile).collect();
    let text = format!(
        "(\n    camera: (eye: (0.0, 1.0, 3.0), target: (0.0, 0.0, 0.0)),\n    objects: [{}],\n)\n",
        objects.join(", ")
    );
    project.write("tiles.ron", &text);
    let out = project.arg("tiles.bin");
    let stderr = fails_with(&["reference", &project.arg("tiles.ron"), "-o", &out], "the reference tracer takes");
    let (per_tile, limit) = (2 * 710 * 710, pipewright::reference::MAX_REFERENCE_TRIANGLES);
    assert!(7 * per_tile > limit && 5 * per_tile < limit);
    for part in [
        format!("the scene has {} triangles, more than the {limit}", 7 * per_tile),
        format!("up to {} bytes a triangle", pipewright::reference::REFERENCE_BYTES_PER_TRIANGLE),
        "2.1 GiB here".into(),
        format!("`tile0`, has {per_tile}"),
    ] {
        assert!(stderr.contains(&part), "expected `{part}` in\n{stderr}");
    }
    assert!(!project.path("tiles.bin").exists() && !project.path("tiles.png").exists());
}

#[test]
fn bad_outputs_fail_before_rendering_and_truncate_nothing() {
    let project = Project::new();
    let pipeline = project.arg("pipeline.ron");
    let existing = project.write("existing.jpg", "precious");
    fails_with(
        &["render", &pipeline, "-o", &existing.to_string_lossy()],
        "the texture file must end in .png or .exr or .npy",
    );
    assert_eq!(std::fs::read(&existing).expect("read"), b"precious");
    std::fs::create_dir(project.path("dir.png")).expect("mkdir");
    fails_with(&["render", &pipeline, "-o", &project.arg("dir.png")], "it is a directory");
    #[cfg(unix)]
    fails_with(&["render", &pipeline, "-o", "/dev/null"], "must end in .png or .exr or .npy");
    fails_with(&["render", &pipeline, "-o", &pipeline], "must end in .png or .exr or .npy");
    // An atomic write that fails leaves the old file whole.
    let target = project.write("kept.png", "old");
    let error = pipewright::fsio::write_atomic(&target.join("child"), b"new").expect_err("not a directory");
    assert!(error.to_string().contains("kept.png"), "{error}");
    assert_eq!(std::fs::read(&target).expect("read"), b"old");
}

#[test]
fn a_closed_stdout_ends_quietly() {
    let mut child = Command::new(env!("CARGO_BIN_EXE_pipewright"))
        .current_dir(root())
        .args(["plan", "pipelines/ssao_toon.ron"])
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("start");
    drop(child.stdout.take());
    let result = child.wait_with_output().expect("wait");
    let stderr = String::from_utf8_lossy(&result.stderr);
    assert!(matches!(result.status.code(), Some(0 | 141)), "{:?}: {stderr}", result.status);
    assert!(!stderr.contains("panicked"), "{stderr}");
}

#[test]
fn colour_only_on_a_terminal_or_when_asked() {
    let project = Project::new();
    project.write("pipeline.ron", "(passes: [], output: \"nope\"");
    let broken = project.arg("pipeline.ron");
    let esc = |args: &[&str], env: &[(&str, &str)]| {
        let result = pipewright(args, env);
        String::from_utf8_lossy(&result.stderr).contains('\u{1b}')
    };
    assert!(!esc(&["check", &broken], &[]), "a pipe gets no colour");
    assert!(esc(&["check", "--color", "always", &broken], &[]));
    assert!(!esc(&["check", "--color", "never", &broken], &[]));
    assert!(esc(&["check", "--color", "always", &broken], &[("NO_COLOR", "1")]), "the flag beats NO_COLOR");
}

#[test]
fn script_arguments_are_validated_with_their_line() {
    for bad in ["wait-reload inf", "wait-reload NaN", "wait-reload -1", "frames -3", "frames 1e9"] {
        let text = format!("frames 1\n{bad}\n");
        let error = pipewright::live::script::parse(&text).expect_err(bad).to_string();
        assert!(error.starts_with("script line 2:"), "{bad}: {error}");
    }
    let project = Project::new();
    let script = project.write("s.txt", "frames 2\nwait-reload inf\n");
    fails_with(&["run", &project.arg("pipeline.ron"), "--script", &script.to_string_lossy()], "s.txt: script line 2");
}

#[test]
fn montage_sizes_and_float_headers_are_checked() {
    let project = Project::new();
    let pipeline = project.arg("pipeline.ron");
    let out = project.arg("m.png");
    fails_with(&["montage", &out, &pipeline, &pipeline, "--size", "4000000000x4000000000"], "too large");
    fails_with(&["montage", &out, &pipeline, &pipeline, "--size", "16000x16000"], "more than the 1073741824 bytes");
    for (width, height, channels) in [(u32::MAX, u32::MAX, 4), (0x4000_0000, 4, 4), (2, 2, 0), (2, 2, 9)] {
        let mut bytes = b"PWF32\0\0\0".to_vec();
        for word in [width, height, channels] {
            bytes.extend_from_slice(&word.to_le_bytes());
        }
        bytes.extend_from_slice(&[0; 16]);
        let error = pipewright::output::FloatBuffer::from_bytes(&bytes).expect_err("corrupt header").to_string();
        assert!(error.contains("channels") || error.contains("needs"), "{error}");
    }
}

#[test]
fn non_finite_values_are_rejected_at_their_location() {
    let project = Project::new();
    project.write("p.ron", &Project::scene_pipeline("File(\"scene.ron\")", "(0.0, NaN, 0.0, 1.0)"));
    let stderr = fails_with(&["check", &project.arg("p.ron")], "the clear value must be finite");
    assert!(stderr.contains("p.ron:5:"), "{stderr}");
    let uniforms = "(uniforms: { \"tint\": Color(value: (1.0, inf, 0.0, 1.0)) }, textures: { \"out\": (format: \
                    Rgba8Unorm, init: Constant((NaN, 0.0, 0.0, 1.0))) },\n passes: [Fullscreen(name: \"p\", shader: \
                    \"shader.wgsl\", writes: [\"out\"])], output: \"out\")";
    project.write("u.ron", uniforms);
    let stderr =
        fails_with(&["check", &project.arg("u.ron")], "uniform `tint`: every component and bound must be finite");
    assert!(stderr.contains("texture `out`: the constant content must be finite"), "{stderr}");
    let scene = "(camera: (eye: (0.0, 1.0, 3.0), target: (0.0, 0.0, 0.0)),\n objects: [(mesh: Cuboid(size: (1.0, \
                 1.0, 1.0)), color: Some((NaN, 0.0, 0.0)))])";
    project.write("scene.ron", scene);
    let stderr = fails_with(&["check", &project.arg("scene_pipeline.ron")], "object 0: the colour must be finite");
    assert!(stderr.contains("scene.ron:2:"), "{stderr}");
    // OBJ `Kd` NaN: the colour is dropped with a warning at the MTL line, and `check` prints it.
    project.write("m.mtl", "newmtl a\nKd NaN 0 0\n");
    project.write("m.obj", "mtllib m.mtl\nusemtl a\nv 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n");
    project.write("scene.ron", &Project::scene("Obj(path: \"m.obj\")"));
    let result = pipewright(&["check", &project.arg("scene_pipeline.ron")], &[]);
    let stderr = String::from_utf8_lossy(&result.stderr);
    assert!(result.status.success(), "{stderr}");
    assert!(stderr.contains("m.mtl:2: Kd is not finite"), "{stderr}");
}

#[test]
fn unspanned_errors_get_a_location() {
    let project = Project::new();
    // Invalid UTF-8 in a shader and in a pipeline file.
    let mut bytes = FULLSCREEN_SHADER.as_bytes().to_vec();
    bytes.splice(20..20, [0xff, 0xfe]);
    std::fs::write(project.path("shader.wgsl"), &bytes).expect("write");
    let first = json_first(&project, "pipeline.ron");
    assert_eq!((first["line"].as_u64(), first["column"].as_u64()), (Some(2), Some(11)), "{first}");
    let mut bytes = Project::pipeline("x.wgsl").into_bytes();
    bytes.insert(3, 0xc3);
    std::fs::write(project.path("bad.ron"), &bytes).expect("write");
    let first = json_first(&project, "bad.ron");
    assert!(first["message"].as_str().is_some_and(|m| m.contains("not valid UTF-8")), "{first}");
    // naga's parser recursion limit (brackets nested past 200).
    let nested = format!("{}x{}", "(".repeat(300), ")".repeat(300));
    project.write("shader.wgsl", &format!("fn f(x: f32) -> f32 {{\n    return {nested};\n}}\n{FULLSCREEN_SHADER}"));
    let first = json_first(&project, "pipeline.ron");
    assert_eq!(first["line"], 2, "{first}");
    // naga's `Invalid image [1]` (a type resolution error without a span): at the image builtin call.
    let image = "@group(0) @binding(0) var smp: sampler;\n@fragment\nfn main(@location(0) uv: vec2<f32>) -> \
                 @location(0) vec4<f32> {\n    let d = textureDimensions(smp);\n    return vec4<f32>(uv, 0.0, 1.0);\n}\n";
    project.write("shader.wgsl", image);
    let first = json_first(&project, "pipeline.ron");
    assert!(first["message"].as_str().is_some_and(|m| m.contains("Invalid image")), "{first}");
    assert_eq!((first["line"].as_u64(), first["column"].as_u64()), (Some(4), Some(13)), "{first}");
}

#[test]
fn a_two_vertex_face_is_a_warning_with_its_line() {
    let project = Project::new();
    project.write("m.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\nf 1 2\nf 3 2 1\n");
    project.write("scene.ron", &Project::scene("Obj(path: \"m.obj\")"));
    let result = pipewright(&["check", &project.arg("scene_pipeline.ron")], &[]);
    let stderr = String::from_utf8_lossy(&result.stderr);
    assert!(result.status.success(), "{stderr}");
    assert!(stderr.contains("m.obj:5: face with 2 vertices ignored"), "{stderr}");
}

#[cfg(unix)]
#[path = "hostile/round_two.rs"]
mod round_two;

#[path = "hostile/round_three.rs"]
mod round_three;
