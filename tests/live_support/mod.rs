//! Shared by the live tests (`tests/live.rs`) and the soak test (`tests/soak.rs`): a copy of the project in a temp
//! dir that tests may edit, with a pipeline (`pipelines/soak.ron`, the paper's pipeline) whose scene also draws an
//! OBJ mesh, so that every kind of file a pipeline reads is there to edit: the pipeline, the scene, a mesh, each
//! shader and an include.

#![allow(dead_code)]

use std::collections::BTreeSet;
use std::path::{Path, PathBuf};

/// The crate root.
pub fn root() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
}

/// A small box as OBJ, `HEIGHT` to be replaced.
pub const BOX_OBJ: &str = "o box\nv -0.3 0 -0.3\nv 0.3 0 -0.3\nv 0.3 0 0.3\nv -0.3 0 0.3\n\
v -0.3 HEIGHT -0.3\nv 0.3 HEIGHT -0.3\nv 0.3 HEIGHT 0.3\nv -0.3 HEIGHT 0.3\n\
f 1 2 3 4\nf 8 7 6 5\nf 1 5 6 2\nf 2 6 7 3\nf 3 7 8 4\nf 4 8 5 1\n";

/// The box at a height.
pub fn box_obj(height: f32) -> String {
    BOX_OBJ.replace("HEIGHT", &format!("{height:.2}"))
}

/// The object the mesh scene adds to the default scene.
pub const MESH_OBJECT: &str = "        (name: Some(\"obj box\"), mesh: Obj(path: \"../meshes/box.obj\"), \
transform: (translation: (1.9, 0.0, -0.9)), color: Some((0.6, 0.3, 0.7))),\n";

/// The shaders of `pipelines/soak.ron` with their includes, relative to the project.
pub const SOAK_SHADERS: &[&str] = &[
    "shaders/gbuffer.wgsl",
    "shaders/ssao_paper.wgsl",
    "shaders/blur_gauss3x3.wgsl",
    "shaders/toon_lighting.wgsl",
    "shaders/outline_paper.wgsl",
    "shaders/lighting.wgsl",
    "shaders/common.wgsl",
];

/// A copy of `pipelines/`, `shaders/` and `assets/scenes/` in a temp dir, plus `assets/meshes/box.obj`,
/// `assets/scenes/with_mesh.ron` (the default scene and the box) and `pipelines/soak.ron` (ssao_toon on it).
pub fn project_copy() -> tempfile::TempDir {
    let dir = tempfile::tempdir().expect("temp dir");
    for folder in ["pipelines", "shaders", "assets/scenes"] {
        let from = root().join(folder);
        let to = dir.path().join(folder);
        std::fs::create_dir_all(&to).expect("mkdir");
        for entry in std::fs::read_dir(&from).expect("read dir").flatten() {
            if entry.path().is_file() {
                std::fs::copy(entry.path(), to.join(entry.file_name())).expect("copy");
            }
        }
    }
    let t = dir.path();
    std::fs::create_dir_all(t.join("assets/meshes")).expect("mkdir");
    std::fs::write(t.join("assets/meshes/box.obj"), box_obj(0.8)).expect("write");
    let scene = std::fs::read_to_string(t.join("assets/scenes/default.ron")).expect("scene");
    let at = scene.rfind("    ],").expect("the objects list ends");
    std::fs::write(t.join("assets/scenes/with_mesh.ron"), format!("{}{MESH_OBJECT}{}", &scene[..at], &scene[at..]))
        .expect("write");
    let pipeline = std::fs::read_to_string(t.join("pipelines/ssao_toon.ron")).expect("pipeline");
    let soak = pipeline.replace("../assets/scenes/default.ron", "../assets/scenes/with_mesh.ron");
    assert_ne!(soak, pipeline, "the scene reference was replaced");
    std::fs::write(t.join("pipelines/soak.ron"), soak).expect("write");
    dir
}

/// Every file `pipelines/soak.ron` reads, written out by hand (not asked of the code under test).
pub fn soak_files(dir: &Path) -> BTreeSet<PathBuf> {
    let mut files: BTreeSet<PathBuf> = SOAK_SHADERS.iter().map(|s| dir.join(s)).collect();
    files.insert(dir.join("pipelines/soak.ron"));
    files.insert(dir.join("assets/scenes/with_mesh.ron"));
    files.insert(dir.join("assets/meshes/box.obj"));
    canonical(files)
}

/// Paths with their directories canonicalised (files may be missing).
pub fn canonical(files: impl IntoIterator<Item = PathBuf>) -> BTreeSet<PathBuf> {
    files.into_iter().map(|f| pipewright::live::watch::canonical(&f)).collect()
}
