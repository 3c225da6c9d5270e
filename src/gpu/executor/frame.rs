//! One frame: changed uniforms written, every pass recorded into one command encoder, one submit. At most
//! [`MAX_FRAMES_IN_FLIGHT`] frames are queued on the device. A frame creates no GPU object and formats no string.

use std::time::Instant;

use super::super::context::{Gpu, GpuError};
use super::super::timings::{FrameTimings, Pending, TimingMode};
use super::super::uniforms::{CopyValues, FrameValues, fill_block};
use super::pass::{GpuBlock, GpuPass, GpuPipeline};
use super::{Executor, MAX_FRAMES_IN_FLIGHT};
use crate::graph::{PlannedPass, PlannedPassKind, level_size};

/// wgpu's limit on colour attachments of a render pass.
const MAX_COLOR_TARGETS: usize = 8;

/// wgpu's default limit on dynamic uniform buffers per pipeline layout.
pub(super) const MAX_DYNAMIC_BLOCKS: usize = 8;

impl Executor {
    /// Runs one frame. With `timed`, waits for the GPU and returns this frame's per-pass times
    /// ([`TimingMode::Wait`]); without, [`TimingMode::Off`].
    pub fn render(&mut self, gpu: &Gpu, timed: bool) -> Result<Option<FrameTimings>, GpuError> {
        self.render_frame(gpu, if timed { TimingMode::Wait } else { TimingMode::Off })
    }

    /// Runs one frame: writes changed uniforms, records every pass into one command buffer and submits it once.
    /// With [`TimingMode::Async`] it returns `None` at once and the frame's figures come later from
    /// [`Executor::poll_timings`]; with [`TimingMode::Wait`] it returns them. Whatever the mode, the CPU runs at most
    /// [`MAX_FRAMES_IN_FLIGHT`] frames ahead of the GPU: before submitting a frame it waits for the one that many
    /// frames back (a no-op while the GPU keeps up), so work queued on the device stays bounded.
    pub fn render_frame(&mut self, gpu: &Gpu, mode: TimingMode) -> Result<Option<FrameTimings>, GpuError> {
        self.throttle(gpu)?;
        self.write_initial_content(gpu)?;
        let slot = self.timing_slot(gpu, mode)?;
        let cpu_fallback = mode == TimingMode::Wait && self.timer.is_none();
        let encode_started = Instant::now();
        let frame_values = FrameValues {
            time: self.time,
            frame: self.frame,
            output_size: self.plan.output_size,
            camera: self.camera,
            towards_light: self.scene.as_ref().map_or(glam::Vec3::Y, |s| s.towards_light),
            light_color: self.scene.as_ref().map_or(glam::Vec3::ONE, |s| s.light_color),
            light: self.scene.as_ref().map_or(crate::scene::LightCamera::IDENTITY, |s| s.light),
            mouse: self.mouse,
        };
        self.write_uniforms(gpu, &frame_values);
        let mut cpu_times = Vec::new();
        let scope = gpu.device.push_error_scope(wgpu::ErrorFilter::Validation);
        let mut encoder = gpu.device.create_command_encoder(&wgpu::CommandEncoderDescriptor { label: Some("frame") });
        self.clear_buffers(&mut encoder);
        for p in 0..self.plan.passes.len() {
            let started = Instant::now();
            match &self.passes[p].pipeline {
                GpuPipeline::Render(pipeline) => self.record_render_pass(&mut encoder, p, pipeline, slot),
                GpuPipeline::Compute(pipeline) => self.record_compute_pass(&mut encoder, p, pipeline, slot),
            }
            self.record_captures(&mut encoder, p);
            if cpu_fallback {
                // Without timestamps, time each pass by submitting it alone and waiting.
                let finished = std::mem::replace(
                    &mut encoder,
                    gpu.device.create_command_encoder(&wgpu::CommandEncoderDescriptor { label: Some("frame") }),
                );
                gpu.queue.submit([finished.finish()]);
                let _ = gpu.device.poll(wgpu::PollType::wait_indefinitely());
                cpu_times.push(started.elapsed().as_secs_f64() * 1e3);
            }
        }
        self.record_frame_end(&mut encoder, slot);
        let submission = gpu.queue.submit([encoder.finish()]);
        let cpu_encode_ms = encode_started.elapsed().as_secs_f64() * 1e3;
        if let Some(error) = pollster::block_on(scope.pop()) {
            return Err(self
                .blame_pass(gpu)
                .unwrap_or(GpuError::Validation { what: "a frame".into(), reason: error.to_string() }));
        }
        let frame = self.stats.frames;
        self.frame = self.frame.wrapping_add(1);
        self.stats.frames += 1;
        self.in_flight.push_back(submission.clone());
        if let (Some(timer), Some(slot)) = (&mut self.timer, slot) {
            timer.submitted(slot, Pending { frame, cpu_encode_ms }, submission);
        }
        match mode {
            TimingMode::Wait if slot.is_some() => self.wait_for(gpu, frame).map(Some),
            TimingMode::Wait if cpu_fallback => Ok(Some(self.cpu_fallback_timings(frame, cpu_times, cpu_encode_ms))),
            _ => Ok(None),
        }
    }

