//! The graph compiler: spec + shader reflection → [`Plan`] (order, culling, ping-pong, memory). Plain data; no GPU.
//!
//! May use: `diag`, `spec`, `shader`.

pub mod alias;
pub mod builtins;
pub mod compile;
pub mod error;
pub mod format;
pub mod limits;
pub mod plan;

pub use builtins::{Attribute, Builtin};
pub use compile::{CompileOptions, Compiled, ShaderCache, compile, compile_with_cache, default_samplers, uniform_type};
pub use error::{GraphError, Warning};
pub use limits::{DeviceLimits, LimitsSource};
pub use plan::*;
