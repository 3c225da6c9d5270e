//! The boundaries ARCHITECTURE.md draws, checked against the code: the library without its front ends pulls in no
//! front-end crate (`cargo tree --no-default-features`), nothing outside `src/gpu/` names wgpu, and `output` and
//! `reference` do not reach into `gpu`.

use std::path::{Path, PathBuf};
use std::process::Command;

/// Crates only the front ends (features `live`, `bench`, `reference`, `hard-cases`, `cli`) may pull in.
const FRONT_END_CRATES: &[&str] = &[
    "egui",
    "egui-wgpu",
    "egui-winit",
    "winit",
    "plotters",
    "indicatif",
    "obvhs",
    "rayon",
    "nv-flip",
    "notify",
    "notify-debouncer-full",
    "clap",
    "env_logger",
    "anyhow",
];

/// The crate names `cargo tree -e normal` lists for the library, with or without its default features.
fn dependency_names(no_default_features: bool) -> Vec<String> {
    // Cargo sets `CARGO` for the processes it runs; a missing cargo is a failure, never a pass.
    let cargo = std::env::var_os("CARGO").unwrap_or_else(|| "cargo".into());
    let manifest = Path::new(env!("CARGO_MANIFEST_DIR")).join("Cargo.toml");
    let mut command = Command::new(&cargo);
    command.args(["tree", "-e", "normal", "--prefix", "none", "--manifest-path"]).arg(&manifest);
    if no_default_features {
        command.arg("--no-default-features");
    }
    let output = command.output().unwrap_or_else(|e| panic!("cannot run {}: {e}", Path::new(&cargo).display()));
    let stdout = String::from_utf8_lossy(&output.stdout);
    assert!(output.status.success(), "cargo tree failed: {}\n{stdout}", String::from_utf8_lossy(&output.stderr));
    let names: Vec<String> =
        stdout.lines().filter_map(|line| line.split_whitespace().next()).map(str::to_owned).collect();
    // Not vacuous: the tree has the crate itself and the GPU layer.
    for needed in ["pipewright", "wgpu", "naga"] {
        assert!(names.iter().any(|n| n == needed), "`cargo tree` lists no {needed}: {stdout}");
    }
    names
}

#[test]
fn the_library_without_default_features_pulls_in_no_front_end_crate() {
    let names = dependency_names(true);
    let found: Vec<&str> = FRONT_END_CRATES.iter().copied().filter(|c| names.iter().any(|n| n == c)).collect();
    assert!(found.is_empty(), "`cargo tree --no-default-features -e normal` lists front-end crates: {found:?}");
}

#[test]
fn the_default_features_do_pull_in_the_front_ends() {
    // The check above looks at names `cargo tree` prints; with the front ends on, those names are there.
    let names = dependency_names(false);
    for c in ["egui", "winit", "plotters", "indicatif", "nv-flip"] {
        assert!(names.iter().any(|n| n == c), "the default build lists no {c}");
    }
}

/// Every `.rs` file under `src/`, with its path relative to the crate root (forward slashes).
fn sources() -> Vec<(String, String)> {
    fn walk(dir: &Path, out: &mut Vec<PathBuf>) {
        let entries = std::fs::read_dir(dir).unwrap_or_else(|e| panic!("cannot list {}: {e}", dir.display()));
        for entry in entries {
            let path = entry.expect("directory entry").path();
            if path.is_dir() {
                walk(&path, out);
            } else if path.extension().is_some_and(|e| e == "rs") {
                out.push(path);
            }
        }
    }
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let mut files = Vec::new();
    walk(&root.join("src"), &mut files);
    assert!(files.len() > 50, "only {} source files under src/", files.len());
    files
        .into_iter()
        .map(|path| {
            let text = std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("cannot read {}: {e}", path.display()));
            let relative = path.strip_prefix(root).expect("under the crate").to_string_lossy().replace('\\', "/");
            (relative, text)
        })
        .collect()
}

/// `file:line: text` for each line of the files `under` that contains `needle`.
fn lines_naming(needle: &str, select: impl Fn(&str) -> bool) -> Vec<String> {
    let mut hits = Vec::new();
    for (path, text) in sources().into_iter().filter(|(path, _)| select(path)) {
        for (i, line) in text.lines().enumerate() {
            if line.contains(needle) {
                hits.push(format!("{path}:{}: {}", i + 1, line.trim()));
            }
        }
    }
    hits
}

#[test]
fn nothing_outside_src_gpu_names_wgpu() {
    let inside = lines_naming("wgpu", |path| path.starts_with("src/gpu/"));
    assert!(!inside.is_empty(), "the check would see wgpu where it is: none found in src/gpu/");
    let outside = lines_naming("wgpu", |path| !path.starts_with("src/gpu/"));
    assert!(outside.is_empty(), "wgpu named outside src/gpu/:\n{}", outside.join("\n"));
}

#[test]
fn output_and_reference_do_not_reach_into_gpu() {
    let hits = lines_naming("gpu::", |path| path.starts_with("src/output/") || path.starts_with("src/reference/"));
    assert!(hits.is_empty(), "`output` or `reference` uses `gpu`:\n{}", hits.join("\n"));
}