    /// After a frame failed validation: records each pass alone, in its own error scope, and names the first that
    /// wgpu rejects (`None` when none does alone). Runs only on that error path, so a frame stays free of strings.
    fn blame_pass(&self, gpu: &Gpu) -> Option<GpuError> {
        for p in 0..self.plan.passes.len() {
            let scope = gpu.device.push_error_scope(wgpu::ErrorFilter::Validation);
            let mut encoder =
                gpu.device.create_command_encoder(&wgpu::CommandEncoderDescriptor { label: Some("blame") });
            match &self.passes[p].pipeline {
                GpuPipeline::Render(pipeline) => self.record_render_pass(&mut encoder, p, pipeline, None),
                GpuPipeline::Compute(pipeline) => self.record_compute_pass(&mut encoder, p, pipeline, None),
            }
            gpu.queue.submit([encoder.finish()]);
            if let Some(error) = pollster::block_on(scope.pop()) {
                let pass = &self.plan.passes[p];
                return Some(GpuError::Pass {
                    pass: pass.name.clone(),
                    shader: pass.shader.path.display().to_string(),
                    reason: error.to_string(),
                });
            }
        }
        None
    }

    /// Waits until the frame [`MAX_FRAMES_IN_FLIGHT`] frames back is done, if that many are queued.
    fn throttle(&mut self, gpu: &Gpu) -> Result<(), GpuError> {
        while self.in_flight.len() >= MAX_FRAMES_IN_FLIGHT {
            let Some(oldest) = self.in_flight.pop_front() else { break };
            gpu.device
                .poll(wgpu::PollType::Wait { submission_index: Some(oldest), timeout: None })
                .map_err(|e| GpuError::Validation { what: "a frame".into(), reason: e.to_string() })?;
        }
        Ok(())
    }

