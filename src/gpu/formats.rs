//! Spec formats → wgpu formats, and initial texture content encoded for upload.

use half::f16;

use crate::spec::{Format, TextureInit};

/// The wgpu format of a spec format.
pub fn wgpu_format(format: Format) -> wgpu::TextureFormat {
    use wgpu::TextureFormat as W;
    match format {
        Format::R8Unorm => W::R8Unorm,
        Format::Rg8Unorm => W::Rg8Unorm,
        Format::Rgba8Unorm => W::Rgba8Unorm,
        Format::Rgba8UnormSrgb => W::Rgba8UnormSrgb,
        Format::Bgra8Unorm => W::Bgra8Unorm,
        Format::R16Float => W::R16Float,
        Format::Rg16Float => W::Rg16Float,
        Format::Rgba16Float => W::Rgba16Float,
        Format::R32Float => W::R32Float,
        Format::Rg32Float => W::Rg32Float,
        Format::Rgba32Float => W::Rgba32Float,
        Format::R32Uint => W::R32Uint,
        Format::Rgba32Uint => W::Rgba32Uint,
        Format::Rgb10a2Unorm => W::Rgb10a2Unorm,
        Format::Rg11b10Ufloat => W::Rg11b10Ufloat,
        Format::Rgb9e5Ufloat => W::Rgb9e5Ufloat,
        Format::Depth32Float => W::Depth32Float,
        Format::Depth24Plus => W::Depth24Plus,
        Format::Depth16Unorm => W::Depth16Unorm,
    }
}

/// SplitMix64: tiny, deterministic, good enough for noise textures, and the same on every platform.
struct SplitMix64(u64);

impl SplitMix64 {
    fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }
    /// Uniform in [0, 1).
    fn next_f32(&mut self) -> f32 {
        (self.next_u64() >> 40) as f32 / (1u64 << 24) as f32
    }
}

/// RGBA texels (row-major, top row first) of a generated initial content. An image's texels are decoded when the
/// file loads (`PhysicalTexture::image`); here it gives transparent black.
pub fn init_texels(init: &TextureInit, width: u32, height: u32) -> Vec<[f32; 4]> {
    let count = width as usize * height as usize;
    match init {
        TextureInit::Constant(value) => vec![*value; count],
        TextureInit::Image { .. } => vec![[0.0; 4]; count],
        TextureInit::RandomVectors { seed } => {
            let mut rng = SplitMix64(u64::from(*seed) ^ 0x5EED_0000_0000_0000);
            (0..count)
                .map(|_| {
                    // Uniform on the sphere: z uniform in [-1, 1], angle uniform (Archimedes).
                    let z = rng.next_f32() * 2.0 - 1.0;
                    let phi = rng.next_f32() * std::f32::consts::TAU;
                    let r = (1.0 - z * z).max(0.0).sqrt();
                    [r * phi.cos(), r * phi.sin(), z, 1.0]
                })
                .collect()
        }
    }
}

