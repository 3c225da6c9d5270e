//! The graph compiler: spec + shader reflection → [`Plan`] (order, culling, ping-pong, memory). Plain data; no GPU.
//!
//! May use: `diag`, `spec`, `shader`.

pub mod alias;
pub mod builtins;
pub mod cache;
pub mod compile;
pub mod error;
pub mod format;
pub mod plan;

pub use builtins::{Attribute, Builtin};
pub use cache::ShaderCache;
pub use compile::{CompileOptions, Compiled, compile, compile_with_cache, default_samplers, uniform_type};
pub use error::{GraphError, Warning};
pub use plan::*;