    /// Records every iteration of render pass `p` (timestamps into ring slot `slot`, if any).
    fn record_render_pass(
        &self,
        encoder: &mut wgpu::CommandEncoder,
        p: usize,
        pipeline: &wgpu::RenderPipeline,
        slot: Option<usize>,
    ) {
        let pass = &self.plan.passes[p];
        let gpu_pass = &self.passes[p];
        let objects = self.object_count();
        for iteration in 0..pass.repeat {
            let first = iteration == 0;
            let last = iteration + 1 == pass.repeat;
            let timestamp_writes = match (&self.timer, slot) {
                (Some(timer), Some(slot)) => timer.writes(slot, p, first, last),
                _ => None,
            };
            let targets = pass.iteration(iteration);
            // On the stack: wgpu allows at most 8 colour attachments (the compiler checks the count).
            let mut attachments: [Option<wgpu::RenderPassColorAttachment>; MAX_COLOR_TARGETS] = Default::default();
            for ((slot, w), clear) in attachments.iter_mut().zip(&targets.writes).zip(&pass.clears) {
                let load = match clear {
                    Some([r, g, b, a]) => wgpu::LoadOp::Clear(wgpu::Color { r: *r, g: *g, b: *b, a: *a }),
                    None => wgpu::LoadOp::Load,
                };
                *slot = Some(wgpu::RenderPassColorAttachment {
                    view: self.views.level(*w, targets.level),
                    depth_slice: None,
                    resolve_target: None,
                    ops: wgpu::Operations { load, store: wgpu::StoreOp::Store },
                });
            }
            let depth_stencil_attachment = match &pass.kind {
                PlannedPassKind::Scene { depth: Some(d), .. } => Some(wgpu::RenderPassDepthStencilAttachment {
                    view: self.views.level(*d, 0),
                    depth_ops: Some(wgpu::Operations { load: wgpu::LoadOp::Clear(0.0), store: wgpu::StoreOp::Store }),
                    stencil_ops: None,
                }),
                _ => None,
            };
            let mut render_pass = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
                label: Some(&self.labels[p][iteration as usize]),
                color_attachments: &attachments[..targets.writes.len().min(MAX_COLOR_TARGETS)],
                depth_stencil_attachment,
                timestamp_writes,
                occlusion_query_set: None,
                multiview_mask: None,
            });
            render_pass.set_pipeline(pipeline);
            let set = iteration as usize % gpu_pass.bind_groups.len().max(1);
            match &pass.kind {
                PlannedPassKind::Fullscreen => {
                    bind(&mut render_pass, gpu_pass, set, 0, iteration, objects);
                    render_pass.draw(0..3, 0..1);
                }
                PlannedPassKind::Scene { .. } => self.draw_scene(&mut render_pass, gpu_pass, set, iteration),
                PlannedPassKind::Compute { .. } => {}
            }
        }
    }

    /// Draws every object of the scene with its copy of the per-object blocks.
    fn draw_scene(&self, render_pass: &mut wgpu::RenderPass, gpu_pass: &GpuPass, set: usize, iteration: u32) {
        let Some(scene) = &self.scene else { return };
        let objects = self.object_count();
        for (o, object) in scene.objects.iter().enumerate() {
            bind(render_pass, gpu_pass, set, o as u64, iteration, objects);
            let mesh = &self.meshes[object.mesh.0];
            for (slot, attribute) in gpu_pass.attributes.iter().enumerate() {
                if let Some(buffer) = mesh.vertex_buffers.get(attribute) {
                    render_pass.set_vertex_buffer(slot as u32, buffer.slice(..));
                }
            }
            render_pass.set_index_buffer(mesh.index_buffer.slice(..), wgpu::IndexFormat::Uint32);
            render_pass.draw_indexed(0..mesh.index_count, 0, 0..1);
        }
    }

    /// The frame-end copies of persistent textures, and the resolve of this frame's timestamps.
    fn record_frame_end(&self, encoder: &mut wgpu::CommandEncoder, slot: Option<usize>) {
        for copy in &self.plan.frame_end_copies {
            let physical = &self.plan.physical[copy.from.0];
            for level in 0..physical.mip_levels.max(1) {
                let (width, height) = level_size(physical.size, level);
                let at = |texture| wgpu::TexelCopyTextureInfo {
                    texture,
                    mip_level: level,
                    origin: wgpu::Origin3d::ZERO,
                    aspect: wgpu::TextureAspect::All,
                };
                encoder.copy_texture_to_texture(
                    at(&self.textures[copy.from.0]),
                    at(&self.textures[copy.to.0]),
                    wgpu::Extent3d { width, height, depth_or_array_layers: 1 },
                );
            }
        }
        if let (Some(timer), Some(slot)) = (&self.timer, slot) {
            timer.resolve(slot, encoder);
        }
    }

    pub(super) fn object_count(&self) -> u64 {
        self.scene.as_ref().map_or(1, |s| s.objects.len().max(1)) as u64
    }

    /// Fills every block's bytes for this frame and writes those that changed.
    fn write_uniforms(&mut self, gpu: &Gpu, frame: &FrameValues) {
        let objects = self.object_count();
        for (p, pass) in self.plan.passes.iter().enumerate() {
            for block in &mut self.passes[p].blocks {
                let mut bytes = std::mem::take(&mut block.scratch);
                fill_copies(pass, block, &self.uniform_values, self.scene.as_ref(), frame, objects, &mut bytes);
                // Only changed bytes reach the queue: a static frame writes nothing.
                if bytes != block.last_written {
                    gpu.queue.write_buffer(&block.buffer, 0, &bytes);
                    self.stats.uniform_writes += 1;
                    self.stats.uniform_bytes_written += bytes.len() as u64;
                    std::mem::swap(&mut block.last_written, &mut bytes);
                }
                block.scratch = bytes;
            }
        }
    }
}

