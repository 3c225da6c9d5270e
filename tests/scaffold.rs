//! Runs from anywhere: the binary run from a directory that is not the checkout finds no `pipelines/ssao_toon.ron`
//! and runs the embedded copy (written to a directory of its own, said on stdout); `new NAME` scaffolds a project
//! that `check` accepts, and refuses a name that exists.

use std::path::Path;
use std::process::{Command, Output};

fn pipewright(cwd: &Path, cache: &Path, args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_pipewright"))
        .args(args)
        .current_dir(cwd)
        .env("XDG_CACHE_HOME", cache)
        .env_remove("DISPLAY")
        .env_remove("WAYLAND_DISPLAY")
        .output()
        .expect("run pipewright")
}

fn text(output: &Output) -> String {
    format!("{}{}", String::from_utf8_lossy(&output.stdout), String::from_utf8_lossy(&output.stderr))
}

#[test]
fn no_arguments_from_another_directory_renders_the_embedded_default_pipeline() {
    let cwd = tempfile::tempdir().expect("temp dir");
    let cache = tempfile::tempdir().expect("temp dir");
    let output = pipewright(cwd.path(), cache.path(), &[]);
    let said = text(&output);
    println!("{said}");
    assert!(output.status.success(), "{said}");
    assert!(said.contains("running the built-in copy in"), "says where: {said}");
    let dir = cache.path().join(format!("pipewright/default-{}", env!("CARGO_PKG_VERSION")));
    let png = dir.join("pipelines/ssao_toon.png");
    let image = image::open(&png).unwrap_or_else(|e| panic!("{}: {e}", png.display())).to_rgb8();
    assert_eq!(image.dimensions(), (1280, 720));
    assert!(image.pixels().any(|p| p.0 != image.get_pixel(0, 0).0), "not a blank image");
    assert_eq!(std::fs::read_dir(cwd.path()).expect("read").count(), 0, "nothing written into the working directory");
}

#[test]
fn new_scaffolds_a_project_that_checks_and_refuses_an_existing_name() {
    let cwd = tempfile::tempdir().expect("temp dir");
    let cache = tempfile::tempdir().expect("temp dir");
    let output = pipewright(cwd.path(), cache.path(), &["new", "mine"]);
    assert!(output.status.success(), "{}", text(&output));
    let check = pipewright(cwd.path(), cache.path(), &["check", "mine/pipelines/ssao_toon.ron"]);
    assert!(check.status.success(), "{}", text(&check));

    // Again: refused, and nothing in the existing folder changes.
    let shader = cwd.path().join("mine/shaders/toon_lighting.wgsl");
    std::fs::write(&shader, "// my own work\n").expect("write");
    let again = pipewright(cwd.path(), cache.path(), &["new", "mine"]);
    assert!(!again.status.success());
    assert!(text(&again).contains("already exists"), "{}", text(&again));
    assert_eq!(std::fs::read_to_string(&shader).expect("read"), "// my own work\n");
}

#[test]
#[ignore = "opens a window: needs a display (CI runs it under Xvfb with --include-ignored)"]
fn run_from_another_directory_opens_the_embedded_default_pipeline() {
    assert!(std::env::var_os("DISPLAY").is_some(), "DISPLAY is not set: run under Xvfb (see .ci/run)");
    let cwd = tempfile::tempdir().expect("temp dir");
    let cache = tempfile::tempdir().expect("temp dir");
    let output = Command::new(env!("CARGO_BIN_EXE_pipewright"))
        .args(["run", "--size", "160x90", "--frames", "3", "--screenshot", "window.png"])
        .current_dir(cwd.path())
        .env("XDG_CACHE_HOME", cache.path())
        .output()
        .expect("run pipewright");
    assert!(output.status.success(), "{}", text(&output));
    assert!(text(&output).contains("running the built-in copy in"), "{}", text(&output));
    assert!(cwd.path().join("window.png").exists());
}
