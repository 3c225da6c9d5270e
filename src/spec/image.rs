//! Image files a texture starts with (`init: Image(path: .., srgb: ..)`): read through the bounded reader, decoded
//! by the `image` crate under limits of our own (format by content: PNG, JPEG, Radiance HDR), as RGBA f32 texels.
//! A file that cannot be read or decoded is an error at the `init` of its texture in the pipeline file.

use std::collections::BTreeMap;
use std::io::Cursor;
use std::path::{Path, PathBuf};
use std::sync::Arc;

use codespan_reporting::diagnostic::Diagnostic;

use super::{Document, PipelineSpec, SpecPath, TextureInit};
use crate::diag::{self, FileId};
use crate::fsio::FileKind;

/// Largest side an image texture may have, pixels: WebGPU's guaranteed 2D texture limit. It also bounds memory: an
/// 8192² image is 1 GiB of f32 texels, held twice while converting.
pub const MAX_IMAGE_SIDE: u32 = 8192;

/// Why an image file could not be read or decoded.
#[derive(Debug, thiserror::Error)]
pub enum ImageError {
    /// The bounded reader refused the file.
    #[error(transparent)]
    Read(#[from] crate::fsio::ReadError),
    /// The `image` crate could not guess the format or decode it.
    #[error("cannot {action} {}: {reason}", path.display())]
    Codec {
        /// `read` or `decode`.
        action: &'static str,
        /// The file.
        path: PathBuf,
        /// The codec's message.
        reason: String,
    },
}

/// A decoded image: row-major RGBA texels, top row first; a layered one (a cube map's faces, a LUT's slices) has its
/// layers one after the other.
#[derive(Clone, Debug, PartialEq)]
pub struct ImageTexels {
    /// The file it came from.
    pub path: PathBuf,
    /// Width in pixels.
    pub width: u32,
    /// Height in pixels.
    pub height: u32,
    /// Layers (1 for a 2D image; 6 faces of a cube map; a 3D LUT's slices).
    pub layers: u32,
    /// `width × height × layers` texels: [0, 1] for 8- and 16-bit files (after sRGB decoding when asked), as stored for HDR.
    pub texels: Vec<[f32; 4]>,
}

/// The sRGB transfer function inverted (IEC 61966-2-1): encoded colour in [0, 1] to linear.
pub fn srgb_to_linear(c: f32) -> f32 {
    if c <= 0.04045 { c / 12.92 } else { ((c + 0.055) / 1.055).powf(2.4) }
}

/// Reads and decodes `path` (see the module docs); `srgb` decodes the colour channels to linear.
pub fn decode_image(path: &Path, srgb: bool) -> Result<ImageTexels, ImageError> {
    let bytes = crate::fsio::read_bytes(path, FileKind::Image)?;
    let codec = |action: &'static str| {
        move |e: image::ImageError| ImageError::Codec { action, path: path.to_owned(), reason: e.to_string() }
    };
    let mut reader = image::ImageReader::new(Cursor::new(bytes))
        .with_guessed_format()
        .map_err(|e| ImageError::Codec { action: "read", path: path.to_owned(), reason: e.to_string() })?;
    let mut limits = image::Limits::default();
    limits.max_image_width = Some(MAX_IMAGE_SIDE);
    limits.max_image_height = Some(MAX_IMAGE_SIDE);
    limits.max_alloc = Some(1 << 30);
    reader.limits(limits);
    let decoded = reader.decode().map_err(codec("decode"))?;
    let rgba = decoded.into_rgba32f();
    let (width, height) = rgba.dimensions();
    let texels = rgba
        .pixels()
        .map(|p| {
            let [r, g, b, a] = p.0;
            if srgb { [srgb_to_linear(r), srgb_to_linear(g), srgb_to_linear(b), a] } else { [r, g, b, a] }
        })
        .collect();
    Ok(ImageTexels { path: path.to_owned(), width, height, layers: 1, texels })
}

/// The image file of every texture that starts with one, resolved beside the pipeline file, by texture name.
pub fn image_paths(doc: &Document<PipelineSpec>) -> BTreeMap<String, (PathBuf, bool)> {
    doc.value
        .textures
        .iter()
        .filter_map(|(name, texture)| match &texture.init {
            Some(TextureInit::Image { path, srgb }) => Some((name.clone(), (super::resolve(doc.dir(), path), *srgb))),
            _ => None,
        })
        .collect()
}

