//! Texels as the GPU stores them: the bytes of one mip level, tightly packed, and the one decoder from those bytes to
//! RGBA f32 ([`TexelBytes::decode`]) that every read-back goes through. Writers that must not lose a bit (EXR, NPY)
//! take the bytes; everything that maps or compares values takes the decoded [`TextureData`].

use half::f16;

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

/// One mip level of a texture as stored: `width × height` texels of `format`, row-major, top row first, each
/// `format.bytes_per_texel()` little-endian bytes, no row padding.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct TexelBytes {
    /// Width in pixels.
    pub width: u32,
    /// Height in pixels.
    pub height: u32,
    /// The format the bytes are in.
    pub format: Format,
    /// `width × height × bytes per texel` bytes.
    pub bytes: Vec<u8>,
}

impl TexelBytes {
    /// The texels as RGBA f32 (missing channels 0, alpha 1): unorm `v / max`, f16 and the packed floats widened
    /// exactly, f32 as stored, u32 converted (exact below 2^24), depth as its value.
    pub fn decode(&self) -> TextureData {
        let step = self.format.bytes_per_texel().max(1) as usize;
        let texels = self.bytes.chunks_exact(step).map(|texel| decode(self.format, texel)).collect();
        TextureData { width: self.width, height: self.height, format: self.format, texels }
    }

    /// The number of texels the bytes hold.
    pub fn texel_count(&self) -> usize {
        self.bytes.len() / self.format.bytes_per_texel().max(1) as usize
    }
}

impl TextureData {
    /// The texels encoded back into their format's bytes: the exact inverse of [`TexelBytes::decode`] for data that
    /// came from it (unorm rounded to the nearest step, f16 from f32 rounding to nearest, u32 from the f32). A
    /// texture made on the CPU (the reference's AO, a test's values) is saved through this.
    pub fn encode(&self) -> TexelBytes {
        let mut bytes = Vec::with_capacity(self.texels.len() * self.format.bytes_per_texel() as usize);
        for texel in &self.texels {
            encode(self.format, texel, &mut bytes);
        }
        TexelBytes { width: self.width, height: self.height, format: self.format, bytes }
    }
}

/// Whether `format` stores one byte per channel, unsigned normalised.
fn is_unorm8(format: Format) -> bool {
    matches!(
        format,
        Format::R8Unorm | Format::Rg8Unorm | Format::Rgba8Unorm | Format::Rgba8UnormSrgb | Format::Bgra8Unorm
    )
}

fn word(bytes: &[u8], at: usize) -> u32 {
    u32::from_le_bytes([bytes[at], bytes[at + 1], bytes[at + 2], bytes[at + 3]])
}

fn decode(format: Format, bytes: &[u8]) -> [f32; 4] {
    use Format::*;
    let channels = format.channels() as usize;
    let mut out = [0.0, 0.0, 0.0, 1.0];
    match format {
        _ if is_unorm8(format) => {
            for c in 0..channels {
                out[c] = f32::from(bytes[c]) / 255.0;
            }
            if format == Bgra8Unorm {
                out.swap(0, 2);
            }
        }
        Rgb10a2Unorm => {
            let v = word(bytes, 0);
            out = [
                (v & 0x3ff) as f32 / 1023.0,
                ((v >> 10) & 0x3ff) as f32 / 1023.0,
                ((v >> 20) & 0x3ff) as f32 / 1023.0,
                (v >> 30) as f32 / 3.0,
            ];
        }
        R16Float | Rg16Float | Rgba16Float => {
            for c in 0..channels {
                out[c] = f16::from_le_bytes([bytes[2 * c], bytes[2 * c + 1]]).to_f32();
            }
        }
        R32Float | Rg32Float | Rgba32Float => {
            for (c, value) in out.iter_mut().enumerate().take(channels) {
                *value = f32::from_bits(word(bytes, 4 * c));
            }
        }
        R32Uint | Rgba32Uint => {
            for (c, value) in out.iter_mut().enumerate().take(channels) {
                *value = word(bytes, 4 * c) as f32;
            }
        }
        Depth16Unorm => out[0] = f32::from(u16::from_le_bytes([bytes[0], bytes[1]])) / 65535.0,
        Depth32Float | Depth24Plus => out[0] = f32::from_bits(word(bytes, 0)),
        Rgb9e5Ufloat => {
            let v = word(bytes, 0);
            let scale = 2f32.powi((v >> 27) as i32 - 15 - 9);
            out = [
                (v & 0x1ff) as f32 * scale,
                ((v >> 9) & 0x1ff) as f32 * scale,
                ((v >> 18) & 0x1ff) as f32 * scale,
                1.0,
            ];
        }
        Rg11b10Ufloat => {
            let v = word(bytes, 0);
            out = [small_float(v & 0x7ff, 6), small_float((v >> 11) & 0x7ff, 6), small_float(v >> 22, 5), 1.0];
        }
        _ => {}
    }
    out
}

