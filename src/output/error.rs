//! Why an output file could not be read or written ([`OutputError`]).

use std::path::PathBuf;

use super::array;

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
        reason: FloatBufferError,
    },
}

/// Why bytes are not a float buffer, or two float buffers cannot be compared ([`super::FloatBuffer`]).
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum FloatBufferError {
    /// Shorter than the header, or not starting with the magic.
    #[error("not a pipewright float buffer (bad magic)")]
    Magic,
    /// A channel count outside 1 to 4.
    #[error("the header says {channels} channels; a float buffer has 1 to 4")]
    Channels {
        /// The count the header gives.
        channels: u32,
    },
    /// The file's length is not what its header's shape needs.
    #[error("{width}×{height}×{channels} needs {needed} bytes, file has {actual}")]
    Length {
        /// Width from the header.
        width: u32,
        /// Height from the header.
        height: u32,
        /// Channels from the header.
        channels: u32,
        /// Bytes the shape needs, in words (`more than 2^64` when it overflows).
        needed: String,
        /// Bytes the file has.
        actual: usize,
    },
    /// Two buffers of different width, height or channel count were compared.
    #[error(
        "shape changed: golden {}×{}×{}, render {}×{}×{}",
        golden[0], golden[1], golden[2], render[0], render[1], render[2]
    )]
    Shape {
        /// Width, height and channels of the golden.
        golden: [u32; 3],
        /// Width, height and channels of the render.
        render: [u32; 3],
    },
}
