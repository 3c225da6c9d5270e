//! The soak test: one scripted live session (a real window, under Xvfb in CI) of hundreds of saves over every kind of
//! file the pipeline reads — each shader, an include, the scene, a mesh, the pipeline file — made the ways editors
//! save (rename into place, in place, delete + create, empty then full), valid and invalid, interleaved.
//!
//! After each valid save the next frame must differ from the last good one and equal a fresh headless render of the
//! same files; after each invalid one the last good frame must stay and the panel must show exactly one located
//! error. At the end, process RSS and wgpu-hal's texture + buffer memory must be within the stated bounds of what
//! they were after warm-up.
//!
//! `PIPEWRIGHT_SOAK_SAVES=1000` runs a longer session (default 200 saves).

mod live_support;
mod support;

use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::process::Command;
use std::time::Instant;

use pipewright::live::LiveSession;

use live_support::project_copy;

/// Saves in the default run.
const DEFAULT_SAVES: usize = 200;
/// Saves before the memory mark (warm-up: caches, driver pools, egui's font atlas).
const WARM_UP_SAVES: usize = 12;
/// Most the process RSS may grow from the mark to the end, MiB.
const RSS_BOUND_MIB: f64 = 48.0;
/// What each new shader text after the mark may add to that (every valid shader save is new text): below
/// pipewright, a new text's pipelines cost memory that is not given back (docs/live.md, "Memory over new shader
/// texts"; a scene pass's text compiles a vertex and a fragment stage), MiB.
const RSS_PER_NEW_TEXT_MIB: f64 = 0.5;
/// Most wgpu-hal's texture + buffer memory may grow from the mark to the end, MiB.
const GPU_BOUND_MIB: f64 = 1.0;
/// The lighting shader's last line (the reload test swaps it).
const LIGHTING_RETURN: &str = "return vec4<f32>(s.albedo * i * u.light_color, 1.0);";
/// Output size (small: the session is about the reload loop, not fill rate).
const SIZE: &str = "160x90";

/// A file the session edits, its valid versions (each renders differently from the other) and its invalid ones.
struct Edited {
    path: &'static str,
    valid: [String; 2],
    invalid: Vec<String>,
}

fn replaced(text: &str, from: &str, to: &str) -> String {
    assert!(text.contains(from), "`{from}` is not in the file: the soak test's edit needs updating");
    text.replace(from, to)
}

fn edited_files(dir: &Path) -> Vec<Edited> {
    let read = |p: &str| std::fs::read_to_string(dir.join(p)).expect(p);
    let wgsl = |path: &'static str, from: &str, to: &str| {
        let a = read(path);
        let b = replaced(&a, from, to);
        let broken = format!("{a}\nfn broken( {{\n");
        Edited { path, valid: [a, b], invalid: vec![broken, String::new()] }
    };
    let scene = read("assets/scenes/with_mesh.ron");
    let pipeline = read("pipelines/soak.ron");
    let ambient = "\"ambient2\":                 F32(value: 0.1,";
    vec![
        wgsl("shaders/gbuffer.wgsl", "out.albedo = obj.base_color;", "out.albedo = obj.base_color.bgra;"),
        wgsl(
            "shaders/ssao_paper.wgsl",
            "return vec4<f32>(ao, ao, ao, 1.0);",
            // Inverted, not scaled: with the include's `ceil` bands and the larger `ambient2`, a halved AO can stay
            // inside every pixel's band at this size (seen in the 1000-save run).
            "return vec4<f32>(1.0 - ao, ao, ao, 1.0);",
        ),
        wgsl("shaders/blur_gauss3x3.wgsl", "return vec4<f32>(v, v, v, 1.0);", "return vec4<f32>(v * 0.8, v, v, 1.0);"),
        wgsl(
            "shaders/toon_lighting.wgsl",
            "return vec4<f32>(s.albedo * i * u.light_color, 1.0);",
            "return vec4<f32>(s.albedo * i * u.light_color * 0.5, 1.0);",
        ),
        wgsl("shaders/outline_paper.wgsl", "u.outline_color.rgb, u.outline_color.a", "vec3<f32>(0.0, 1.0, 1.0), 1.0"),
        // The include (toon_lighting.wgsl pastes it in).
        wgsl("shaders/lighting.wgsl", "return floor(i * b) / b;", "return ceil(i * b) / b;"),
        Edited {
            path: "assets/scenes/with_mesh.ron",
            valid: [scene.clone(), replaced(&scene, "(0.6, 0.3, 0.7)", "(0.2, 0.8, 0.3)")],
            invalid: vec![format!("{scene}\n)"), String::new()],
        },
        Edited {
            path: "assets/meshes/box.obj",
            valid: [live_support::box_obj(0.8), live_support::box_obj(1.3)],
            invalid: vec![format!("{}f 1 2 99\n", live_support::box_obj(0.8))],
        },
        Edited {
            path: "pipelines/soak.ron",
            valid: [pipeline.clone(), replaced(&pipeline, ambient, &ambient.replace("0.1", "0.4"))],
            invalid: vec![replaced(&pipeline, "passes: [", "passes: [["), String::new()],
        },
    ]
}

