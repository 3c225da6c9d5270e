//! Saving the panel's pass order, enabled flags, repeat counts and uniform values without destroying the user's
//! file: the original text is edited in place of the values that changed — comments and layout kept — and written
//! to a new file beside it (`NAME.edited-N.ron`, the first N not taken). The original is never written.

use std::path::{Path, PathBuf};

use crate::live::session::LiveSession;
use crate::spec::UniformSpec;
pub use crate::spec::edit::{edit_text, same_at_precision};

/// Why the edited copy was not saved.
#[derive(Debug, thiserror::Error)]
pub enum SaveError {
    /// The file on disk cannot take the edits (it no longer parses, or lacks a pass or uniform the panel edited).
    #[error("{reason}")]
    Edit {
        /// What is wrong, in words.
        reason: String,
    },
    /// The copy could not be written.
    #[error(transparent)]
    Write(#[from] crate::fsio::WriteError),
}

/// Writes the edited copy beside the file, under the first `NAME.edited-N.ron` not taken (never over a file, even
/// one created meanwhile); returns its path.
pub fn save_beside(session: &LiveSession) -> Result<PathBuf, SaveError> {
    let loaded = &session.pipeline().loaded;
    let text = loaded.sources.text(loaded.doc.file);
    // Only what the user changed in the panel; the file's own values are left as written.
    let values: Vec<(String, UniformSpec)> =
        session.overlay().uniforms.iter().map(|(name, value)| (name.clone(), value.clone())).collect();
    let edited = edit_text(&text, &loaded.doc.path, &loaded.doc.value.passes, &values)
        .map_err(|reason| SaveError::Edit { reason })?;
    let original = &loaded.doc.path;
    let stem = original.file_stem().map_or_else(|| "pipeline".into(), |s| s.to_string_lossy().into_owned());
    let dir = original.parent().filter(|d| !d.as_os_str().is_empty()).unwrap_or(Path::new("."));
    let candidates = (1..=10_000).map(|n| dir.join(format!("{stem}.edited-{n}.ron")));
    Ok(crate::fsio::write_new(dir, candidates, edited.as_bytes())?)
}
