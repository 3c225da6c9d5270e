//! The only module that talks to wgpu: device, textures, pipelines, bind groups, uniform buffers, per-pass
//! timestamps, readback.
//!
//! May use: `graph` (plans), `scene`, `spec` (formats), `shader` (modules to hand to wgpu).

pub mod conditions;
pub mod context;
pub mod executor;
pub mod formats;
pub mod pipeline_cache;
pub mod readback;
#[cfg(feature = "live")]
pub mod surface;
pub mod timings;
pub mod uniforms;
pub mod viewer_blit;
pub mod workaround;

pub use conditions::{MixedConditions, TimingConditions, UniformBinding};
pub use context::{DeviceCounters, Gpu, GpuError, INSTALL_HINT};
pub use executor::{CaptureId, Executor, FrameStats, MAX_FRAMES_IN_FLIGHT, MeshBuffers, ResourceReport};
pub use readback::{TexelBytes, TextureData};
#[cfg(feature = "live")]
pub use surface::{PanelDraw, Shown, WindowSurface};
pub use timings::{FrameTimings, PassTiming, RING_SLOTS, TimingMode, TimingSource, TimingStats, median};
pub use viewer_blit::{ViewMapping, ViewerBlit};
