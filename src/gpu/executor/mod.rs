//! Runs a [`Plan`] on a device. `objects` holds the executor's GPU objects; `build/` makes them once per plan
//! (textures, samplers, meshes, storage buffers, then each pass by kind: `raster`, `compute`); `record/` records a
//! frame with them, one submit, again by pass kind; `timing` is its side of the timestamp ring, `capture` the
//! mid-frame copies; reading textures and buffers back is here.

mod build;
mod capture;
mod meshes;
mod objects;
mod record;
mod timing;
mod views;

pub use self::meshes::MeshBuffers;
pub use self::objects::{CaptureId, Executor, FULLSCREEN_VS, FrameStats, MAX_FRAMES_IN_FLIGHT, ResourceReport};
use super::context::{Gpu, GpuError};
use super::readback::{TexelBytes, TextureData, read_layer_bytes};
use crate::graph::{BufferId, PhysicalId, Plan, TextureId, level_size};
use crate::scene::{Camera, Scene};
use crate::spec::UniformSpec;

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
    /// `width × height` of the texture, times its layers, layer after layer), e.g. to feed a pass with data computed elsewhere. Only textures with initial content (never
    /// aliased, never written before they are read) keep it across frames; others are overwritten by their writer.
    pub fn upload(&self, gpu: &Gpu, texture: TextureId, texels: &[[f32; 4]]) -> Result<(), GpuError> {
        // The initial content goes first, so it cannot overwrite these texels later.
        self.write_initial_content(gpu)?;
        let logical = &self.plan.textures[texture.0];
        let layers = crate::graph::dimension::layers(logical.dimension) as usize;
        let expected = logical.size.0 as usize * logical.size.1 as usize * layers;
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
            build::upload_texels(
                gpu,
                &self.plan.physical[physical.0],
                &self.textures[physical.0],
                level,
                texels,
                false,
            )?;
        }
        Ok(())
    }

    /// Writes every texture's initial content (`init:`) if no frame, upload or read has yet; the executor is built
    /// without touching the queue (see `build/mod.rs`).
    pub(in crate::gpu::executor) fn write_initial_content(&self, gpu: &Gpu) -> Result<(), GpuError> {
        if self.init_pending.swap(false, std::sync::atomic::Ordering::AcqRel) {
            build::upload_init_content(gpu, &self.plan, &self.textures)?;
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
        self.read_physical_layer_bytes(gpu, physical, level, 0)
    }

    /// [`Executor::read_level_bytes`] of one layer (array layer, cube face or 3D slice).
    pub fn read_layer_bytes(
        &self,
        gpu: &Gpu,
        texture: TextureId,
        level: u32,
        layer: u32,
    ) -> Result<TexelBytes, GpuError> {
        let physical = self.plan.readable(texture).map_err(|e| GpuError::Unsupported(e.to_string()))?;
        self.read_physical_layer_bytes(gpu, physical, level, layer)
    }

    /// Reads layer `layer` of mip level `level` of a GPU texture back as the bytes it stores.
    pub fn read_physical_layer_bytes(
        &self,
        gpu: &Gpu,
        physical: PhysicalId,
        level: u32,
        layer: u32,
    ) -> Result<TexelBytes, GpuError> {
        self.write_initial_content(gpu)?;
        let p = &self.plan.physical[physical.0];
        let layers = crate::graph::dimension::layers(p.dimension);
        if level >= p.mip_levels.max(1) || layer >= layers {
            return Err(GpuError::Unsupported(format!(
                "texture `{}` has {} mip level(s) and {layers} layer(s); level {level}, layer {layer} does not exist",
                p.label, p.mip_levels
            )));
        }
        let level = (level, level_size(p.size, level));
        read_layer_bytes(gpu, &self.textures[physical.0], p.format, level, layer, &p.label)
    }

    /// Reads a storage buffer back as 32-bit little-endian words (`length × element bytes / 4` of them), as the last
    /// frame left it. Blocks until the GPU is done.
    pub fn read_buffer(&self, gpu: &Gpu, buffer: BufferId) -> Result<Vec<u32>, GpuError> {
        let planned = self.plan.buffers.get(buffer.0).ok_or_else(|| GpuError::Unsupported("no such buffer".into()))?;
        let Some(Some(source)) = self.buffers.get(buffer.0) else {
            return Err(GpuError::Unsupported(format!("buffer `{}` is bound by no surviving pass", planned.name)));
        };
        let bytes = super::readback::read_buffer(gpu, source, &planned.name)?;
        Ok(bytes.chunks_exact(4).map(|w| u32::from_le_bytes([w[0], w[1], w[2], w[3]])).collect())
    }

    /// [`Executor::read_buffer`] with the name and element type the file declares (what `output::save_buffer` takes).
    pub fn read_buffer_data(&self, gpu: &Gpu, buffer: BufferId) -> Result<crate::texture_data::BufferData, GpuError> {
        let words = self.read_buffer(gpu, buffer)?;
        let planned = &self.plan.buffers[buffer.0];
        Ok(crate::texture_data::BufferData { name: planned.name.clone(), element: planned.spec.element, words })
    }
}
