//! The bridge from a loaded [`Scene`] to what the tracer needs: world-space triangles and the camera the GPU's
//! scene passes use for an output size.

use glam::Vec3;

use super::{ReferenceCamera, ReferenceScene};
use crate::scene::{Camera, Scene};
use crate::spec::Cull;

/// Most triangles the tracer takes from a scene (the objects' triangles, counted before anything is built): with
/// [`REFERENCE_BYTES_PER_TRIANGLE`], about 1.8 GiB at the peak, beside the scene's own meshes.
pub const MAX_REFERENCE_TRIANGLES: u64 = 6_000_000;

/// Peak heap bytes per input triangle while [`reference_scene`] builds the tracer's scene (the world-space triangle
/// list, the unique triangles, obvhs' BVH builder and BVH, the traced triangles): what [`MAX_REFERENCE_TRIANGLES`]
/// is sized by. Measured 290 or less (the BVH build's peak); `tests/reference_memory.rs` checks it holds.
pub const REFERENCE_BYTES_PER_TRIANGLE: u64 = 320;

/// Why the tracer refused a scene.
#[derive(Debug, thiserror::Error, PartialEq)]
pub enum ReferenceError {
    /// More triangles than [`MAX_REFERENCE_TRIANGLES`].
    #[error(
        "the scene has {triangles} triangles, more than the {limit} the reference tracer takes (it needs up to \
         {bytes_per_triangle} bytes a triangle while it builds its BVH: {} here); the largest object, `{object}`, \
         has {object_triangles}",
        gib(triangles.saturating_mul(*bytes_per_triangle))
    )]
    TooManyTriangles {
        /// Triangles in the scene (every object's, instances counted each time).
        triangles: u64,
        /// [`MAX_REFERENCE_TRIANGLES`].
        limit: u64,
        /// [`REFERENCE_BYTES_PER_TRIANGLE`].
        bytes_per_triangle: u64,
        /// The object with the most triangles.
        object: String,
        /// Its triangles.
        object_triangles: u64,
    },
    /// A float buffer read back as a reference has other than the 4 channels one is written with.
    #[error("a reference has 4 channels (ao, depth, coverage, error), this file {channels}")]
    Channels {
        /// The buffer's channel count.
        channels: u32,
    },
}

fn gib(bytes: u64) -> String {
    format!("{:.1} GiB", bytes as f64 / f64::from(1u32 << 30))
}

/// The scene's triangle count and its largest object (name, triangles), from the index counts alone.
fn triangle_counts(scene: &Scene) -> (u64, Option<(&str, u64)>) {
    let mut total = 0u64;
    let mut largest: Option<(&str, u64)> = None;
    for object in &scene.objects {
        let one = scene.meshes.get(object.mesh.0).map_or(0, |m| m.indices.len() as u64 / 3);
        let count = one.saturating_mul(u64::from(object.copies()));
        total = total.saturating_add(count);
        if largest.is_none_or(|(_, most)| count > most) {
            largest = Some((&object.name, count));
        }
    }
    (total, largest)
}

/// Refuses a scene with more than [`MAX_REFERENCE_TRIANGLES`] triangles, before any of the tracer's memory is taken.
pub fn check_reference_size(scene: &Scene) -> Result<(), ReferenceError> {
    let (triangles, largest) = triangle_counts(scene);
    if triangles <= MAX_REFERENCE_TRIANGLES {
        return Ok(());
    }
    let (object, object_triangles) = largest.unwrap_or(("", 0));
    Err(ReferenceError::TooManyTriangles {
        triangles,
        limit: MAX_REFERENCE_TRIANGLES,
        bytes_per_triangle: REFERENCE_BYTES_PER_TRIANGLE,
        object: object.to_owned(),
        object_triangles,
    })
}

/// Every object's triangles in world space (its model matrix applied, then each copy's `instance` placement), in
/// index order, so the winding (and with it back-face culling) is the GPU's.
pub fn scene_triangles(scene: &Scene) -> Vec<[Vec3; 3]> {
    let capacity = usize::try_from(triangle_counts(scene).0).unwrap_or(0);
    let mut triangles = Vec::with_capacity(capacity);
    let once = [[0.0, 0.0, 0.0, 1.0]];
    for object in &scene.objects {
        let Some(mesh) = scene.meshes.get(object.mesh.0) else { continue };
        let model: Vec<Vec3> = mesh.positions.iter().map(|p| object.model.transform_point3(Vec3::from(*p))).collect();
        let copies: &[[f32; 4]] = if object.instances.is_empty() { &once } else { &object.instances };
        for &[x, y, z, scale] in copies {
            let world: Vec<Vec3> = model.iter().map(|p| *p * scale + Vec3::new(x, y, z)).collect();
            for face in mesh.indices.chunks_exact(3) {
                let vertex = |i: u32| world.get(i as usize).copied();
                if let (Some(a), Some(b), Some(c)) = (vertex(face[0]), vertex(face[1]), vertex(face[2])) {
                    triangles.push([a, b, c]);
                }
            }
        }
    }
    triangles
}

/// The tracer's scene for `scene`; refused past [`MAX_REFERENCE_TRIANGLES`] ([`check_reference_size`]).
pub fn reference_scene(scene: &Scene) -> Result<ReferenceScene, ReferenceError> {
    check_reference_size(scene)?;
    Ok(ReferenceScene::new(scene_triangles(scene)))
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
