//! Writing read-back data: viewable 8-bit images (colour as is, depth and float data mapped to a stated range), and
//! the files that keep every value: EXR, NPY, 16-bit PNG for textures, NPY, JSON and CSV for buffers
//! ([`save_texture`], [`save_buffer`]), the `PWF32` float file.

pub mod array;
pub mod exr;
mod float_buffer;
pub mod montage;
pub mod npy;
pub mod png16;
mod rgb8;
mod save;
pub mod table;
#[cfg(test)]
mod tests;

use std::path::{Path, PathBuf};

pub use float_buffer::FloatBuffer;
pub use rgb8::Rgb8;
pub use save::{
    BUFFER_FILE, BufferFile, TEXTURE_FILE, TextureFile, buffer_file, check_texture, encode_texture, save_array,
    save_buffer, save_texture, texture_file,
};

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

/// Why an image or float file could not be read or written.
#[derive(Debug, thiserror::Error)]
pub enum OutputError {
    /// The output is not allowed (extension, an input, a directory) or writing it failed.
    #[error(transparent)]
    Write(#[from] crate::fsio::WriteError),
    /// The file could not be read.
    #[error(transparent)]
    Read(#[from] crate::fsio::ReadError),
    /// The image codec refused (encoding, decoding or writing through it).
    #[error("cannot {action} {}: {reason}", path.display())]
    Image {
        /// `encode`, `read` or `write`.
        action: &'static str,
        /// The file.
        path: PathBuf,
        /// The codec's message.
        reason: String,
    },
    /// The OS refused a step of a write (creating the directory, renaming the temporary file into place).
    #[error("cannot {action} {}: {source}", path.display())]
    Io {
        /// What was being done, as the user reads it (`create`, `move a temporary file to`).
        action: &'static str,
        /// The file or directory.
        path: PathBuf,
        /// The OS error.
        source: std::io::Error,
    },
    /// The data cannot go into the file type asked for (a 16-bit PNG of a float format, a depth format that has no
    /// bytes to read).
    #[error("cannot write {}: {reason}", path.display())]
    Unsupported {
        /// The file.
        path: PathBuf,
        /// What cannot be saved there, and what to do instead.
        reason: array::Unsavable,
    },
    /// The bytes are not a float buffer.
    #[error("{}: {reason}", path.display())]
    Format {
        /// The file.
        path: PathBuf,
        /// What is wrong with it.
        reason: String,
    },
}
