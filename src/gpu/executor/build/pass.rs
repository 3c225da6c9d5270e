//! Building one pass on the device: its uniform buffers, bind group layouts, pipeline and bind groups (one set per
//! ping-pong parity). Every object is made inside an error scope and labelled with the pass's name.
//!
//! A pass kind decides its pipeline ([`GpuPipeline`]: `raster.rs` for scene and fullscreen passes, `compute.rs`
//! for compute passes, with their storage bindings) and how a frame records it (`record/`); layouts, uniform blocks
//! and bind groups are shared by every kind and built here.

use std::collections::{BTreeMap, HashMap};
use std::num::NonZeroU64;

use super::super::objects::{GpuBindGroup, GpuBlock, GpuPass, GpuPipeline, Shared};
use super::raster::{PipelineDescription, render_pipeline};
use crate::gpu::context::{Gpu, GpuError};
use crate::gpu::pipeline_cache::{CachedKind, CachedPipeline};
use crate::graph::{Builtin, FieldSource, PlannedPass, PlannedPassKind};
use crate::shader::TextureKind;

/// Builds `pass`. Its pipeline comes from the device's cache when the same description was built before (see
/// `gpu::pipeline_cache`); otherwise `modules` gives the shader module and the pipeline is compiled and kept.
pub(super) fn build_pass(
    shared: &Shared,
    pass: &PlannedPass,
    modules: &mut ShaderModules,
) -> Result<GpuPass, GpuError> {
    let blocks = uniform_blocks(shared, pass)?;
    let entries = layout_entries(pass, shared.binding.ty);
    let description = PipelineDescription::of(shared, pass);
    let key = pipeline_key(shared.gpu, pass, &entries, &description);
    let cache = &shared.gpu.pipelines;
    let cached = match cache.get(&key) {
        Some(cached) => cached,
        None => {
            let module = modules.get(shared.gpu, pass)?;
            let layouts = bind_group_layouts(shared.gpu, pass, entries)?;
            let layout = pipeline_layout(shared.gpu, pass, &layouts)?;
            let pipeline = match &description {
                PipelineDescription::Render(render) => {
                    CachedKind::Render(render_pipeline(shared, pass, render, &module, &layout)?)
                }
                PipelineDescription::Compute => {
                    CachedKind::Compute(super::compute::compute_pipeline(shared, pass, &module, &layout)?)
                }
            };
            let cached = CachedPipeline { pipeline, layouts };
            cache.insert(key, cached.clone());
            cached
        }
    };
    let pipeline = match cached.pipeline {
        CachedKind::Render(pipeline) => GpuPipeline::Render(pipeline),
        CachedKind::Compute(pipeline) => GpuPipeline::Compute(pipeline),
    };
    let bind_groups = bind_groups(shared, pass, &cached.layouts, &blocks)?;
    let attributes = match &description {
        PipelineDescription::Render(render) => render.vertex_attributes.iter().map(|(a, _)| *a).collect(),
        PipelineDescription::Compute => Vec::new(),
    };
    Ok(GpuPass { pipeline, blocks, bind_groups, attributes })
}

/// Everything that decides a pass's pipeline, written out: equal keys build equal pipelines.
fn pipeline_key(
    gpu: &Gpu,
    pass: &PlannedPass,
    entries: &BTreeMap<u32, Vec<wgpu::BindGroupLayoutEntry>>,
    description: &PipelineDescription,
) -> String {
    format!(
        "{}\0storage uniforms {}\0{}\0{:?}\0{:?}",
        pass.name, gpu.storage_uniforms, pass.shader.source.text, entries, description
    )
}

/// The pipeline layout over `layouts`, with an empty layout in any group index the shader skips.
fn pipeline_layout(
    gpu: &Gpu,
    pass: &PlannedPass,
    layouts: &BTreeMap<u32, wgpu::BindGroupLayout>,
) -> Result<wgpu::PipelineLayout, GpuError> {
    let empty = gpu.scoped(&format!("empty bind group layout of pass `{}`", pass.name), |d| {
        d.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some(&format!("{} empty group", pass.name)),
            entries: &[],
        })
    })?;
    let layout_refs: Vec<Option<&wgpu::BindGroupLayout>> = match layouts.keys().copied().max() {
        Some(max) => (0..=max).map(|g| Some(layouts.get(&g).unwrap_or(&empty))).collect(),
        None => Vec::new(),
    };
    gpu.scoped(&format!("pipeline layout of pass `{}`", pass.name), |d| {
        d.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
            label: Some(&pass.name),
            bind_group_layouts: &layout_refs,
            immediate_size: 0,
        })
    })
}

