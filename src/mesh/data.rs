//! The CPU-side mesh and the description of which attributes a consumer reads.

/// Triangle mesh on the CPU, indexed, ready for upload. Right-handed, counter-clockwise front faces, Y up.
///
/// Units are whatever the source uses (procedural meshes: the sizes passed in; OBJ files: the file's units).
/// [`MeshData::validate`] checks the invariants below; every constructor in this module upholds them.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct MeshData {
    /// Human-readable name: the OBJ object's name, or the procedural shape's kind (`"sphere"`, ...).
    pub name: String,
    /// Vertex positions. Always finite.
    pub positions: Vec<[f32; 3]>,
    /// Unit-length vertex normals, one per position, never NaN.
    ///
    /// Empty when the mesh was built with [`AttributeNeeds::normals`] `== false`.
    pub normals: Vec<[f32; 3]>,
    /// Texture coordinates, one per position, when present and asked for.
    ///
    /// Origin at the image's top-left, `v` growing downwards (the GPU's texture convention; OBJ `vt` values are flipped
    /// on load). `None` when not asked for ([`AttributeNeeds::uvs`] `== false`) or when the source has none.
    pub uvs: Option<Vec<[f32; 2]>>,
    /// Triangle list: every three entries are one triangle's 0-based vertex indices, counter-clockwise when
    /// seen from the front.
    pub indices: Vec<u32>,
    /// Linear RGB diffuse colour, from the MTL's `Kd` of the OBJ object's material when there is one.
    pub material_color: Option<[f32; 3]>,
}

impl MeshData {
    /// Number of vertices (`positions.len()`).
    pub fn vertex_count(&self) -> usize {
        self.positions.len()
    }

    /// Number of whole triangles (`indices.len() / 3`).
    pub fn triangle_count(&self) -> usize {
        self.indices.len() / 3
    }
}

/// Which vertex attributes the consumer (the scene shader, by reflection) reads.
///
/// Builders and the loader neither compute nor keep what is not asked for: without `normals` no normals are
/// read or generated and [`MeshData::normals`] is left empty; without `uvs` [`MeshData::uvs`] is `None`.
/// Positions are always present.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct AttributeNeeds {
    /// The consumer reads vertex normals.
    pub normals: bool,
    /// The consumer reads texture coordinates.
    pub uvs: bool,
}

impl AttributeNeeds {
    /// Normals and UVs both.
    pub const ALL: Self = Self { normals: true, uvs: true };
    /// Positions only.
    pub const POSITIONS_ONLY: Self = Self { normals: false, uvs: false };
}

impl Default for AttributeNeeds {
    /// [`AttributeNeeds::ALL`]: asking for too much is cheaper to notice than a missing attribute.
    fn default() -> Self {
        Self::ALL
    }
}