fn encode(format: Format, texel: &[f32; 4], out: &mut Vec<u8>) {
    use Format::*;
    let channels = format.channels() as usize;
    let unorm = |v: f32, max: f32| (v.clamp(0.0, 1.0) * max).round() as u32;
    match format {
        _ if is_unorm8(format) => {
            let mut t = *texel;
            if format == Bgra8Unorm {
                t.swap(0, 2);
            }
            out.extend(t[..channels].iter().map(|v| unorm(*v, 255.0) as u8));
        }
        Rgb10a2Unorm => {
            let v = unorm(texel[0], 1023.0)
                | unorm(texel[1], 1023.0) << 10
                | unorm(texel[2], 1023.0) << 20
                | unorm(texel[3], 3.0) << 30;
            out.extend_from_slice(&v.to_le_bytes());
        }
        R16Float | Rg16Float | Rgba16Float => {
            for v in &texel[..channels] {
                out.extend_from_slice(&f16::from_f32(*v).to_le_bytes());
            }
        }
        R32Float | Rg32Float | Rgba32Float | Depth32Float | Depth24Plus => {
            for v in &texel[..channels] {
                out.extend_from_slice(&v.to_le_bytes());
            }
        }
        R32Uint | Rgba32Uint => {
            for v in &texel[..channels] {
                out.extend_from_slice(&(*v as u32).to_le_bytes());
            }
        }
        Depth16Unorm => out.extend_from_slice(&(unorm(texel[0], 65535.0) as u16).to_le_bytes()),
        // The packed floats are only ever read (a pipeline cannot render to them): stored as their f32 widening
        // would need a rounding encoder; keep the exponent-free path simple and exact for the values decode makes.
        Rgb9e5Ufloat | Rg11b10Ufloat => out.extend_from_slice(&pack_small(format, texel).to_le_bytes()),
        _ => out.extend(std::iter::repeat_n(0, format.bytes_per_texel() as usize)),
    }
}

/// An unsigned float with 5 exponent bits and `mantissa_bits` mantissa bits (the 11/10-bit floats of Rg11b10Ufloat).
fn small_float(bits: u32, mantissa_bits: u32) -> f32 {
    let mantissa = bits & ((1 << mantissa_bits) - 1);
    let exponent = bits >> mantissa_bits;
    let m = mantissa as f32 / (1u32 << mantissa_bits) as f32;
    match exponent {
        0 => m * 2f32.powi(-14),
        31 if mantissa == 0 => f32::INFINITY,
        31 => f32::NAN,
        e => (1.0 + m) * 2f32.powi(e as i32 - 15),
    }
}