/// A small deterministic generator (the session is the same every run).
struct Lcg(u64);

impl Lcg {
    fn next(&mut self, n: usize) -> usize {
        self.0 = self.0.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
        ((self.0 >> 33) % n as u64) as usize
    }
}

const METHODS: [&str; 4] = ["copy", "write", "recreate", "empty-then"];

/// Writes the variants under `dir/variants` and returns the script and the number of saves of each kind.
fn script(dir: &Path, saves: usize) -> (String, Counts) {
    let files = edited_files(dir);
    let variants = dir.join("variants");
    std::fs::create_dir_all(&variants).expect("mkdir");
    let variant = |file: usize, name: &str, text: &str| -> PathBuf {
        let path = variants.join(format!("{file}-{name}"));
        std::fs::write(&path, text).expect("write");
        path
    };
    let mut out = String::from("frames 2\nexpect-frame headless\n");
    let mut counts = Counts::default();
    let mut version = vec![0usize; files.len()];
    let mut rng = Lcg(12);
    let save =
        |out: &mut String, counts: &mut Counts, file: usize, text: &str, name: &str, valid: bool, rng: &mut Lcg| {
            let target = dir.join(files[file].path);
            // Every valid shader save is a text never seen before (what typing does): it compiles a new pipeline.
            let fresh = format!("{text}\n// save {}\n", counts.total());
            let new_text = valid && files[file].path.ends_with(".wgsl");
            let source = variant(file, &format!("{name}-{}", counts.total()), if new_text { &fresh } else { text });
            let method = if !valid && text.is_empty() {
                "truncate"
            } else if valid || rng.next(2) == 0 {
                METHODS[rng.next(METHODS.len())]
            } else {
                "copy"
            };
            if method == "truncate" {
                let _ = writeln!(out, "truncate {}", target.display());
            } else {
                let _ = writeln!(out, "{method} {} {}", source.display(), target.display());
            }
            let checks = if valid {
                "expect ok\nframes 1\nexpect-frame changed\nexpect-frame headless"
            } else {
                "expect error\nframes 1\nexpect-frame unchanged"
            };
            let _ = writeln!(out, "wait-reload 60\n{checks}");
            counts.add(files[file].path, method, valid);
            if new_text && counts.total() > WARM_UP_SAVES {
                counts.new_texts_after_mark += 1;
            }
        };
    let mut marked = false;
    while counts.total() < saves {
        if !marked && counts.total() >= WARM_UP_SAVES {
            out.push_str("mark-memory\n");
            marked = true;
        }
        let file = rng.next(files.len());
        if rng.next(10) < 3 {
            // A broken save, then the fix (to the other valid version, so the fix shows).
            let invalid = &files[file].invalid[rng.next(files[file].invalid.len())];
            save(&mut out, &mut counts, file, invalid, "invalid", false, &mut rng);
        }
        version[file] = 1 - version[file];
        let text = files[file].valid[version[file]].clone();
        save(&mut out, &mut counts, file, &text, &format!("v{}", version[file]), true, &mut rng);
    }
    let rss_bound = RSS_BOUND_MIB + RSS_PER_NEW_TEXT_MIB * counts.new_texts_after_mark as f64;
    let _ = writeln!(out, "expect-memory {rss_bound} {GPU_BOUND_MIB}\nquit");
    (out, counts)
}

#[derive(Default)]
struct Counts {
    by_file: std::collections::BTreeMap<String, usize>,
    by_method: std::collections::BTreeMap<String, usize>,
    valid: usize,
    invalid: usize,
    /// Valid shader saves (each a new text) after the memory mark.
    new_texts_after_mark: usize,
}

