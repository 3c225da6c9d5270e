//! The live window's keyboard shortcuts, one table the window reads and the panel lists. Keys reach the window
//! only when the panel does not want them (a text field being edited keeps its keys).

use winit::keyboard::{Key, NamedKey};

/// What a shortcut does.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Shortcut {
    /// Pause or restart time.
    PauseTime,
    /// Pause and step time by one frame.
    StepTime,
    /// Time and frame back to 0.
    ResetTime,
    /// The camera back to the scene file's.
    ResetCamera,
    /// Save the window as a PNG beside the pipeline file, under a new name.
    Screenshot,
    /// Fullscreen on or off.
    Fullscreen,
}

/// Every shortcut: the keys as the panel shows them, the shortcut, what it does.
pub const SHORTCUTS: &[(&str, Shortcut, &str)] = &[
    ("Space", Shortcut::PauseTime, "pause / resume time"),
    ("→ or .", Shortcut::StepTime, "step time by one frame"),
    ("Home or 0", Shortcut::ResetTime, "time and frame to 0"),
    ("C", Shortcut::ResetCamera, "camera back to the scene's"),
    ("F12 or P", Shortcut::Screenshot, "screenshot beside the file"),
    ("F11 or F", Shortcut::Fullscreen, "fullscreen on / off"),
];

/// What the pointer does over the view (listed with the keys).
pub const POINTER: &[(&str, &str)] = &[
    ("left drag", "orbit (and the `mouse` built-in)"),
    ("right drag", "pan"),
    ("wheel", "zoom"),
    ("Shift+click", "inspect the pixel"),
];

/// The shortcut a pressed key stands for.
pub fn shortcut(key: &Key) -> Option<Shortcut> {
    match key {
        Key::Named(NamedKey::Space) => Some(Shortcut::PauseTime),
        Key::Named(NamedKey::ArrowRight) => Some(Shortcut::StepTime),
        Key::Named(NamedKey::Home) => Some(Shortcut::ResetTime),
        Key::Named(NamedKey::F12) => Some(Shortcut::Screenshot),
        Key::Named(NamedKey::F11) => Some(Shortcut::Fullscreen),
        Key::Character(c) => match c.to_lowercase().as_str() {
            "." => Some(Shortcut::StepTime),
            "0" => Some(Shortcut::ResetTime),
            "c" => Some(Shortcut::ResetCamera),
            "p" => Some(Shortcut::Screenshot),
            "f" => Some(Shortcut::Fullscreen),
            _ => None,
        },
        _ => None,
    }
}