/// Sets the pass's bind groups of `set` with the dynamic offsets of `object`'s and `iteration`'s block copies, on
/// the stack (wgpu's default limit is 8 dynamic buffers per pipeline layout; a layout over it was refused when the
/// pass was built).
fn bind(render_pass: &mut wgpu::RenderPass, gpu_pass: &GpuPass, set: usize, object: u64, iteration: u32, objects: u64) {
    for group in &gpu_pass.bind_groups[set] {
        let mut offsets = [0u32; MAX_DYNAMIC_BLOCKS];
        for (offset, b) in offsets.iter_mut().zip(&group.blocks) {
            let block = &gpu_pass.blocks[*b];
            *offset = (block.stride * copy_index(block, object, iteration, objects)) as u32;
        }
        let bind_group = group.per_object.get(object as usize).unwrap_or(&group.bind_group);
        render_pass.set_bind_group(group.group, bind_group, &offsets[..group.blocks.len().min(MAX_DYNAMIC_BLOCKS)]);
    }
}

/// Every copy of one block (per object, per iteration) into `bytes`, at its stride.
fn fill_copies(
    pass: &PlannedPass,
    block: &GpuBlock,
    uniforms: &[crate::spec::UniformSpec],
    scene: Option<&crate::scene::Scene>,
    frame: &FrameValues,
    objects: u64,
    bytes: &mut Vec<u8>,
) {
    let plan_block = &pass.uniforms[block.plan_index];
    let object_copies = if block.per_object { objects } else { 1 };
    let iteration_copies = if block.per_iteration { u64::from(pass.repeat) } else { 1 };
    bytes.clear();
    bytes.resize((block.stride * object_copies * iteration_copies) as usize, 0);
    for object in 0..object_copies {
        for iteration in 0..iteration_copies as u32 {
            let scene_object = if block.per_object {
                scene.and_then(|s| s.objects.get(object as usize)).map(|o| (object as u32, o))
            } else {
                None
            };
            let targets = pass.iteration(iteration);
            let copy = CopyValues { target_size: targets.size, iteration, level: targets.level, object: scene_object };
            let start = (block.stride * copy_index(block, object, iteration, objects)) as usize;
            fill_block(plan_block, uniforms, frame, &copy, &mut bytes[start..start + plan_block.size as usize]);
        }
    }
}

/// Which copy of `block` an object and iteration use (iteration-major).
pub(super) fn copy_index(block: &GpuBlock, object: u64, iteration: u32, objects: u64) -> u64 {
    let object_part = if block.per_object { object.min(objects.saturating_sub(1)) } else { 0 };
    let iteration_part = if block.per_iteration { u64::from(iteration) } else { 0 };
    let object_copies = if block.per_object { objects } else { 1 };
    iteration_part * object_copies + object_part
}
