//! Mesh sizes against the device's buffer limit, checked while the scene is built so that an oversized mesh is an
//! error at the object that names it instead of a failure (or a panic) inside the GPU layer's buffer creation.

use crate::limits::DeviceLimits;
use crate::mesh::{AttributeNeeds, MeshData, ProceduralMesh};

/// A mesh whose GPU buffers would pass the device's buffer limit.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum LimitError {
    /// A procedural mesh, judged from its parameters.
    #[error(
        "this {kind} needs an index or vertex buffer of up to {bytes} bytes ({which}), above the {limit}-byte buffer \
         limit of {device}"
    )]
    Procedural {
        /// The shape's kind (`sphere`, `plane`...).
        kind: &'static str,
        /// Bytes of its largest buffer, at most.
        bytes: u64,
        /// `index buffer` or `vertex buffer`.
        which: &'static str,
        /// The device's buffer limit in bytes.
        limit: u64,
        /// The device, in words.
        device: String,
    },
    /// A built or loaded mesh.
    #[error(
        "mesh `{name}` needs a {bytes}-byte {which} ({vertices} vertices, {triangles} triangles), above the \
         {limit}-byte buffer limit of {device}"
    )]
    Mesh {
        /// The mesh's name.
        name: String,
        /// Bytes of its largest buffer.
        bytes: u64,
        /// Which buffer.
        which: &'static str,
        /// Vertices.
        vertices: usize,
        /// Triangles.
        triangles: usize,
        /// The device's buffer limit in bytes.
        limit: u64,
        /// The device, in words.
        device: String,
    },
}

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
pub fn check_procedural(mesh: &ProceduralMesh, limits: &DeviceLimits) -> Result<(), LimitError> {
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
    Err(LimitError::Procedural {
        kind: mesh.kind(),
        bytes,
        which,
        limit: limits.max_buffer_bytes,
        device: limits.describe(),
    })
}

/// An error message when a buffer of `mesh` would pass `limits.max_buffer_bytes`.
pub fn check_mesh(mesh: &MeshData, needs: AttributeNeeds, limits: &DeviceLimits) -> Result<(), LimitError> {
    let (bytes, which) = largest_buffer(mesh, needs);
    if bytes <= limits.max_buffer_bytes {
        return Ok(());
    }
    Err(LimitError::Mesh {
        name: mesh.name.clone(),
        bytes,
        which,
        vertices: mesh.positions.len(),
        triangles: mesh.indices.len() / 3,
        limit: limits.max_buffer_bytes,
        device: limits.describe(),
    })
}
