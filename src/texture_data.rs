//! Texels as plain data, shared by the layers that make them (`gpu` reads textures back) and those that consume
//! them (`output` maps and writes them, `reference` produces its own): neither side depends on the other for it.
//!
//! May use: `spec` (the format a texture was stored in).

mod bytes;

pub use bytes::{TexelBytes, TextureData};

/// A storage buffer as read back ([`crate::gpu::Executor::read_buffer`]): its words as stored, and what its file
/// declares them to be.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct BufferData {
    /// Its name in the pipeline file.
    pub name: String,
    /// The element type the file declares.
    pub element: crate::spec::Element,
    /// `length × element bytes / 4` little-endian 32-bit words.
    pub words: Vec<u32>,
}

impl BufferData {
    /// Values per element: 1 for the scalars, 2 for `Vec2`, 4 for `Vec4`.
    pub fn components(&self) -> usize {
        (self.element.bytes() / 4) as usize
    }

    /// Elements held.
    pub fn len(&self) -> usize {
        self.words.len() / self.components().max(1)
    }

    /// Whether it holds no element.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }
}

impl TextureData {
    /// This texture read the way `load_bilinear` (`shaders/common.wgsl`) reads it at the centre of every pixel of a
    /// `size` target, which is how every lighting shader reads its AO (`load_ao`): uv = (p + ½) / size, x = uv ·
    /// this size − ½, the four texels around x (clamped to the edge) mixed by the fraction of x; at equal sizes that
    /// is this texture itself, unchanged and not copied. The bench and the hard-case suite judge an AO smaller than
    /// the output (one that lighting upsamples itself) through it, as the user sees it.
    pub fn read_as_lighting(self, size: (u32, u32)) -> TextureData {
        if (self.width, self.height) == size {
            return self;
        }
        let (sw, sh) = (i64::from(self.width), i64::from(self.height));
        let texel = |x: i64, y: i64| self.texels[(y.clamp(0, sh - 1) * sw + x.clamp(0, sw - 1)) as usize];
        let mix = |a: [f32; 4], b: [f32; 4], t: f32| std::array::from_fn(|c| a[c] + (b[c] - a[c]) * t);
        let mut texels = Vec::with_capacity(size.0 as usize * size.1 as usize);
        for y in 0..size.1 {
            for x in 0..size.0 {
                let px = (x as f32 + 0.5) / size.0 as f32 * sw as f32 - 0.5;
                let py = (y as f32 + 0.5) / size.1 as f32 * sh as f32 - 0.5;
                let (ix, iy) = (px.floor() as i64, py.floor() as i64);
                let (fx, fy) = (px - px.floor(), py - py.floor());
                let top = mix(texel(ix, iy), texel(ix + 1, iy), fx);
                let bottom = mix(texel(ix, iy + 1), texel(ix + 1, iy + 1), fx);
                texels.push(mix(top, bottom, fy));
            }
        }
        TextureData { width: size.0, height: size.1, format: self.format, texels }
    }

    /// The texel at (x, y), 0-based from the top left.
    pub fn at(&self, x: u32, y: u32) -> [f32; 4] {
        self.texels[(y * self.width + x) as usize]
    }

    /// One channel of every texel.
    pub fn channel(&self, c: usize) -> Vec<f32> {
        self.texels.iter().map(|t| t[c]).collect()
    }
}

/// The texels of a level of size `from` that texel `x` of the next level (of size `to`) covers, on one axis: from
/// `floor(x · from / to)` to `ceil((x + 1) · from / to)`, exclusive. On an even side these are `2x, 2x + 1`; on an odd
/// side three texels, the middle one shared with a neighbour, so every texel of the larger level is covered.
pub fn footprint(x: u32, from: u32, to: u32) -> std::ops::Range<u32> {
    let (x, from, to) = (u64::from(x), u64::from(from), u64::from(to.max(1)));
    let start = x * from / to;
    let end = ((x + 1) * from).div_ceil(to).max(start + 1);
    start as u32..end.min(from) as u32
}

/// One mip reduction of `texels` (a level of size `from`) to size `to`: each texel the mean of its [`footprint`].
pub fn downsample(texels: &[[f32; 4]], from: (u32, u32), to: (u32, u32)) -> Vec<[f32; 4]> {
    let mut out = Vec::with_capacity(to.0 as usize * to.1 as usize);
    for y in 0..to.1 {
        let rows = footprint(y, from.1, to.1);
        for x in 0..to.0 {
            let columns = footprint(x, from.0, to.0);
            let mut sum = [0.0f64; 4];
            let mut count = 0.0f64;
            for row in rows.clone() {
                for column in columns.clone() {
                    let texel = texels.get((row * from.0 + column) as usize).copied().unwrap_or_default();
                    for (s, t) in sum.iter_mut().zip(texel) {
                        *s += f64::from(t);
                    }
                    count += 1.0;
                }
            }
            out.push(sum.map(|s| (s / count.max(1.0)) as f32));
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::{TextureData, downsample, footprint};
    use crate::spec::Format;

    fn row(values: &[f32]) -> TextureData {
        TextureData {
            width: values.len() as u32,
            height: 1,
            format: Format::R16Float,
            texels: values.iter().map(|&v| [v, v, v, 1.0]).collect(),
        }
    }

    #[test]
    fn read_as_lighting_interpolates_between_texel_centres_and_clamps_at_the_edges() {
        // Pixel centres 0.5 … 3.5 of 4 map to x = −0.25, 0.25, 0.75, 1.25 of the 2 texels: the first and last clamp
        // to the edge texel, the middle two are ¼ and ¾ of the way from texel 0 to texel 1.
        let up = row(&[0.0, 1.0]).read_as_lighting((4, 1));
        let values: Vec<f32> = up.texels.iter().map(|t| t[0]).collect();
        assert_eq!(values, [0.0, 0.25, 0.75, 1.0]);
        let same = row(&[0.1, 0.7, 0.3]);
        assert_eq!(same.clone().read_as_lighting((3, 1)).texels, same.texels, "the same size returns every texel");
    }

    #[test]
    fn footprints_halve_even_sides_and_cover_odd_ones() {
        assert_eq!((0..4).map(|x| footprint(x, 8, 4)).collect::<Vec<_>>(), [0..2, 2..4, 4..6, 6..8]);
        // 5 → 2: three texels each, sharing the middle one.
        assert_eq!((0..2).map(|x| footprint(x, 5, 2)).collect::<Vec<_>>(), [0..3, 2..5]);
        assert_eq!(footprint(0, 1, 1), 0..1);
    }

    #[test]
    fn downsampling_averages_each_two_by_two_block() {
        // A 4×2 level: rows [0 1 2 3] and [4 5 6 7] in red → 2×1: (0+1+4+5)/4, (2+3+6+7)/4.
        let texels: Vec<[f32; 4]> = (0..8).map(|v| [v as f32, 0.0, 0.0, 1.0]).collect();
        let reduced = downsample(&texels, (4, 2), (2, 1));
        assert_eq!(reduced, [[2.5, 0.0, 0.0, 1.0], [4.5, 0.0, 0.0, 1.0]]);
    }
}
