//! The texture viewer's draw: a full-screen pass that maps the chosen channels and value range of one float
//! texture to display colours (live mode's view of any texture of the plan), and the same draw used to present the
//! composed window frame.

use super::{Gpu, GpuError};

/// The fragment stage of the viewer; the vertex stage is the executor's fullscreen triangle.
const VIEW_FS: &str = r#"
struct View {
    lo: f32,
    hi: f32,
    channel: i32,   // -1: rgb, 0..3: that channel as grey
    _pad: u32,
}
@group(0) @binding(0) var<uniform> view: View;
@group(0) @binding(1) var source: texture_2d<f32>;

fn map(v: vec4<f32>) -> vec4<f32> {
    let range = max(view.hi - view.lo, 1e-20);
    let m = clamp((v - vec4<f32>(view.lo)) / range, vec4<f32>(0.0), vec4<f32>(1.0));
    var rgb = m.rgb;
    if view.channel >= 0 {
        rgb = vec3<f32>(m[view.channel]);
    }
    // NaN shows magenta so it cannot hide.
    if any(v != v) {
        rgb = vec3<f32>(1.0, 0.0, 1.0);
    }
    return vec4<f32>(rgb, 1.0);
}
@fragment
fn fs(in: FullscreenOut) -> @location(0) vec4<f32> {
    let size = vec2<f32>(textureDimensions(source));
    let texel = vec2<i32>(clamp(in.uv * size, vec2<f32>(0.0), size - vec2<f32>(1.0)));
    return map(textureLoad(source, texel, 0));
}
"#;

/// Channel and range of the texture viewer.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ViewMapping {
    /// Value shown black.
    pub lo: f32,
    /// Value shown white.
    pub hi: f32,
    /// `None`: RGB; `Some(c)`: channel `c` as grey.
    pub channel: Option<u8>,
}

impl Default for ViewMapping {
    fn default() -> Self {
        Self { lo: 0.0, hi: 1.0, channel: None }
    }
}

/// The last source drawn with its bind group, and the last mapping written.
#[derive(Default)]
struct Cached {
    source: Option<(wgpu::TextureView, wgpu::BindGroup)>,
    mapping: Option<ViewMapping>,
}

/// A draw of one float texture into a target of one format.
pub struct ViewerBlit {
    pipeline: wgpu::RenderPipeline,
    layout: wgpu::BindGroupLayout,
    uniforms: wgpu::Buffer,
    /// The bind group of the last source drawn, and the mapping last written: rebuilt or rewritten only on change.
    cached: std::cell::RefCell<Cached>,
}

impl ViewerBlit {
    /// A viewer that draws into targets of `format`; its objects are created in one error scope.
    pub fn new(gpu: &Gpu, format: wgpu::TextureFormat) -> Result<Self, GpuError> {
        let shader = gpu.builtin_shader("texture view", &format!("{}{VIEW_FS}", super::executor::FULLSCREEN_VS))?;
        gpu.scoped("texture view", |d| {
            let layout = d.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
                label: Some("texture view"),
                entries: &[
                    wgpu::BindGroupLayoutEntry {
                        binding: 0,
                        visibility: wgpu::ShaderStages::FRAGMENT,
                        ty: wgpu::BindingType::Buffer {
                            ty: wgpu::BufferBindingType::Uniform,
                            has_dynamic_offset: false,
                            min_binding_size: None,
                        },
                        count: None,
                    },
                    wgpu::BindGroupLayoutEntry {
                        binding: 1,
                        visibility: wgpu::ShaderStages::FRAGMENT,
                        ty: wgpu::BindingType::Texture {
                            sample_type: wgpu::TextureSampleType::Float { filterable: false },
                            view_dimension: wgpu::TextureViewDimension::D2,
                            multisampled: false,
                        },
                        count: None,
                    },
                ],
            });
            let pipeline_layout = d.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
                label: Some("texture view"),
                bind_group_layouts: &[Some(&layout)],
                immediate_size: 0,
            });
            let pipeline = d.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
                label: Some("texture view"),
                layout: Some(&pipeline_layout),
                vertex: wgpu::VertexState {
                    module: &shader,
                    entry_point: Some("fullscreen_vs"),
                    compilation_options: Default::default(),
                    buffers: &[],
                },
                primitive: wgpu::PrimitiveState::default(),
                depth_stencil: None,
                multisample: wgpu::MultisampleState::default(),
                fragment: Some(wgpu::FragmentState {
                    module: &shader,
                    entry_point: Some("fs"),
                    compilation_options: Default::default(),
                    targets: &[Some(format.into())],
                }),
                multiview_mask: None,
                cache: None,
            });
            let uniforms = d.create_buffer(&wgpu::BufferDescriptor {
                label: Some("texture view mapping"),
                size: 16,
                usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
                mapped_at_creation: false,
            });
            Self { pipeline, layout, uniforms, cached: Default::default() }
        })
    }

    /// Draws `source` over `target` (clearing it first) with `mapping`, inside `viewport` (x, y, w, h in pixels).
    /// A new `source` gets its bind group built in an error scope.
    pub fn draw(
        &self,
        gpu: &Gpu,
        encoder: &mut wgpu::CommandEncoder,
        source: &wgpu::TextureView,
        target: &wgpu::TextureView,
        viewport: (f32, f32, f32, f32),
        mapping: ViewMapping,
    ) -> Result<(), GpuError> {
        let mut cached = self.cached.borrow_mut();
        if cached.mapping != Some(mapping) {
            let channel: i32 = mapping.channel.map_or(-1, i32::from);
            let mut bytes = [0u8; 16];
            bytes[0..4].copy_from_slice(&mapping.lo.to_le_bytes());
            bytes[4..8].copy_from_slice(&mapping.hi.to_le_bytes());
            bytes[8..12].copy_from_slice(&channel.to_le_bytes());
            gpu.queue.write_buffer(&self.uniforms, 0, &bytes);
            cached.mapping = Some(mapping);
        }
        if cached.source.as_ref().is_none_or(|(view, _)| view != source) {
            let bind_group = gpu.scoped("texture view bind group", |d| {
                d.create_bind_group(&wgpu::BindGroupDescriptor {
                    label: Some("texture view"),
                    layout: &self.layout,
                    entries: &[
                        wgpu::BindGroupEntry { binding: 0, resource: self.uniforms.as_entire_binding() },
                        wgpu::BindGroupEntry { binding: 1, resource: wgpu::BindingResource::TextureView(source) },
                    ],
                })
            })?;
            cached.source = Some((source.clone(), bind_group));
        }
        let Some((_, bind_group)) = &cached.source else { return Ok(()) };
        let mut pass = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
            label: Some("texture view"),
            color_attachments: &[Some(wgpu::RenderPassColorAttachment {
                view: target,
                depth_slice: None,
                resolve_target: None,
                ops: wgpu::Operations {
                    load: wgpu::LoadOp::Clear(wgpu::Color { r: 0.1, g: 0.1, b: 0.1, a: 1.0 }),
                    store: wgpu::StoreOp::Store,
                },
            })],
            depth_stencil_attachment: None,
            timestamp_writes: None,
            occlusion_query_set: None,
            multiview_mask: None,
        });
        pass.set_viewport(viewport.0, viewport.1, viewport.2.max(1.0), viewport.3.max(1.0), 0.0, 1.0);
        pass.set_pipeline(&self.pipeline);
        pass.set_bind_group(0, bind_group, &[]);
        pass.draw(0..3, 0..1);
        Ok(())
    }
}
