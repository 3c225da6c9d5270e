//! The executor's GPU objects, under every other file of `executor/`: the [`Executor`] itself, a pass made real
//! ([`GpuPass`]: its pipeline, uniform blocks and bind groups), what building shares ([`Shared`]), the mid-frame
//! copies ([`Capture`]), the reports, and the few rules both building and recording follow (copy indices, entry
//! names, limits). `build/` makes these objects, `record/` records frames with them, both by pass kind.

use std::collections::VecDeque;

use super::meshes::GpuMesh;
use super::views::TextureViews;
use crate::gpu::context::Gpu;
use crate::gpu::readback::Staging;
use crate::gpu::timings::{FrameTimings, TimestampRing};
use crate::graph::{Attribute, CapturePoint, Plan, PlannedPass};
use crate::scene::{Camera, Scene};
use crate::spec::UniformSpec;

/// The vertex stage of every fullscreen pass (entry `fullscreen_vs`): one triangle covering the target; `uv` is
/// (0,0) top-left. The live texture viewer draws with it too.
pub const FULLSCREEN_VS: &str = r#"
struct FullscreenOut {
    @builtin(position) position: vec4<f32>,
    @location(0) uv: vec2<f32>,
}
@vertex
fn fullscreen_vs(@builtin(vertex_index) index: u32) -> FullscreenOut {
    let uv = vec2<f32>(f32((index << 1u) & 2u), f32(index & 2u));
    var out: FullscreenOut;
    out.position = vec4<f32>(uv.x * 2.0 - 1.0, 1.0 - uv.y * 2.0, 0.0, 1.0);
    out.uv = uv;
    return out;
}
"#;

/// Frames the CPU may submit before the GPU has finished the oldest: frame N+1 is recorded while frame N runs, and
/// the device never queues more (each queued frame holds its command buffer and the driver's per-submission state).
pub const MAX_FRAMES_IN_FLIGHT: usize = 2;

/// What an executor holds on the device, from its own records (bytes as requested; the driver may pad).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct ResourceReport {
    /// wgpu textures (one per allocation: aliased GPU textures share one).
    pub textures: usize,
    /// Their bytes.
    pub texture_bytes: u64,
    /// Vertex buffers (one per mesh and attribute the scene shaders read, and one per object for `instance`).
    pub vertex_buffers: usize,
    /// Their bytes.
    pub vertex_bytes: u64,
    /// Index buffers (one per mesh).
    pub index_buffers: usize,
    /// Their bytes.
    pub index_bytes: u64,
    /// Uniform buffers (one per uniform block of each pass).
    pub uniform_buffers: usize,
    /// Their bytes.
    pub uniform_bytes: u64,
    /// Render and compute pipelines (one per surviving pass).
    pub pipelines: usize,
    /// Bind groups (per pass, group and ping-pong parity).
    pub bind_groups: usize,
}

/// Work the executor did since it was built, for steady-state checks.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct FrameStats {
    /// Frames rendered.
    pub frames: u64,
    /// `write_buffer` calls for uniform blocks.
    pub uniform_writes: u64,
    /// Bytes those calls wrote.
    pub uniform_bytes_written: u64,
}

/// A plan made real on one device.
pub struct Executor {
    pub(super) plan: Plan,
    pub(super) textures: Vec<wgpu::Texture>,
    pub(super) views: TextureViews,
    /// Storage buffers by [`crate::graph::BufferId`] (`None`: bound by no surviving pass).
    pub(super) buffers: Vec<Option<wgpu::Buffer>>,
    pub(super) passes: Vec<GpuPass>,
    pub(super) meshes: Vec<GpuMesh>,
    /// Each scene object's `instance` vertex buffer (empty when no scene shader reads `instance`).
    pub(super) instances: Vec<wgpu::Buffer>,
    pub(super) scene: Option<Scene>,
    pub(super) uniform_values: Vec<UniformSpec>,
    pub(super) timer: Option<TimestampRing>,
    /// Submissions of the frames the GPU may still be running, oldest first (at most [`MAX_FRAMES_IN_FLIGHT`]).
    pub(super) in_flight: VecDeque<wgpu::SubmissionIndex>,
    /// Figures collected while waiting for a later frame, handed out by [`Executor::poll_timings`].
    pub(super) collected: Vec<FrameTimings>,
    /// The `frame` built-in of the next frame (counts up by one per frame; live mode sets it from its clock).
    pub frame: u32,
    /// Seconds, for the `time` built-in.
    pub time: f32,
    /// Seconds since the previous frame, for the `time_delta` built-in (headless: 1/`--fps`, else 0).
    pub time_delta: f32,
    /// The `date` built-in (year, 0-based month, day, seconds since midnight); `None`: 2000-01-01 at `time`
    /// seconds past midnight, so headless renders are reproducible (live mode sets the wall clock's).
    pub date: Option<[f32; 4]>,
    /// The `mouse` built-in (see [`Executor::set_mouse`]).
    pub(super) mouse: [f32; 4],
    pub(super) camera: Camera,
    pub(super) resources: ResourceReport,
    pub(super) stats: FrameStats,
    /// Whether the initial content is still to be written (see [`Executor::write_initial_content`]).
    pub(super) init_pending: std::sync::atomic::AtomicBool,
    /// Render-pass labels, per pass and iteration, made once so a frame formats nothing.
    pub(super) labels: Vec<Vec<String>>,
    /// Mid-frame copies ([`Executor::add_capture`]).
    pub(super) captures: Vec<Capture>,
}

