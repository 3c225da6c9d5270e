//! A scene or fullscreen pass's render pipeline: what it is made of ([`PipelineDescription`], the pipeline cache
//! key's tail) and its compilation.

use super::super::objects::{Shared, entry_name};
use crate::gpu::context::GpuError;
use crate::gpu::formats::wgpu_format;
use crate::graph::{Attribute, PlannedPass, PlannedPassKind};
use crate::spec::{Blend, Cull};

/// What a pass's pipeline is made of besides its shader and layouts (the cache key's tail).
#[derive(Debug)]
pub(super) enum PipelineDescription {
    /// Scene and fullscreen passes.
    Render(RenderDescription),
    /// Compute passes: the shader's one `@compute` entry point and the layouts say everything.
    Compute,
}

impl PipelineDescription {
    pub(super) fn of(shared: &Shared, pass: &PlannedPass) -> Self {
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
pub(super) struct RenderDescription {
    pub(super) color_targets: Vec<Option<wgpu::ColorTargetState>>,
    /// Vertex-buffer slot order and each slot's attribute (scene passes).
    pub(super) vertex_attributes: Vec<(Attribute, [wgpu::VertexAttribute; 1])>,
    /// The pass's own vertex entry point, or `None` for the built-in fullscreen triangle.
    pub(super) vertex_entry: Option<String>,
    pub(super) fragment_entry: String,
    pub(super) primitive: wgpu::PrimitiveState,
    pub(super) depth_stencil: Option<wgpu::DepthStencilState>,
}

impl RenderDescription {
    pub(super) fn of(shared: &Shared, pass: &PlannedPass) -> Self {
        let color_targets = pass
            .writes
            .iter()
            .zip(&pass.blends)
            .map(|(t, blend)| {
                Some(wgpu::ColorTargetState {
                    format: wgpu_format(shared.plan.textures[t.0].format),
                    blend: match blend {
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
                        let format = match attribute {
                            Attribute::Uv => wgpu::VertexFormat::Float32x2,
                            Attribute::Instance => wgpu::VertexFormat::Float32x4,
                            Attribute::Position | Attribute::Normal => wgpu::VertexFormat::Float32x3,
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
pub(super) fn render_pipeline(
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
                array_stride: match attribute {
                    Attribute::Uv => 8,
                    Attribute::Instance => 16,
                    Attribute::Position | Attribute::Normal => 12,
                },
                step_mode: if attribute.per_vertex() {
                    wgpu::VertexStepMode::Vertex
                } else {
                    wgpu::VertexStepMode::Instance
                },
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
