//! Tests for the mesh module: procedural meshes and normals (`procedural`), OBJ loading (`obj`). Tests of the shared test models read them from `$PIPEWRIGHT_MODELS` and are ignored
//! unless asked for (`cargo test -- --include-ignored`, as CI runs), so they never pass without their data;
//! temporary OBJ files go to the system temp directory and are removed again.

mod obj;
mod procedural;

use std::path::PathBuf;

use glam::Vec3;

use super::*;

fn models_dir() -> PathBuf {
    std::env::var_os("PIPEWRIGHT_MODELS")
        .map(PathBuf::from)
        .unwrap_or_else(|| panic!("PIPEWRIGHT_MODELS must point at the shared models folder (../shared/models)"))
}

fn model(name: &str) -> PathBuf {
    let path = models_dir().join(name);
    assert!(path.is_file(), "test model {} is missing (set PIPEWRIGHT_MODELS)", path.display());
    path
}

fn load(name: &str, options: ObjOptions) -> LoadedObj {
    let path = model(name);
    load_obj(&path, &options).unwrap_or_else(|e| panic!("{e}"))
}

/// An OBJ file in the temp directory, removed on drop.
struct TempObj(PathBuf);

impl TempObj {
    fn new(name: &str, text: &str) -> Self {
        let path = std::env::temp_dir().join(format!("pipewright-mesh-{}-{name}.obj", std::process::id()));
        std::fs::write(&path, text).expect("temp dir is writable");
        Self(path)
    }
}

impl Drop for TempObj {
    fn drop(&mut self) {
        let _ = std::fs::remove_file(&self.0);
    }
}

fn v3(p: [f32; 3]) -> Vec3 {
    Vec3::from_array(p)
}

fn triangles(mesh: &MeshData) -> impl Iterator<Item = [usize; 3]> + '_ {
    mesh.indices.chunks_exact(3).map(|t| [t[0] as usize, t[1] as usize, t[2] as usize])
}

fn geometric_normal(mesh: &MeshData, [a, b, c]: [usize; 3]) -> Vec3 {
    let p = |i: usize| v3(mesh.positions[i]);
    (p(b) - p(a)).cross(p(c) - p(a))
}

fn signed_volume(mesh: &MeshData) -> f64 {
    triangles(mesh)
        .map(|[a, b, c]| {
            let p = |i: usize| v3(mesh.positions[i]).as_dvec3();
            p(a).dot(p(b).cross(p(c))) / 6.0
        })
        .sum()
}

fn area(mesh: &MeshData) -> f32 {
    triangles(mesh).map(|t| geometric_normal(mesh, t).length() * 0.5).sum()
}

/// The invariants every built or loaded mesh must keep, plus winding that agrees with the normals.
fn check_mesh(mesh: &MeshData, closed: bool) {
    mesh.validate().unwrap_or_else(|e| panic!("{e}"));
    assert!(!mesh.indices.is_empty(), "{} has no triangles", mesh.name);
    assert_eq!(mesh.normals.len(), mesh.positions.len(), "{}", mesh.name);
    for n in &mesh.normals {
        assert!((v3(*n).length() - 1.0).abs() < 1e-4, "{}: normal {n:?} not unit", mesh.name);
    }
    for t in triangles(mesh) {
        let g = geometric_normal(mesh, t);
        assert!(g.length() > 0.0, "{}: zero-area triangle {t:?}", mesh.name);
        for &i in &t {
            let dot = g.normalize().dot(v3(mesh.normals[i]));
            assert!(dot > 0.0, "{}: triangle {t:?} winds against normal {i} (dot {dot})", mesh.name);
        }
    }
    if closed {
        assert!(signed_volume(mesh) > 0.0, "{}: signed volume {} not positive", mesh.name, signed_volume(mesh));
    }
}
