//! The live window, scripted (under a display: Xvfb in CI, see .ci/run), for what only the window does: the panel's
//! widgets leave the file's values alone until moved, `time` is seconds of wall clock with pause / step / reset,
//! and a redraw that changes no input of the pipeline (pointer motion) runs no pipeline.

mod live_support;

use std::path::Path;
use std::process::Command;

use live_support::project_copy;

/// Runs `pipewright run PIPELINE --size SIZE --script` with `script`; returns stdout, panicking with both streams
/// when the session fails.
fn run_script(dir: &Path, pipeline: &Path, size: &str, script: &str) -> String {
    assert!(std::env::var_os("DISPLAY").is_some(), "DISPLAY is not set: run under Xvfb (see .ci/run)");
    let script_path = dir.join("script.txt");
    std::fs::write(&script_path, script).expect("write the script");
    let result = Command::new(env!("CARGO_BIN_EXE_pipewright"))
        .args(["run", &pipeline.display().to_string(), "--size", size, "--script"])
        .arg(&script_path)
        .output()
        .expect("run pipewright");
    let stdout = String::from_utf8_lossy(&result.stdout).into_owned();
    let stderr = String::from_utf8_lossy(&result.stderr);
    assert!(result.status.success(), "{} failed:\n{stdout}\n{stderr}", pipeline.display());
    stdout
}

/// Issue 28 item 1: a ranged F32 whose value is not a whole number of steps above its minimum (`hiz.ron`'s
/// `show_fraction` 0.0625, step 0.005; `gtao_temporal.ron`'s `temporal_min_blend`) was put on the slider's grid on
/// the first frame and marked edited. Every shipped pipeline opens unedited, and its frames equal a headless render
/// of the same file.
#[test]
#[ignore = "opens windows: needs a display (CI runs it under Xvfb with --include-ignored)"]
fn every_shipped_pipeline_opens_unedited_and_draws_what_render_draws() {
    // The shipped files themselves (nothing is written beside them); the script goes in a temp dir.
    let dir = tempfile::tempdir().expect("temp dir");
    let mut files: Vec<_> = std::fs::read_dir(live_support::root().join("pipelines"))
        .expect("pipelines")
        .flatten()
        .map(|e| e.path())
        .filter(|p| p.extension().is_some_and(|x| x == "ron") && !p.ends_with("soak.ron"))
        .collect();
    files.sort();
    assert!(files.len() >= 20, "the shipped pipelines: {files:?}");
    let mut checked = Vec::new();
    for file in &files {
        // Paused: a pipeline that reads the clock or keeps textures renders headless exactly as in the window.
        let script = "clock pause\nframes 3\nexpect-unedited\nexpect-frame headless\nquit\n";
        let stdout = run_script(dir.path(), file, "64x36", script);
        assert!(stdout.contains("expect-unedited: yes") && stdout.contains("expect-frame Headless: yes"), "{stdout}");
        checked.push(file.file_name().expect("name").to_string_lossy().into_owned());
    }
    for must in ["hiz.ron", "gtao_temporal.ron"] {
        assert!(checked.iter().any(|c| c == must), "{must} was checked: {checked:?}");
    }
}

/// A pass that shows `fract(time)` and `frame`.
fn clock_pipeline(dir: &Path) -> std::path::PathBuf {
    std::fs::write(
        dir.join("shaders/clock.wgsl"),
        "struct U { time: f32, frame: u32 }\n@group(0) @binding(0) var<uniform> u: U;\n\
         @fragment fn fs_main() -> @location(0) vec4<f32> {\n\
         return vec4<f32>(fract(u.time), fract(u.time * 7.0), f32(u.frame % 256u) / 255.0, 1.0);\n}\n",
    )
    .expect("write");
    let path = dir.join("pipelines/clock.ron");
    std::fs::write(
        &path,
        "(textures: { \"out\": (format: Rgba32Float) }, passes: [Fullscreen(name: \"clock\", shader: \
         \"../shaders/clock.wgsl\", writes: [\"out\"])], output: \"out\")",
    )
    .expect("write");
    path
}

