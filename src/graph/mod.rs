//! The graph compiler: spec + shader reflection → [`Plan`] (order, culling, ping-pong, memory). Plain data; no GPU.
//!
//! The stages, in order: `resolve` (names → typed handles), `check` (every pass against its shader, one checker
//! per concern), `cull`, `schedule` with `pingpong`, `assemble` (the plan, aliasing, limits); `compiler` holds the
//! shared state, constants and options under every stage, and `compile` the entry points that run them in a line.
//!
//! May use: `diag`, `spec`, `shader`.

pub mod alias;
mod assemble;
pub mod builtins;
pub mod cache;
pub mod capture;
mod check;
pub mod compile;
mod compiler;
mod cull;
pub mod dimension;
pub mod error;
pub mod format;
pub mod limits;
mod pingpong;
pub mod plan;
mod plan_display;
mod resolve;
mod schedule;
#[cfg(test)]
mod tests;

pub use builtins::{Attribute, Builtin};
pub use cache::ShaderCache;
pub use capture::{CaptureError, CapturePoint};
pub use check::work::FRAME_WORK_BUDGET;
pub use compile::{Compiled, compile, compile_with_cache};
pub use compiler::{CompileOptions, default_samplers, uniform_type};
pub use compiler::{long_frames_allowed, set_allow_long_frames};
pub use error::{GraphError, ReadError, Warning};
pub use limits::{DeviceLimits, LimitsSource};
pub use plan::*;
