//! Read-back values to viewable RGBA8 ([`Mapping`]: colour as is, depth and floats over a stated range) and PNG
//! files of them, written atomically.

use std::path::Path;

use super::error::OutputError;
use crate::texture_data::TextureData;

/// How values were mapped to 0–255.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Mapping {
    /// Values in [0, 1] written as they are (clamped).
    Unit,
    /// `lo..hi` mapped linearly to 0–1 (depth and float data outside [0, 1]).
    Range {
        /// Value shown as black.
        lo: f32,
        /// Value shown as white.
        hi: f32,
    },
}

impl std::fmt::Display for Mapping {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Mapping::Unit => write!(f, "values in [0, 1] as is"),
            Mapping::Range { lo, hi } => write!(f, "[{lo}, {hi}] mapped to black..white"),
        }
    }
}

/// Picks a mapping: colour formats and data already in [0, 1] as is; anything else by its finite min..max over the
/// colour channels that carry data (alpha excluded).
pub fn auto_mapping(data: &TextureData) -> Mapping {
    let channels = data.format.channels() as usize;
    let mut lo = f32::INFINITY;
    let mut hi = f32::NEG_INFINITY;
    for texel in &data.texels {
        for value in &texel[..channels.min(3)] {
            if value.is_finite() {
                lo = lo.min(*value);
                hi = hi.max(*value);
            }
        }
    }
    let unit_range = lo >= 0.0 && hi <= 1.0;
    if !data.format.is_depth() && unit_range {
        return Mapping::Unit;
    }
    if lo > hi {
        return Mapping::Unit;
    }
    if hi - lo < 1e-12 {
        hi = lo + 1.0;
    }
    Mapping::Range { lo, hi }
}

/// RGBA8 pixels of `data` under `mapping`. One-channel data is shown grey; alpha is kept for 4-channel colour and
/// set opaque otherwise. NaN shows as magenta, so it cannot hide.
pub fn to_rgba8(data: &TextureData, mapping: Mapping) -> Vec<u8> {
    let channels = data.format.channels() as usize;
    let map = |v: f32| -> u8 {
        let unit = match mapping {
            Mapping::Unit => v,
            Mapping::Range { lo, hi } => (v - lo) / (hi - lo),
        };
        (unit.clamp(0.0, 1.0) * 255.0).round() as u8
    };
    let mut out = Vec::with_capacity(data.texels.len() * 4);
    for texel in &data.texels {
        if texel[..channels].iter().any(|v| v.is_nan()) {
            out.extend_from_slice(&[255, 0, 255, 255]);
            continue;
        }
        let rgba = match channels {
            1 => [map(texel[0]), map(texel[0]), map(texel[0]), 255],
            2 => [map(texel[0]), map(texel[1]), 0, 255],
            3 => [map(texel[0]), map(texel[1]), map(texel[2]), 255],
            _ if mapping == Mapping::Unit => [map(texel[0]), map(texel[1]), map(texel[2]), map(texel[3])],
            _ => [map(texel[0]), map(texel[1]), map(texel[2]), 255],
        };
        out.extend_from_slice(&rgba);
    }
    out
}

/// Writes `data` to a PNG under `mapping`, atomically (see [`crate::fsio::write_atomic`]): the whole image is
/// encoded first, and an existing file is only replaced once the new one is complete. The path must end in `.png`.
pub fn save_png(data: &TextureData, mapping: Mapping, path: &Path) -> Result<(), OutputError> {
    let pixels = to_rgba8(data, mapping);
    write_png(path, &pixels, data.width, data.height)
}

/// Encodes RGBA8 `pixels` (`width` × `height`) as PNG and writes them to `path` atomically; `path` must end in
/// `.png` and must not be a directory or device.
pub fn write_png(path: &Path, pixels: &[u8], width: u32, height: u32) -> Result<(), OutputError> {
    crate::fsio::check_output(path, crate::fsio::write::PNG, &[])?;
    let bytes = png_bytes(pixels, width, height).map_err(|reason| OutputError::Image {
        action: "encode",
        path: path.to_path_buf(),
        reason,
    })?;
    Ok(crate::fsio::write_atomic(path, &bytes)?)
}

/// RGBA8 `pixels` (`width` × `height`) encoded as a PNG file, or the encoder's message.
pub fn png_bytes(pixels: &[u8], width: u32, height: u32) -> Result<Vec<u8>, String> {
    use image::ImageEncoder;
    let mut bytes = Vec::new();
    image::codecs::png::PngEncoder::new(&mut bytes)
        .write_image(pixels, width, height, image::ExtendedColorType::Rgba8)
        .map_err(|e| e.to_string())?;
    Ok(bytes)
}
