//! Mesh sizes against the device's buffer limit, checked while the scene is built so that an oversized mesh is an
//! error at the object that names it instead of a failure (or a panic) inside the GPU layer's buffer creation.

use crate::limits::DeviceLimits;
use crate::mesh::{AttributeNeeds, MeshData, ProceduralMesh};

/// Bytes of the largest GPU buffer `mesh` needs (one vertex buffer per attribute, one index buffer), and which.
pub fn largest_buffer(mesh: &MeshData, needs: AttributeNeeds) -> (u64, &'static str) {
    let vertices = mesh.positions.len() as u64;
    let mut largest = (vertices.saturating_mul(12), "position buffer");
    if needs.normals {
        largest = largest.max((vertices.saturating_mul(12), "normal buffer"));
    }
    if needs.uvs {
        largest = largest.max((vertices.saturating_mul(8), "UV buffer"));
    }
    let indices = (mesh.indices.len() as u64).saturating_mul(4);
    if indices > largest.0 { (indices, "index buffer") } else { largest }
}

/// An error message when a procedural mesh's buffers could pass `limits.max_buffer_bytes`, from its parameters
/// alone (before building it).
pub fn check_procedural(mesh: &ProceduralMesh, limits: &DeviceLimits) -> Result<(), String> {
    let (vertices, indices) = mesh.count_bounds();
    // Positions (and normals) take 12 bytes a vertex, UVs 8: the largest vertex buffer is 12 bytes a vertex.
    let per_vertex = 12;
    let (bytes, which) = if indices.saturating_mul(4) > vertices.saturating_mul(per_vertex) {
        (indices.saturating_mul(4), "index buffer")
    } else {
        (vertices.saturating_mul(per_vertex), "vertex buffer")
    };
    if bytes <= limits.max_buffer_bytes {
        return Ok(());
    }
    Err(format!(
        "this {} needs an index or vertex buffer of up to {bytes} bytes ({which}), above the {}-byte buffer limit of {}",
        mesh.kind(),
        limits.max_buffer_bytes,
        limits.describe()
    ))
}

/// An error message when a buffer of `mesh` would pass `limits.max_buffer_bytes`.
pub fn check_mesh(mesh: &MeshData, needs: AttributeNeeds, limits: &DeviceLimits) -> Result<(), String> {
    let (bytes, which) = largest_buffer(mesh, needs);
    if bytes <= limits.max_buffer_bytes {
        return Ok(());
    }
    Err(format!(
        "mesh `{}` needs a {bytes}-byte {which} ({} vertices, {} triangles), above the {}-byte buffer limit of {}",
        mesh.name,
        mesh.positions.len(),
        mesh.indices.len() / 3,
        limits.max_buffer_bytes,
        limits.describe()
    ))
}
