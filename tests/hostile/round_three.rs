//! Issue 25, round two, the rest of the table (rows 6, 7, 8, 9, 10b): each a test that failed on the code before
//! it, with its own time and memory bound (`round_two::measured`: the child's own peak RSS).

use std::time::Duration;

use super::round_two::{CHECK_MEMORY, RENDER_MEMORY, measured, os};
use super::{FULLSCREEN_SHADER, Project, SCENE_SHADER};

/// `check` on `project`'s `pipeline`: exit 1 within 30 s, with every one of `parts` in stderr.
fn check_fails_with(project: &Project, pipeline: &str, parts: &[&str]) {
    let result = measured(&[os("check"), project.path(pipeline).as_os_str()], None);
    result.within(Duration::from_secs(30), CHECK_MEMORY);
    assert_eq!(result.code, Some(1), "{pipeline}: {}", result.stderr);
    for part in parts {
        assert!(result.stderr.contains(part), "{pipeline}: expected `{part}` in\n{}", result.stderr);
    }
}

/// Row 7: a binding index past `maxBindingsPerBindGroup`, a vertex input past `maxVertexAttributes` and inter-stage
/// locations the vertex stage does not write (`check` passed them; `render` failed with wgpu's validation text) are
/// `check` errors at the attribute, and `render` stops at the same error.
#[test]
fn binding_indices_and_locations_past_the_device_are_located_check_errors() {
    let project = Project::new();
    let binding = "struct U { time: f32 }\n@group(0) @binding(1000000) var<uniform> u: U;\n@fragment\nfn main(@location(0) \
                   uv: vec2<f32>) -> @location(0) vec4<f32> {\n    return vec4<f32>(uv, u.time, 1.0);\n}\n";
    project.write("bind.wgsl", binding);
    project.write("bind.ron", &Project::pipeline("bind.wgsl"));
    check_fails_with(&project, "bind.ron", &["uses @binding(1000000); bindings 0..1000 exist", "bind.wgsl:2:"]);
    let out = project.path("bind.png");
    let result = measured(&[os("render"), project.path("bind.ron").as_os_str(), os("-o"), out.as_os_str()], None);
    result.within(Duration::from_secs(60), RENDER_MEMORY);
    assert_eq!(result.code, Some(1), "{}", result.stderr);
    assert!(result.stderr.contains("bind.wgsl:2:") && !result.stderr.contains("Validation Error"), "{}", result.stderr);
    assert!(!out.exists());

    project.write("v31.wgsl", &SCENE_SHADER.replace("@location(0) position", "@location(31) position"));
    let scene = std::fs::read_to_string(project.path("scene_pipeline.ron")).expect("read");
    project.write("v31.ron", &scene.replace("gbuffer.wgsl", "v31.wgsl"));
    check_fails_with(
        &project,
        "v31.ron",
        &["vertex input `position` is at @location(31); vertex attributes have locations 0..16", "v31.wgsl:6:12"],
    );

    for (location, expected) in [
        ("31", "@fragment input `uv` is at @location(31); inter-stage values have locations 0..16"),
        ("2", "@fragment input `uv` at @location(2) (vec2<f32>): the runner's vertex stage writes only `uv"),
    ] {
        let shader = FULLSCREEN_SHADER.replace("@location(0) uv", &format!("@location({location}) uv"));
        project.write("f.wgsl", &shader);
        project.write("f.ron", &Project::pipeline("f.wgsl"));
        check_fails_with(&project, "f.ron", &[expected, "f.wgsl:2:9"]);
    }
}