impl Counts {
    fn add(&mut self, file: &str, method: &str, valid: bool) {
        *self.by_file.entry(file.to_owned()).or_default() += 1;
        *self.by_method.entry(method.to_owned()).or_default() += 1;
        if valid {
            self.valid += 1;
        } else {
            self.invalid += 1;
        }
    }

    fn total(&self) -> usize {
        self.valid + self.invalid
    }
}

#[test]
#[ignore = "opens a window: needs a display (CI runs it under Xvfb with --include-ignored)"]
fn hundreds_of_saves_of_every_file_kind_every_way_stay_correct_and_flat_in_memory() {
    assert!(std::env::var_os("DISPLAY").is_some(), "DISPLAY is not set: run under Xvfb (see .ci/run)");
    let saves = match std::env::var("PIPEWRIGHT_SOAK_SAVES") {
        Ok(n) => n.parse().unwrap_or_else(|_| panic!("PIPEWRIGHT_SOAK_SAVES={n} is not a count")),
        Err(_) => DEFAULT_SAVES,
    };
    let dir = project_copy();
    let kept;
    let t: &Path = if std::env::var_os("PIPEWRIGHT_SOAK_KEEP").is_some() {
        // For a look afterwards: the project, the variants and script.txt stay.
        kept = dir.keep();
        println!("soak project kept in {}", kept.display());
        &kept
    } else {
        dir.path()
    };
    let (text, counts) = script(t, saves);
    assert!(counts.by_file.len() == 9 && counts.by_method.len() == 5, "every file and way: {:?}", counts.by_method);
    std::fs::write(t.join("script.txt"), text).expect("write");
    let started = std::time::Instant::now();
    let result = Command::new(env!("CARGO_BIN_EXE_pipewright"))
        .args(["run", &t.join("pipelines/soak.ron").display().to_string(), "--size", SIZE, "--script"])
        .arg(t.join("script.txt"))
        .output()
        .expect("run pipewright");
    let stdout = String::from_utf8_lossy(&result.stdout);
    let stderr = String::from_utf8_lossy(&result.stderr);
    let tail = |s: &str| s.lines().rev().take(40).collect::<Vec<_>>().into_iter().rev().collect::<Vec<_>>().join("\n");
    assert!(result.status.success(), "the session failed:\n{}\n{}", tail(&stdout), tail(&stderr));
    // Every check ran: one `expect` per save, a frame check per save, and the memory check.
    assert_eq!(stdout.matches("expect ok: yes").count(), counts.valid);
    assert_eq!(stdout.matches("expect error: yes").count(), counts.invalid);
    assert_eq!(stdout.matches("expect-frame Headless: yes").count(), counts.valid + 1);
    assert_eq!(stdout.matches("expect-frame Changed: yes").count(), counts.valid);
    assert_eq!(stdout.matches("expect-frame Unchanged: yes").count(), counts.invalid);
    let memory: Vec<&str> = stdout.lines().filter(|l| l.starts_with("memory")).collect();
    assert_eq!(memory.len(), 2, "{stdout}");
    let latencies: Vec<f64> = stdout
        .lines()
        .filter_map(|l| l.strip_prefix("reload latency: "))
        .filter_map(|l| l.split(' ').next()?.parse().ok())
        .collect();
    let mut sorted = latencies.clone();
    sorted.sort_by(f64::total_cmp);
    println!(
        "soak: {} saves ({} valid, {} invalid) in {:.0} s at {SIZE}\nby file: {:?}\nby way: {:?}\n{}\n\
         reload latency (write → first new frame), {} good reloads: median {:.0} ms, 10–90 % {:.0}–{:.0} ms",
        counts.total(),
        counts.valid,
        counts.invalid,
        started.elapsed().as_secs_f64(),
        counts.by_file,
        counts.by_method,
        memory.join("\n"),
        sorted.len(),
        sorted.get(sorted.len() / 2).copied().unwrap_or(f64::NAN),
        sorted.get(sorted.len() / 10).copied().unwrap_or(f64::NAN),
        sorted.get(sorted.len() * 9 / 10).copied().unwrap_or(f64::NAN),
    );
    assert!(latencies.len() >= counts.valid, "a latency per good reload");
}

/// Process RSS in MiB (`VmRSS`).
fn rss_mib() -> f64 {
    pipewright::process::process_rss().expect("VmRSS in /proc/self/status") as f64 / (1024.0 * 1024.0)
}

