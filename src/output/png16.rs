//! 16-bit PNG of the unorm formats: every stored step kept (8-bit `v · 257`, 10-bit and 2-bit rounded to the nearest
//! 16-bit step, Depth16 as is), one channel grey, two as red and green (blue 0), four as RGBA.

use super::array::Unsavable;
use crate::spec::Format;
use crate::texture_data::TexelBytes;

/// The formats a 16-bit PNG holds without mapping.
pub fn holds(format: Format) -> bool {
    use Format::*;
    matches!(format, R8Unorm | Rg8Unorm | Rgba8Unorm | Rgba8UnormSrgb | Bgra8Unorm | Rgb10a2Unorm | Depth16Unorm)
}

/// Why a 16-bit PNG cannot hold `format`, or `Ok`.
pub fn check(format: Format) -> Result<(), Unsavable> {
    if holds(format) {
        return Ok(());
    }
    Err(Unsavable {
        what: format!(
            "--png16 writes the unorm formats (Rgba8Unorm, Rgb10a2Unorm, Depth16Unorm...); {format:?} is not one"
        ),
        hint: "save float and integer textures as .exr or .npy".into(),
    })
}

/// The PNG file of `texels` (the encoder takes native-endian samples and stores them big-endian, as PNG does).
pub fn to_bytes(texels: &TexelBytes) -> Result<Vec<u8>, Unsavable> {
    use image::ImageEncoder;
    check(texels.format)?;
    let decoded = texels.decode();
    let channels = texels.format.channels() as usize;
    let to16 = |v: f32| (v.clamp(0.0, 1.0) * 65535.0).round() as u16;
    let (layout, per_pixel): (_, &[usize]) = match channels {
        1 => (image::ExtendedColorType::L16, &[0]),
        2 => (image::ExtendedColorType::Rgb16, &[0, 1, 4]),
        _ => (image::ExtendedColorType::Rgba16, &[0, 1, 2, 3]),
    };
    let mut samples = Vec::with_capacity(decoded.texels.len() * per_pixel.len() * 2);
    for texel in &decoded.texels {
        for &c in per_pixel {
            // Index 4 is the blue a two-channel texture does not have.
            let value = if c < 4 { to16(texel[c]) } else { 0 };
            samples.extend_from_slice(&value.to_ne_bytes());
        }
    }
    let mut bytes = Vec::new();
    image::codecs::png::PngEncoder::new(&mut bytes)
        .write_image(&samples, texels.width, texels.height, layout)
        .map_err(|e| Unsavable { what: format!("the PNG encoder refused: {e}"), hint: "save it as .npy".into() })?;
    Ok(bytes)
}
