//! Runs a [`Plan`] on a device: allocates its textures, builds pipelines and bind groups once, writes uniform buffers
//! only when their bytes change, encodes one frame, times passes with timestamp queries, reads textures back.

use std::borrow::Cow;
use std::collections::{BTreeMap, HashMap, VecDeque};
use std::num::NonZeroU64;
use std::sync::Arc;
use std::time::Instant;

use super::context::{Gpu, GpuError};
use super::formats::{encode_texels, init_texels, wgpu_format};
use super::readback::{TextureData, read_texture};
use super::timings::{FrameTimings, PassTiming, Pending, TimestampRing, TimingMode, TimingSource, TimingStats};
use super::uniforms::{CopyValues, FrameValues, fill_block};
use crate::graph::{Attribute, Builtin, FieldSource, PhysicalId, PhysicalTexture, Plan, PlannedPassKind, TextureId};
use crate::scene::{Camera, Scene};
use crate::shader::TextureKind;
use crate::spec::{AddressMode, Cull, Filter, TextureInit, UniformSpec};

/// The vertex stage of every fullscreen pass (entry `fullscreen_vs`): one triangle covering the target; `uv` is
/// (0,0) top-left. The live texture viewer draws with it too.
pub const FULLSCREEN_VS: &str = r#"
struct FullscreenOut {
    @builtin(position) position: vec4<f32>,
    @location(0) uv: vec2<f32>,
}
@vertex
fn fullscreen_vs(@builtin(vertex_index) index: u32) -> FullscreenOut {
    let uv = vec2<f32>(f32((index << 1u) & 2u), f32(index & 2u));
    var out: FullscreenOut;
    out.position = vec4<f32>(uv.x * 2.0 - 1.0, 1.0 - uv.y * 2.0, 0.0, 1.0);
    out.uv = uv;
    return out;
}
"#;

/// wgpu's limit on colour attachments of a render pass.
const MAX_COLOR_TARGETS: usize = 8;

/// Frames the CPU may submit before the GPU has finished the oldest: frame N+1 is recorded while frame N runs, and
/// the device never queues more (each queued frame holds its command buffer and the driver's per-submission state).
pub const MAX_FRAMES_IN_FLIGHT: usize = 2;

/// wgpu's default limit on dynamic uniform buffers per pipeline layout.
const MAX_DYNAMIC_BLOCKS: usize = 8;

/// What an executor holds on the device, from its own records (bytes as requested; the driver may pad).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct ResourceReport {
    /// wgpu textures (one per allocation: aliased GPU textures share one).
    pub textures: usize,
    /// Their bytes.
    pub texture_bytes: u64,
    /// Vertex buffers (one per mesh and attribute the scene shaders read).
    pub vertex_buffers: usize,
    /// Their bytes.
    pub vertex_bytes: u64,
    /// Index buffers (one per mesh).
    pub index_buffers: usize,
    /// Their bytes.
    pub index_bytes: u64,
    /// Uniform buffers (one per uniform block of each pass).
    pub uniform_buffers: usize,
    /// Their bytes.
    pub uniform_bytes: u64,
    /// Render pipelines (one per surviving pass).
    pub pipelines: usize,
    /// Bind groups (per pass, group and ping-pong parity).
    pub bind_groups: usize,
}

/// Work the executor did since it was built, for steady-state checks.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct FrameStats {
    /// Frames rendered.
    pub frames: u64,
    /// `write_buffer` calls for uniform blocks.
    pub uniform_writes: u64,
    /// Bytes those calls wrote.
    pub uniform_bytes_written: u64,
}

struct GpuMesh {
    vertex_buffers: HashMap<Attribute, wgpu::Buffer>,
    index_buffer: wgpu::Buffer,
    index_count: u32,
}

struct GpuBlock {
    plan_index: usize,
    buffer: wgpu::Buffer,
    stride: u64,
    per_object: bool,
    per_iteration: bool,
    last_written: Vec<u8>,
    /// This frame's bytes, kept so the steady state allocates nothing.
    scratch: Vec<u8>,
}

struct GpuPass {
    pipeline: wgpu::RenderPipeline,
    blocks: Vec<GpuBlock>,
    /// For each iteration target set: (group index, bind group, blocks in dynamic-offset order).
    bind_groups: Vec<Vec<(u32, wgpu::BindGroup, Vec<usize>)>>,
    /// Vertex buffer slot order.
    attributes: Vec<Attribute>,
}

