//! Live mode: the reload transaction (no window), the file watcher against what editors do, the panel's reorder
//! path, and — under a display (Xvfb in CI) — the window itself, scripted: a shader edit shows on screen, a broken
//! shader keeps the last good pipeline running with the error reported, and fixing it recovers.

mod support;

use std::path::{Path, PathBuf};
use std::process::Command;
use std::sync::mpsc;
use std::time::{Duration, Instant};

use pipewright::gpu::TextureData;
use pipewright::live::watch::Watcher;
use pipewright::live::{LiveSession, PassEdit};

/// A copy of the project's pipelines, shaders and assets in a temp dir, so tests can edit files freely.
fn project_copy() -> tempfile::TempDir {
    let dir = tempfile::tempdir().expect("temp dir");
    for folder in ["pipelines", "shaders", "assets/scenes"] {
        let from = support::root().join(folder);
        let to = dir.path().join(folder);
        std::fs::create_dir_all(&to).expect("mkdir");
        for entry in std::fs::read_dir(&from).expect("read dir").flatten() {
            if entry.path().is_file() {
                std::fs::copy(entry.path(), to.join(entry.file_name())).expect("copy");
            }
        }
    }
    dir
}

const LIGHTING_RETURN: &str = "return vec4<f32>(s.albedo * i * u.light_color, 1.0);";
const MAGENTA_RETURN: &str = "return vec4<f32>(1.0, 0.0, 1.0, 1.0);";

fn magenta_pixels(data: &TextureData) -> usize {
    data.texels.iter().filter(|t| t[0] > 0.9 && t[1] < 0.1 && t[2] > 0.9).count()
}

fn open(dir: &Path) -> LiveSession {
    let gpu = support::gpu();
    LiveSession::open(gpu, &dir.join("pipelines/ssao_toon.ron"), (96, 54)).unwrap_or_else(|e| panic!("{e}"))
}

fn render(session: &mut LiveSession) -> TextureData {
    let gpu = support::gpu();
    session.executor_mut().render(gpu, false).unwrap_or_else(|e| panic!("{e}"));
    session.executor().read_output(gpu).unwrap_or_else(|e| panic!("{e}"))
}

#[test]
fn a_bad_reload_keeps_the_last_good_pipeline_and_a_good_one_recovers() {
    let gpu = support::gpu();
    let dir = project_copy();
    let shader = dir.path().join("shaders/toon_lighting.wgsl");
    let original = std::fs::read_to_string(&shader).expect("shader");
    let mut session = open(dir.path());
    let before = render(&mut session);
    assert_eq!(magenta_pixels(&before), 0);

    // An editor's half-written save: the file is empty for a moment.
    std::fs::write(&shader, "").expect("truncate");
    let outcome = session.reload(gpu, std::slice::from_ref(&shader), Instant::now()).clone();
    assert!(!outcome.ok);
    let error = session.error.clone().expect("an error is shown");
    println!("{error}");
    assert!(error.contains("toon_lighting.wgsl"), "{error}");
    assert_eq!(render(&mut session).texels, before.texels, "the last good pipeline keeps rendering");

    // A syntax error names its line.
    std::fs::write(&shader, original.replace(LIGHTING_RETURN, "return vec4<f32>(;")).expect("write");
    session.reload(gpu, std::slice::from_ref(&shader), Instant::now());
    let error = session.error.clone().expect("an error is shown");
    assert!(error.contains("WGSL parse error") && error.contains("toon_lighting.wgsl:"), "{error}");

    // The fix is picked up; uniform values edited in the panel survive it.
    std::fs::write(&shader, original.replace(LIGHTING_RETURN, MAGENTA_RETURN)).expect("write");
    session
        .set_uniform("toon_bands", pipewright::spec::UniformSpec::F32 { value: 3.0, min: None, max: None, step: None });
    let outcome = session.reload(gpu, std::slice::from_ref(&shader), Instant::now()).clone();
    assert!(outcome.ok, "{:?}", session.error);
    assert!(session.error.is_none());
    let edited = render(&mut session);
    assert!(
        magenta_pixels(&edited) > 200,
        "the edited shader is running: {} magenta of {}",
        magenta_pixels(&edited),
        edited.texels.len()
    );
    let bands = session.plan().uniform_by_name("toon_bands").expect("uniform");
    assert!(matches!(
        session.executor().uniform_values()[bands.0],
        pipewright::spec::UniformSpec::F32 { value: 3.0, .. }
    ));
}

