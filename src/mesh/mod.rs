//! CPU-side triangle meshes for the scene passes: procedural shapes, OBJ files (through tobj) and vertex
//! normals, with errors and warnings that point at the offending file, line and column.
//!
//! Conventions: right-handed, Y up, counter-clockwise front faces, UV origin at the image's top-left.
//! Nothing here touches the GPU; [`MeshData`] is what gets uploaded.

mod data;
mod error;
mod normals;
mod obj;
mod procedural;
mod validate;

#[cfg(test)]
mod tests;

pub use data::{AttributeNeeds, MeshData};
pub use error::{MeshError, MeshWarning};
pub use normals::compute_normals;
pub use obj::{LoadedObj, ObjOptions, load_obj};
pub use procedural::{
    MAX_PROCEDURAL_EXTENT, MAX_PROCEDURAL_VERTICES, ProceduralMesh, concave_corner, cuboid, plane, sphere, stairs,
    torus,
};