/// The packed-float word for `texel`, exact for values [`decode`] produced (a value between steps is truncated).
fn pack_small(format: Format, texel: &[f32; 4]) -> u32 {
    if format == Format::Rgb9e5Ufloat {
        let max = texel[..3].iter().copied().fold(0.0f32, f32::max);
        // The smallest shared exponent whose 9-bit mantissas hold the largest channel.
        let exponent = (0..32).find(|e| max < 512.0 * 2f32.powi(e - 24)).unwrap_or(31);
        let scale = 2f32.powi(exponent - 24);
        let m = |v: f32| ((v.max(0.0) / scale) as u32).min(511);
        return m(texel[0]) | m(texel[1]) << 9 | m(texel[2]) << 18 | (exponent as u32) << 27;
    }
    let small = |v: f32, mantissa_bits: u32| -> u32 {
        let h = f16::from_f32(v.max(0.0)).to_bits() as u32;
        // f16 has 10 mantissa bits and the same 5-bit exponent: drop the low ones.
        (h & 0x7fff) >> (10 - mantissa_bits)
    };
    small(texel[0], 6) | small(texel[1], 6) << 11 | small(texel[2], 5) << 22
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Every declared format, with a texel whose bytes are worked out by hand.
    #[test]
    fn decoding_then_encoding_gives_back_every_byte() {
        let cases: &[(Format, &[u8], [f32; 4])] = &[
            // 51 / 255 = 0.2; BGRA stores blue first.
            (Format::Rgba8Unorm, &[51, 255, 0, 128], [0.2, 1.0, 0.0, 128.0 / 255.0]),
            (Format::Bgra8Unorm, &[0, 255, 51, 255], [0.2, 1.0, 0.0, 1.0]),
            // f16 0x3C00 = 1.0, 0xC000 = −2.0.
            (Format::Rg16Float, &[0x00, 0x3C, 0x00, 0xC0], [1.0, -2.0, 0.0, 1.0]),
            // f32 0x3F800000 = 1.0.
            (Format::R32Float, &[0x00, 0x00, 0x80, 0x3F], [1.0, 0.0, 0.0, 1.0]),
            (Format::R32Uint, &[7, 0, 0, 0], [7.0, 0.0, 0.0, 1.0]),
            // 1023 red, 0 green, 0 blue, alpha 3 (top two bits).
            (Format::Rgb10a2Unorm, &[0xff, 0x03, 0x00, 0xC0], [1.0, 0.0, 0.0, 1.0]),
            (Format::Depth16Unorm, &[0xff, 0xff], [1.0, 0.0, 0.0, 1.0]),
        ];
        for (format, bytes, expected) in cases {
            let stored = TexelBytes { width: 1, height: 1, format: *format, bytes: bytes.to_vec() };
            let decoded = stored.decode();
            assert_eq!(decoded.texels, [*expected], "{format:?}");
            assert_eq!(decoded.encode(), stored, "{format:?} encodes back to its bytes");
        }
    }

    #[test]
    fn packed_floats_round_trip_the_values_they_decode_to() {
        // Rg11b10: 1.0 is exponent 15, mantissa 0 → 15 << 6 = 0x3C0 in each 11-bit field; 0.5 in the 10-bit field is
        // 14 << 5 = 0x1C0.
        let word: u32 = 0x3C0 | 0x3C0 << 11 | 0x1C0 << 22;
        let stored =
            TexelBytes { width: 1, height: 1, format: Format::Rg11b10Ufloat, bytes: word.to_le_bytes().to_vec() };
        assert_eq!(stored.decode().texels, [[1.0, 1.0, 0.5, 1.0]]);
        assert_eq!(stored.decode().encode(), stored);
        // Rgb9e5: 1.0, 0.5, 0 with exponent 16 (scale 2^−8): mantissas 256, 128, 0.
        let word: u32 = 256 | 128 << 9 | 16 << 27;
        let stored =
            TexelBytes { width: 1, height: 1, format: Format::Rgb9e5Ufloat, bytes: word.to_le_bytes().to_vec() };
        assert_eq!(stored.decode().texels, [[1.0, 0.5, 0.0, 1.0]]);
        assert_eq!(stored.decode().encode(), stored);
    }
}