#[test]
fn a_shader_edit_does_not_reload_meshes_and_keeps_the_camera() {
    let gpu = support::gpu();
    let dir = project_copy();
    let mut session = open(dir.path());
    let mut camera = session.executor().camera();
    camera.eye.x += 0.5;
    session.executor_mut().set_camera(camera);
    let meshes_before: Vec<*const pipewright::mesh::MeshData> =
        session.executor().scene().expect("scene").meshes.iter().map(std::sync::Arc::as_ptr).collect();
    let shader = dir.path().join("shaders/outline_paper.wgsl");
    let text = std::fs::read_to_string(&shader).expect("shader");
    std::fs::write(&shader, format!("{text}\n// touched\n")).expect("write");
    assert!(session.reload(gpu, &[shader], Instant::now()).ok);
    let meshes_after: Vec<*const pipewright::mesh::MeshData> =
        session.executor().scene().expect("scene").meshes.iter().map(std::sync::Arc::as_ptr).collect();
    assert_eq!(meshes_before, meshes_after, "the same loaded meshes");
    assert_eq!(session.executor().camera(), camera);
}

#[test]
fn the_watcher_sees_rename_into_place_delete_and_create_and_coalesces_bursts() {
    let dir = tempfile::tempdir().expect("temp dir");
    let file = dir.path().join("shader.wgsl");
    std::fs::write(&file, "// v0").expect("write");
    let (sender, receiver) = mpsc::channel::<Vec<PathBuf>>();
    let mut watcher = Watcher::new(move |changed| {
        let _ = sender.send(changed);
    })
    .expect("watcher");
    watcher.set_files(std::slice::from_ref(&file));
    let expect_change = |what: &str| {
        let changed = receiver.recv_timeout(Duration::from_secs(10)).unwrap_or_else(|_| panic!("no event for {what}"));
        assert!(changed.iter().any(|p| p.ends_with("shader.wgsl")), "{what}: {changed:?}");
        // Drain whatever else the burst produced.
        std::thread::sleep(Duration::from_millis(400));
        receiver.try_iter().count()
    };

    // Rename into place (vim, VS Code, most editors).
    let tmp = dir.path().join(".shader.wgsl.swp");
    std::fs::write(&tmp, "// v1").expect("write");
    std::fs::rename(&tmp, &file).expect("rename");
    expect_change("rename into place");

    // Delete, then create.
    std::fs::remove_file(&file).expect("remove");
    std::fs::write(&file, "// v2").expect("write");
    expect_change("delete and create");

    // A burst of saves arrives as one or two debounced notifications, not ten.
    for i in 0..10 {
        std::fs::write(&file, format!("// burst {i}")).expect("write");
    }
    let extra = expect_change("a burst");
    assert!(extra <= 1, "a burst of 10 saves gave {} notifications", extra + 1);

    // Files that are not watched do not notify.
    std::fs::write(dir.path().join("other.txt"), "x").expect("write");
    assert!(receiver.recv_timeout(Duration::from_millis(600)).is_err());
}

#[test]
fn a_panel_reorder_renders_like_a_file_written_in_that_order() {
    let gpu = support::gpu();
    let dir = project_copy();
    let mut session = open(dir.path());
    // The blur and the lighting swap: legal, the blur is then culled (nothing after it reads the blurred AO).
    let names: Vec<String> = session.pipeline().loaded.doc.value.passes.iter().map(|p| p.common.name.clone()).collect();
    let blur = names.iter().position(|n| n == "blur").expect("blur");
    session.edit(gpu, &PassEdit::Move { from: blur, to: blur + 1 }).expect("legal reorder");
    let via_panel = render(&mut session);

    // The same order, written in a file.
    let path = dir.path().join("pipelines/ssao_toon.ron");
    let text = std::fs::read_to_string(&path).expect("read");
    let pipeline = pipewright::load(&path).expect("load");
    let blur_range = pipeline.loaded.doc.span(&pipewright::spec::SpecPath::root().field("passes").index(blur)).range;
    let lighting_range =
        pipeline.loaded.doc.span(&pipewright::spec::SpecPath::root().field("passes").index(blur + 1)).range;
    let swapped = format!(
        "{}{}{}{}{}",
        &text[..blur_range.start],
        &text[lighting_range.clone()],
        &text[blur_range.end..lighting_range.start],
        &text[blur_range.clone()],
        &text[lighting_range.end..]
    );
    let reordered = dir.path().join("pipelines/reordered.ron");
    std::fs::write(&reordered, swapped).expect("write");
    let via_file = pipewright::render_file(gpu, &reordered, (96, 54), &[]).unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(via_panel.texels, via_file.texels);

    // A reorder that cannot work is refused with the reason, and the last good chain stays.
    let outline = names.iter().position(|n| n == "outline").expect("outline");
    let refused = session.edit(gpu, &PassEdit::Move { from: outline, to: 0 }).expect_err("outline before its inputs");
    println!("{refused}");
    assert!(refused.contains("before anything wrote it"), "{refused}");
    assert_eq!(render(&mut session).texels, via_panel.texels);
}

