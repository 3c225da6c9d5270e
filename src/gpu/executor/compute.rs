//! Compute passes on the device: the storage-texture layout and bind-group entries, the compute pipeline, and the
//! recording of a frame's dispatches. Every iteration of a pass is one dispatch inside a single compute pass (wgpu
//! makes each dispatch its own usage scope, so iteration `i + 1` sees what `i` stored), timed as one pass.

use std::collections::BTreeMap;

use super::super::context::GpuError;
use super::super::formats::wgpu_format;
use super::Executor;
use super::frame::{MAX_DYNAMIC_BLOCKS, copy_index};
use super::pass::{GpuPass, Shared, entry_name};
use super::views::TextureViews;
use crate::graph::{IterationTargets, PlannedPass, PlannedPassKind, StorageBindingPlan};
use crate::shader::StorageAccess;

/// Adds a layout entry per storage binding to the entries of its group.
pub(super) fn storage_layout_entries(
    storage: &[StorageBindingPlan],
    entries: &mut BTreeMap<u32, Vec<wgpu::BindGroupLayoutEntry>>,
) {
    for s in storage {
        let access = match s.access {
            StorageAccess::Read => wgpu::StorageTextureAccess::ReadOnly,
            StorageAccess::Write => wgpu::StorageTextureAccess::WriteOnly,
            StorageAccess::ReadWrite => wgpu::StorageTextureAccess::ReadWrite,
        };
        entries.entry(s.slot.group).or_default().push(wgpu::BindGroupLayoutEntry {
            binding: s.slot.binding,
            visibility: wgpu::ShaderStages::COMPUTE,
            ty: wgpu::BindingType::StorageTexture {
                access,
                format: wgpu_format(s.format),
                view_dimension: wgpu::TextureViewDimension::D2,
            },
            count: None,
        });
    }
}

/// Adds the bind-group entries of group `group`'s storage bindings: binding `i` gets the view of one iteration's
/// `storage[i]` at `storage_levels[i]`.
pub(super) fn storage_group_entries<'a>(
    storage: &[StorageBindingPlan],
    group: u32,
    targets: &IterationTargets,
    views: &'a TextureViews,
    entries: &mut Vec<wgpu::BindGroupEntry<'a>>,
) {
    let bound = targets.storage.iter().zip(&targets.storage_levels);
    for (s, (p, level)) in storage.iter().zip(bound).filter(|(s, _)| s.slot.group == group) {
        entries.push(wgpu::BindGroupEntry {
            binding: s.slot.binding,
            resource: wgpu::BindingResource::TextureView(views.level(*p, *level)),
        });
    }
}

/// The compute pipeline of a compute pass (its shader's one `@compute` entry point).
pub(super) fn compute_pipeline(
    shared: &Shared,
    pass: &PlannedPass,
    module: &wgpu::ShaderModule,
    layout: &wgpu::PipelineLayout,
) -> Result<wgpu::ComputePipeline, GpuError> {
    let entry = entry_name(pass, naga::ShaderStage::Compute);
    shared.gpu.scoped(&format!("compute pipeline of pass `{}`", pass.name), |d| {
        d.create_compute_pipeline(&wgpu::ComputePipelineDescriptor {
            label: Some(&pass.name),
            layout: Some(layout),
            module,
            entry_point: Some(&entry),
            compilation_options: Default::default(),
            cache: None,
        })
    })
}

impl Executor {
    /// Records every iteration of compute pass `p` as one dispatch each, in one compute pass (timestamps into ring
    /// slot `slot`, if any).
    pub(super) fn record_compute_pass(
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
