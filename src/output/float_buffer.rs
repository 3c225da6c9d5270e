//! A lossless file for float images: what `reference` writes, what float snapshots are kept as.

use std::path::Path;

use super::error::{FloatBufferError, OutputError};
use crate::texture_data::TextureData;

/// A read-back texture stored losslessly: magic `PWF32\0\0\0` (8 bytes), then width, height and channel count as
/// little-endian u32, then width × height × channels little-endian f32, row-major, top row first. Every texture
/// format the runner reads back (8-bit unorm, f16, f32, depth) is exact in f32, so nothing is lost.
#[derive(Clone, Debug, PartialEq)]
pub struct FloatBuffer {
    /// Width in pixels.
    pub width: u32,
    /// Height in pixels.
    pub height: u32,
    /// Channels stored per texel (the format's own channel count, 1–4).
    pub channels: u32,
    /// The values.
    pub values: Vec<f32>,
}

const FLOAT_MAGIC: &[u8; 8] = b"PWF32\0\0\0";

impl FloatBuffer {
    /// The channels `data`'s format carries.
    pub fn from_texture(data: &TextureData) -> Self {
        let channels = data.format.channels().clamp(1, 4);
        let values = data.texels.iter().flat_map(|t| t[..channels as usize].to_vec()).collect();
        Self { width: data.width, height: data.height, channels, values }
    }

    /// Serialises (see the type's doc).
    pub fn to_bytes(&self) -> Vec<u8> {
        let mut bytes = Vec::with_capacity(20 + self.values.len() * 4);
        bytes.extend_from_slice(FLOAT_MAGIC);
        for v in [self.width, self.height, self.channels] {
            bytes.extend_from_slice(&v.to_le_bytes());
        }
        for v in &self.values {
            bytes.extend_from_slice(&v.to_le_bytes());
        }
        bytes
    }

    /// Parses (see the type's doc).
    pub fn from_bytes(bytes: &[u8]) -> Result<Self, FloatBufferError> {
        if bytes.len() < 20 || &bytes[..8] != FLOAT_MAGIC {
            return Err(FloatBufferError::Magic);
        }
        let word =
            |i: usize| u32::from_le_bytes([bytes[8 + 4 * i], bytes[9 + 4 * i], bytes[10 + 4 * i], bytes[11 + 4 * i]]);
        let (width, height, channels) = (word(0), word(1), word(2));
        if !(1..=4).contains(&channels) {
            return Err(FloatBufferError::Channels { channels });
        }
        let needed = u64::from(width)
            .checked_mul(u64::from(height))
            .and_then(|n| n.checked_mul(u64::from(channels)))
            .and_then(|n| n.checked_mul(4))
            .and_then(|n| n.checked_add(20));
        if needed != Some(bytes.len() as u64) {
            let needed = needed.map_or_else(|| "more than 2^64".to_owned(), |n| n.to_string());
            return Err(FloatBufferError::Length { width, height, channels, needed, actual: bytes.len() });
        }
        let values = bytes[20..].chunks_exact(4).map(|c| f32::from_le_bytes([c[0], c[1], c[2], c[3]])).collect();
        Ok(Self { width, height, channels, values })
    }

    /// Reads a `.bin` file (a regular file, at most [`crate::fsio::FileKind::FloatBuffer`]'s cap).
    pub fn load(path: &Path) -> Result<Self, OutputError> {
        let bytes = crate::fsio::read_bytes(path, crate::fsio::FileKind::FloatBuffer)?;
        Self::from_bytes(&bytes).map_err(|reason| OutputError::Format { path: path.to_path_buf(), reason })
    }

    /// Writes a `.bin`, atomically (a temp file beside it, then a rename), creating the directory.
    pub fn save(&self, path: &Path) -> Result<(), OutputError> {
        Ok(crate::fsio::write_atomic(path, &self.to_bytes())?)
    }

    /// RMSE and largest absolute difference against `other` (same shape), NaN-aware: a NaN on one side only counts
    /// as an infinite error.
    pub fn rmse(&self, other: &Self) -> Result<(f64, f64), FloatBufferError> {
        if (self.width, self.height, self.channels) != (other.width, other.height, other.channels) {
            return Err(FloatBufferError::Shape {
                golden: [self.width, self.height, self.channels],
                render: [other.width, other.height, other.channels],
            });
        }
        let mut sum = 0.0f64;
        let mut max = 0.0f64;
        for (a, b) in self.values.iter().zip(&other.values) {
            let d = if a.to_bits() == b.to_bits() { 0.0 } else { f64::from(*a) - f64::from(*b) };
            let d = if d.is_nan() { f64::INFINITY } else { d.abs() };
            sum += d * d;
            max = max.max(d);
        }
        Ok(((sum / self.values.len().max(1) as f64).sqrt(), max))
    }
}
