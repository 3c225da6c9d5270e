//! Runs a [`Plan`] on a device: allocates its textures, builds pipelines and bind groups once (`build`, `pass`,
//! `compute` for compute passes, `meshes`), writes uniform buffers only when their bytes change and records one frame into one submit (`frame`),
//! times passes through the timestamp ring without waiting (`timing`), reads textures back (here).

mod albedo;
mod buffers;
mod build;
mod capture;
mod compute;
mod frame;
mod meshes;
mod pass;
mod timing;
mod views;

use std::collections::VecDeque;

use self::build::upload_texels;
pub use self::capture::CaptureId;
use self::meshes::GpuMesh;
pub use self::meshes::MeshBuffers;
use self::pass::GpuPass;
use super::context::{Gpu, GpuError};
use super::readback::{TexelBytes, TextureData, read_texture_bytes};
use super::timings::{FrameTimings, TimestampRing};
use crate::graph::{PhysicalId, Plan, TextureId, level_size};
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
    /// Vertex buffers (one per mesh and attribute the scene shaders read).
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
    plan: Plan,
    textures: Vec<wgpu::Texture>,
    views: views::TextureViews,
    /// Storage buffers by [`crate::graph::BufferId`] (`None`: bound by no surviving pass).
    buffers: Vec<Option<wgpu::Buffer>>,
    passes: Vec<GpuPass>,
    meshes: Vec<GpuMesh>,
    scene: Option<Scene>,
    uniform_values: Vec<UniformSpec>,
    timer: Option<TimestampRing>,
    /// Submissions of the frames the GPU may still be running, oldest first (at most [`MAX_FRAMES_IN_FLIGHT`]).
    in_flight: VecDeque<wgpu::SubmissionIndex>,
    /// Figures collected while waiting for a later frame, handed out by [`Executor::poll_timings`].
    collected: Vec<FrameTimings>,
    /// The `frame` built-in of the next frame (counts up by one per frame; live mode sets it from its clock).
    pub frame: u32,
    /// Seconds, for the `time` built-in.
    pub time: f32,
    /// The `mouse` built-in (see [`Executor::set_mouse`]).
    mouse: [f32; 4],
    camera: Camera,
    resources: ResourceReport,
    stats: FrameStats,
    /// Whether the initial content is still to be written (see [`Executor::write_initial_content`]).
    init_pending: std::sync::atomic::AtomicBool,
    /// Render-pass labels, per pass and iteration, made once so a frame formats nothing.
    labels: Vec<Vec<String>>,
    /// Mid-frame copies ([`Executor::add_capture`]).
    captures: Vec<capture::Capture>,
}

/// The camera of a plan without a scene.
fn default_camera() -> Camera {
    Camera {
        eye: glam::Vec3::new(0.0, 0.0, 5.0),
        target: glam::Vec3::ZERO,
        up: glam::Vec3::Y,
        fov_y: 0.8,
        near: 0.1,
        far: 100.0,
    }
}

impl Executor {
    /// What this executor holds on the device.
    pub fn resources(&self) -> ResourceReport {
        self.resources
    }

    /// Work done since it was built.
    pub fn stats(&self) -> FrameStats {
        self.stats
    }

    /// Replaces the content of a logical texture's GPU texture(s) (level 0) with `texels` (row-major RGBA,
    /// `width × height` of the texture), e.g. to feed a pass with data computed elsewhere. Only textures with initial content (never
    /// aliased, never written before they are read) keep it across frames; others are overwritten by their writer.
    pub fn upload(&self, gpu: &Gpu, texture: TextureId, texels: &[[f32; 4]]) -> Result<(), GpuError> {
        // The initial content goes first, so it cannot overwrite these texels later.
        self.write_initial_content(gpu)?;
        let logical = &self.plan.textures[texture.0];
        let expected = logical.size.0 as usize * logical.size.1 as usize;
        if texels.len() != expected {
            return Err(GpuError::Unsupported(format!(
                "texture `{}` is {}×{} ({expected} texels), got {} texels",
                logical.name,
                logical.size.0,
                logical.size.1,
                texels.len()
            )));
        }
        for physical in &logical.physical {
            let level = (0, logical.size);
            upload_texels(gpu, &self.plan.physical[physical.0], &self.textures[physical.0], level, texels, false)?;
        }
        Ok(())
    }

    /// Writes every texture's initial content (`init:`) if no frame, upload or read has yet; the executor is built
    /// without touching the queue (see `build.rs`).
    pub(super) fn write_initial_content(&self, gpu: &Gpu) -> Result<(), GpuError> {
        if self.init_pending.swap(false, std::sync::atomic::Ordering::AcqRel) {
            self::build::upload_init_content(gpu, &self.plan, &self.textures)?;
        }
        Ok(())
    }

