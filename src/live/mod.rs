//! Live mode: a window with the pipeline's output and an egui panel, hot reload of every file the pipeline read,
//! pass edits and uniform widgets that go through the same reload transaction, scripted runs for tests.
//!
//! May use: everything below it (`spec`, `graph`, `gpu`, `scene`), winit, egui, notify.

pub mod app;
pub mod clock;
pub mod keys;
pub mod orbit;
pub mod overlay;
pub mod panel;
pub mod pointer;
pub mod reload;
pub mod save;
pub mod script;
pub mod session;
pub mod starter;
pub mod watch;

pub use app::{LiveOptions, run};
pub use session::{LiveSession, PassEdit, ReloadOutcome};
