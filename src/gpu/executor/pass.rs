//! Building one pass on the device: its uniform buffers, bind group layouts, pipeline and bind groups (one set per
//! ping-pong parity). Every object is made inside an error scope and labelled with the pass's name.
//!
//! A pass kind decides its pipeline ([`GpuPipeline`]) and how a frame records it (`frame.rs`); layouts, uniform
//! blocks and bind groups are shared by every kind; a compute pass's pipeline, storage bindings and recording are
//! in `compute.rs`.

use std::collections::{BTreeMap, HashMap};
use std::num::NonZeroU64;

use super::super::context::{Gpu, GpuError};
use super::super::formats::wgpu_format;
use super::super::pipeline_cache::{CachedKind, CachedPipeline};
use crate::graph::{Attribute, Builtin, FieldSource, Plan, PlannedPass, PlannedPassKind};
use crate::shader::TextureKind;
use crate::spec::{Blend, Cull};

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
}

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
                view_dimension: wgpu::TextureViewDimension::D2,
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
        let ty = if s.filtering { wgpu::SamplerBindingType::Filtering } else { wgpu::SamplerBindingType::NonFiltering };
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
    for list in entries.values_mut() {
        list.sort_by_key(|e| e.binding);
    }
    entries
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

/// The name of the shader's first entry point of `stage` (the compiler checked there is one).
pub(super) fn entry_name(pass: &PlannedPass, stage: naga::ShaderStage) -> String {
    pass.shader.interface.entry(stage).first().map(|e| e.name.clone()).unwrap_or_default()
}

/// What a pass's pipeline is made of besides its shader and layouts (the cache key's tail).
#[derive(Debug)]
enum PipelineDescription {
    /// Scene and fullscreen passes.
    Render(RenderDescription),
    /// Compute passes: the shader's one `@compute` entry point and the layouts say everything.
    Compute,
}

impl PipelineDescription {
    fn of(shared: &Shared, pass: &PlannedPass) -> Self {
        match pass.kind {
            PlannedPassKind::Compute { .. } => Self::Compute,
            PlannedPassKind::Scene { .. } | PlannedPassKind::Fullscreen => {
                Self::Render(RenderDescription::of(shared, pass))
            }
        }
    }
}

/// What a scene or fullscreen pass's render pipeline is made of, as owned values.
#[derive(Debug)]
struct RenderDescription {
    color_targets: Vec<Option<wgpu::ColorTargetState>>,
    /// Vertex-buffer slot order and each slot's attribute (scene passes).
    vertex_attributes: Vec<(Attribute, [wgpu::VertexAttribute; 1])>,
    /// The pass's own vertex entry point, or `None` for the built-in fullscreen triangle.
    vertex_entry: Option<String>,
    fragment_entry: String,
    primitive: wgpu::PrimitiveState,
    depth_stencil: Option<wgpu::DepthStencilState>,
}

impl RenderDescription {
    fn of(shared: &Shared, pass: &PlannedPass) -> Self {
        let color_targets = pass
            .writes
            .iter()
            .map(|t| {
                Some(wgpu::ColorTargetState {
                    format: wgpu_format(shared.plan.textures[t.0].format),
                    blend: match pass.blend {
                        Blend::Replace => None,
                        Blend::Additive => Some(wgpu::BlendState::ADDITIVE),
                        Blend::Alpha => Some(wgpu::BlendState::ALPHA_BLENDING),
                        Blend::Premultiplied => Some(wgpu::BlendState::PREMULTIPLIED_ALPHA_BLENDING),
                    },
                    write_mask: wgpu::ColorWrites::ALL,
                })
            })
            .collect();
        let fragment_entry = entry_name(pass, naga::ShaderStage::Fragment);
        match &pass.kind {
            PlannedPassKind::Scene { attributes, depth, cull, .. } => {
                let vertex_attributes = attributes
                    .iter()
                    .map(|(location, attribute)| {
                        let format = if *attribute == Attribute::Uv {
                            wgpu::VertexFormat::Float32x2
                        } else {
                            wgpu::VertexFormat::Float32x3
                        };
                        (*attribute, [wgpu::VertexAttribute { format, offset: 0, shader_location: *location }])
                    })
                    .collect();
                let cull_mode = match cull {
                    Cull::Back => Some(wgpu::Face::Back),
                    Cull::Front => Some(wgpu::Face::Front),
                    Cull::None => None,
                };
                let depth_stencil = depth.map(|p| wgpu::DepthStencilState {
                    format: wgpu_format(shared.plan.physical[p.0].format),
                    depth_write_enabled: Some(true),
                    // Reversed-Z: nearer is larger.
                    depth_compare: Some(wgpu::CompareFunction::Greater),
                    stencil: wgpu::StencilState::default(),
                    bias: wgpu::DepthBiasState::default(),
                });
                Self {
                    color_targets,
                    vertex_attributes,
                    vertex_entry: Some(entry_name(pass, naga::ShaderStage::Vertex)),
                    fragment_entry,
                    primitive: wgpu::PrimitiveState { cull_mode, ..Default::default() },
                    depth_stencil,
                }
            }
            PlannedPassKind::Fullscreen | PlannedPassKind::Compute { .. } => Self {
                color_targets,
                vertex_attributes: Vec::new(),
                vertex_entry: None,
                fragment_entry,
                primitive: wgpu::PrimitiveState::default(),
                depth_stencil: None,
            },
        }
    }
}

/// Compiles the render pipeline `description` describes.
fn render_pipeline(
    shared: &Shared,
    pass: &PlannedPass,
    description: &RenderDescription,
    module: &wgpu::ShaderModule,
    layout: &wgpu::PipelineLayout,
) -> Result<wgpu::RenderPipeline, GpuError> {
    let vertex_layouts: Vec<Option<wgpu::VertexBufferLayout>> = description
        .vertex_attributes
        .iter()
        .map(|(attribute, attrs)| {
            Some(wgpu::VertexBufferLayout {
                array_stride: if *attribute == Attribute::Uv { 8 } else { 12 },
                step_mode: wgpu::VertexStepMode::Vertex,
                attributes: attrs,
            })
        })
        .collect();
    let (vertex_module, vertex_entry) = match &description.vertex_entry {
        Some(entry) => (module, entry.as_str()),
        None => (shared.fullscreen_vs, "fullscreen_vs"),
    };
    shared.gpu.scoped(&format!("render pipeline of pass `{}`", pass.name), |d| {
        d.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
            label: Some(&pass.name),
            layout: Some(layout),
            vertex: wgpu::VertexState {
                module: vertex_module,
                entry_point: Some(vertex_entry),
                compilation_options: Default::default(),
                buffers: &vertex_layouts,
            },
            primitive: description.primitive,
            depth_stencil: description.depth_stencil.clone(),
            multisample: wgpu::MultisampleState::default(),
            fragment: Some(wgpu::FragmentState {
                module,
                entry_point: Some(&description.fragment_entry),
                compilation_options: Default::default(),
                targets: &description.color_targets,
            }),
            multiview_mask: None,
            cache: None,
        })
    })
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
            let bind_group = shared.gpu.scoped(&format!("bind group {group} of pass `{}`", pass.name), |d| {
                d.create_bind_group(&wgpu::BindGroupDescriptor { label: Some(&label), layout, entries: &entries })
            })?;
            groups.push(GpuBindGroup {
                group: *group,
                bind_group,
                blocks: dynamic.into_iter().map(|(_, b)| b).collect(),
            });
        }
        sets.push(groups);
    }
    Ok(sets)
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
            super::super::workaround::uniforms_to_storage(&mut naga_module);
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
