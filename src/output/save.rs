//! One function for each kind of read-back: [`save_texture`] (PNG, 16-bit PNG, EXR, NPY) and [`save_buffer`] (NPY,
//! JSON, CSV), the file type taken from the extension, checked before anything is computed ([`texture_file`],
//! [`buffer_file`], [`check_texture`]), written atomically (a temporary file beside it, renamed into place).

use std::path::{Path, PathBuf};

use super::array::{Array, Unsavable};
use super::{OutputError, auto_mapping, to_rgba8};
use crate::fsio::OutputKind;
use crate::spec::Format;
use crate::texture_data::{BufferData, TexelBytes};

/// A texture file: `.png` (8-bit, mapped to a stated range), `.exr` or `.npy`.
pub const TEXTURE_FILE: OutputKind = OutputKind { what: "the texture file", extensions: &[".png", ".exr", ".npy"] };
/// A buffer file: `.npy`, `.json` or `.csv`.
pub const BUFFER_FILE: OutputKind = OutputKind { what: "the buffer file", extensions: &[".npy", ".json", ".csv"] };

/// What a texture is written as.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum TextureFile {
    /// An 8-bit PNG, values mapped to a range the caller is told ([`super::auto_mapping`]).
    Png,
    /// A 16-bit PNG of a unorm format, every step kept.
    Png16,
    /// OpenEXR, each channel at the texture's precision.
    Exr,
    /// NumPy, H × W × C in the format's type.
    Npy,
}

impl TextureFile {
    /// The extension, without the dot.
    pub fn extension(self) -> &'static str {
        match self {
            TextureFile::Png | TextureFile::Png16 => "png",
            TextureFile::Exr => "exr",
            TextureFile::Npy => "npy",
        }
    }
}

/// What a buffer is written as.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum BufferFile {
    /// NumPy: N or N × C.
    Npy,
    /// JSON: name, element, length, values.
    Json,
    /// CSV: a row per element.
    Csv,
}

fn extension(path: &Path) -> String {
    path.extension().map(|e| e.to_string_lossy().to_lowercase()).unwrap_or_default()
}

/// The texture file `path` names (`.png` is 16-bit with `png16`), checked as an output (extension, not a directory,
/// none of `inputs`).
pub fn texture_file(path: &Path, png16: bool, inputs: &[PathBuf]) -> Result<TextureFile, OutputError> {
    crate::fsio::check_output(path, TEXTURE_FILE, inputs)?;
    Ok(match extension(path).as_str() {
        "exr" => TextureFile::Exr,
        "npy" => TextureFile::Npy,
        _ if png16 => TextureFile::Png16,
        _ => TextureFile::Png,
    })
}

/// The buffer file `path` names, checked as an output.
pub fn buffer_file(path: &Path, inputs: &[PathBuf]) -> Result<BufferFile, OutputError> {
    crate::fsio::check_output(path, BUFFER_FILE, inputs)?;
    Ok(match extension(path).as_str() {
        "json" => BufferFile::Json,
        "csv" => BufferFile::Csv,
        _ => BufferFile::Npy,
    })
}

/// Whether a texture of `format` can be written as `file`, known before rendering: a 16-bit PNG holds only the
/// unorm formats; nothing holds Depth24Plus, which has no bytes to read back.
pub fn check_texture(format: Format, file: TextureFile) -> Result<(), Unsavable> {
    if format == Format::Depth24Plus {
        return Err(Unsavable {
            what: "Depth24Plus cannot be read back (its bytes are the driver's own)".into(),
            hint: "declare the texture Depth32Float to save it".into(),
        });
    }
    match file {
        TextureFile::Png16 => super::png16::check(format),
        TextureFile::Png | TextureFile::Exr | TextureFile::Npy => Ok(()),
    }
}