/// Issue 28 item 2: `time` was 1/60 per drawn frame. It is seconds of wall clock: over a half-second pause of the
/// window it moves half a second; paused it stands still (and nothing is drawn); a step moves it one frame; reset
/// brings it back near 0; and what the shader saw equals a headless render at that time and frame.
#[test]
#[ignore = "opens a window: needs a display (CI runs it under Xvfb with --include-ignored)"]
fn time_is_seconds_of_wall_clock_and_pauses_steps_and_resets() {
    let dir = project_copy();
    let pipeline = clock_pipeline(dir.path());
    let script = "frames 2\nmark-clock\nsleep 0.5\nframes 3\nexpect-clock wall\n\
                  clock pause\nframes 1\nmark-clock\nmark-runs\nsleep 0.3\nframes 5\nexpect-clock moved 0\n\
                  expect-runs 0\nexpect-frame headless\n\
                  clock step\nframes 1\nexpect-clock moved 0.0166667\nexpect-frame headless\n\
                  clock reset\nframes 1\nexpect-clock at 0\nexpect-frame headless\n\
                  clock resume\nframes 2\nmark-clock\nsleep 0.2\nframes 2\nexpect-clock wall\nquit\n";
    let stdout = run_script(dir.path(), &pipeline, "32x18", script);
    let moved: Vec<f64> = stdout
        .lines()
        .filter_map(|l| l.split("(moved ").nth(1))
        .filter_map(|l| l.split(')').next()?.parse().ok())
        .collect();
    assert_eq!(moved.len(), 5, "{stdout}");
    assert!(moved[0] >= 0.5, "half a second of wall clock moved time by {} s", moved[0]);
    assert!(moved[4] >= 0.2, "running again after the reset: {} s", moved[4]);
    let reset = stdout.lines().any(|l| l.starts_with("clock: ") && l.contains("→ 0.0000 s") && l.ends_with("→ 0"));
    assert!(reset, "reset brings time and frame to 0: {stdout}");
    assert_eq!(stdout.matches("expect-frame Headless: yes").count(), 3, "{stdout}");
}

/// Issue 28 item 4: a pointer moving over the view and the panel without a button changes no input of the
/// pipeline, so the window composes the panel over the last output and runs no pipeline.
#[test]
#[ignore = "opens a window: needs a display (CI runs it under Xvfb with --include-ignored)"]
fn pointer_motion_without_a_button_runs_no_pipeline() {
    let dir = project_copy();
    let mut script = String::from("frames 3\nmark-runs\n");
    for i in 0..40 {
        // Over the view (160 px wide) and over the panel beside it.
        let x = if i % 2 == 0 { 10 + i * 3 } else { 170 + i * 5 };
        script.push_str(&format!("pointer {x} {}\nframes 1\n", 5 + i * 2));
    }
    script.push_str("expect-runs 0\nexpect-frame headless\nquit\n");
    let stdout = run_script(dir.path(), &dir.path().join("pipelines/ssao_toon.ron"), "160x90", &script);
    assert!(stdout.contains("the pipeline ran 0 times since the mark"), "{stdout}");
}

/// Issue 28 item 8: every way an editor saves (rename into place, in place, delete + create, empty then full) is
/// one reload, not two. Each save is followed by a pause long enough for a second reload to happen if one were
/// coming; the terminal's reload lines are counted.
#[test]
#[ignore = "opens a window: needs a display (CI runs it under Xvfb with --include-ignored)"]
fn every_save_style_reloads_once() {
    let dir = project_copy();
    let t = dir.path();
    let shader = t.join("shaders/toon_lighting.wgsl");
    let original = std::fs::read_to_string(&shader).expect("read");
    let mut script = String::from("frames 2\n");
    let styles = ["copy", "write", "recreate", "empty-then"];
    // Each style twice: a second reload of one save depends on timing (the editor's two writes landing in two
    // of the watcher's bursts), so more saves catch it more often.
    for (i, style) in styles.iter().chain(&styles).enumerate() {
        let version = t.join(format!("v{i}.wgsl"));
        std::fs::write(&version, format!("{original}\n// save {i}\n")).expect("write");
        script.push_str(&format!(
            "{style} {} {}\nwait-reload 60\nexpect ok\nframes 2\nsleep 0.4\nframes 2\n",
            version.display(),
            shader.display()
        ));
    }
    script.push_str("quit\n");
    std::fs::write(t.join("script.txt"), &script).expect("write");
    let result = Command::new(env!("CARGO_BIN_EXE_pipewright"))
        .args(["run", &t.join("pipelines/ssao_toon.ron").display().to_string(), "--size", "96x54", "--script"])
        .arg(t.join("script.txt"))
        .output()
        .expect("run pipewright");
    let stderr = String::from_utf8_lossy(&result.stderr);
    assert!(result.status.success(), "{stderr}");
    let reloads: Vec<&str> = stderr.lines().filter(|l| l.starts_with("reload ")).collect();
    // The first line is the window's own first build (no change).
    let after_saves: Vec<&&str> = reloads.iter().filter(|l| l.contains("toon_lighting.wgsl")).collect();
    assert_eq!(after_saves.len(), 2 * styles.len(), "one reload per save: {reloads:#?}");
}