/// One buffer per uniform block, sized for its copies (per object of the scene, per iteration when it reads
/// `iteration` in a repeated pass).
fn uniform_blocks(shared: &Shared, pass: &PlannedPass) -> Result<Vec<GpuBlock>, GpuError> {
    let align = shared.binding.align;
    let mut blocks = Vec::with_capacity(pass.uniforms.len());
    for (index, block) in pass.uniforms.iter().enumerate() {
        // A copy per iteration when one reads what differs between iterations: the index, or (a pass that runs
        // once per mip level) the level and its size.
        let varies = |b: Builtin| match b {
            Builtin::Iteration => true,
            Builtin::Level | Builtin::Resolution | Builtin::InvResolution => {
                pass.targets.windows(2).any(|w| w[0].level != w[1].level)
            }
            Builtin::Layer => pass.targets.windows(2).any(|w| w[0].layer != w[1].layer),
            _ => false,
        };
        let per_iteration =
            pass.repeat > 1 && block.fields.iter().any(|f| matches!(f.source, FieldSource::Builtin(b) if varies(b)));
        let copies = (if block.per_object { shared.object_count } else { 1 })
            * (if per_iteration { u64::from(pass.repeat) } else { 1 });
        let stride = u64::from(block.size).div_ceil(align) * align;
        let label = format!("{}.{}", pass.name, block.name);
        let buffer = shared.gpu.scoped(&format!("uniform buffer `{label}`"), |d| {
            d.create_buffer(&wgpu::BufferDescriptor {
                label: Some(&label),
                size: stride * copies,
                usage: shared.binding.usage | wgpu::BufferUsages::COPY_DST,
                mapped_at_creation: false,
            })
        })?;
        blocks.push(GpuBlock {
            plan_index: index,
            buffer,
            stride,
            per_object: block.per_object,
            per_iteration,
            last_written: Vec::new(),
            scratch: Vec::new(),
        });
    }
    Ok(blocks)
}

/// The layout entries of every group index the shader uses, sorted by binding.
fn layout_entries(
    pass: &PlannedPass,
    block_ty: wgpu::BufferBindingType,
) -> BTreeMap<u32, Vec<wgpu::BindGroupLayoutEntry>> {
    let mut entries: BTreeMap<u32, Vec<wgpu::BindGroupLayoutEntry>> = BTreeMap::new();
    let visibility = match &pass.kind {
        PlannedPassKind::Compute { storage, .. } => {
            super::compute::storage_layout_entries(storage, &mut entries);
            wgpu::ShaderStages::COMPUTE
        }
        _ => wgpu::ShaderStages::VERTEX_FRAGMENT,
    };
    for t in &pass.textures {
        let sample_type = match t.kind {
            TextureKind::Float => wgpu::TextureSampleType::Float { filterable: t.filterable },
            TextureKind::Depth => wgpu::TextureSampleType::Depth,
            TextureKind::Uint => wgpu::TextureSampleType::Uint,
            TextureKind::Sint => wgpu::TextureSampleType::Sint,
        };
        entries.entry(t.slot.group).or_default().push(wgpu::BindGroupLayoutEntry {
            binding: t.slot.binding,
            visibility,
            ty: wgpu::BindingType::Texture {
                sample_type,
                view_dimension: crate::gpu::executor::views::wgpu_view_dimension(t.view),
                multisampled: false,
            },
            count: None,
        });
    }
    for b in &pass.buffers {
        // A raster pass's storage is read-only (the compiler checked), so the vertex stage may see it too.
        entries.entry(b.slot.group).or_default().push(super::buffers::layout_entry(b, visibility));
    }
    for s in &pass.samplers {
        let ty = match (s.comparison, s.filtering) {
            (true, _) => wgpu::SamplerBindingType::Comparison,
            (false, true) => wgpu::SamplerBindingType::Filtering,
            (false, false) => wgpu::SamplerBindingType::NonFiltering,
        };
        entries.entry(s.slot.group).or_default().push(wgpu::BindGroupLayoutEntry {
            binding: s.slot.binding,
            visibility,
            ty: wgpu::BindingType::Sampler(ty),
            count: None,
        });
    }
    for block in &pass.uniforms {
        entries.entry(block.slot.group).or_default().push(wgpu::BindGroupLayoutEntry {
            binding: block.slot.binding,
            visibility,
            ty: wgpu::BindingType::Buffer {
                ty: block_ty,
                has_dynamic_offset: true,
                min_binding_size: NonZeroU64::new(u64::from(block.size)),
            },
            count: None,
        });
    }
    albedo_layout_entry(pass, &mut entries);
    for list in entries.values_mut() {
        list.sort_by_key(|e| e.binding);
    }
    entries
}

