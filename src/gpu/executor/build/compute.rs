//! A compute pass's own objects: the storage-texture layout and bind-group entries, and the compute pipeline (its
//! shader's one `@compute` entry point).

use std::collections::BTreeMap;

use super::super::objects::{Shared, entry_name};
use super::super::views::TextureViews;
use crate::gpu::context::GpuError;
use crate::gpu::formats::wgpu_format;
use crate::graph::{IterationTargets, PlannedPass, StorageBindingPlan};
use crate::shader::StorageAccess;

/// Adds a layout entry per storage binding to the entries of its group.
pub(in crate::gpu::executor) fn storage_layout_entries(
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
pub(in crate::gpu::executor) fn storage_group_entries<'a>(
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
pub(in crate::gpu::executor) fn compute_pipeline(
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
