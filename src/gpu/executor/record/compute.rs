//! Recording a compute pass: every iteration is one dispatch inside a single compute pass (wgpu makes each dispatch
//! its own usage scope, so iteration `i + 1` sees what `i` stored), timed as one pass.

use super::super::objects::{Executor, GpuPass, MAX_DYNAMIC_BLOCKS, copy_index};
use crate::graph::PlannedPassKind;

impl Executor {
    /// Records every iteration of compute pass `p` as one dispatch each, in one compute pass (timestamps into ring
    /// slot `slot`, if any).
    pub(in crate::gpu::executor) fn record_compute_pass(
        &self,
        encoder: &mut wgpu::CommandEncoder,
        p: usize,
        pipeline: &wgpu::ComputePipeline,
        slot: Option<usize>,
    ) {
        let pass = &self.plan.passes[p];
        let PlannedPassKind::Compute { groups, .. } = &pass.kind else { return };
        let gpu_pass = &self.passes[p];
        let timestamp_writes = match (&self.timer, slot) {
            (Some(timer), Some(slot)) => Some(timer.compute_writes(slot, p)),
            _ => None,
        };
        let mut compute_pass =
            encoder.begin_compute_pass(&wgpu::ComputePassDescriptor { label: Some(&pass.name), timestamp_writes });
        compute_pass.set_pipeline(pipeline);
        let objects = self.object_count();
        for iteration in 0..pass.repeat {
            if pass.repeat > 1 {
                compute_pass.push_debug_group(&self.labels[p][iteration as usize]);
            }
            let set = iteration as usize % gpu_pass.bind_groups.len().max(1);
            bind(&mut compute_pass, gpu_pass, set, iteration, objects);
            let [x, y, z] = groups[iteration as usize % groups.len().max(1)];
            compute_pass.dispatch_workgroups(x, y, z);
            if pass.repeat > 1 {
                compute_pass.pop_debug_group();
            }
        }
    }
}

/// Sets the pass's bind groups of `set` with the dynamic offsets of `iteration`'s block copies (a compute pass has
/// no per-object copies), on the stack.
fn bind(compute_pass: &mut wgpu::ComputePass, gpu_pass: &GpuPass, set: usize, iteration: u32, objects: u64) {
    for group in &gpu_pass.bind_groups[set] {
        let mut offsets = [0u32; MAX_DYNAMIC_BLOCKS];
        for (offset, b) in offsets.iter_mut().zip(&group.blocks) {
            let block = &gpu_pass.blocks[*b];
            *offset = (block.stride * copy_index(block, 0, iteration, objects)) as u32;
        }
        compute_pass.set_bind_group(
            group.group,
            &group.bind_group,
            &offsets[..group.blocks.len().min(MAX_DYNAMIC_BLOCKS)],
        );
    }
}
