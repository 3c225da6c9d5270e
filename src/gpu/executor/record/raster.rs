//! Recording a scene or fullscreen pass: every iteration one render pass, its colour and depth attachments, and for a
//! scene pass every object drawn with its copy of the per-object blocks.

use super::super::objects::{Executor, GpuPass, MAX_DYNAMIC_BLOCKS, copy_index};
use crate::graph::{Attribute, PlannedPassKind};

/// wgpu's limit on colour attachments of a render pass.
const MAX_COLOR_TARGETS: usize = 8;

impl Executor {
    /// Records every iteration of render pass `p` (timestamps into ring slot `slot`, if any).
    pub(in crate::gpu::executor) fn record_render_pass(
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
                let (view, depth_slice) = self.views.target(*w, targets.level, targets.layer);
                *slot = Some(wgpu::RenderPassColorAttachment {
                    view,
                    depth_slice,
                    resolve_target: None,
                    ops: wgpu::Operations { load, store: wgpu::StoreOp::Store },
                });
            }
            let depth_stencil_attachment = match &pass.kind {
                PlannedPassKind::Scene { depth: Some(d), .. } => Some(wgpu::RenderPassDepthStencilAttachment {
                    view: self.views.target(*d, 0, targets.layer).0,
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
                PlannedPassKind::Scene { .. } => self.draw_scene(&mut render_pass, gpu_pass, p, set, iteration),
                PlannedPassKind::Compute { .. } => {}
            }
        }
    }

    /// Draws every object of the scene the pass draws (its `objects`, or all), each with its copy of the
    /// per-object blocks and all its instances.
    fn draw_scene(&self, render_pass: &mut wgpu::RenderPass, gpu_pass: &GpuPass, p: usize, set: usize, iteration: u32) {
        let Some(scene) = &self.scene else { return };
        let subset = match &self.plan.passes[p].kind {
            PlannedPassKind::Scene { objects: Some(subset), .. } => Some(subset),
            _ => None,
        };
        let objects = self.object_count();
        for (o, object) in scene.objects.iter().enumerate() {
            if subset.is_some_and(|s| !s.contains(&object.source)) {
                continue;
            }
            bind(render_pass, gpu_pass, set, o as u64, iteration, objects);
            let mesh = &self.meshes[object.mesh.0];
            for (slot, attribute) in gpu_pass.attributes.iter().enumerate() {
                let buffer = match attribute {
                    Attribute::Instance => self.instances.get(o),
                    _ => mesh.vertex_buffers.get(attribute),
                };
                if let Some(buffer) = buffer {
                    render_pass.set_vertex_buffer(slot as u32, buffer.slice(..));
                }
            }
            render_pass.set_index_buffer(mesh.index_buffer.slice(..), wgpu::IndexFormat::Uint32);
            render_pass.draw_indexed(0..mesh.index_count, 0, 0..object.copies());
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
