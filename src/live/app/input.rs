//! Keyboard shortcuts of the live window (see [`crate::live::keys`]) and the screenshot they save.

use std::path::{Path, PathBuf};

use winit::event::{ElementState, KeyEvent};

use super::Running;
use crate::live::clock::ClockAction;
use crate::live::keys::{self, Shortcut};
use crate::live::panel::Action;

/// Why a screenshot was not saved.
#[derive(Debug, thiserror::Error)]
pub enum ScreenshotError {
    /// The window could not be read back.
    #[error("cannot read the window back: {reason}")]
    Read {
        /// What failed.
        reason: String,
    },
    /// The PNG could not be encoded.
    #[error("cannot encode the PNG: {reason}")]
    Encode {
        /// What failed.
        reason: String,
    },
    /// The file could not be written.
    #[error(transparent)]
    Write(#[from] crate::fsio::WriteError),
}

impl Running {
    /// A key went down or up: a shortcut acts on its press, unless the panel wants the keyboard.
    pub(super) fn key(&mut self, event: &KeyEvent) {
        if event.state != ElementState::Pressed || self.egui_ctx.egui_wants_keyboard_input() {
            return;
        }
        let Some(shortcut) = keys::shortcut(&event.logical_key) else { return };
        let action = match shortcut {
            Shortcut::PauseTime => Action::Clock(ClockAction::TogglePause),
            Shortcut::StepTime => Action::Clock(ClockAction::Step),
            Shortcut::ResetTime => Action::Clock(ClockAction::Reset),
            Shortcut::ResetCamera => Action::ResetCamera,
            Shortcut::Screenshot => Action::Screenshot,
            Shortcut::Fullscreen => Action::Fullscreen,
        };
        self.apply(action);
        self.ask_redraw();
    }

    /// Saves the window as `STEM.screenshot-N.png` beside the pipeline file, the first N not taken (never over a
    /// file).
    pub(super) fn screenshot_beside(&self) -> Result<PathBuf, ScreenshotError> {
        let data = self.surface.screenshot(&self.gpu).map_err(|e| ScreenshotError::Read { reason: e.to_string() })?;
        let pixels = crate::output::to_rgba8(&data, crate::output::Mapping::Unit);
        let bytes = crate::output::png_bytes(&pixels, data.width, data.height)
            .map_err(|reason| ScreenshotError::Encode { reason })?;
        let original = self.session.path();
        let stem = original.file_stem().map_or_else(|| "pipeline".into(), |s| s.to_string_lossy().into_owned());
        let dir = original.parent().filter(|d| !d.as_os_str().is_empty()).unwrap_or(Path::new("."));
        let candidates = (1..=10_000).map(|n| dir.join(format!("{stem}.screenshot-{n}.png")));
        Ok(crate::fsio::write_new(dir, candidates, &bytes)?)
    }
}
