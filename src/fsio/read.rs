//! Bounded, typed reads of user files: only regular files are read (a FIFO, a device or a directory is refused before
//! anything blocks), each kind of file has a cap counted in bytes actually read (a device reports length 0), and
//! text that is not UTF-8 is reported at its line and column.

use std::io::Read;
use std::path::{Path, PathBuf};

/// The kinds of file the runner reads, each with its own size cap.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum FileKind {
    /// A pipeline RON file.
    Pipeline,
    /// A scene RON file (`scene: File(..)` or `--scene`).
    Scene,
    /// A scene set RON file (`--scenes`: a train and a validation list of scene files).
    SceneSet,
    /// A WGSL shader or a file it `#include`s.
    Shader,
    /// A Wavefront OBJ mesh.
    Obj,
    /// A material library an OBJ names (`mtllib`).
    Mtl,
    /// A live-mode script (`--script`).
    Script,
    /// A `PWF32` float file (references, float snapshots).
    FloatBuffer,
    /// An image a texture starts with (`init: Image(..)`): PNG, JPEG or Radiance HDR.
    Image,
}

impl FileKind {
    /// The most bytes a file of this kind may have.
    pub fn cap(self) -> u64 {
        match self {
            FileKind::Pipeline | FileKind::Scene | FileKind::Shader | FileKind::Mtl => 16 << 20,
            FileKind::Script | FileKind::SceneSet => 1 << 20,
            FileKind::Image => 256 << 20,
            FileKind::Obj => 512 << 20,
            // 20 header bytes plus the largest image `reference` writes (16384² texels, 4 channels of f32).
            FileKind::FloatBuffer => 20 + 4 * 4 * 16384 * 16384,
        }
    }

    /// What the file is, in words, with its article ("an OBJ file").
    pub fn name(self) -> &'static str {
        match self {
            FileKind::Pipeline => "a pipeline file",
            FileKind::Scene => "a scene file",
            FileKind::SceneSet => "a scene set file",
            FileKind::Shader => "a shader",
            FileKind::Obj => "an OBJ file",
            FileKind::Mtl => "a material library",
            FileKind::Script => "a script",
            FileKind::FloatBuffer => "a float file",
            FileKind::Image => "an image",
        }
    }
}

/// Why a file could not be read.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
pub enum ReadError {
    /// The OS refused to stat, open or read it.
    #[error("cannot read {}: {message}", path.display())]
    Io {
        /// The file.
        path: PathBuf,
        /// The OS error.
        message: String,
    },
    /// Not a regular file (a directory, FIFO, device or socket).
    #[error("cannot read {}: it is {what}, not a regular file", path.display())]
    NotRegular {
        /// The file.
        path: PathBuf,
        /// "a directory", "a FIFO (named pipe)", ...
        what: &'static str,
    },
    /// More bytes than the kind allows.
    #[error("cannot read {}: {kind} may have at most {cap} bytes", path.display())]
    TooLarge {
        /// The file.
        path: PathBuf,
        /// What kind of file it was read as ("an OBJ file").
        kind: &'static str,
        /// The cap.
        cap: u64,
    },
}

impl ReadError {
    /// The reason without the path (for messages that name the file themselves).
    pub fn reason(&self) -> String {
        match self {
            ReadError::Io { message, .. } => message.clone(),
            ReadError::NotRegular { what, .. } => format!("it is {what}, not a regular file"),
            ReadError::TooLarge { kind, cap, .. } => format!("{kind} may have at most {cap} bytes"),
        }
    }
}

/// Text that is not valid UTF-8: where the first bad byte is, and the text with bad bytes replaced (U+FFFD).
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct InvalidUtf8 {
    /// The file.
    pub path: PathBuf,
    /// 1-based line of the first invalid byte.
    pub line: usize,
    /// 1-based column (characters) of the first invalid byte.
    pub column: usize,
    /// Byte offset of the first invalid byte; the same offset in `lossy`, whose prefix is unchanged.
    pub offset: usize,
    /// The text with invalid sequences replaced by U+FFFD.
    pub lossy: String,
}

impl std::fmt::Display for InvalidUtf8 {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{}:{}:{}: not valid UTF-8", self.path.display(), self.line, self.column)
    }
}

/// A failed text read: the bytes could not be read, or they are not UTF-8.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
pub enum TextError {
    /// See [`ReadError`].
    #[error(transparent)]
    Read(#[from] ReadError),
    /// See [`InvalidUtf8`].
    #[error("{0}")]
    Utf8(InvalidUtf8),
}

pub(super) fn describe(file_type: std::fs::FileType) -> &'static str {
    #[cfg(unix)]
    {
        use std::os::unix::fs::FileTypeExt;
        if file_type.is_fifo() {
            return "a FIFO (named pipe)";
        }
        if file_type.is_char_device() {
            return "a character device";
        }
        if file_type.is_block_device() {
            return "a block device";
        }
        if file_type.is_socket() {
            return "a socket";
        }
    }
    if file_type.is_dir() { "a directory" } else { "not a regular file" }
}

