//! The bridge from a loaded [`Scene`] to what the tracer needs: world-space triangles and the camera the GPU's
//! scene passes use for an output size.

use glam::Vec3;

use super::{ReferenceCamera, ReferenceScene};
use crate::scene::{Camera, Scene};
use crate::spec::Cull;

/// Every object's triangles in world space (its model matrix applied), in index order, so the winding (and with it
/// back-face culling) is the GPU's.
pub fn scene_triangles(scene: &Scene) -> Vec<[Vec3; 3]> {
    let mut triangles = Vec::new();
    for object in &scene.objects {
        let Some(mesh) = scene.meshes.get(object.mesh.0) else { continue };
        let world: Vec<Vec3> = mesh.positions.iter().map(|p| object.model.transform_point3(Vec3::from(*p))).collect();
        for face in mesh.indices.chunks_exact(3) {
            let vertex = |i: u32| world.get(i as usize).copied();
            if let (Some(a), Some(b), Some(c)) = (vertex(face[0]), vertex(face[1]), vertex(face[2])) {
                triangles.push([a, b, c]);
            }
        }
    }
    triangles
}

/// The tracer's scene for `scene`.
pub fn reference_scene(scene: &Scene) -> ReferenceScene {
    ReferenceScene::new(scene_triangles(scene))
}

/// The camera the executor gives scene passes at `size` (its aspect is the output's), for the tracer. Only back-face
/// culling is modelled for primary rays; `Cull::Front` is rare enough to be traced as no culling.
pub fn reference_camera(camera: &Camera, size: (u32, u32), cull: Cull) -> ReferenceCamera {
    let aspect = size.0 as f32 / size.1.max(1) as f32;
    ReferenceCamera {
        view: camera.view(),
        proj: camera.proj(aspect),
        width: size.0,
        height: size.1,
        cull_back_faces: cull == Cull::Back,
    }
}