/// The per-object albedo texture's entry, when a scene pass's shader declares one: filterable float.
fn albedo_layout_entry(pass: &PlannedPass, entries: &mut BTreeMap<u32, Vec<wgpu::BindGroupLayoutEntry>>) {
    if let PlannedPassKind::Scene { albedo: Some(slot), .. } = &pass.kind {
        entries.entry(slot.group).or_default().push(wgpu::BindGroupLayoutEntry {
            binding: slot.binding,
            visibility: wgpu::ShaderStages::VERTEX_FRAGMENT,
            ty: wgpu::BindingType::Texture {
                sample_type: wgpu::TextureSampleType::Float { filterable: true },
                view_dimension: wgpu::TextureViewDimension::D2,
                multisampled: false,
            },
            count: None,
        });
    }
}

/// One bind group layout per group index the shader uses.
fn bind_group_layouts(
    gpu: &Gpu,
    pass: &PlannedPass,
    entries: BTreeMap<u32, Vec<wgpu::BindGroupLayoutEntry>>,
) -> Result<BTreeMap<u32, wgpu::BindGroupLayout>, GpuError> {
    let mut layouts = BTreeMap::new();
    for (group, list) in entries {
        let label = format!("{} group {group}", pass.name);
        let layout = gpu.scoped(&format!("bind group layout {group} of pass `{}`", pass.name), |d| {
            d.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor { label: Some(&label), entries: &list })
        })?;
        layouts.insert(group, layout);
    }
    Ok(layouts)
}

/// One set of bind groups per iteration target set: the textures each iteration reads, the samplers, the blocks.
fn bind_groups(
    shared: &Shared,
    pass: &PlannedPass,
    layouts: &BTreeMap<u32, wgpu::BindGroupLayout>,
    blocks: &[GpuBlock],
) -> Result<Vec<Vec<GpuBindGroup>>, GpuError> {
    let mut sets = Vec::with_capacity(pass.targets.len());
    for targets in &pass.targets {
        let mut groups = Vec::with_capacity(layouts.len());
        for (group, layout) in layouts {
            let mut entries = Vec::new();
            let mut dynamic: Vec<(u32, usize)> = Vec::new();
            for (i, t) in pass.textures.iter().enumerate().filter(|(_, t)| t.slot.group == *group) {
                let view = shared.views.read(targets.reads[i], targets.read_levels[i]);
                entries.push(wgpu::BindGroupEntry {
                    binding: t.slot.binding,
                    resource: wgpu::BindingResource::TextureView(view),
                });
            }
            if let PlannedPassKind::Compute { storage, .. } = &pass.kind {
                super::compute::storage_group_entries(storage, *group, targets, shared.views, &mut entries);
            }
            let buffers = pass.buffers.iter().filter(|b| b.slot.group == *group);
            entries.extend(buffers.filter_map(|b| super::buffers::group_entry(b, shared.buffers)));
            for s in pass.samplers.iter().filter(|s| s.slot.group == *group) {
                entries.push(wgpu::BindGroupEntry {
                    binding: s.slot.binding,
                    resource: wgpu::BindingResource::Sampler(&shared.samplers[s.sampler.0]),
                });
            }
            for (b, block) in pass.uniforms.iter().enumerate().filter(|(_, b)| b.slot.group == *group) {
                entries.push(wgpu::BindGroupEntry {
                    binding: block.slot.binding,
                    resource: wgpu::BindingResource::Buffer(wgpu::BufferBinding {
                        buffer: &blocks[b].buffer,
                        offset: 0,
                        size: NonZeroU64::new(u64::from(block.size)),
                    }),
                });
                dynamic.push((block.slot.binding, b));
            }
            dynamic.sort_by_key(|(binding, _)| *binding);
            let label = format!("{} group {group}", pass.name);
            let per_object = albedo_bind_groups(shared, pass, *group, layout, &entries)?;
            let bind_group = shared.gpu.scoped(&format!("bind group {group} of pass `{}`", pass.name), |d| {
                // The group drawn with when no per-object group applies: it still needs a view in the slot.
                let fallback = shared.object_albedo.first();
                let mut entries = entries.clone();
                if let (PlannedPassKind::Scene { albedo: Some(slot), .. }, Some(view)) = (&pass.kind, fallback)
                    && slot.group == *group
                {
                    entries.push(wgpu::BindGroupEntry {
                        binding: slot.binding,
                        resource: wgpu::BindingResource::TextureView(view),
                    });
                }
                d.create_bind_group(&wgpu::BindGroupDescriptor { label: Some(&label), layout, entries: &entries })
            })?;
            groups.push(GpuBindGroup {
                group: *group,
                bind_group,
                blocks: dynamic.into_iter().map(|(_, b)| b).collect(),
                per_object,
            });
        }
        sets.push(groups);
    }
    Ok(sets)
}