/// Writes `texels` to `path` as the extension says (`png16`: a `.png` is 16-bit) and returns what it wrote, for the
/// user: the mapping of an 8-bit PNG, the type of an EXR's channels, the dtype and shape of an NPY.
pub fn save_texture(texels: &TexelBytes, path: &Path, png16: bool) -> Result<String, OutputError> {
    let file = texture_file(path, png16, &[])?;
    let (bytes, note) =
        encode_texture(texels, file).map_err(|reason| OutputError::Unsupported { path: path.to_path_buf(), reason })?;
    crate::fsio::write_atomic(path, &bytes)?;
    Ok(note)
}

/// The bytes of `texels` as a `file`, and what they hold (see [`save_texture`]), without writing anything.
pub fn encode_texture(texels: &TexelBytes, file: TextureFile) -> Result<(Vec<u8>, String), Unsavable> {
    check_texture(texels.format, file)?;
    match file {
        TextureFile::Png => {
            let data = texels.decode();
            let mapping = auto_mapping(&data);
            let bytes = super::png_bytes(&to_rgba8(&data, mapping), data.width, data.height).map_err(|reason| {
                Unsavable { what: format!("the PNG encoder refused: {reason}"), hint: "save it as .npy".into() }
            })?;
            Ok((bytes, format!("8-bit PNG, {mapping}")))
        }
        TextureFile::Png16 => Ok((super::png16::to_bytes(texels)?, "16-bit PNG, every step".into())),
        TextureFile::Exr => {
            let array = Array::from_texels(texels)?;
            let note = exr_note(&array);
            Ok((super::exr::to_bytes(&array)?, note))
        }
        TextureFile::Npy => {
            let array = Array::from_texels(texels)?;
            Ok((super::npy::to_bytes(&array), npy_note(&array)))
        }
    }
}

fn exr_note(array: &Array) -> String {
    format!("EXR, channels {} as {}", array.channels.join(", "), super::exr::stored_as(array))
}

/// Writes `array` to `path` as `.exr` (shape H × W × C, a named channel each) or `.npy`, atomically, and returns
/// what it wrote.
pub fn save_array(array: &Array, path: &Path) -> Result<String, OutputError> {
    let unsupported = |reason| OutputError::Unsupported { path: path.to_path_buf(), reason };
    let (bytes, note) = match extension(path).as_str() {
        "exr" => (super::exr::to_bytes(array).map_err(unsupported)?, exr_note(array)),
        "npy" => (super::npy::to_bytes(array), npy_note(array)),
        _ => {
            let expected = vec![".exr", ".npy"];
            return Err(crate::fsio::WriteError::Extension {
                path: path.to_path_buf(),
                what: "the array file",
                expected,
            }
            .into());
        }
    };
    crate::fsio::write_atomic(path, &bytes)?;
    Ok(note)
}

fn npy_note(array: &Array) -> String {
    let shape: Vec<String> = array.shape.iter().map(usize::to_string).collect();
    format!("NPY, {} {}", array.samples.numpy_name(), shape.join("×"))
}

/// Writes `buffer` to `path` as the extension says (`.npy`, `.json`, `.csv`) and returns what it wrote.
pub fn save_buffer(buffer: &BufferData, path: &Path) -> Result<String, OutputError> {
    let unsupported = |reason| OutputError::Unsupported { path: path.to_path_buf(), reason };
    let (bytes, note) = match buffer_file(path, &[])? {
        BufferFile::Npy => {
            let array = Array::from_buffer(buffer).map_err(unsupported)?;
            (super::npy::to_bytes(&array), npy_note(&array))
        }
        BufferFile::Json => {
            (super::table::json(buffer).into_bytes(), format!("JSON, {} × {:?}", buffer.len(), buffer.element))
        }
        BufferFile::Csv => {
            (super::table::csv(buffer).into_bytes(), format!("CSV, {} × {:?}", buffer.len(), buffer.element))
        }
    };
    crate::fsio::write_atomic(path, &bytes)?;
    Ok(note)
}