/// Encodes RGBA f32 texels into `format`'s bytes, or says why it cannot. `signed` content (random vectors) is stored
/// as v·0.5 + 0.5 in unorm formats, the usual encoding.
pub fn encode_texels(format: Format, texels: &[[f32; 4]], signed: bool) -> Result<Vec<u8>, String> {
    let channels = format.channels() as usize;
    let mut out = Vec::with_capacity(texels.len() * format.bytes_per_texel() as usize);
    for texel in texels {
        match format {
            Format::R16Float | Format::Rg16Float | Format::Rgba16Float => {
                for c in &texel[..channels] {
                    out.extend_from_slice(&f16::from_f32(*c).to_le_bytes());
                }
            }
            Format::R32Float | Format::Rg32Float | Format::Rgba32Float => {
                for c in &texel[..channels] {
                    out.extend_from_slice(&c.to_le_bytes());
                }
            }
            Format::R8Unorm | Format::Rg8Unorm | Format::Rgba8Unorm | Format::Rgba8UnormSrgb => {
                for c in &texel[..channels] {
                    let v = if signed { c * 0.5 + 0.5 } else { *c };
                    out.push((v.clamp(0.0, 1.0) * 255.0).round() as u8);
                }
            }
            Format::R32Uint | Format::Rgba32Uint => {
                for c in &texel[..channels] {
                    out.extend_from_slice(&(c.max(0.0) as u32).to_le_bytes());
                }
            }
            Format::Bgra8Unorm | Format::Rgb10a2Unorm | Format::Rg11b10Ufloat | Format::Rgb9e5Ufloat => {
                // The packed and swizzled formats: texture_data's encoder (the inverse of the read-back decoder).
                let texel = if signed { texel.map(|c| c * 0.5 + 0.5) } else { *texel };
                let data = crate::texture_data::TextureData { width: 1, height: 1, format, texels: vec![texel] };
                out.extend_from_slice(&data.encode().bytes);
            }
            other => return Err(format!("initial content is not supported for {other:?} textures")),
        }
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Every format a pipeline can declare.
    const ALL_FORMATS: [Format; 19] = {
        use Format::*;
        [
            R8Unorm,
            Rg8Unorm,
            Rgba8Unorm,
            Rgba8UnormSrgb,
            Bgra8Unorm,
            R16Float,
            Rg16Float,
            Rgba16Float,
            R32Float,
            Rg32Float,
            Rgba32Float,
            R32Uint,
            Rgba32Uint,
            Rgb10a2Unorm,
            Rg11b10Ufloat,
            Rgb9e5Ufloat,
            Depth32Float,
            Depth24Plus,
            Depth16Unorm,
        ]
    };

    #[test]
    fn depth_and_colour_formats_map_to_their_wgpu_twins() {
        assert_eq!(wgpu_format(Format::Depth32Float), wgpu::TextureFormat::Depth32Float);
        assert_eq!(wgpu_format(Format::R16Float), wgpu::TextureFormat::R16Float);
        assert_eq!(wgpu_format(Format::Rgba8UnormSrgb), wgpu::TextureFormat::Rgba8UnormSrgb);
        // Every colour format's texel size agrees with wgpu's block size (what row pitches are computed from).
        for format in [Format::R8Unorm, Format::Rg16Float, Format::Rgba16Float, Format::R32Float, Format::Rgba32Uint] {
            let wgpu_size = wgpu_format(format).block_copy_size(None).expect("a colour format has a copy size");
            assert_eq!(wgpu_size, format.bytes_per_texel(), "{format:?}");
        }
    }

    /// The compiler's rule for `init` content (`Format::takes_init`, checked by `check`) is what the upload can
    /// encode, for every format a pipeline can declare.
    #[test]
    fn init_content_is_encoded_for_exactly_the_formats_check_accepts() {
        use Format::*;
        for format in ALL_FORMATS {
            let encoded = encode_texels(format, &[[0.25, 0.5, 1.0, 1.0]], false);
            assert_eq!(encoded.is_ok(), format.takes_init(), "{format:?}");
            if let Ok(bytes) = encoded {
                assert_eq!(bytes.len(), format.bytes_per_texel() as usize, "{format:?}");
            }
        }
        // 0.25, 0.5, 1.0 are exact in the shared exponent of Rgb9e5 (2^-8 steps): the decoder gives them back.
        let bytes = encode_texels(Rgb9e5Ufloat, &[[0.25, 0.5, 1.0, 1.0]], false).expect("encodes");
        let back = crate::texture_data::TexelBytes { width: 1, height: 1, format: Rgb9e5Ufloat, bytes }.decode();
        assert_eq!(back.texels[0], [0.25, 0.5, 1.0, 1.0]);
    }

    /// The compiler's storage and blending rules (`graph::format`, no wgpu there) agree with what wgpu guarantees
    /// without optional features, for every format a pipeline can declare.
    #[test]
    fn storage_formats_agree_with_wgpu_guarantees() {
        for format in ALL_FORMATS {
            let features = wgpu_format(format).guaranteed_format_features(wgpu::Features::empty());
            let storage = features.allowed_usages.contains(wgpu::TextureUsages::STORAGE_BINDING);
            let read_write = features.flags.contains(wgpu::TextureFormatFeatureFlags::STORAGE_READ_WRITE);
            assert_eq!(format.is_storage(), storage, "{format:?} storage");
            assert_eq!(format.is_storage_read_write(), read_write, "{format:?} read_write");
            let renderable = features.allowed_usages.contains(wgpu::TextureUsages::RENDER_ATTACHMENT);
            let blendable = features.flags.contains(wgpu::TextureFormatFeatureFlags::BLENDABLE);
            if renderable && !format.is_depth() {
                assert_eq!(format.is_blendable(), blendable, "{format:?} blendable");
            }
        }
    }

    #[test]
    fn texels_encode_little_endian_per_channel() {
        let texel = [[1.0, -0.5, 0.25, 1.0]];
        let f16s = encode_texels(Format::Rg16Float, &texel, false).expect("supported");
        assert_eq!(f16s, [0x00, 0x3c, 0x00, 0xb8], "1.0 and -0.5 as IEEE half, little-endian");
        let f32s = encode_texels(Format::R32Float, &texel, false).expect("supported");
        assert_eq!(f32s, 1.0f32.to_le_bytes());
        // Signed content in unorm: v * 0.5 + 0.5, rounded; unsigned content clamps.
        assert_eq!(encode_texels(Format::Rgba8Unorm, &texel, true).expect("supported"), [255, 64, 159, 255]);
        assert_eq!(encode_texels(Format::Rgba8Unorm, &texel, false).expect("supported"), [255, 0, 64, 255]);
        assert!(encode_texels(Format::Depth32Float, &texel, false).is_err(), "no initial content for depth");
    }

    #[test]
    fn random_vectors_are_unit_length_and_deterministic() {
        let init = TextureInit::RandomVectors { seed: 1 };
        let a = init_texels(&init, 4, 4);
        assert_eq!(a.len(), 16);
        assert_eq!(a, init_texels(&init, 4, 4), "same seed, same texels");
        assert_ne!(a, init_texels(&TextureInit::RandomVectors { seed: 2 }, 4, 4));
        for [x, y, z, w] in a {
            assert!(((x * x + y * y + z * z).sqrt() - 1.0).abs() < 1e-5);
            assert_eq!(w, 1.0);
        }
    }
}
