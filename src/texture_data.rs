//! Texels as plain data, shared by the layers that make them (`gpu` reads textures back) and those that consume
//! them (`output` maps and writes them, `reference` produces its own): neither side depends on the other for it.
//!
//! May use: `spec` (the format a texture was stored in).

use crate::spec::Format;

/// A texture as plain data (what the GPU layer reads back, what `output` and `reference` take): RGBA f32 per
/// texel, row-major, top row first. Missing channels read as 0 (alpha as 1).
#[derive(Clone, Debug, PartialEq)]
pub struct TextureData {
    /// Width in pixels.
    pub width: u32,
    /// Height in pixels.
    pub height: u32,
    /// The format it was stored in.
    pub format: Format,
    /// `width × height` texels.
    pub texels: Vec<[f32; 4]>,
}

impl TextureData {
    /// The texel at (x, y), 0-based from the top left.
    pub fn at(&self, x: u32, y: u32) -> [f32; 4] {
        self.texels[(y * self.width + x) as usize]
    }

    /// One channel of every texel.
    pub fn channel(&self, c: usize) -> Vec<f32> {
        self.texels.iter().map(|t| t[c]).collect()
    }
}