/// A plan made real on one device.
pub struct Executor {
    plan: Plan,
    textures: Vec<wgpu::Texture>,
    views: Vec<wgpu::TextureView>,
    passes: Vec<GpuPass>,
    meshes: Vec<GpuMesh>,
    scene: Option<Scene>,
    uniform_values: Vec<UniformSpec>,
    timer: Option<TimestampRing>,
    /// Submissions of the frames the GPU may still be running, oldest first (at most [`MAX_FRAMES_IN_FLIGHT`]).
    in_flight: VecDeque<wgpu::SubmissionIndex>,
    /// Figures collected while waiting for a later frame, handed out by [`Executor::poll_timings`].
    collected: Vec<FrameTimings>,
    frame: u32,
    /// Seconds, for the `time` built-in.
    pub time: f32,
    camera: Camera,
    resources: ResourceReport,
    stats: FrameStats,
    /// Render-pass labels, per pass and iteration, made once so a frame formats nothing.
    labels: Vec<Vec<String>>,
}

fn default_camera() -> Camera {
    Camera {
        eye: glam::Vec3::new(0.0, 0.0, 5.0),
        target: glam::Vec3::ZERO,
        up: glam::Vec3::Y,
        fov_y: 0.8,
        near: 0.1,
        far: 100.0,
    }
}