/// Decodes every image texture of `doc`; an error at the `init` of each texture whose file fails, and at its `size`
/// when it gives one (the image decides the size). Each file is noted in `sources` as read (live mode watches it,
/// also when it fails).
pub fn load_images(
    doc: &Document<PipelineSpec>,
    sources: &crate::diag::Sources,
) -> Result<BTreeMap<String, Arc<ImageTexels>>, Vec<Diagnostic<FileId>>> {
    let mut images = BTreeMap::new();
    let mut errors = Vec::new();
    for (name, (path, srgb)) in image_paths(doc) {
        let at = SpecPath::root().field("textures").key(&name);
        if doc.value.textures.get(&name).is_some_and(|t| t.size.is_some()) {
            errors.push(
                Diagnostic::error()
                    .with_message(format!("texture `{name}` takes its size from its image and may not give one"))
                    .with_labels(vec![diag::primary(&doc.span(&at.field("size")), "remove this")]),
            );
        }
        sources.note_attempt(&path);
        let dimension = doc.value.textures.get(&name).map_or(super::Dimension::D2, |t| t.dimension);
        match decode_layered(&path, srgb, dimension, sources) {
            Ok(image) => {
                images.insert(name, Arc::new(image));
            }
            Err(Failure::Message(message)) => errors.push(
                Diagnostic::error()
                    .with_message(format!("texture `{name}`: {message}"))
                    .with_labels(vec![diag::primary(&doc.span(&at.field("init")), "this image")]),
            ),
            Err(Failure::InFile(diagnostic)) => {
                let label = diag::secondary(&doc.span(&at.field("init")), format!("texture `{name}` reads it"));
                errors.push(diagnostic.with_labels(vec![label]));
            }
        }
    }
    if errors.is_empty() { Ok(images) } else { Err(errors) }
}

/// Why an image texture's file gave no texels.
enum Failure {
    /// A message for the texture's `init`.
    Message(String),
    /// An error at a line of the file itself (a `.cube` LUT).
    InFile(Diagnostic<FileId>),
}

/// The texels of `path` for a texture of `dimension`: a 2D image, a cube map's horizontal cross
/// (`layered::cube_from_cross`), or a `.cube` LUT for a 3D texture whose depth must be the LUT's size.
fn decode_layered(
    path: &Path,
    srgb: bool,
    dimension: super::Dimension,
    sources: &crate::diag::Sources,
) -> Result<ImageTexels, Failure> {
    use super::layered::{LutFailure, cube_from_cross, load_cube_lut};
    match dimension {
        super::Dimension::D3(depth) => {
            if path.extension().is_none_or(|e| !e.eq_ignore_ascii_case("cube")) {
                return Err(Failure::Message(format!(
                    "a 3D texture's `Image` is a `.cube` LUT file; {} is not one",
                    path.display()
                )));
            }
            let lut = load_cube_lut(path, sources).map_err(|failure| match failure {
                LutFailure::Read(message) => Failure::Message(message),
                LutFailure::Parse(diagnostic) => Failure::InFile(diagnostic),
            })?;
            if lut.layers != depth {
                let n = lut.layers;
                return Err(Failure::Message(format!(
                    "{} is a {n}³ LUT; write `dimension: D3({n})` (it says D3({depth}))",
                    path.display()
                )));
            }
            Ok(ImageTexels {
                path: path.to_owned(),
                width: lut.side,
                height: lut.side,
                layers: lut.layers,
                texels: lut.texels,
            })
        }
        super::Dimension::Cube => {
            let image = decode_image(path, srgb).map_err(|e| Failure::Message(e.to_string()))?;
            let faces = cube_from_cross(image.width, image.height, &image.texels)
                .map_err(|e| Failure::Message(format!("{}: {e}", path.display())))?;
            Ok(ImageTexels {
                path: path.to_owned(),
                width: faces.side,
                height: faces.side,
                layers: 6,
                texels: faces.texels,
            })
        }
        _ => decode_image(path, srgb).map_err(|e| Failure::Message(e.to_string())),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn srgb_decoding_matches_the_standard_at_its_anchors() {
        // IEC 61966-2-1: 0 → 0, 1 → 1, the linear segment below 0.04045, 0.5 → 0.21404.
        assert_eq!(srgb_to_linear(0.0), 0.0);
        assert!((srgb_to_linear(1.0) - 1.0).abs() < 1e-6);
        assert!((srgb_to_linear(0.04) - 0.04 / 12.92).abs() < 1e-9);
        assert!((srgb_to_linear(0.5) - 0.214_041).abs() < 1e-5);
    }
}