    /// Sets the `mouse` built-in for the next frames: pointer position in output pixels while a button is held, and
    /// where the press began, negated once released (Shadertoy's `iMouse`). Headless renders leave it at zero.
    pub fn set_mouse(&mut self, mouse: [f32; 4]) {
        self.mouse = mouse;
    }

    /// The scene's mesh buffers as uploaded, for the next executor of the same scene ([`Executor::with_meshes`]);
    /// `None` when the plan draws no scene.
    pub fn mesh_buffers(&self) -> Option<MeshBuffers> {
        let scene = self.scene.as_ref().filter(|_| self.plan.draws_scene)?;
        Some(MeshBuffers::new(scene, &self.plan.attributes, self.meshes.clone()))
    }

    /// The plan this executor runs.
    pub fn plan(&self) -> &Plan {
        &self.plan
    }

    /// The scene, if the plan draws one.
    pub fn scene(&self) -> Option<&Scene> {
        self.scene.as_ref()
    }

    /// The camera used for the next frame.
    pub fn camera(&self) -> Camera {
        self.camera
    }

    /// Replaces the camera (live orbit).
    pub fn set_camera(&mut self, camera: Camera) {
        self.camera = camera;
    }

    /// Current uniform values, in plan order.
    pub fn uniform_values(&self) -> &[UniformSpec] {
        &self.uniform_values
    }

    /// Sets a uniform's value; takes effect next frame (its buffer is rewritten only because the bytes change).
    pub fn set_uniform(&mut self, name: &str, value: UniformSpec) -> bool {
        match self.plan.uniform_by_name(name) {
            Some(id) => {
                self.uniform_values[id.0] = value;
                true
            }
            None => false,
        }
    }

    /// The texture view holding the output's final version (what live mode blits).
    pub fn output_view(&self) -> &wgpu::TextureView {
        self.views.level(self.plan.output.1, 0)
    }

    /// View of one mip level of a GPU texture (level 0 for a texture without mips).
    pub fn view(&self, physical: PhysicalId, level: u32) -> &wgpu::TextureView {
        self.views.level(physical, level)
    }

    /// Reads the final version of a logical texture back (render at least one frame first).
    pub fn read(&self, gpu: &Gpu, texture: TextureId) -> Result<TextureData, GpuError> {
        self.read_level(gpu, texture, 0)
    }

    /// Reads mip level `level` of the final version of a logical texture back.
    pub fn read_level(&self, gpu: &Gpu, texture: TextureId, level: u32) -> Result<TextureData, GpuError> {
        // The plan refuses a texture whose memory a later texture reused (see `Plan::readable`).
        let physical = self.plan.readable(texture).map_err(|e| GpuError::Unsupported(e.to_string()))?;
        self.read_physical(gpu, physical, level)
    }

    /// Reads the output back (at the level the plan shows, see `CompileOptions::showing`).
    pub fn read_output(&self, gpu: &Gpu) -> Result<TextureData, GpuError> {
        self.read_physical(gpu, self.plan.output.1, self.plan.output_level)
    }

    /// Reads mip level `level` of a GPU texture back.
    pub fn read_physical(&self, gpu: &Gpu, physical: PhysicalId, level: u32) -> Result<TextureData, GpuError> {
        Ok(self.read_physical_bytes(gpu, physical, level)?.decode())
    }

    /// [`Executor::read_level`] as the bytes the texture stores (nothing lost: u32 above 2^24, f16 bit patterns).
    pub fn read_level_bytes(&self, gpu: &Gpu, texture: TextureId, level: u32) -> Result<TexelBytes, GpuError> {
        let physical = self.plan.readable(texture).map_err(|e| GpuError::Unsupported(e.to_string()))?;
        self.read_physical_bytes(gpu, physical, level)
    }

    /// [`Executor::read_output`] as the bytes the texture stores.
    pub fn read_output_bytes(&self, gpu: &Gpu) -> Result<TexelBytes, GpuError> {
        self.read_physical_bytes(gpu, self.plan.output.1, self.plan.output_level)
    }

    /// Reads mip level `level` of a GPU texture back as the bytes it stores.
    pub fn read_physical_bytes(&self, gpu: &Gpu, physical: PhysicalId, level: u32) -> Result<TexelBytes, GpuError> {
        self.write_initial_content(gpu)?;
        let p = &self.plan.physical[physical.0];
        if level >= p.mip_levels.max(1) {
            return Err(GpuError::Unsupported(format!(
                "texture `{}` has {} mip level(s); level {level} does not exist",
                p.label, p.mip_levels
            )));
        }
        read_texture_bytes(gpu, &self.textures[physical.0], p.format, (level, level_size(p.size, level)), &p.label)
    }
}
