//! One frame: changed uniforms written, every pass recorded into one command encoder, one submit. At most
//! [`MAX_FRAMES_IN_FLIGHT`] frames are queued on the device. A frame creates no GPU object and formats no string.
//! Each pass is recorded by its kind: `raster` (scene and fullscreen passes), `compute`.

use std::time::Instant;

mod compute;
mod raster;

use super::objects::{Executor, GpuBlock, GpuPipeline, MAX_FRAMES_IN_FLIGHT, copy_index};
use crate::gpu::context::{Gpu, GpuError};
use crate::gpu::timings::{FrameTimings, Pending, TimingMode};
use crate::gpu::uniforms::{CopyValues, FrameValues, fill_block};
use crate::graph::{PlannedPass, level_size};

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
        gpu.check_lost()?;
        self.throttle(gpu)?;
        self.write_initial_content(gpu)?;
        let slot = self.timing_slot(gpu, mode)?;
        let cpu_fallback = mode == TimingMode::Wait && self.timer.is_none();
        let encode_started = Instant::now();
        let frame_values = FrameValues {
            time: self.time,
            time_delta: self.time_delta,
            frame: self.frame,
            date: self.date.unwrap_or([2000.0, 0.0, 1.0, self.time]),
            output_size: self.plan.output_size,
            camera: self.camera,
            aspect: None,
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

    /// Zeroes every non-persistent storage buffer, first thing in a frame.
    pub(super) fn clear_buffers(&self, encoder: &mut wgpu::CommandEncoder) {
        for (buffer, planned) in self.buffers.iter().zip(&self.plan.buffers) {
            if let Some(buffer) = buffer
                && !planned.spec.persistent
            {
                encoder.clear_buffer(buffer, 0, None);
            }
        }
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
    // A pass with a named camera sees that camera, projected at its own targets' aspect.
    let named = pass.camera.and_then(|c| scene.and_then(|s| s.cameras.get(c)));
    let own;
    let frame = match named {
        Some((_, camera)) => {
            let aspect = pass.target_size.0 as f32 / pass.target_size.1.max(1) as f32;
            own = FrameValues { camera: *camera, aspect: Some(aspect), ..*frame };
            &own
        }
        None => frame,
    };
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
            let copy = CopyValues {
                target_size: targets.size,
                iteration,
                level: targets.level,
                layer: targets.layer,
                object: scene_object,
            };
            let start = (block.stride * copy_index(block, object, iteration, objects)) as usize;
            fill_block(plan_block, uniforms, frame, &copy, &mut bytes[start..start + plan_block.size as usize]);
        }
    }
}