/// One bind group per scene object for the group holding the scene pass's albedo texture: `entries` (the group's
/// other bindings) plus that object's albedo view. Empty for any other group.
fn albedo_bind_groups(
    shared: &Shared,
    pass: &PlannedPass,
    group: u32,
    layout: &wgpu::BindGroupLayout,
    entries: &[wgpu::BindGroupEntry],
) -> Result<Vec<wgpu::BindGroup>, GpuError> {
    let PlannedPassKind::Scene { albedo: Some(slot), .. } = &pass.kind else { return Ok(Vec::new()) };
    if slot.group != group {
        return Ok(Vec::new());
    }
    let mut groups = Vec::with_capacity(shared.object_albedo.len());
    for (o, view) in shared.object_albedo.iter().enumerate() {
        let mut entries = entries.to_vec();
        entries
            .push(wgpu::BindGroupEntry { binding: slot.binding, resource: wgpu::BindingResource::TextureView(view) });
        entries.sort_by_key(|e| e.binding);
        let label = format!("{} group {group} object {o}", pass.name);
        groups.push(shared.gpu.scoped(&format!("bind group {group} of pass `{}`, object {o}", pass.name), |d| {
            d.create_bind_group(&wgpu::BindGroupDescriptor { label: Some(&label), layout, entries: &entries })
        })?);
    }
    Ok(groups)
}

/// The plan's shader modules, made the first time a pass needs one (a pass whose pipeline comes from the cache needs
/// none); passes running one shader share it. Uniform blocks are rewritten to storage where the device needs it.
#[derive(Default)]
pub(super) struct ShaderModules {
    made: HashMap<*const crate::shader::Shader, wgpu::ShaderModule>,
}

impl ShaderModules {
    fn get(&mut self, gpu: &Gpu, pass: &PlannedPass) -> Result<wgpu::ShaderModule, GpuError> {
        let key = std::sync::Arc::as_ptr(&pass.shader);
        if let Some(module) = self.made.get(&key) {
            return Ok(module.clone());
        }
        let label = pass.shader.path.display().to_string();
        let mut naga_module = pass.shader.module.clone();
        if gpu.storage_uniforms {
            crate::gpu::workaround::uniforms_to_storage(&mut naga_module);
        }
        let module = gpu.scoped(&format!("shader module `{label}`"), |d| {
            d.create_shader_module(wgpu::ShaderModuleDescriptor {
                label: Some(&label),
                source: wgpu::ShaderSource::Naga(std::borrow::Cow::Owned(naga_module)),
            })
        })?;
        self.made.insert(key, module.clone());
        Ok(module)
    }
}