/// Row 8: `init` content per format. An `Image` on an `Rgb9e5Ufloat` texture (`render` failed, unlocated: "initial
/// content is not supported") renders, its texels what the image holds; `Constant` on `Depth32Float` is a `check`
/// error at the texture's `init`.
#[test]
fn init_content_is_checked_per_format_and_packed_formats_take_it() {
    let project = Project::new();
    let colour = image::Rgba([64u8, 128, 255, 255]);
    image::RgbaImage::from_pixel(4, 4, colour).save(project.path("img.png")).expect("write png");
    let shader = "@group(0) @binding(0) var hdr: texture_2d<f32>;\n@fragment\nfn main(@builtin(position) p: \
                  vec4<f32>) -> @location(0) vec4<f32> {\n    return vec4<f32>(textureLoad(hdr, vec2<i32>(p.xy), 0).rgb, \
                  1.0);\n}\n";
    project.write("hdr.wgsl", shader);
    let pipeline = "(textures: { \"hdr\": (format: Rgb9e5Ufloat, init: Image(path: \"img.png\")), \"out\": (format: \
                    Rgba8Unorm, size: Absolute(4, 4)) },\n passes: [Fullscreen(name: \"p\", shader: \"hdr.wgsl\", \
                    reads: [\"hdr\"], writes: [\"out\"])], output: \"out\")\n";
    project.write("hdr.ron", pipeline);
    let (file, out) = (project.path("hdr.ron"), project.path("out.png"));
    let args = [os("render"), file.as_os_str(), os("-o"), out.as_os_str(), os("--size"), os("4x4")];
    let result = measured(&args, None);
    result.within(Duration::from_secs(60), RENDER_MEMORY);
    assert_eq!(result.code, Some(0), "{}", result.stderr);
    let rendered = image::open(&out).expect("the render's PNG").to_rgba8();
    for pixel in rendered.pixels() {
        let close = pixel.0.iter().zip(colour.0).all(|(a, b)| a.abs_diff(b) <= 1);
        assert!(close, "{:?} vs {:?}", pixel.0, colour.0);
    }

    let depth = "(textures: { \"out\": (format: Rgba8Unorm),\n  \"d\": (format: Depth32Float, init: Constant((1.0, \
                 0.0, 0.0, 0.0))) },\n passes: [Fullscreen(name: \"p\", shader: \"shader.wgsl\", writes: [\"out\"])], \
                 output: \"out\")\n";
    project.write("depth.ron", depth);
    check_fails_with(&project, "depth.ron", &["a Depth32Float texture cannot take `init` content", "depth.ron:2:"]);
}

/// Runs `step` (a file step of a live script) on a thread of its own; its error, or a panic past `limit` (a FIFO
/// opened the old way never returns).
fn refused_within(step: &str, limit: Duration) -> String {
    let steps = pipewright::live::script::parse(step).expect("the step parses");
    let (sender, receiver) = std::sync::mpsc::channel();
    std::thread::spawn(move || {
        let _ = sender.send(steps[0].apply_to_files());
    });
    match receiver.recv_timeout(limit) {
        Ok(result) => result.expect_err(step).to_string(),
        Err(_) => panic!("`{step}` did not finish within {limit:?}"),
    }
}

/// A zeroed `rusage` for `getrusage` / `wait4` to fill.
fn zeroed_rusage() -> libc::rusage {
    // SAFETY: all-zero bytes are a valid rusage (integers and timevals).
    unsafe { std::mem::zeroed() }
}

/// This process's peak resident set, bytes.
fn peak_rss() -> u64 {
    let mut usage = zeroed_rusage();
    // SAFETY: a valid, writable rusage.
    assert_eq!(unsafe { libc::getrusage(libc::RUSAGE_SELF, &mut usage) }, 0);
    u64::try_from(usage.ru_maxrss).unwrap_or(0) * 1024
}