#[test]
#[ignore = "opens a window: needs a display (CI runs it under Xvfb with --include-ignored)"]
fn the_window_hot_reloads_shaders_and_survives_a_broken_one() {
    assert!(std::env::var_os("DISPLAY").is_some(), "DISPLAY is not set: run under Xvfb (see .ci/run)");
    let dir = project_copy();
    let t = dir.path();
    let shader = t.join("shaders/toon_lighting.wgsl");
    let original = std::fs::read_to_string(&shader).expect("shader");
    std::fs::write(t.join("original.wgsl"), &original).expect("write");
    std::fs::write(t.join("magenta.wgsl"), original.replace(LIGHTING_RETURN, MAGENTA_RETURN)).expect("write");
    std::fs::write(t.join("broken.wgsl"), original.replace(LIGHTING_RETURN, "return vec4<f32>(;")).expect("write");
    let p = |name: &str| t.join(name).display().to_string();
    let script = format!(
        "frames 3\nsave-output {before}\n\
         copy {magenta} {shader}\nwait-reload 60\nexpect ok\nframes 2\nsave-output {after}\n\
         copy {broken} {shader}\nwait-reload 60\nexpect error\nframes 2\nsave-output {during}\nscreenshot {window}\n\
         copy {original} {shader}\nwait-reload 60\nexpect ok\nframes 2\nsave-output {recovered}\nquit\n",
        before = p("before.png"),
        magenta = p("magenta.wgsl"),
        shader = shader.display(),
        after = p("after.png"),
        broken = p("broken.wgsl"),
        during = p("during.png"),
        window = p("window.png"),
        original = p("original.wgsl"),
        recovered = p("recovered.png"),
    );
    std::fs::write(t.join("script.txt"), script).expect("write");
    let result = Command::new(env!("CARGO_BIN_EXE_pipewright"))
        .args(["run", &p("pipelines/ssao_toon.ron"), "--size", "320x180", "--script", &p("script.txt")])
        .output()
        .expect("run pipewright");
    let stdout = String::from_utf8_lossy(&result.stdout);
    let stderr = String::from_utf8_lossy(&result.stderr);
    println!("{stdout}\n{stderr}");
    assert!(result.status.success(), "the scripted session failed");
    assert!(stderr.contains("reload FAILED") && stderr.contains("toon_lighting.wgsl:"), "the error is reported");
    assert!(stdout.contains("reload latency:"), "{stdout}");
    let load = |name: &str| image::open(t.join(name)).expect(name).to_rgba8();
    let magenta = |img: &image::RgbaImage| img.pixels().filter(|p| p[0] > 230 && p[1] < 25 && p[2] > 230).count();
    let (before, after, during, recovered) =
        (load("before.png"), load("after.png"), load("during.png"), load("recovered.png"));
    assert_eq!(magenta(&before), 0);
    assert!(magenta(&after) > 2000, "the shader edit took effect: {} magenta pixels", magenta(&after));
    assert_eq!(during.as_raw(), after.as_raw(), "the last good pipeline kept rendering");
    assert_eq!(recovered.as_raw(), before.as_raw(), "fixing the shader recovers");
    let window = load("window.png");
    assert_eq!(window.width(), 320 + pipewright::live::app::PANEL_WIDTH as u32);
    if let Some(out) = std::env::var_os("PIPEWRIGHT_TEST_OUT") {
        let _ = std::fs::copy(t.join("window.png"), Path::new(&out).join("live-window.png"));
    }
}
