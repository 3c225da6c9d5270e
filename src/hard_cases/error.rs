//! Failures of the hard-case suite itself, not of a check ([`HardCaseError`]).

use std::path::PathBuf;

use crate::Error;

/// Failures of the suite itself (not of a check).
#[derive(Debug, thiserror::Error)]
pub enum HardCaseError {
    /// Loading, compiling or rendering failed.
    #[error("{pipeline} on {scene}: {source}")]
    Render {
        /// Pipeline file.
        pipeline: String,
        /// Hard scene.
        scene: String,
        /// What went wrong (boxed: the suite's error stays small).
        source: Box<Error>,
    },
    /// A scene reads the shared models but no folder was given.
    #[error("scene `{scene}` reads ../shared/models: set PIPEWRIGHT_MODELS to that folder")]
    ModelsUnset {
        /// Hard scene.
        scene: String,
    },
    /// The models folder lacks a file a scene names.
    #[error("scene `{scene}` needs {}, which does not exist (is PIPEWRIGHT_MODELS right?)", path.display())]
    ModelMissing {
        /// Hard scene.
        scene: String,
        /// The missing file.
        path: PathBuf,
    },
    /// The pipeline contract (`assets/hard-cases.ron`) could not be read.
    #[error("cannot read the hard-case contract {}: {reason}", path.display())]
    Contract {
        /// The contract file.
        path: PathBuf,
        /// Why.
        reason: String,
    },
    /// A directory could not be listed.
    #[error("cannot read {}: {source}", path.display())]
    Io {
        /// The directory.
        path: PathBuf,
        /// Why.
        source: std::io::Error,
    },
}
