//! What can go wrong building or loading a mesh, and the non-fatal problems reported alongside a result.

use std::fmt;
use std::path::PathBuf;

/// A mesh could not be built or loaded.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum MeshError {
    /// A procedural mesh parameter (or a loader option) is out of range.
    #[error("bad {what} = {value}: {reason}")]
    BadParameter {
        /// Which parameter, e.g. `"sphere segments"`.
        what: String,
        /// The rejected value, as written by `{:?}`.
        value: String,
        /// Why it was rejected, e.g. `"must be at least 3"`.
        reason: &'static str,
    },
    /// The OBJ file is malformed at a known place.
    ///
    /// `line` and `column` are 1-based; `column` counts characters (not bytes) from the start of the line.
    /// Both are 0 only when tobj rejected a file this module's own checks had accepted (a bug to report).
    #[error("{}:{line}:{column}: {message}", path.display())]
    Obj {
        /// The OBJ file (or the file it names, e.g. an MTL, where the message says so).
        path: PathBuf,
        /// 1-based line number.
        line: usize,
        /// 1-based column, in characters.
        column: usize,
        /// What is wrong, in words.
        message: String,
    },
    /// The file could not be opened or read.
    #[error("{}: {message}", path.display())]
    Io {
        /// The file that failed.
        path: PathBuf,
        /// The operating system's reason.
        message: String,
    },
    /// The file parsed but no drawable triangle remained (no faces, or only degenerate ones).
    #[error("{}: no drawable triangles", path.display())]
    Empty {
        /// The file that was loaded.
        path: PathBuf,
    },
    /// A [`MeshData`](super::MeshData) breaks one of its invariants (see [`MeshData::validate`](super::MeshData::validate)).
    #[error("mesh '{mesh}': {reason}")]
    Invalid {
        /// The mesh's name.
        mesh: String,
        /// Which invariant is broken, with the offending index.
        reason: String,
    },
}

/// A problem that did not stop loading, e.g. a dropped degenerate triangle or a missing MTL file.
///
/// `Display` writes `path:line: message`.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct MeshWarning {
    /// The file the warning is about (the OBJ, or an MTL it names).
    pub path: PathBuf,
    /// 1-based line in `path`; 0 when the warning is about the file as a whole.
    pub line: usize,
    /// What happened and what was done about it.
    pub message: String,
}

impl fmt::Display for MeshWarning {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}:{}: {}", self.path.display(), self.line, self.message)
    }
}
