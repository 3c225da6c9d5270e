//! Live mode: the reload transaction (no window), the file watcher against what editors do, the panel's reorder
//! path, and — under a display (Xvfb in CI) — the window itself, scripted: a shader edit shows on screen, a broken
//! shader keeps the last good pipeline running with the error reported, and fixing it recovers.

mod live_support;
mod support;

use std::collections::BTreeSet;
use std::path::{Path, PathBuf};
use std::process::Command;
use std::sync::mpsc;
use std::time::{Duration, Instant};

use pipewright::gpu::TextureData;
use pipewright::live::watch::Watcher;
use pipewright::live::{LiveSession, PassEdit};

use live_support::project_copy;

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
    let mut watcher = Watcher::new(move |burst| {
        let _ = sender.send(burst.files);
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

fn open_soak(dir: &Path) -> LiveSession {
    LiveSession::open(support::gpu(), &dir.join("pipelines/soak.ron"), (96, 54)).unwrap_or_else(|e| panic!("{e}"))
}

fn watched(session: &LiveSession) -> BTreeSet<PathBuf> {
    live_support::canonical(session.watched_files())
}

/// Rewrites `path` with `edit` applied to its text (asserting the edit changed something) and reloads.
fn edit_and_reload(session: &mut LiveSession, path: &Path, edit: impl Fn(&str) -> String) -> bool {
    let text = std::fs::read_to_string(path).unwrap_or_default();
    let edited = edit(&text);
    assert_ne!(edited, text, "the test's edit of {} changed nothing", path.display());
    std::fs::write(path, edited).expect("write");
    session.reload(support::gpu(), &[path.to_path_buf()], Instant::now()).ok
}

#[test]
fn the_watch_set_is_every_file_the_running_and_the_last_attempted_load_read_after_every_kind_of_reload() {
    let dir = project_copy();
    let t = dir.path();
    let all = live_support::soak_files(t);
    let mut session = open_soak(t);
    assert_eq!(watched(&session), all, "after opening");

    // Good reloads of each kind of file.
    let shader = t.join("shaders/toon_lighting.wgsl");
    assert!(edit_and_reload(&mut session, &shader, |s| format!("{s}\n// edit\n")), "{:?}", session.error);
    assert_eq!(watched(&session), all, "after a shader reload (the other shaders came from the cache)");
    let include = t.join("shaders/common.wgsl");
    assert!(edit_and_reload(&mut session, &include, |s| format!("{s}\n// edit\n")), "{:?}", session.error);
    assert_eq!(watched(&session), all, "after an include reload");
    let scene = t.join("assets/scenes/with_mesh.ron");
    assert!(edit_and_reload(&mut session, &scene, |s| s.replace("(0.6, 0.3, 0.7)", "(0.2, 0.8, 0.3)")));
    assert_eq!(watched(&session), all, "after a scene reload");
    let mesh = t.join("assets/meshes/box.obj");
    assert!(edit_and_reload(&mut session, &mesh, |_| live_support::box_obj(1.2)), "{:?}", session.error);
    assert_eq!(watched(&session), all, "after a mesh reload");
    let pipeline = t.join("pipelines/soak.ron");
    let value = "\"ambient2\":                 F32(value: 0.1,";
    assert!(edit_and_reload(&mut session, &pipeline, |s| s.replace(value, &value.replace("0.1", "0.15"))));
    assert_eq!(watched(&session), all, "after a pipeline-file reload");

    // Failed reloads: what the failed load read is watched too.
    let broken = |s: &str| s.replace(LIGHTING_RETURN, "return vec4<f32>(;");
    assert!(!edit_and_reload(&mut session, &shader, broken));
    assert_eq!(watched(&session), all, "after a shader that does not parse");
    std::fs::write(&shader, std::fs::read_to_string(live_support::root().join("shaders/toon_lighting.wgsl")).unwrap())
        .expect("write");
    assert!(session.reload(support::gpu(), std::slice::from_ref(&shader), Instant::now()).ok, "{:?}", session.error);

    assert!(!edit_and_reload(&mut session, &pipeline, |s| s.replacen("passes: [", "passes: [[", 1)));
    assert_eq!(watched(&session), all, "after a pipeline file that does not parse");
    assert!(edit_and_reload(&mut session, &pipeline, |s| s.replacen("passes: [[", "passes: [", 1)));

    // A new shader that includes a file that is not there yet: both are watched, and creating the include fixes it.
    let fresh = t.join("shaders/outline_new.wgsl");
    let outline = std::fs::read_to_string(t.join("shaders/outline_paper.wgsl")).expect("read");
    std::fs::write(&fresh, outline.replace("#include \"common.wgsl\"", "#include \"not_yet.wgsl\"")).expect("write");
    assert!(!edit_and_reload(&mut session, &pipeline, |s| s.replace("outline_paper.wgsl", "outline_new.wgsl")));
    let not_yet = t.join("shaders/not_yet.wgsl");
    let mut expected = all.clone();
    expected.extend(live_support::canonical([fresh.clone(), not_yet.clone()]));
    assert_eq!(watched(&session), expected, "the running pipeline's files and the failed load's, missing one included");
    std::fs::copy(t.join("shaders/common.wgsl"), &not_yet).expect("create the include");
    assert!(session.reload(support::gpu(), std::slice::from_ref(&not_yet), Instant::now()).ok, "{:?}", session.error);
    let mut now_read = all.clone();
    now_read.remove(&live_support::canonical([t.join("shaders/outline_paper.wgsl")]).pop_first().unwrap());
    now_read.extend(live_support::canonical([fresh, not_yet]));
    assert_eq!(watched(&session), now_read, "after the fix: exactly what the new pipeline reads");

    // A scene naming a mesh that does not exist: the missing mesh is watched.
    let missing = t.join("assets/meshes/later.obj");
    assert!(!edit_and_reload(&mut session, &scene, |s| s.replace("box.obj", "later.obj")));
    let mut with_missing = now_read.clone();
    with_missing.extend(live_support::canonical([missing.clone()]));
    assert_eq!(watched(&session), with_missing, "the failed scene's missing mesh");
    std::fs::write(&missing, live_support::box_obj(0.5)).expect("create the mesh");
    assert!(session.reload(support::gpu(), std::slice::from_ref(&missing), Instant::now()).ok, "{:?}", session.error);
    let mut final_set = now_read;
    final_set.remove(&live_support::canonical([mesh]).pop_first().unwrap());
    final_set.extend(live_support::canonical([missing]));
    assert_eq!(watched(&session), final_set);
}

#[test]
fn a_shader_edit_after_a_shader_edit_after_a_scene_edit_all_show_up_through_the_watcher() {
    let gpu = support::gpu();
    let dir = project_copy();
    let t = dir.path();
    let mut session = open_soak(t);
    let (sender, receiver) = mpsc::channel();
    let mut watcher = Watcher::new(move |burst| {
        let _ = sender.send(burst);
    })
    .expect("watcher");
    watcher.set_files(&session.watched_files());
    let mut last = render(&mut session);
    let mut save_and_see = |session: &mut LiveSession, path: &Path, edit: &dyn Fn(&str) -> String, what: &str| {
        let text = std::fs::read_to_string(path).expect("read");
        std::fs::write(path, edit(&text)).expect("write");
        let burst = receiver.recv_timeout(Duration::from_secs(10)).unwrap_or_else(|_| panic!("{what}: not noticed"));
        assert!(session.reload(gpu, &burst.files, burst.first).ok, "{what}: {:?}", session.error);
        watcher.set_files(&session.watched_files());
        let now = render(session);
        assert_ne!(now.texels, last.texels, "{what}: the output changed");
        last = now;
    };
    let scene = t.join("assets/scenes/with_mesh.ron");
    save_and_see(&mut session, &scene, &|s| s.replace("(0.85, 0.35, 0.3)", "(0.1, 0.9, 0.1)"), "the scene edit");
    let lighting = t.join("shaders/toon_lighting.wgsl");
    save_and_see(&mut session, &lighting, &|s| s.replace(LIGHTING_RETURN, MAGENTA_RETURN), "the lighting shader edit");
    let outline = t.join("shaders/outline_paper.wgsl");
    let outline_colour = |s: &str| s.replace("u.outline_color.rgb, u.outline_color.a", "vec3<f32>(0.0, 1.0, 1.0), 1.0");
    save_and_see(&mut session, &outline, &outline_colour, "the outline shader edit after the lighting one");
}

#[test]
fn panel_edits_and_the_camera_survive_reloads_unless_the_file_changed_the_same_thing() {
    let gpu = support::gpu();
    let dir = project_copy();
    let t = dir.path();
    let mut session = open_soak(t);
    let names = |s: &LiveSession| -> Vec<String> {
        s.pipeline().loaded.doc.value.passes.iter().map(|p| p.common.name.clone()).collect()
    };
    let file_order = names(&session);
    let blur = file_order.iter().position(|n| n == "blur").expect("blur");
    session.edit(gpu, &PassEdit::Move { from: blur, to: blur + 1 }).expect("legal reorder");
    session.edit(gpu, &PassEdit::SetRepeat { index: blur + 1, repeat: 3 }).expect("repeat");
    let bias = pipewright::spec::UniformSpec::F32 { value: 0.2, min: Some(0.0), max: Some(0.5), step: Some(0.001) };
    session.set_uniform("ssao_bias", bias.clone());
    let panel_order = names(&session);
    assert_ne!(panel_order, file_order);
    let mut camera = session.executor().camera();
    camera.eye.x += 0.75;
    session.executor_mut().set_camera(camera);

    // A shader, a scene (not its camera) and a pipeline-file edit elsewhere keep all of it.
    let shader = t.join("shaders/toon_lighting.wgsl");
    assert!(edit_and_reload(&mut session, &shader, |s| format!("{s}\n// edit\n")));
    let scene = t.join("assets/scenes/with_mesh.ron");
    assert!(edit_and_reload(&mut session, &scene, |s| s.replace("(0.6, 0.3, 0.7)", "(0.2, 0.8, 0.3)")));
    let pipeline = t.join("pipelines/soak.ron");
    let ambient = "\"ambient2\":                 F32(value: 0.1,";
    assert!(edit_and_reload(&mut session, &pipeline, |s| s.replace(ambient, &ambient.replace("0.1", "0.15"))));
    assert_eq!(names(&session), panel_order, "the panel's order survives reloads of other things");
    let blur_now = session.pipeline().loaded.doc.value.passes.iter().find(|p| p.common.name == "blur").unwrap();
    assert_eq!(blur_now.common.repeat, 3);
    let value_of = |s: &LiveSession, name: &str| {
        let id = s.plan().uniform_by_name(name).expect("uniform");
        s.executor().uniform_values()[id.0].clone()
    };
    assert_eq!(value_of(&session, "ssao_bias"), bias);
    assert!(
        matches!(value_of(&session, "ambient2"), pipewright::spec::UniformSpec::F32 { value, .. } if value == 0.15)
    );
    assert_eq!(session.executor().camera(), camera, "the camera survives a scene edit that left the camera alone");

    // The file changes the same things: it wins.
    let bias_line = "\"ssao_bias\":                F32(value: 0.01,";
    assert!(edit_and_reload(&mut session, &pipeline, |s| s.replace(bias_line, &bias_line.replace("0.01", "0.02"))));
    assert!(
        matches!(value_of(&session, "ssao_bias"), pipewright::spec::UniformSpec::F32 { value, .. } if value == 0.02)
    );
    assert_eq!(names(&session), panel_order, "changing a value in the file keeps the panel's order");
    assert!(edit_and_reload(&mut session, &pipeline, |s| s.replace("repeat: 10", "repeat: 4")));
    let blur_now = session.pipeline().loaded.doc.value.passes.iter().find(|p| p.common.name == "blur").unwrap();
    assert_eq!(blur_now.common.repeat, 4, "the file's new repeat count wins over the panel's");
    assert!(edit_and_reload(&mut session, &scene, |s| s.replace("eye: (4.2, 3.4, 5.6)", "eye: (4.0, 3.0, 6.0)")));
    assert_ne!(session.executor().camera(), camera, "a new camera in the scene file replaces the orbited one");
    assert_eq!(session.executor().camera().eye, glam::Vec3::new(4.0, 3.0, 6.0));
}

#[test]
fn an_error_in_an_include_is_shown_once_with_its_source() {
    let dir = project_copy();
    let t = dir.path();
    let mut session = open_soak(t);
    let include = t.join("shaders/common.wgsl");
    assert!(!edit_and_reload(&mut session, &include, |s| format!("{s}\nfn broken( {{\n")));
    let error = session.error.clone().expect("an error");
    println!("{error}");
    assert_eq!(session.error_count, 1, "{error}");
    assert_eq!(error.matches("common.wgsl:").count(), 1, "shown once, not once per including shader: {error}");
    assert!(!error.contains("source not shown"), "{error}");
}

#[test]
fn a_file_caught_half_written_is_read_again_before_an_error_is_reported() {
    let gpu = support::gpu();
    let dir = project_copy();
    let shader = dir.path().join("shaders/toon_lighting.wgsl");
    let edited = std::fs::read_to_string(&shader).expect("read").replace(LIGHTING_RETURN, MAGENTA_RETURN);
    let mut session = open(dir.path());
    std::fs::write(&shader, "").expect("truncate");
    let mut job = session.begin_reload(std::slice::from_ref(&shader), Instant::now());
    // A window long enough for any machine; the writer finishes the save well inside it.
    job.retry_window = Duration::from_secs(20);
    let writer = std::thread::spawn({
        let shader = shader.clone();
        move || {
            std::thread::sleep(Duration::from_millis(200));
            std::fs::write(&shader, edited).expect("write");
        }
    });
    let done = job.run(gpu);
    writer.join().expect("writer");
    let outcome = session.finish_reload(done).clone();
    assert!(outcome.ok, "{:?}", session.error);
    assert!(outcome.attempts > 1, "it was read while empty first: {} attempts", outcome.attempts);
    assert!(magenta_pixels(&render(&mut session)) > 200);

    // A file that stays broken is reported after the window, not retried forever.
    std::fs::write(&shader, "").expect("truncate");
    let outcome = session.reload(gpu, std::slice::from_ref(&shader), Instant::now()).clone();
    assert!(!outcome.ok && outcome.attempts > 1, "{outcome:?}");
    assert!(outcome.rebuild < pipewright::live::reload::RETRY_WINDOW * 10, "{outcome:?}");
}

#[test]
fn save_beside_writes_only_what_the_user_changed() {
    let dir = project_copy();
    let path = dir.path().join("pipelines/ssao_toon.ron");
    let original = std::fs::read_to_string(&path).expect("read");
    let mut session = open(dir.path());
    // What an untouched slider hands back: the file's f32 one ulp off.
    let nudged = |value: f32| f32::from_bits(value.to_bits() + 1);
    let f = |value: f32, min: f32, max: f32, step: f32| pipewright::spec::UniformSpec::F32 {
        value,
        min: Some(min),
        max: Some(max),
        step: Some(step),
    };
    session.set_uniform("ssao_bias", f(nudged(0.01), 0.0, 0.5, 0.001));
    session.set_uniform("ambient1", f(nudged(0.2), 0.0, 1.0, 0.01));
    session.set_uniform("toon_bands", f(6.0, 1.0, 16.0, 1.0));
    let written = pipewright::live::save::save_beside(&session).expect("saved");
    assert!(written.file_name().unwrap().to_string_lossy().starts_with("ssao_toon.edited-"), "{}", written.display());
    assert_eq!(std::fs::read_to_string(&path).expect("read"), original, "the original is never written");
    let edited = std::fs::read_to_string(&written).expect("read");
    let changed: Vec<(&str, &str)> = original.lines().zip(edited.lines()).filter(|(a, b)| a != b).collect();
    assert_eq!(changed.len(), 1, "one line differs: {changed:#?}");
    assert!(changed[0].1.contains("\"toon_bands\"") && changed[0].1.contains("value: 6.0"), "{changed:?}");
}

#[test]
fn the_window_redraws_continuously_only_when_a_shader_reads_the_clock() {
    let dir = project_copy();
    let t = dir.path();
    assert!(!open(t).animated(), "the paper's pipeline reads neither time nor frame");
    std::fs::write(
        t.join("shaders/clock.wgsl"),
        "struct U { time: f32 }\n@group(0) @binding(0) var<uniform> u: U;\n\
         @fragment fn fs_main() -> @location(0) vec4<f32> { return vec4<f32>(fract(u.time), 0.0, 0.0, 1.0); }\n",
    )
    .expect("write");
    std::fs::write(
        t.join("pipelines/clock.ron"),
        "(textures: { \"out\": (format: Rgba8Unorm) }, passes: [Fullscreen(name: \"clock\", shader: \
         \"../shaders/clock.wgsl\", writes: [\"out\"])], output: \"out\")",
    )
    .expect("write");
    let session =
        LiveSession::open(support::gpu(), &t.join("pipelines/clock.ron"), (16, 16)).unwrap_or_else(|e| panic!("{e}"));
    assert!(session.animated());
}

/// An OBJ's material library decides its colour, so it is watched with the OBJ, and editing it reloads the mesh
/// (the scene is not reused) and shows, equal to a fresh render of the files.
#[test]
fn an_edit_of_a_mesh_material_library_is_watched_and_shows() {
    let dir = project_copy();
    let t = dir.path();
    let obj = live_support::box_obj(0.8).replacen("o box\n", "mtllib box.mtl\no box\nusemtl paint\n", 1);
    std::fs::write(t.join("assets/meshes/box.obj"), obj).expect("write");
    let mtl = t.join("assets/meshes/box.mtl");
    std::fs::write(&mtl, "newmtl paint\nKd 0.9 0.1 0.1\n").expect("write");
    let scene = t.join("assets/scenes/with_mesh.ron");
    let text = std::fs::read_to_string(&scene).expect("read");
    let uncoloured = text.replace(", color: Some((0.6, 0.3, 0.7))", "");
    assert_ne!(uncoloured, text, "the box takes its colour from the material");
    std::fs::write(&scene, uncoloured).expect("write");

    // Large enough for the box to cover pixels (at 96×54 it is too far off to the side).
    let size = (320, 180);
    let mut session =
        LiveSession::open(support::gpu(), &t.join("pipelines/soak.ron"), size).unwrap_or_else(|e| panic!("{e}"));
    assert!(watched(&session).contains(&live_support::canonical([mtl.clone()]).into_iter().next().expect("one")));
    let before = render(&mut session);
    assert!(
        edit_and_reload(&mut session, &mtl, |s| s.replace("Kd 0.9 0.1 0.1", "Kd 0.1 0.9 0.1")),
        "{:?}",
        session.error
    );
    let after = render(&mut session);
    let fresh = pipewright::render_file(support::gpu(), &t.join("pipelines/soak.ron"), size, &[])
        .unwrap_or_else(|e| panic!("{e}"));
    let differ = |a: &TextureData, b: &TextureData| a.texels.iter().zip(&b.texels).filter(|(x, y)| x != y).count();
    assert!(
        differ(&before, &after) > 0,
        "the material edit shows (a fresh render differs from before in {} texels)",
        differ(&before, &fresh)
    );
    assert_eq!(differ(&after, &fresh), 0, "the reloaded frame equals a fresh render of the files");
}

/// The texture viewer's choice is retained by every plan the session compiles (issue 16): in the aliasing fixture
/// `ao` shares its memory with the later `y` until it is shown; shown, the plan keeps it intact to the end of the
/// frame, a reload keeps retaining it, and showing the output again needs no re-plan.
#[test]
fn the_shown_texture_is_retained_by_the_sessions_plans() {
    let gpu = support::gpu();
    let path = support::root().join("tests/fixtures/aliasing/pipeline.ron");
    let mut session = LiveSession::open(gpu, &path, (64, 36)).unwrap_or_else(|e| panic!("{e}"));
    let ao_readable = |session: &LiveSession| {
        let plan = session.plan();
        plan.readable(plan.texture_by_name("ao").expect("the fixture has `ao`")).is_ok()
    };
    assert!(!ao_readable(&session), "the fixture must alias `ao` with `y` for this to prove anything");
    session.show(gpu, Some("ao".into())).unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(session.shown(), Some("ao"));
    assert!(ao_readable(&session) && session.shown_intact(), "shown, `ao` is retained");
    let outcome = session.reload(gpu, std::slice::from_ref(&path), Instant::now());
    assert!(outcome.ok, "reload: {:?}", session.error);
    assert!(ao_readable(&session), "a reload plans with the shown texture retained");
    let generation = session.generation();
    session.show(gpu, None).unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(session.generation(), generation, "the output is always intact: no re-plan");
}

/// The viewer's "save shown" (issue 23): the shown texture and level as EXR or NPY beside the pipeline file, under
/// the first free name, never over a file, every value as the GPU stored it.
#[test]
fn the_viewer_saves_the_shown_texture_beside_the_file_under_a_free_name() {
    use pipewright::output::TextureFile;
    let gpu = support::gpu();
    let dir = project_copy();
    let pipelines = dir.path().join("pipelines");
    let mut session = open(dir.path());
    session.show(gpu, Some("ao".into())).unwrap_or_else(|e| panic!("{e}"));
    render(&mut session);
    let save = |shown: Option<&str>, file| pipewright::live::save::save_shown(&session, gpu, (shown, 0), file);
    let (first, _) = save(Some("ao"), TextureFile::Exr).unwrap_or_else(|e| panic!("{e}"));
    let (second, _) = save(Some("ao"), TextureFile::Exr).unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(first, pipelines.join("ssao_toon.ao.exr"));
    assert_eq!(second, pipelines.join("ssao_toon.ao-2.exr"), "the next free name, not over the first");
    let (npy, note) = save(Some("ao"), TextureFile::Npy).unwrap_or_else(|e| panic!("{e}"));
    assert!(note.contains("float16"), "{note}");
    // ao is R16Float, one channel: the NPY's data section is exactly the texture's bytes.
    let plan = session.plan();
    let stored = session.executor().read_level_bytes(gpu, plan.texture_by_name("ao").expect("ao"), 0).expect("read");
    let bytes = std::fs::read(&npy).expect("read the NPY");
    let header = u16::from_le_bytes([bytes[8], bytes[9]]) as usize;
    assert_eq!(&bytes[10 + header..], stored.bytes.as_slice(), "bit for bit");
    // The output, with a file already where its first name would go: that file is kept.
    let precious = pipelines.join("ssao_toon.final.exr");
    std::fs::write(&precious, "precious").expect("write");
    let (output, _) = save(None, TextureFile::Exr).unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(output, pipelines.join("ssao_toon.final-2.exr"));
    assert_eq!(std::fs::read(&precious).expect("read"), b"precious");
}