impl Executor {
    /// Allocates and builds everything `plan` needs. `scene` must be given when the plan draws it.
    pub fn new(gpu: &Gpu, plan: Plan, scene: Option<Scene>) -> Result<Self, GpuError> {
        let limits = gpu.device.limits();
        for physical in &plan.physical {
            let side = physical.size.0.max(physical.size.1);
            if side > limits.max_texture_dimension_2d {
                return Err(GpuError::Unsupported(format!(
                    "texture `{}` is {}×{}, above this device's limit of {} pixels per side",
                    physical.label, physical.size.0, physical.size.1, limits.max_texture_dimension_2d
                )));
            }
        }
        if plan.draws_scene && scene.is_none() {
            return Err(GpuError::Unsupported("the plan draws a scene but none was loaded".into()));
        }
        let (textures, views) = create_textures(gpu, &plan)?;
        let samplers = create_samplers(gpu, &plan);
        let meshes = match &scene {
            Some(scene) if plan.draws_scene => upload_meshes(gpu, scene, &plan.attributes),
            _ => Vec::new(),
        };
        let object_count = scene.as_ref().map_or(1, |s| s.objects.len().max(1)) as u64;
        let fullscreen_vs = gpu.builtin_shader("fullscreen_vs", FULLSCREEN_VS)?;
        let mut modules: HashMap<*const crate::shader::Shader, wgpu::ShaderModule> = HashMap::new();
        let (align, block_binding, block_usage) = if gpu.storage_uniforms {
            let align = limits.min_uniform_buffer_offset_alignment.max(limits.min_storage_buffer_offset_alignment);
            (u64::from(align), wgpu::BufferBindingType::Storage { read_only: true }, wgpu::BufferUsages::STORAGE)
        } else {
            let align = u64::from(limits.min_uniform_buffer_offset_alignment);
            (align, wgpu::BufferBindingType::Uniform, wgpu::BufferUsages::UNIFORM)
        };
        let mut passes = Vec::new();
        for pass in &plan.passes {
            let key = Arc::as_ptr(&pass.shader);
            if let std::collections::hash_map::Entry::Vacant(e) = modules.entry(key) {
                let label = pass.shader.path.display().to_string();
                let mut naga_module = pass.shader.module.clone();
                if gpu.storage_uniforms {
                    super::workaround::uniforms_to_storage(&mut naga_module);
                }
                let module = gpu.scoped(&label, |d| {
                    d.create_shader_module(wgpu::ShaderModuleDescriptor {
                        label: Some(&label),
                        source: wgpu::ShaderSource::Naga(Cow::Owned(naga_module)),
                    })
                })?;
                e.insert(module);
            }
            let module = &modules[&key];

            // Bind group layouts, one per group index the shader uses.
            let mut entries: BTreeMap<u32, Vec<wgpu::BindGroupLayoutEntry>> = BTreeMap::new();
            let visibility = wgpu::ShaderStages::VERTEX_FRAGMENT;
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
            for s in &pass.samplers {
                let ty = if s.filtering {
                    wgpu::SamplerBindingType::Filtering
                } else {
                    wgpu::SamplerBindingType::NonFiltering
                };
                entries.entry(s.slot.group).or_default().push(wgpu::BindGroupLayoutEntry {
                    binding: s.slot.binding,
                    visibility,
                    ty: wgpu::BindingType::Sampler(ty),
                    count: None,
                });
            }
            let mut blocks = Vec::new();
            for (index, block) in pass.uniforms.iter().enumerate() {
                entries.entry(block.slot.group).or_default().push(wgpu::BindGroupLayoutEntry {
                    binding: block.slot.binding,
                    visibility,
                    ty: wgpu::BindingType::Buffer {
                        ty: block_binding,
                        has_dynamic_offset: true,
                        min_binding_size: NonZeroU64::new(u64::from(block.size)),
                    },
                    count: None,
                });
                let per_iteration = block.fields.iter().any(|f| f.source == FieldSource::Builtin(Builtin::Iteration))
                    && pass.repeat > 1;
                let copies = (if block.per_object { object_count } else { 1 })
                    * (if per_iteration { u64::from(pass.repeat) } else { 1 });
                let stride = u64::from(block.size).div_ceil(align) * align;
                let buffer = gpu.device.create_buffer(&wgpu::BufferDescriptor {
                    label: Some(&format!("{}.{}", pass.name, block.name)),
                    size: stride * copies,
                    usage: block_usage | wgpu::BufferUsages::COPY_DST,
                    mapped_at_creation: false,
                });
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
            let max_group = entries.keys().copied().max();
            let layouts: BTreeMap<u32, wgpu::BindGroupLayout> = entries
                .iter_mut()
                .map(|(group, list)| {
                    list.sort_by_key(|e| e.binding);
                    let layout = gpu.device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
                        label: Some(&format!("{} group {group}", pass.name)),
                        entries: list,
                    });
                    (*group, layout)
                })
                .collect();
            let empty = gpu
                .device
                .create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor { label: Some("empty"), entries: &[] });
            let layout_refs: Vec<Option<&wgpu::BindGroupLayout>> = match max_group {
                Some(max) => (0..=max).map(|g| Some(layouts.get(&g).unwrap_or(&empty))).collect(),
                None => Vec::new(),
            };
            let pipeline_layout = gpu.device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
                label: Some(&pass.name),
                bind_group_layouts: &layout_refs,
                immediate_size: 0,
            });

            // The pipeline.
            let color_targets: Vec<Option<wgpu::ColorTargetState>> = pass
                .writes
                .iter()
                .map(|t| {
                    Some(wgpu::ColorTargetState {
                        format: wgpu_format(plan.textures[t.0].format),
                        blend: None,
                        write_mask: wgpu::ColorWrites::ALL,
                    })
                })
                .collect();
            let vertex_layouts_storage: Vec<(Attribute, [wgpu::VertexAttribute; 1])> = match &pass.kind {
                PlannedPassKind::Scene { attributes, .. } => attributes
                    .iter()
                    .map(|(location, attribute)| {
                        let format = match attribute {
                            Attribute::Uv => wgpu::VertexFormat::Float32x2,
                            _ => wgpu::VertexFormat::Float32x3,
                        };
                        (*attribute, [wgpu::VertexAttribute { format, offset: 0, shader_location: *location }])
                    })
                    .collect(),
                PlannedPassKind::Fullscreen => Vec::new(),
            };
            let vertex_layouts: Vec<Option<wgpu::VertexBufferLayout>> = vertex_layouts_storage
                .iter()
                .map(|(attribute, attrs)| {
                    Some(wgpu::VertexBufferLayout {
                        array_stride: if *attribute == Attribute::Uv { 8 } else { 12 },
                        step_mode: wgpu::VertexStepMode::Vertex,
                        attributes: attrs,
                    })
                })
                .collect();
            let fragment_entry = pass
                .shader
                .interface
                .entry(naga::ShaderStage::Fragment)
                .first()
                .map(|e| e.name.clone())
                .unwrap_or_default();
            let (vertex_module, vertex_entry, primitive, depth_stencil) = match &pass.kind {
                PlannedPassKind::Scene { depth, cull, .. } => {
                    let vertex_entry = pass
                        .shader
                        .interface
                        .entry(naga::ShaderStage::Vertex)
                        .first()
                        .map(|e| e.name.clone())
                        .unwrap_or_default();
                    let cull_mode = match cull {
                        Cull::Back => Some(wgpu::Face::Back),
                        Cull::Front => Some(wgpu::Face::Front),
                        Cull::None => None,
                    };
                    let depth_stencil = depth.map(|p| wgpu::DepthStencilState {
                        format: wgpu_format(plan.physical[p.0].format),
                        depth_write_enabled: Some(true),
                        // Reversed-Z: nearer is larger.
                        depth_compare: Some(wgpu::CompareFunction::Greater),
                        stencil: wgpu::StencilState::default(),
                        bias: wgpu::DepthBiasState::default(),
                    });
                    (module, vertex_entry, wgpu::PrimitiveState { cull_mode, ..Default::default() }, depth_stencil)
                }
                PlannedPassKind::Fullscreen => {
                    (&fullscreen_vs, "fullscreen_vs".to_owned(), wgpu::PrimitiveState::default(), None)
                }
            };
            let pipeline = gpu.scoped(&format!("render pipeline of pass `{}`", pass.name), |d| {
                d.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
                    label: Some(&pass.name),
                    layout: Some(&pipeline_layout),
                    vertex: wgpu::VertexState {
                        module: vertex_module,
                        entry_point: Some(&vertex_entry),
                        compilation_options: Default::default(),
                        buffers: &vertex_layouts,
                    },
                    primitive,
                    depth_stencil,
                    multisample: wgpu::MultisampleState::default(),
                    fragment: Some(wgpu::FragmentState {
                        module,
                        entry_point: Some(&fragment_entry),
                        compilation_options: Default::default(),
                        targets: &color_targets,
                    }),
                    multiview_mask: None,
                    cache: None,
                })
            })?;

            // Bind groups per iteration target set.
            let mut bind_groups = Vec::new();
            for targets in &pass.targets {
                let mut groups = Vec::new();
                for (group, layout) in &layouts {
                    let mut bind_entries = Vec::new();
                    let mut dynamic: Vec<(u32, usize)> = Vec::new();
                    for (i, t) in pass.textures.iter().enumerate() {
                        if t.slot.group == *group {
                            bind_entries.push(wgpu::BindGroupEntry {
                                binding: t.slot.binding,
                                resource: wgpu::BindingResource::TextureView(&views[targets.reads[i].0]),
                            });
                        }
                    }
                    for s in &pass.samplers {
                        if s.slot.group == *group {
                            bind_entries.push(wgpu::BindGroupEntry {
                                binding: s.slot.binding,
                                resource: wgpu::BindingResource::Sampler(&samplers[s.sampler.0]),
                            });
                        }
                    }
                    for (b, block) in pass.uniforms.iter().enumerate() {
                        if block.slot.group == *group {
                            bind_entries.push(wgpu::BindGroupEntry {
                                binding: block.slot.binding,
                                resource: wgpu::BindingResource::Buffer(wgpu::BufferBinding {
                                    buffer: &blocks[b].buffer,
                                    offset: 0,
                                    size: NonZeroU64::new(u64::from(block.size)),
                                }),
                            });
                            dynamic.push((block.slot.binding, b));
                        }
                    }
                    dynamic.sort_by_key(|(binding, _)| *binding);
                    let bind_group = gpu.scoped(&format!("bind group {group} of pass `{}`", pass.name), |d| {
                        d.create_bind_group(&wgpu::BindGroupDescriptor {
                            label: Some(&format!("{} group {group}", pass.name)),
                            layout,
                            entries: &bind_entries,
                        })
                    })?;
                    groups.push((*group, bind_group, dynamic.into_iter().map(|(_, b)| b).collect()));
                }
                bind_groups.push(groups);
            }
            let attributes = vertex_layouts_storage.iter().map(|(a, _)| *a).collect();
            passes.push(GpuPass { pipeline, blocks, bind_groups, attributes });
        }
        upload_init_content(gpu, &plan, &textures)?;
        let timer = if gpu.timestamps && !plan.passes.is_empty() {
            Some(TimestampRing::new(gpu, plan.passes.iter().map(|p| p.name.clone()).collect())?)
        } else {
            None
        };
        let uniform_values = plan.uniforms.iter().map(|u| u.spec.clone()).collect();
        let camera = scene.as_ref().map_or_else(default_camera, |s| s.camera);
        let resources = resource_report(&plan, &passes, &meshes);
        let labels = plan
            .passes
            .iter()
            .map(|pass| match pass.repeat {
                1 => vec![pass.name.clone()],
                n => (0..n).map(|i| format!("{} #{i}", pass.name)).collect(),
            })
            .collect();
        Ok(Self {
            plan,
            textures,
            views,
            passes,
            meshes,
            scene,
            uniform_values,
            timer,
            in_flight: VecDeque::with_capacity(MAX_FRAMES_IN_FLIGHT),
            collected: Vec::new(),
            frame: 0,
            time: 0.0,
            camera,
            resources,
            stats: FrameStats::default(),
            labels,
        })
    }

    /// What this executor holds on the device.
    pub fn resources(&self) -> ResourceReport {
        self.resources
    }

    /// Work done since it was built.
    pub fn stats(&self) -> FrameStats {
        self.stats
    }

    /// Replaces the content of a logical texture's GPU texture(s) with `texels` (row-major RGBA, `width × height` of
    /// the texture), e.g. to feed a pass with data computed elsewhere. Only textures with initial content (never
    /// aliased, never written before they are read) keep it across frames; others are overwritten by their writer.
    pub fn upload(&self, gpu: &Gpu, texture: TextureId, texels: &[[f32; 4]]) -> Result<(), GpuError> {
        let logical = &self.plan.textures[texture.0];
        let expected = logical.size.0 as usize * logical.size.1 as usize;
        if texels.len() != expected {
            return Err(GpuError::Unsupported(format!(
                "texture `{}` is {}×{} ({expected} texels), got {} texels",
                logical.name,
                logical.size.0,
                logical.size.1,
                texels.len()
            )));
        }
        for physical in &logical.physical {
            upload_texels(gpu, &self.plan.physical[physical.0], &self.textures[physical.0], texels, false)?;
        }
        Ok(())
    }

    /// The plan this executor runs.
    pub fn plan(&self) -> &Plan {
        &self.plan
    }

    /// The scene, if the plan draws one.
    pub fn scene(&self) -> Option<&Scene> {
        self.scene.as_ref()
    }

    /// The camera used for the next frame.
    pub fn camera(&self) -> Camera {
        self.camera
    }

    /// Replaces the camera (live orbit).
    pub fn set_camera(&mut self, camera: Camera) {
        self.camera = camera;
    }

    /// Current uniform values, in plan order.
    pub fn uniform_values(&self) -> &[UniformSpec] {
        &self.uniform_values
    }

    /// Sets a uniform's value; takes effect next frame (its buffer is rewritten only because the bytes change).
    pub fn set_uniform(&mut self, name: &str, value: UniformSpec) -> bool {
        match self.plan.uniform_by_name(name) {
            Some(id) => {
                self.uniform_values[id.0] = value;
                true
            }
            None => false,
        }
    }

    /// The texture view holding the output's final version (what live mode blits).
    pub fn output_view(&self) -> &wgpu::TextureView {
        &self.views[self.plan.output.1.0]
    }

    /// View of a GPU texture.
    pub fn view(&self, physical: PhysicalId) -> &wgpu::TextureView {
        &self.views[physical.0]
    }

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
        };
        self.write_uniforms(gpu, &frame_values);
        let mut cpu_times = Vec::new();
        let scope = gpu.device.push_error_scope(wgpu::ErrorFilter::Validation);
        let mut encoder = gpu.device.create_command_encoder(&wgpu::CommandEncoderDescriptor { label: Some("frame") });
        for (p, pass) in self.plan.passes.iter().enumerate() {
            let started = Instant::now();
            let gpu_pass = &self.passes[p];
            for iteration in 0..pass.repeat {
                let targets = pass.iteration(iteration);
                let clear = match &pass.kind {
                    PlannedPassKind::Scene { clear, .. } => {
                        wgpu::Color { r: clear[0], g: clear[1], b: clear[2], a: clear[3] }
                    }
                    PlannedPassKind::Fullscreen => wgpu::Color::TRANSPARENT,
                };
                // On the stack: wgpu allows at most 8 colour attachments (the compiler checks the count).
                let mut attachments: [Option<wgpu::RenderPassColorAttachment>; MAX_COLOR_TARGETS] = Default::default();
                for (slot, w) in attachments.iter_mut().zip(&targets.writes) {
                    *slot = Some(wgpu::RenderPassColorAttachment {
                        view: &self.views[w.0],
                        depth_slice: None,
                        resolve_target: None,
                        ops: wgpu::Operations { load: wgpu::LoadOp::Clear(clear), store: wgpu::StoreOp::Store },
                    });
                }
                let attachments = &attachments[..targets.writes.len().min(MAX_COLOR_TARGETS)];
                let depth_attachment = match &pass.kind {
                    PlannedPassKind::Scene { depth: Some(d), .. } => Some(wgpu::RenderPassDepthStencilAttachment {
                        view: &self.views[d.0],
                        depth_ops: Some(wgpu::Operations {
                            load: wgpu::LoadOp::Clear(0.0),
                            store: wgpu::StoreOp::Store,
                        }),
                        stencil_ops: None,
                    }),
                    _ => None,
                };
                let first = iteration == 0;
                let last = iteration + 1 == pass.repeat;
                let timestamp_writes = match (&self.timer, slot) {
                    (Some(timer), Some(slot)) => timer.writes(slot, p, first, last),
                    _ => None,
                };
                let mut render_pass = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
                    label: Some(&self.labels[p][iteration as usize]),
                    color_attachments: attachments,
                    depth_stencil_attachment: depth_attachment,
                    timestamp_writes,
                    occlusion_query_set: None,
                    multiview_mask: None,
                });
                render_pass.set_pipeline(&gpu_pass.pipeline);
                let set = iteration as usize % gpu_pass.bind_groups.len().max(1);
                let objects = self.object_count();
                // Dynamic offsets of one group's blocks, on the stack (wgpu's default limit is 8 dynamic uniform
                // buffers per pipeline layout; a layout over it was refused when the pass was built).
                let bind = |render_pass: &mut wgpu::RenderPass, object: u64| {
                    for (group, bind_group, blocks) in &gpu_pass.bind_groups[set] {
                        let mut offsets = [0u32; MAX_DYNAMIC_BLOCKS];
                        for (offset, b) in offsets.iter_mut().zip(blocks) {
                            let block = &gpu_pass.blocks[*b];
                            *offset = (block.stride * copy_index(block, object, iteration, objects)) as u32;
                        }
                        render_pass.set_bind_group(
                            *group,
                            bind_group,
                            &offsets[..blocks.len().min(MAX_DYNAMIC_BLOCKS)],
                        );
                    }
                };
                match &pass.kind {
                    PlannedPassKind::Fullscreen => {
                        bind(&mut render_pass, 0);
                        render_pass.draw(0..3, 0..1);
                    }
                    PlannedPassKind::Scene { .. } => {
                        let Some(scene) = &self.scene else { continue };
                        for (o, object) in scene.objects.iter().enumerate() {
                            bind(&mut render_pass, o as u64);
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
                }
            }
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
        for copy in &self.plan.frame_end_copies {
            let size = self.plan.physical[copy.from.0].size;
            encoder.copy_texture_to_texture(
                self.textures[copy.from.0].as_image_copy(),
                self.textures[copy.to.0].as_image_copy(),
                wgpu::Extent3d { width: size.0, height: size.1, depth_or_array_layers: 1 },
            );
        }
        if let (Some(timer), Some(slot)) = (&self.timer, slot) {
            timer.resolve(slot, &mut encoder);
        }
        let submission = gpu.queue.submit([encoder.finish()]);
        let cpu_encode_ms = encode_started.elapsed().as_secs_f64() * 1e3;
        if let Some(error) = pollster::block_on(scope.pop()) {
            return Err(GpuError::Validation { what: "a frame".into(), reason: error.to_string() });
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
            TimingMode::Wait if cpu_fallback => {
                let passes = self
                    .plan
                    .passes
                    .iter()
                    .zip(cpu_times)
                    .map(|(pass, ms)| PassTiming { name: pass.name.clone(), ms })
                    .collect();
                Ok(Some(FrameTimings { frame, passes, source: TimingSource::CpuFallback, cpu_encode_ms }))
            }
            _ => Ok(None),
        }
    }

    /// Figures of frames the GPU has finished since the last call, newest first: the newest is returned and older
    /// ones are dropped (the live panel shows the latest). Never waits. `None` when no timed frame finished.
    pub fn poll_timings(&mut self, gpu: &Gpu) -> Result<Option<FrameTimings>, GpuError> {
        if let Some(timer) = &mut self.timer {
            timer.collect(gpu, &mut self.collected)?;
        }
        let newest = self.collected.pop();
        self.collected.clear();
        Ok(newest)
    }

    /// What the timing ring did since this executor was built (all zero without timestamp queries).
    pub fn timing_stats(&self) -> TimingStats {
        self.timer.as_ref().map(TimestampRing::stats).unwrap_or_default()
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

    /// The ring slot this frame records its timestamps into. `Wait` makes room by collecting frames left by `Async`
    /// (waiting for the oldest when the ring is full); `Async` takes a slot only when one is free.
    fn timing_slot(&mut self, gpu: &Gpu, mode: TimingMode) -> Result<Option<usize>, GpuError> {
        let Some(timer) = &mut self.timer else { return Ok(None) };
        match mode {
            TimingMode::Off => Ok(None),
            TimingMode::Async => {
                if timer.free_slot().is_none() {
                    timer.collect(gpu, &mut self.collected)?;
                }
                let slot = timer.free_slot();
                if slot.is_none() {
                    timer.note_dropped();
                }
                Ok(slot)
            }
            TimingMode::Wait => {
                while timer.free_slot().is_none() {
                    match timer.wait_oldest(gpu)? {
                        Some(t) => self.collected.push(t),
                        None => break,
                    }
                }
                Ok(timer.free_slot())
            }
        }
    }

    /// Waits for `frame`'s figures (it must be in the ring); earlier frames' figures are kept for `poll_timings`.
    fn wait_for(&mut self, gpu: &Gpu, frame: u64) -> Result<FrameTimings, GpuError> {
        let timer = self.timer.as_mut().ok_or_else(|| GpuError::Unsupported("no timestamp queries".into()))?;
        loop {
            match timer.wait_oldest(gpu)? {
                Some(t) if t.frame == frame => return Ok(t),
                Some(t) => self.collected.push(t),
                None => {
                    return Err(GpuError::Readback {
                        texture: "timestamps".into(),
                        reason: format!("frame {frame} is not in the timing ring"),
                    });
                }
            }
        }
    }

    fn object_count(&self) -> u64 {
        self.scene.as_ref().map_or(1, |s| s.objects.len().max(1)) as u64
    }

    fn write_uniforms(&mut self, gpu: &Gpu, frame: &FrameValues) {
        let objects = self.object_count();
        for (p, pass) in self.plan.passes.iter().enumerate() {
            for block in &mut self.passes[p].blocks {
                let plan_block = &pass.uniforms[block.plan_index];
                let object_copies = if block.per_object { objects } else { 1 };
                let iteration_copies = if block.per_iteration { u64::from(pass.repeat) } else { 1 };
                let mut bytes = std::mem::take(&mut block.scratch);
                bytes.clear();
                bytes.resize((block.stride * object_copies * iteration_copies) as usize, 0);
                for object in 0..object_copies {
                    for iteration in 0..iteration_copies as u32 {
                        let scene_object = if block.per_object {
                            self.scene.as_ref().and_then(|s| s.objects.get(object as usize)).map(|o| (object as u32, o))
                        } else {
                            None
                        };
                        let copy = CopyValues { target_size: pass.target_size, iteration, object: scene_object };
                        let start = (block.stride * copy_index(block, object, iteration, objects)) as usize;
                        fill_block(
                            plan_block,
                            &self.uniform_values,
                            frame,
                            &copy,
                            &mut bytes[start..start + plan_block.size as usize],
                        );
                    }
                }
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

    /// Reads the final version of a logical texture back (render at least one frame first).
    pub fn read(&self, gpu: &Gpu, texture: TextureId) -> Result<TextureData, GpuError> {
        // The plan refuses a texture whose memory a later texture reused (see `Plan::readable`).
        let physical = self.plan.readable(texture).map_err(|e| GpuError::Unsupported(e.to_string()))?;
        self.read_physical(gpu, physical)
    }

    /// Reads the output back.
    pub fn read_output(&self, gpu: &Gpu) -> Result<TextureData, GpuError> {
        self.read_physical(gpu, self.plan.output.1)
    }

    /// Reads a GPU texture back.
    pub fn read_physical(&self, gpu: &Gpu, physical: PhysicalId) -> Result<TextureData, GpuError> {
        let p = &self.plan.physical[physical.0];
        read_texture(gpu, &self.textures[physical.0], p.format, p.size, &p.label)
    }
}

fn copy_index(block: &GpuBlock, object: u64, iteration: u32, objects: u64) -> u64 {
    let object_part = if block.per_object { object.min(objects.saturating_sub(1)) } else { 0 };
    let iteration_part = if block.per_iteration { u64::from(iteration) } else { 0 };
    let object_copies = if block.per_object { objects } else { 1 };
    iteration_part * object_copies + object_part
}

/// One wgpu texture per allocation; GPU textures that alias share its handle (wgpu handles are reference counted).
fn create_textures(gpu: &Gpu, plan: &Plan) -> Result<(Vec<wgpu::Texture>, Vec<wgpu::TextureView>), GpuError> {
    let mut allocations: HashMap<usize, (wgpu::Texture, wgpu::TextureView)> = HashMap::new();
    let mut textures = Vec::new();
    let mut views = Vec::new();
    for (index, physical) in plan.physical.iter().enumerate() {
        let allocation = plan.allocation.get(index).copied().unwrap_or(usize::MAX - index);
        if let Some((texture, view)) = allocations.get(&allocation) {
            textures.push(texture.clone());
            views.push(view.clone());
            continue;
        }
        let label = plan
            .physical
            .iter()
            .zip(&plan.allocation)
            .filter(|(_, a)| **a == allocation)
            .map(|(p, _)| p.label.as_str())
            .collect::<Vec<_>>()
            .join("+");
        let label = if label.is_empty() { physical.label.clone() } else { label };
        let mut usage =
            wgpu::TextureUsages::TEXTURE_BINDING | wgpu::TextureUsages::COPY_SRC | wgpu::TextureUsages::COPY_DST;
        if physical.format.is_color_renderable() || physical.format.is_depth() {
            usage |= wgpu::TextureUsages::RENDER_ATTACHMENT;
        }
        let texture = gpu.scoped(&format!("texture `{label}`"), |d| {
            d.create_texture(&wgpu::TextureDescriptor {
                label: Some(&label),
                size: wgpu::Extent3d { width: physical.size.0, height: physical.size.1, depth_or_array_layers: 1 },
                mip_level_count: 1,
                sample_count: 1,
                dimension: wgpu::TextureDimension::D2,
                format: wgpu_format(physical.format),
                usage,
                view_formats: &[],
            })
        })?;
        let view = texture.create_view(&wgpu::TextureViewDescriptor { label: Some(&label), ..Default::default() });
        allocations.insert(allocation, (texture.clone(), view.clone()));
        views.push(view);
        textures.push(texture);
    }
    Ok((textures, views))
}

fn create_samplers(gpu: &Gpu, plan: &Plan) -> Vec<wgpu::Sampler> {
    plan.samplers
        .iter()
        .map(|(name, spec)| {
            let filter = match spec.filter {
                Filter::Linear => wgpu::FilterMode::Linear,
                Filter::Nearest => wgpu::FilterMode::Nearest,
            };
            let address = match spec.address {
                AddressMode::ClampToEdge => wgpu::AddressMode::ClampToEdge,
                AddressMode::Repeat => wgpu::AddressMode::Repeat,
                AddressMode::MirrorRepeat => wgpu::AddressMode::MirrorRepeat,
            };
            gpu.device.create_sampler(&wgpu::SamplerDescriptor {
                label: Some(name),
                address_mode_u: address,
                address_mode_v: address,
                address_mode_w: address,
                mag_filter: filter,
                min_filter: filter,
                ..Default::default()
            })
        })
        .collect()
}

fn upload_init_content(gpu: &Gpu, plan: &Plan, textures: &[wgpu::Texture]) -> Result<(), GpuError> {
    for (index, physical) in plan.physical.iter().enumerate() {
        let Some(init) = &physical.init else { continue };
        let texels = init_texels(init, physical.size.0, physical.size.1);
        let signed = matches!(init, TextureInit::RandomVectors { .. });
        upload_texels(gpu, physical, &textures[index], &texels, signed)?;
    }
    Ok(())
}

fn upload_texels(
    gpu: &Gpu,
    physical: &PhysicalTexture,
    texture: &wgpu::Texture,
    texels: &[[f32; 4]],
    signed: bool,
) -> Result<(), GpuError> {
    let bytes = encode_texels(physical.format, texels, signed)
        .map_err(|reason| GpuError::Unsupported(format!("texture `{}`: {reason}", physical.label)))?;
    gpu.queue.write_texture(
        texture.as_image_copy(),
        &bytes,
        wgpu::TexelCopyBufferLayout {
            offset: 0,
            bytes_per_row: Some(physical.size.0 * physical.format.bytes_per_texel()),
            rows_per_image: Some(physical.size.1),
        },
        wgpu::Extent3d { width: physical.size.0, height: physical.size.1, depth_or_array_layers: 1 },
    );
    Ok(())
}

/// Counts what [`Executor::new`] made (its own records, not the driver's).
fn resource_report(plan: &Plan, passes: &[GpuPass], meshes: &[GpuMesh]) -> ResourceReport {
    let mut distinct = std::collections::BTreeSet::new();
    let mut report = ResourceReport::default();
    for (index, physical) in plan.physical.iter().enumerate() {
        let allocation = plan.allocation.get(index).copied().unwrap_or(usize::MAX - index);
        if distinct.insert(allocation) {
            report.textures += 1;
            report.texture_bytes += physical.bytes();
        }
    }
    for mesh in meshes {
        report.vertex_buffers += mesh.vertex_buffers.len();
        report.vertex_bytes += mesh.vertex_buffers.values().map(wgpu::Buffer::size).sum::<u64>();
        report.index_buffers += 1;
        report.index_bytes += mesh.index_buffer.size();
    }
    for pass in passes {
        report.pipelines += 1;
        report.uniform_buffers += pass.blocks.len();
        report.uniform_bytes += pass.blocks.iter().map(|b| b.buffer.size()).sum::<u64>();
        report.bind_groups += pass.bind_groups.iter().map(Vec::len).sum::<usize>();
    }
    report
}

fn upload_meshes(gpu: &Gpu, scene: &Scene, attributes: &[Attribute]) -> Vec<GpuMesh> {
    use wgpu::util::DeviceExt;
    scene
        .meshes
        .iter()
        .map(|mesh| {
            let mut vertex_buffers = HashMap::new();
            for attribute in attributes {
                let bytes: Vec<u8> = match attribute {
                    Attribute::Position => bytemuck::cast_slice(&mesh.positions).to_vec(),
                    Attribute::Normal if mesh.normals.len() == mesh.positions.len() => {
                        bytemuck::cast_slice(&mesh.normals).to_vec()
                    }
                    // A shader that reads an attribute the mesh lacks gets zeros (the loader was asked for it, so
                    // this only happens for UVs of a mesh that has none).
                    Attribute::Normal => vec![0u8; mesh.positions.len() * 12],
                    Attribute::Uv => match &mesh.uvs {
                        Some(uvs) if uvs.len() == mesh.positions.len() => bytemuck::cast_slice(uvs).to_vec(),
                        _ => vec![0u8; mesh.positions.len() * 8],
                    },
                };
                let buffer = gpu.device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
                    label: Some(&format!("{} {}", mesh.name, attribute.name())),
                    contents: &bytes,
                    usage: wgpu::BufferUsages::VERTEX,
                });
                vertex_buffers.insert(*attribute, buffer);
            }
            let index_buffer = gpu.device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
                label: Some(&format!("{} indices", mesh.name)),
                contents: bytemuck::cast_slice(&mesh.indices),
                usage: wgpu::BufferUsages::INDEX,
            });
            GpuMesh { vertex_buffers, index_buffer, index_count: mesh.indices.len() as u32 }
        })
        .collect()
}