/// wgpu-hal's counters once the device is idle, without `textures` (wgpu-hal 30's Vulkan backend never counts a
/// texture up, only down: the count drifts below zero by one per texture dropped; `texture_memory` is right).
fn settled_counters() -> pipewright::gpu::DeviceCounters {
    let gpu = support::gpu();
    gpu.wait_idle();
    pipewright::gpu::DeviceCounters { textures: 0, ..gpu.counters() }
}

/// Most the process may grow over the measured reloads, MiB (allocator slack; a leak of one executor or one parsed
/// shader per reload would be several MiB per reload).
const RELOAD_RSS_BOUND_MIB: f64 = 16.0;

/// In this binary, beside the window test (whose session runs in a child process), so that process RSS measures
/// the reloads alone: the live tests run in parallel threads of one process.
#[test]
fn a_hundred_reloads_good_and_bad_leave_gpu_objects_and_memory_where_they_were() {
    let gpu = support::gpu();
    let dir = project_copy();
    let t = dir.path();
    let mut session = LiveSession::open(gpu, &t.join("pipelines/soak.ron"), (96, 54)).unwrap_or_else(|e| panic!("{e}"));
    let shader = t.join("shaders/toon_lighting.wgsl");
    let original = std::fs::read_to_string(&shader).expect("read");
    let versions = [
        original.clone(),
        original.replace(LIGHTING_RETURN, "return vec4<f32>(1.0, 0.0, 1.0, 1.0);"),
        String::from("fn broken( {"),
    ];
    let reload = |i: usize, session: &mut LiveSession| {
        std::fs::write(&shader, &versions[if i % 5 == 4 { 2 } else { i % 2 }]).expect("write");
        let ok = session.reload(gpu, std::slice::from_ref(&shader), Instant::now()).ok;
        assert_eq!(ok, i % 5 != 4, "reload {i}: {:?}", session.error);
        // What a frame does for the new executor's uploads: wgpu releases a buffer written through the queue only
        // after a submission. (No frame is rendered here: this measures the reload path alone.)
        gpu.submit_nothing();
    };
    for i in 0..10 {
        reload(i, &mut session);
    }
    let (counters, rss) = (settled_counters(), rss_mib());
    for i in 10..110 {
        reload(i, &mut session);
    }
    let (after, rss_after) = (settled_counters(), rss_mib());
    println!(
        "after warm-up: {counters:?}, rss {rss:.1} MiB\nafter 100 more reloads: {after:?}, rss {rss_after:.1} MiB"
    );
    assert_eq!(after, counters, "the driver layer holds exactly what it held after warm-up");
    assert!(rss_after - rss <= RELOAD_RSS_BOUND_MIB, "RSS grew {:.1} MiB over 100 reloads", rss_after - rss);
}

/// Saves of new shader text before the memory is measured (caches and driver pools fill; the pipeline cache holds
/// at most 64 pipelines, so it is full after this many saves).
const NEW_TEXT_WARM_UP: usize = 80;
/// New shader texts measured after the warm-up (issue 28: at least 300).
const NEW_TEXTS: usize = 300;
/// Most RSS may grow per new shader text once warm, KiB. Not flat: below pipewright (wgpu's and the driver's
/// compile of each new pipeline) a new text costs about 115–125 KiB on Mesa 25.0.7's lavapipe (docs/live.md, "Memory
/// over new shader texts"); pipewright's own side is bounded at 4 KiB by the test without a device. This bound
/// catches a leak of ours the size of a pipeline or an executor per save on top of that.
const NEW_TEXT_KIB_BOUND: f64 = 160.0;

