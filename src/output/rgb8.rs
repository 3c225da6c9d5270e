//! 8-bit RGB images: what FLIP compares and what goldens are stored as.

use std::path::Path;

use super::error::OutputError;
use crate::texture_data::TextureData;

/// An RGB8 image (what FLIP compares).
#[derive(Clone, Debug, PartialEq)]
pub struct Rgb8 {
    /// Width in pixels.
    pub width: u32,
    /// Height in pixels.
    pub height: u32,
    /// Row-major, top row first, 3 bytes a pixel.
    pub pixels: Vec<u8>,
}

impl Rgb8 {
    /// The output as the CLI would save it (alpha dropped).
    pub fn from_texture(data: &TextureData) -> Self {
        let rgba = crate::output::to_rgba8(data, crate::output::auto_mapping(data));
        Self {
            width: data.width,
            height: data.height,
            pixels: rgba.chunks_exact(4).flat_map(|p| [p[0], p[1], p[2]]).collect(),
        }
    }

    /// 2×2 box average (sizes must be even; an odd last row or column is dropped).
    pub fn downsample2(&self) -> Self {
        let (w, h) = (self.width / 2, self.height / 2);
        let mut pixels = Vec::with_capacity((w * h * 3) as usize);
        for y in 0..h {
            for x in 0..w {
                for c in 0..3 {
                    let at = |dx: u32, dy: u32| {
                        u32::from(self.pixels[(((2 * y + dy) * self.width + 2 * x + dx) * 3 + c) as usize])
                    };
                    pixels.push(((at(0, 0) + at(1, 0) + at(0, 1) + at(1, 1) + 2) / 4) as u8);
                }
            }
        }
        Self { width: w, height: h, pixels }
    }

    /// Reads a PNG (any colour type; alpha is dropped).
    pub fn load(path: &Path) -> Result<Self, OutputError> {
        let image = image::open(path)
            .map_err(|e| OutputError::Image { action: "read", path: path.to_path_buf(), reason: e.to_string() })?
            .into_rgb8();
        Ok(Self { width: image.width(), height: image.height(), pixels: image.into_raw() })
    }

    /// Writes an 8-bit RGB PNG, creating the directory; atomically (a temp file beside it, then a rename), so a
    /// reader never sees half a PNG.
    pub fn save(&self, path: &Path) -> Result<(), OutputError> {
        let dir = path.parent().filter(|d| !d.as_os_str().is_empty()).unwrap_or(Path::new("."));
        std::fs::create_dir_all(dir).map_err(|source| OutputError::Io {
            action: "create",
            path: dir.into(),
            source,
        })?;
        let name = path.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_default();
        // Keep the extension last: `image` picks the encoder from it.
        let tmp = dir.join(format!(".{name}.{}.tmp.png", std::process::id()));
        image::save_buffer(&tmp, &self.pixels, self.width, self.height, image::ExtendedColorType::Rgb8)
            .map_err(|e| OutputError::Image { action: "write", path: tmp.clone(), reason: e.to_string() })?;
        std::fs::rename(&tmp, path).map_err(|source| OutputError::Io {
            action: "move the temporary file into place at",
            path: path.to_path_buf(),
            source,
        })
    }
}