/// Checks that `path` names a regular file (following symlinks), without opening it.
pub fn require_regular(path: &Path) -> Result<std::fs::Metadata, ReadError> {
    let metadata =
        std::fs::metadata(path).map_err(|e| ReadError::Io { path: path.to_owned(), message: e.to_string() })?;
    if !metadata.is_file() {
        return Err(ReadError::NotRegular { path: path.to_owned(), what: describe(metadata.file_type()) });
    }
    Ok(metadata)
}

/// Opens without blocking: a FIFO swapped in after the check would otherwise wait for a writer.
fn open_nonblocking(path: &Path) -> std::io::Result<std::fs::File> {
    let mut options = std::fs::OpenOptions::new();
    options.read(true);
    #[cfg(unix)]
    {
        use std::os::unix::fs::OpenOptionsExt;
        options.custom_flags(libc::O_NONBLOCK);
    }
    options.open(path)
}

/// Reads the whole of a regular file of `kind`, refusing anything else and anything past the kind's cap.
pub fn read_bytes(path: &Path, kind: FileKind) -> Result<Vec<u8>, ReadError> {
    read_bytes_capped(path, kind, kind.cap())
}

/// [`read_bytes`] with an explicit cap (tests use small ones).
pub fn read_bytes_capped(path: &Path, kind: FileKind, cap: u64) -> Result<Vec<u8>, ReadError> {
    let io = |e: std::io::Error| ReadError::Io { path: path.to_owned(), message: e.to_string() };
    require_regular(path)?;
    let file = open_nonblocking(path).map_err(io)?;
    // The path may have been replaced between the check and the open: the handle's own type is what counts.
    let metadata = file.metadata().map_err(io)?;
    if !metadata.is_file() {
        return Err(ReadError::NotRegular { path: path.to_owned(), what: describe(metadata.file_type()) });
    }
    let too_large = || ReadError::TooLarge { path: path.to_owned(), kind: kind.name(), cap };
    if metadata.len() > cap {
        return Err(too_large());
    }
    let mut bytes = Vec::with_capacity(usize::try_from(metadata.len()).unwrap_or(0));
    file.take(cap.saturating_add(1)).read_to_end(&mut bytes).map_err(io)?;
    if bytes.len() as u64 > cap {
        return Err(too_large());
    }
    Ok(bytes)
}

/// Reads a regular file of `kind` as UTF-8 text (a leading byte-order mark is kept; callers that care drop it).
pub fn read_text(path: &Path, kind: FileKind) -> Result<String, TextError> {
    let bytes = read_bytes(path, kind)?;
    decode(path, bytes).map_err(TextError::Utf8)
}

/// UTF-8 text of `bytes`, or where the first invalid byte is.
pub fn decode(path: &Path, bytes: Vec<u8>) -> Result<String, InvalidUtf8> {
    match String::from_utf8(bytes) {
        Ok(text) => Ok(text),
        Err(error) => {
            let offset = error.utf8_error().valid_up_to();
            let bytes = error.into_bytes();
            let lossy = String::from_utf8_lossy(&bytes).into_owned();
            let (line, column) = crate::diag::line_column(&lossy, offset);
            Err(InvalidUtf8 { path: path.to_owned(), line, column, offset, lossy })
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn invalid_utf8_is_located_at_its_line_and_column() {
        let error = decode(Path::new("x.wgsl"), b"ok\nab\xffc\n".to_vec()).unwrap_err();
        assert_eq!((error.line, error.column, error.offset), (2, 3, 5));
        assert_eq!(error.to_string(), "x.wgsl:2:3: not valid UTF-8");
        assert!(error.lossy.starts_with("ok\nab\u{fffd}c"));
    }

    #[test]
    fn caps_count_bytes_read_and_directories_are_refused() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("a.ron");
        std::fs::write(&path, "0123456789").unwrap();
        assert_eq!(read_bytes_capped(&path, FileKind::Pipeline, 10).unwrap().len(), 10);
        let error = read_bytes_capped(&path, FileKind::Pipeline, 9).unwrap_err();
        assert!(matches!(error, ReadError::TooLarge { cap: 9, .. }), "{error:?}");
        let error = read_bytes(dir.path(), FileKind::Pipeline).unwrap_err();
        assert!(error.to_string().ends_with("it is a directory, not a regular file"), "{error}");
    }

    #[cfg(unix)]
    #[test]
    fn devices_are_refused_without_reading() {
        let error = read_bytes(Path::new("/dev/zero"), FileKind::Obj).unwrap_err();
        assert_eq!(error, ReadError::NotRegular { path: "/dev/zero".into(), what: "a character device" });
    }
}
