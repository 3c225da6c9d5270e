//! The shape fields of the schema: a texture's `dimension` and a pass's `layer` (re-exported by `types`).

use serde::Deserialize;

/// The shape of a texture: its `size` is each layer's, face's or slice's width and height.
#[derive(Clone, Copy, Debug, Default, Deserialize, PartialEq, Eq)]
pub enum Dimension {
    /// One 2D image (`texture_2d`).
    #[default]
    D2,
    /// This many 2D layers of one size (`texture_2d_array`).
    D2Array(u32),
    /// Six square faces (`texture_cube`), in WebGPU's order +X, −X, +Y, −Y, +Z, −Z.
    Cube,
    /// A volume this many slices deep (`texture_3d`).
    D3(u32),
}

/// Which layer (array layer, cube face, 3D slice) of its layered targets a raster pass writes, and how often it runs.
#[derive(Clone, Copy, Debug, Deserialize, PartialEq, Eq)]
pub enum Layer {
    /// Writes this layer of every texture it writes.
    At(u32),
    /// Runs once per layer `0 .. N−1` of the textures it writes (N layers), writing that layer; the `layer`
    /// built-in says which.
    Each,
}
