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

/// Writes the texture the viewer shows (`shown`, `None`: the output) at mip level `level`, as the last frame left it,
/// beside the pipeline file as `STEM.TEXTURE[-levelL].exr` (or `.npy`), under the first free name (`-2`, `-3`, ...
/// before the extension), never over a file. Returns the path and what it holds.
pub fn save_shown(
    session: &LiveSession,
    gpu: &crate::gpu::Gpu,
    (shown, level): (Option<&str>, u32),
    file: crate::output::TextureFile,
) -> Result<(PathBuf, String), SaveError> {
    let executor = session.executor();
    let plan = executor.plan();
    let (name, physical) = match shown.and_then(|name| plan.texture_by_name(name)) {
        Some(id) => {
            let physical = plan.readable(id).map_err(|e| SaveError::Edit { reason: e.to_string() })?;
            (plan.textures[id.0].name.clone(), physical)
        }
        None => (plan.textures[plan.output.0.0].name.clone(), plan.output.1),
    };
    let level = level.min(plan.physical[physical.0].mip_levels.saturating_sub(1));
    let texels = executor
        .read_physical_bytes(gpu, physical, level)
        .map_err(|e| SaveError::Edit { reason: format!("cannot read `{name}` back: {e}") })?;
    let (bytes, note) =
        crate::output::encode_texture(&texels, file).map_err(|e| SaveError::Edit { reason: e.to_string() })?;
    let original = &session.pipeline().loaded.doc.path;
    let stem = original.file_stem().map_or_else(|| "pipeline".into(), |s| s.to_string_lossy().into_owned());
    let dir = original.parent().filter(|d| !d.as_os_str().is_empty()).unwrap_or(Path::new("."));
    let level_part = if level > 0 { format!("-level{level}") } else { String::new() };
    let base = format!("{stem}.{name}{level_part}");
    let extension = file.extension();
    let candidates = std::iter::once(dir.join(format!("{base}.{extension}")))
        .chain((2..=10_000).map(|n| dir.join(format!("{base}-{n}.{extension}"))));
    Ok((crate::fsio::write_new(dir, candidates, &bytes)?, note))
}