/// Row 6 / item 5: a live script's file steps read their source through the bounded reader shaders go through (a
/// FIFO as `copy`'s source hung, `/dev/zero` grew past 2 GiB), with the cap of the kind of file the destination is,
/// and write only a regular destination; the destination is untouched by a refused step. Each step within 5 s.
#[test]
fn live_script_file_steps_are_bounded_like_shaders() {
    let project = Project::new();
    let fifo = project.fifo("pipe.wgsl");
    let target = project.write("lighting.wgsl", FULLSCREEN_SHADER);
    let big = project.path("big.wgsl");
    let file = std::fs::File::create(&big).expect("create");
    file.set_len(pipewright::fsio::FileKind::Shader.cap() + 1).expect("a sparse file past the shader cap");
    let limit = Duration::from_secs(5);
    let (fifo, target, big) = (fifo.display(), target.display(), big.display());
    for (step, expected) in [
        (format!("copy {fifo} {target}"), format!("cannot read {fifo}: it is a FIFO (named pipe), not a regular file")),
        (format!("copy /dev/zero {target}"), "cannot read /dev/zero: it is a character device".to_owned()),
        (format!("write {big} {target}"), format!("cannot read {big}: a shader may have at most")),
        (format!("write {target} {fifo}"), format!("cannot write {fifo}: it is a FIFO (named pipe)")),
        (format!("truncate {fifo}"), format!("cannot write {fifo}: it is a FIFO (named pipe)")),
    ] {
        let message = refused_within(&step, limit);
        assert!(message.contains(&expected), "`{step}`: expected `{expected}` in `{message}`");
        assert_eq!(std::fs::read_to_string(target.to_string()).expect("read"), FULLSCREEN_SHADER, "{step}");
    }
    assert!(peak_rss() < 1 << 30, "peak RSS {} bytes", peak_rss());
    // A regular source within the cap is copied as before.
    let copy = project.path("copy.wgsl");
    let steps = pipewright::live::script::parse(&format!("copy {target} {}", copy.display())).expect("parses");
    steps[0].apply_to_files().expect("copies");
    assert_eq!(std::fs::read_to_string(&copy).expect("read"), FULLSCREEN_SHADER);
}

/// A private X server (`Xvfb -displayfd`: it picks a free display), killed when dropped.
struct PrivateX {
    server: std::process::Child,
    display: String,
}

impl PrivateX {
    fn start() -> Self {
        use std::io::BufRead;
        let mut server = std::process::Command::new("Xvfb")
            .args(["-displayfd", "1", "-screen", "0", "640x480x24", "-nolisten", "tcp"])
            .stdout(std::process::Stdio::piped())
            .stderr(std::process::Stdio::null())
            .spawn()
            .expect("start Xvfb (the test needs it installed)");
        let mut line = String::new();
        std::io::BufReader::new(server.stdout.take().expect("stdout")).read_line(&mut line).expect("display number");
        let number: u32 = line.trim().parse().unwrap_or_else(|_| panic!("Xvfb printed `{line}`"));
        Self { server, display: format!(":{number}") }
    }

    /// Kills the server (the display goes away under whoever uses it).
    fn kill(&mut self) {
        let _ = self.server.kill();
        let _ = self.server.wait();
    }
}

impl Drop for PrivateX {
    fn drop(&mut self) {
        self.kill();
    }
}