/// The camera of a plan without a scene.
pub(super) fn default_camera() -> Camera {
    Camera {
        eye: glam::Vec3::new(0.0, 0.0, 5.0),
        target: glam::Vec3::ZERO,
        up: glam::Vec3::Y,
        fov_y: 0.8,
        near: 0.1,
        far: 100.0,
    }
}

/// wgpu's default limit on dynamic uniform buffers per pipeline layout.
pub(super) const MAX_DYNAMIC_BLOCKS: usize = 8;

/// How uniform blocks are bound on this device (see `gpu::workaround`).
#[derive(Clone, Copy, Debug)]
pub(super) struct BlockBinding {
    /// Dynamic-offset alignment of a block copy.
    pub align: u64,
    /// Uniform, or read-only storage on lavapipe before Mesa 23.1.
    pub ty: wgpu::BufferBindingType,
    /// The buffer usage that goes with it.
    pub usage: wgpu::BufferUsages,
}

impl BlockBinding {
    /// The binding this device needs.
    pub fn for_device(gpu: &Gpu) -> Self {
        let limits = gpu.device.limits();
        if gpu.storage_uniforms {
            let align = limits.min_uniform_buffer_offset_alignment.max(limits.min_storage_buffer_offset_alignment);
            Self {
                align: u64::from(align),
                ty: wgpu::BufferBindingType::Storage { read_only: true },
                usage: wgpu::BufferUsages::STORAGE,
            }
        } else {
            Self {
                align: u64::from(limits.min_uniform_buffer_offset_alignment),
                ty: wgpu::BufferBindingType::Uniform,
                usage: wgpu::BufferUsages::UNIFORM,
            }
        }
    }
}

/// One uniform block's buffer: one copy per object and/or iteration, `stride` bytes apart.
pub(super) struct GpuBlock {
    pub plan_index: usize,
    pub buffer: wgpu::Buffer,
    pub stride: u64,
    pub per_object: bool,
    pub per_iteration: bool,
    pub last_written: Vec<u8>,
    /// This frame's bytes, kept so the steady state allocates nothing.
    pub scratch: Vec<u8>,
}

/// The pipeline of a pass, by kind.
pub(super) enum GpuPipeline {
    /// A render pipeline (scene and fullscreen passes).
    Render(wgpu::RenderPipeline),
    /// A compute pipeline (compute passes; `compute.rs`).
    Compute(wgpu::ComputePipeline),
}

/// One bind group of a pass: its group index, the group, and the blocks whose dynamic offsets it takes, in order.
pub(super) struct GpuBindGroup {
    pub group: u32,
    pub bind_group: wgpu::BindGroup,
    pub blocks: Vec<usize>,
    /// One group per scene object when this group holds the per-object albedo texture (`albedo.rs`); empty
    /// otherwise.
    pub per_object: Vec<wgpu::BindGroup>,
}

/// A pass made real.
pub(super) struct GpuPass {
    pub pipeline: GpuPipeline,
    pub blocks: Vec<GpuBlock>,
    /// One set of bind groups per iteration target set (ping-pong parity).
    pub bind_groups: Vec<Vec<GpuBindGroup>>,
    /// Vertex buffer slot order (scene passes).
    pub attributes: Vec<Attribute>,
}

/// What every pass of a plan shares while it is built.
pub(super) struct Shared<'a> {
    pub gpu: &'a Gpu,
    pub plan: &'a Plan,
    pub views: &'a super::views::TextureViews,
    pub samplers: &'a [wgpu::Sampler],
    pub buffers: &'a [Option<wgpu::Buffer>],
    pub fullscreen_vs: &'a wgpu::ShaderModule,
    pub binding: BlockBinding,
    pub object_count: u64,
    /// Each scene object's albedo texture view, in object order (empty without a scene).
    pub object_albedo: &'a [wgpu::TextureView],
}

/// The name of the shader's first entry point of `stage` (the compiler checked there is one).
pub(super) fn entry_name(pass: &PlannedPass, stage: naga::ShaderStage) -> String {
    pass.shader.interface.entry(stage).first().map(|e| e.name.clone()).unwrap_or_default()
}

/// One planned copy and the buffer it lands in.
pub(super) struct Capture {
    pub(super) point: CapturePoint,
    pub(super) staging: Staging,
    pub(super) label: String,
}

/// A capture of this executor ([`Executor::add_capture`]).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct CaptureId(pub(super) usize);

impl Executor {
    /// Scene objects (1 without a scene): the copies of a per-object block.
    pub(in crate::gpu::executor) fn object_count(&self) -> u64 {
        self.scene.as_ref().map_or(1, |s| s.objects.len().max(1)) as u64
    }
}

/// Which copy of `block` an object and iteration use (iteration-major).
pub(super) fn copy_index(block: &GpuBlock, object: u64, iteration: u32, objects: u64) -> u64 {
    let object_part = if block.per_object { object.min(objects.saturating_sub(1)) } else { 0 };
    let iteration_part = if block.per_iteration { u64::from(iteration) } else { 0 };
    let object_copies = if block.per_object { objects } else { 1 };
    iteration_part * object_copies + object_part
}