/// Issue 28 item 3: every save of a shader with text never seen before (what a person editing does) parses,
/// validates and compiles a new pipeline. Memory must not grow with the number of texts: the caches keyed by text
/// are bounded, and nothing else keeps an old text's shader alive. Each save is reloaded and drawn, as in the
/// window; RSS is sampled after the warm-up and at the end.
#[test]
fn three_hundred_new_shader_texts_keep_memory_flat() {
    let gpu = support::gpu();
    let dir = project_copy();
    let t = dir.path();
    let mut session = LiveSession::open(gpu, &t.join("pipelines/soak.ron"), (96, 54)).unwrap_or_else(|e| panic!("{e}"));
    let shader = t.join("shaders/toon_lighting.wgsl");
    let original = std::fs::read_to_string(&shader).expect("read");
    assert!(original.contains(LIGHTING_RETURN), "the lighting shader's return line is where the test edits");
    let save = |n: usize, session: &mut LiveSession| {
        // A new constant every time: a new text, a new module and a new pipeline for the lighting pass.
        let scale = format!("{:.6}", 1.0 - n as f64 * 1e-6);
        let text = original
            .replace(LIGHTING_RETURN, &LIGHTING_RETURN.replace("u.light_color", &format!("u.light_color * {scale}")));
        std::fs::write(&shader, text).expect("write");
        let ok = session.reload(gpu, std::slice::from_ref(&shader), Instant::now()).ok;
        assert!(ok, "save {n}: {:?}", session.error);
        session.run_frame(gpu, pipewright::gpu::TimingMode::Off).unwrap_or_else(|e| panic!("{e}"));
    };
    for n in 0..NEW_TEXT_WARM_UP {
        save(n, &mut session);
    }
    let (counters, start) = (settled_counters(), rss_mib());
    let mut samples = Vec::new();
    for n in NEW_TEXT_WARM_UP..NEW_TEXT_WARM_UP + NEW_TEXTS {
        save(n, &mut session);
        if (n + 1 - NEW_TEXT_WARM_UP).is_multiple_of(50) {
            gpu.wait_idle();
            samples.push(format!("{:.1}", rss_mib()));
        }
    }
    let (after, end) = (settled_counters(), rss_mib());
    // Every object wgpu-hal created for the old texts was destroyed again (the pipeline cache is full and evicts one
    // pipeline per new one): what RSS still gains is kept inside the driver after `vkDestroyPipeline` (heaptrack
    // puts every growing allocation below wgpu-hal's `create_render_pipeline`, docs/live.md).
    assert_eq!(after, counters, "the driver layer holds exactly the objects it held after the warm-up");
    let per_save_kib = (end - start) * 1024.0 / NEW_TEXTS as f64;
    println!(
        "{NEW_TEXTS} new shader texts after {NEW_TEXT_WARM_UP}: RSS {start:.1} → {end:.1} MiB ({per_save_kib:+.1} KiB \
         per save); every 50: {samples:?}"
    );
    assert!(
        per_save_kib <= NEW_TEXT_KIB_BOUND,
        "RSS grew {per_save_kib:.1} KiB per new shader text (bound {NEW_TEXT_KIB_BOUND}): {samples:?}"
    );
}

/// Most RSS may grow per new shader text on the CPU side alone (load, naga parse and validation, reflection,
/// planning through one shader cache), KiB.
const NEW_TEXT_COMPILE_KIB_BOUND: f64 = 4.0;

/// The part of a new shader text's cost that is pipewright's own, without a device: loading the files, the shader
/// cache (by path and text) and planning. A cache keyed by text that kept every text would grow here.
#[test]
fn three_hundred_new_shader_texts_compiled_without_a_device_keep_memory_flat() {
    let dir = project_copy();
    let t = dir.path();
    let path = t.join("pipelines/soak.ron");
    let shader = t.join("shaders/toon_lighting.wgsl");
    let original = std::fs::read_to_string(&shader).expect("read");
    let mut cache = pipewright::graph::ShaderCache::default();
    let options = pipewright::graph::CompileOptions::new(96, 54);
    let mut compile = |n: usize| {
        let scale = format!("{:.6}", 1.0 - n as f64 * 1e-6);
        let text = original
            .replace(LIGHTING_RETURN, &LIGHTING_RETURN.replace("u.light_color", &format!("u.light_color * {scale}")));
        std::fs::write(&shader, text).expect("write");
        let pipeline = pipewright::load(&path).unwrap_or_else(|e| panic!("{e}"));
        pipeline.compile_with_cache(&options, &mut cache).unwrap_or_else(|e| panic!("{e}"));
    };
    for n in 0..NEW_TEXT_WARM_UP {
        compile(n);
    }
    let start = rss_mib();
    for n in NEW_TEXT_WARM_UP..NEW_TEXT_WARM_UP + NEW_TEXTS {
        compile(n);
    }
    let per_save_kib = (rss_mib() - start) * 1024.0 / NEW_TEXTS as f64;
    println!("{NEW_TEXTS} new shader texts compiled without a device: {per_save_kib:+.1} KiB per text");
    assert!(per_save_kib <= NEW_TEXT_COMPILE_KIB_BOUND, "RSS grew {per_save_kib:.1} KiB per new text");
}