/// Row 10b / item 1: the X server going away under a live window (winit's X11 backend unwrapped its connection: a
/// panic with a backtrace) ends live mode with a message and exit code 1, within 30 s of the loss and 1 GiB.
#[test]
#[ignore = "starts its own Xvfb and opens a window on the GPU: cargo test --test hostile -- --ignored display"]
fn a_lost_display_ends_live_mode_with_a_message() {
    use std::os::unix::process::ExitStatusExt;
    let project = Project::new();
    let mut x = PrivateX::start();
    let started = std::time::Instant::now();
    let mut child = std::process::Command::new(env!("CARGO_BIN_EXE_pipewright"))
        .args(["run", &project.arg("pipeline.ron"), "--size", "64x36", "--frames", "1000000"])
        .env("DISPLAY", &x.display)
        .env_remove("WAYLAND_DISPLAY")
        .stdin(std::process::Stdio::null())
        .stdout(std::process::Stdio::piped())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .expect("start pipewright");
    let stderr = child.stderr.take().expect("stderr");
    let reader = std::thread::spawn(move || std::io::read_to_string(stderr).unwrap_or_default());
    // Let the window open and draw, then take the display away.
    std::thread::sleep(Duration::from_secs(8));
    assert!(child.try_wait().expect("wait").is_none(), "live mode ended before the display went away");
    x.kill();
    let lost = std::time::Instant::now();
    let pid = i32::try_from(child.id()).expect("pid");
    let (mut status, mut usage) = (0, zeroed_rusage());
    loop {
        // SAFETY: `pid` is our child; status and usage are valid, writable.
        let reaped = unsafe { libc::wait4(pid, &mut status, libc::WNOHANG, &mut usage) };
        assert!(reaped >= 0, "wait4: {}", std::io::Error::last_os_error());
        if reaped == pid {
            break;
        }
        if lost.elapsed() > Duration::from_secs(30) {
            let _ = child.kill();
            panic!("live mode did not end within 30 s of losing the display");
        }
        std::thread::sleep(Duration::from_millis(50));
    }
    let stderr = reader.join().expect("stderr");
    let status = std::process::ExitStatus::from_raw(status);
    assert_eq!(status.signal(), None, "{stderr}");
    assert_eq!(status.code(), Some(1), "{stderr}");
    let peak = u64::try_from(usage.ru_maxrss).unwrap_or(0) * 1024;
    assert!(peak < 1 << 30, "peak RSS {peak} bytes");
    assert!(!stderr.contains("panicked") && !stderr.contains("RUST_BACKTRACE"), "{stderr}");
    assert!(stderr.contains("did the display go away?"), "{stderr}");
    assert!(started.elapsed() < Duration::from_secs(60));
}

/// Row 9 / item 2: `dispatch: Groups(65535, 65535, 64)` is within every per-axis limit and ran for minutes; the frame
/// has a budget of shader invocations (`FRAME_WORK_BUDGET`), an error at the pass's `dispatch` past it, lifted by
/// `--allow-long-frames`. Every shipped pipeline passes at 1920×1080.
#[test]
fn the_work_of_a_frame_has_a_budget() {
    let budget = pipewright::graph::FRAME_WORK_BUDGET;
    let project = Project::new();
    let shader = "@group(0) @binding(0) var img: texture_storage_2d<rgba8unorm, write>;\n@compute @workgroup_size(1)\n\
                  fn main(@builtin(global_invocation_id) id: vec3<u32>) {\n    textureStore(img, vec2<i32>(id.xy % \
                  vec2<u32>(4u)), vec4<f32>(1.0));\n}\n";
    project.write("c.wgsl", shader);
    let pipeline = |groups: &str| {
        format!(
            "(textures: {{ \"img\": (format: Rgba8Unorm, size: Absolute(4, 4)) }},\n passes: [Compute(name: \"c\", \
             shader: \"c.wgsl\", writes: [\"img\"],\n   dispatch: {groups})], output: \"img\")\n"
        )
    };
    project.write("long.ron", &pipeline("Groups(65535, 65535, 64)"));
    let expected = format!(
        "pass `c` brings the frame's work to {} shader invocations (this pass {0}), past the budget of {budget}",
        65535u64 * 65535 * 64
    );
    check_fails_with(&project, "long.ron", &[&expected, "long.ron:3:", "--allow-long-frames"]);
    let long = project.path("long.ron");
    let allowed = [os("check"), os("--allow-long-frames"), long.as_os_str()];
    let result = measured(&allowed, None);
    result.within(Duration::from_secs(30), CHECK_MEMORY);
    assert_eq!(result.code, Some(0), "{}", result.stderr);
    // At the budget exactly (2^34 = 65536 · 65536 · 4 with one axis 32768 · 2): accepted; one workgroup more is not.
    project.write("edge.ron", &pipeline("Groups(32768, 65535, 8)"));
    let result = measured(&[os("check"), project.path("edge.ron").as_os_str()], None);
    result.within(Duration::from_secs(30), CHECK_MEMORY);
    assert_eq!(result.code, Some(0), "{}", result.stderr);
    project.write("over.ron", &pipeline("Groups(32769, 65535, 8)"));
    check_fails_with(&project, "over.ron", &["past the budget"]);

    let limits = pipewright::limits::DeviceLimits::webgpu_default();
    let mut files: Vec<_> = std::fs::read_dir(super::root().join("pipelines"))
        .expect("pipelines")
        .flatten()
        .map(|e| e.path())
        .filter(|p| p.extension().is_some_and(|x| x == "ron"))
        .collect();
    files.sort();
    assert!(files.len() >= 20, "{files:?}");
    for file in &files {
        let checked = pipewright::check::check_file(file, (1920, 1080), &limits);
        assert!(checked.is_ok(), "{} at 1920×1080: {:?}", file.display(), checked.err().map(|e| e.to_string()));
    }
}

/// Item 6, headless: a device that goes away mid-session (`Device::destroy`, as a driver reset does) makes the next
/// frame and the next read back a clear error naming the loss, within 30 s, with no panic; a new device renders the
/// same file again.
#[test]
fn a_lost_device_is_a_clear_error_headless() {
    use pipewright::{CompileOptions, Gpu, Renderer};
    let project = Project::new();
    let started = std::time::Instant::now();
    let gpu = Gpu::new().expect("a GPU (lavapipe: WGPU_BACKEND=vulkan WGPU_ADAPTER_NAME=llvmpipe)");
    let pipeline = pipewright::load(&project.path("pipeline.ron")).expect("load");
    let plan = pipeline.compile(&CompileOptions::new(16, 16)).expect("compile").plan;
    let mut renderer = Renderer::new(&gpu, &pipeline, plan.clone()).expect("renderer");
    renderer.render(&gpu, 1, false).expect("a frame before the loss");
    let before = renderer.read_output(&gpu).expect("read back before the loss");
    assert_eq!(gpu.lost(), None);
    gpu.device().destroy();
    let frame = renderer.render(&gpu, 1, false).expect_err("a frame on a lost device");
    assert!(frame.to_string().contains("the GPU device was lost"), "{frame}");
    let read = renderer.read_output(&gpu).expect_err("a read back on a lost device");
    assert!(read.to_string().contains("the GPU device was lost"), "{read}");
    assert!(gpu.lost().is_some_and(|reason| reason.contains("Destroyed")), "{:?}", gpu.lost());
    drop(renderer);
    drop(gpu);
    let gpu = Gpu::new().expect("a new device");
    let mut renderer = Renderer::new(&gpu, &pipeline, plan).expect("renderer");
    renderer.render(&gpu, 1, false).expect("a frame on the new device");
    assert_eq!(renderer.read_output(&gpu).expect("read back").texels, before.texels);
    assert!(started.elapsed() < Duration::from_secs(30), "{:?}", started.elapsed());
    assert!(peak_rss() < 1 << 30, "peak RSS {} bytes", peak_rss());
}

/// Item 6, live (in part): the device destroyed mid-session (the `lose-device` step, as a driver reset does) ends
/// live mode with the loss named and exit code 1, no panic (egui's renderer panicked on the lost device), within
/// 60 s and 1 GiB. Opening a new device and going on with the last good pipeline is not done yet.
#[test]
#[ignore = "starts its own Xvfb and opens a window on the GPU: cargo test --test hostile -- --ignored device"]
fn a_lost_device_ends_live_mode_with_a_clear_error() {
    let project = Project::new();
    let x = PrivateX::start();
    let script = "clock pause\nframes 3\nexpect-frame headless\nlose-device\nframes 5\nquit\n";
    let script_path = project.write("script.txt", script);
    let pipeline = project.path("scene_pipeline.ron");
    let args = [os("run"), pipeline.as_os_str(), os("--size"), os("64x36"), os("--script"), script_path.as_os_str()];
    let result = with_display(&x.display, || measured(&args, None));
    result.within(Duration::from_secs(60), RENDER_MEMORY);
    assert_eq!(result.code, Some(1), "{}\n{}", result.stdout, result.stderr);
    assert!(result.stdout.contains("expect-frame Headless: yes"), "{}", result.stdout);
    let expected = "error: the GPU device was lost (Destroyed: ";
    assert!(result.stderr.contains(expected), "expected `{expected}` in {}", result.stderr);
}

/// Runs `work` with `DISPLAY` set to `display` (children inherit it); tests that need a display are `#[ignore]`d
/// and run one at a time.
fn with_display<T>(display: &str, work: impl FnOnce() -> T) -> T {
    // SAFETY: the ignored display tests set it before spawning their child; no other thread reads DISPLAY.
    unsafe { std::env::set_var("DISPLAY", display) };
    work()
}

/// `check` ⊇ `render` for the bytes a sample of a pass's colour targets take: three `Rgba32Float` targets (48
/// bytes) passed `check` and failed `render` in wgpu's pipeline validation; `check` now refuses them at the pass's
/// `writes` with the count and the limit, and `render` stops at the same error. Two of them (32 bytes) still render.
#[test]
fn colour_targets_past_the_bytes_per_sample_limit_are_a_check_error() {
    let project = Project::new();
    let shader = "struct Out { @location(0) a: vec4<f32>, @location(1) b: vec4<f32>, @location(2) c: vec4<f32> }\n\
                  @fragment\nfn main(@location(0) uv: vec2<f32>) -> Out {\n    return Out(vec4(uv, 0.0, 1.0), \
                  vec4(1.0), vec4(0.5));\n}\n";
    project.write("three.wgsl", shader);
    let target = "(format: Rgba32Float, size: Absolute(4, 4))";
    let pipeline = format!(
        "(textures: {{ \"a\": {target}, \"b\": {target}, \"c\": {target} }},\n passes: [Fullscreen(name: \"p\", \
         shader: \"three.wgsl\", writes: [\"a\", \"b\", \"c\"])], output: \"a\")\n"
    );
    project.write("three.ron", &pipeline);
    check_fails_with(
        &project,
        "three.ron",
        &["the colour targets of pass `p` take 48 bytes a sample, above 32", "three.ron:2:"],
    );
    let out = project.path("three.png");
    let result = measured(&[os("render"), project.path("three.ron").as_os_str(), os("-o"), out.as_os_str()], None);
    result.within(Duration::from_secs(60), RENDER_MEMORY);
    assert_eq!(result.code, Some(1), "{}", result.stderr);
    assert!(
        result.stderr.contains("48 bytes a sample") && !result.stderr.contains("Validation Error"),
        "{}",
        result.stderr
    );

    let two = shader.replace(", @location(2) c: vec4<f32>", "").replace(", \n                  vec4(0.5)", "");
    let two = two.replace(", vec4(0.5))", ")");
    project.write("two.wgsl", &two);
    let pipeline = format!(
        "(textures: {{ \"a\": {target}, \"b\": {target} }},\n passes: [Fullscreen(name: \"p\", shader: \"two.wgsl\", \
         writes: [\"a\", \"b\"])], output: \"a\")\n"
    );
    project.write("two.ron", &pipeline);
    let out = project.path("two.png");
    let result = measured(&[os("render"), project.path("two.ron").as_os_str(), os("-o"), out.as_os_str()], None);
    result.within(Duration::from_secs(60), RENDER_MEMORY);
    assert_eq!(result.code, Some(0), "two Rgba32Float targets (32 bytes) render: {}", result.stderr);
}
