//! Harness overhead (issue 6): the paper's pipeline (`pipelines/ssao_toon.ron`) written by hand against wgpu — no
//! RON, no reflection, no graph compiler, no executor; the same WGSL files — timed against the harness running the
//! RON file, in one process, interleaved.
//!
//! ```sh
//! cargo bench --bench handwritten -- [--size WxH] [--frames N] [--rounds R] [--out FILE.md]
//! ```
//!
//! Defaults: 1280x720, 10 timed frames per path per round after 2 warm-up frames, 5 rounds. Without a GPU, pin
//! lavapipe: `WGPU_BACKEND=vulkan WGPU_ADAPTER_NAME=llvmpipe`.
//!
//! What both sides share is data, not pipeline: the device (`Gpu::new`), the scene (`assets/scenes/default.ron`
//! through `load_scene_file` + `build_scene`), the noise texels (`init_texels`, the generator behind
//! `RandomVectors(seed: 1)`), the WGSL files (with `#include` expanded by the library's `shader::expand`) and the
//! fullscreen-triangle vertex shader. Everything the harness derives from the RON file and the shaders' reflection
//! is spelled out below: textures, bind group layouts, pipelines, uniform structs at WGSL offsets, the blur
//! ping-pong, timestamps. The file doubles as a reference of what the harness saves you from writing.
//!
//! The bench first renders one frame with each path and requires the outputs to match (FLIP mean ≤ 0.002, ideally
//! bit-identical): otherwise the two are not the same pipeline and the ratio means nothing. It exits non-zero then.

use std::borrow::Cow;
use std::fmt::Write as _;
use std::mem::{offset_of, size_of};
use std::num::NonZeroU64;
use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::time::Instant;

use anyhow::{Context, Result, anyhow, bail, ensure};
use bytemuck::{Pod, Zeroable};
use glam::Vec3;
use half::f16;
use pipewright::gpu::executor::FULLSCREEN_VS;
use pipewright::gpu::{Gpu, UniformBinding, median};
use pipewright::graph::CompileOptions;
use pipewright::mesh::AttributeNeeds;
use pipewright::scene::{Scene, build_scene};
use pipewright::spec::TextureInit;

const PIPELINE: &str = "pipelines/ssao_toon.ron";
const SCENE: &str = "assets/scenes/default.ron";
/// The passes in execution order, as the harness names them (its timings are matched against these).
const PASSES: [&str; 5] = ["gbuffer", "ssao", "blur", "lighting", "outline"];
/// `repeat: 10` of the blur (paper: a 3x3 Gaussian applied ten times).
const BLUR_REPEAT: u32 = 10;
/// The largest FLIP mean at which the two outputs still count as the same picture.
const FLIP_LIMIT: f32 = 0.002;

// ---------------------------------------------------------------------------------------------------------------
// Command line
// ---------------------------------------------------------------------------------------------------------------

struct Args {
    size: (u32, u32),
    frames: u32,
    rounds: u32,
    warmup: u32,
    out: Option<PathBuf>,
    /// `--memory hand|harness`: run only that path for `frames` frames and report memory instead of timing.
    memory: Option<MemoryPath>,
}

/// Which path `--memory` runs (one per process, so each has its own resident set).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum MemoryPath {
    Hand,
    Harness,
}

const USAGE: &str = "usage: cargo bench --bench handwritten -- [--size WxH] [--frames N] [--rounds R] [--out FILE.md] \
                     [--memory hand|harness]";

fn parse_args() -> Result<Args> {
    let mut args = Args { size: (1280, 720), frames: 10, rounds: 5, warmup: 2, out: None, memory: None };
    let mut it = std::env::args().skip(1);
    while let Some(arg) = it.next() {
        let mut value = |name: &str| it.next().ok_or_else(|| anyhow!("{name} needs a value\n{USAGE}"));
        match arg.as_str() {
            // `cargo bench` appends `--bench` to a harness-less bench's arguments.
            "--bench" => {}
            "--size" => {
                let v = value("--size")?;
                let (w, h) = v.split_once(['x', 'X']).ok_or_else(|| anyhow!("--size: expected WxH, got `{v}`"))?;
                let w: u32 = w.parse().map_err(|_| anyhow!("--size: bad width in `{v}`"))?;
                let h: u32 = h.parse().map_err(|_| anyhow!("--size: bad height in `{v}`"))?;
                ensure!(w > 0 && h > 0, "--size: both sides must be positive, got `{v}`");
                args.size = (w, h);
            }
            "--frames" => args.frames = positive("--frames", &value("--frames")?)?,
            "--rounds" => args.rounds = positive("--rounds", &value("--rounds")?)?,
            "--out" => args.out = Some(PathBuf::from(value("--out")?)),
            "--memory" => {
                args.memory = Some(match value("--memory")?.as_str() {
                    "hand" => MemoryPath::Hand,
                    "harness" => MemoryPath::Harness,
                    other => bail!("--memory: expected `hand` or `harness`, got `{other}`"),
                })
            }
            "-h" | "--help" => {
                println!("{USAGE}");
                std::process::exit(0);
            }
            other => bail!("unknown argument `{other}`\n{USAGE}"),
        }
    }
    Ok(args)
}

fn positive(name: &str, v: &str) -> Result<u32> {
    match v.parse::<u32>() {
        Ok(n) if n > 0 => Ok(n),
        _ => bail!("{name}: expected a positive integer, got `{v}`"),
    }
}

// ---------------------------------------------------------------------------------------------------------------
// Uniform structs: the WGSL structs byte for byte (uniform address space: vec3 and vec4 and mat4 align to 16, a
// struct's size rounds up to its alignment). `check_layout` compares them with naga's offsets at start-up, so a
// shader edit that moves a member fails loudly instead of rendering garbage.
// ---------------------------------------------------------------------------------------------------------------

/// gbuffer.wgsl `Frame`.
#[repr(C)]
#[derive(Clone, Copy, Pod, Zeroable)]
struct GbufferFrame {
    proj: [f32; 16],
}

/// gbuffer.wgsl `Object`: one copy per object, at a dynamic offset.
#[repr(C)]
#[derive(Clone, Copy, Pod, Zeroable)]
struct GbufferObject {
    model_view: [f32; 16],
    normal_view: [f32; 16],
    base_color: [f32; 4],
}

/// ssao_paper.wgsl `Params`.
#[repr(C)]
#[derive(Clone, Copy, Pod, Zeroable)]
struct SsaoParams {
    proj: [f32; 16],
    inv_proj: [f32; 16],
    resolution: [f32; 2],
    ssao_radius: f32,
    ssao_bias: f32,
    ssao_samples: u32,
    ssao_threshold: u32,
    ssao_strength: f32,
    _pad: f32, // struct size rounds up to 16
}

/// toon_lighting.wgsl `Params`.
#[repr(C)]
#[derive(Clone, Copy, Pod, Zeroable)]
struct LightingParams {
    inv_proj: [f32; 16],
    resolution: [f32; 2],
    _pad0: [f32; 2], // vec3 aligns to 16
    light_direction_view: [f32; 3],
    _pad1: f32, // vec3 aligns to 16 (its size is 12)
    light_color: [f32; 3],
    shininess: f32, // a scalar may sit in a vec3's tail
    specular_strength: f32,
    ambient1: f32,
    ambient2: f32,
    toon_bands: f32,
    background_color: [f32; 4],
}

/// outline_paper.wgsl `Params`.
#[repr(C)]
#[derive(Clone, Copy, Pod, Zeroable)]
struct OutlineParams {
    resolution: [f32; 2],
    outline_width: u32,
    outline_depth_threshold: f32,
    outline_normal_threshold: f32,
    _pad: [f32; 3], // vec4 aligns to 16
    outline_color: [f32; 4],
}

/// `(size, [(member, offset)])` of a Rust uniform struct, for [`check_layout`]; padding fields are left out.
macro_rules! layout {
    ($ty:ty: $($field:ident),* $(,)?) => {
        (size_of::<$ty>(), &[$((stringify!($field), offset_of!($ty, $field))),*][..])
    };
}

/// Fails when the WGSL struct `name` in `module` does not have exactly these members at these offsets and size.
fn check_layout(module: &naga::Module, shader: &str, name: &str, rust: (usize, &[(&str, usize)])) -> Result<()> {
    let (rust_size, rust_members) = rust;
    let ty = module.types.iter().find(|(_, t)| t.name.as_deref() == Some(name)).map(|(_, t)| &t.inner);
    let Some(naga::TypeInner::Struct { members, span }) = ty else {
        bail!("{shader}: no struct `{name}`");
    };
    let wgsl: Vec<(&str, usize)> =
        members.iter().map(|m| (m.name.as_deref().unwrap_or("?"), m.offset as usize)).collect();
    ensure!(
        wgsl == rust_members && *span as usize == rust_size,
        "{shader}: `{name}` is {wgsl:?} ({span} bytes) in WGSL but {rust_members:?} ({rust_size} bytes) in Rust"
    );
    Ok(())
}

/// The RON file's uniform defaults (`pipelines/ssao_toon.ron`), typed.
struct Settings {
    ssao_radius: f32,
    ssao_bias: f32,
    ssao_samples: u32,
    ssao_threshold: u32,
    ssao_strength: f32,
    shininess: f32,
    specular_strength: f32,
    ambient1: f32,
    ambient2: f32,
    toon_bands: f32,
    background_color: [f32; 4],
    outline_width: u32,
    outline_depth_threshold: f32,
    outline_normal_threshold: f32,
    outline_color: [f32; 4],
}

const SETTINGS: Settings = Settings {
    ssao_radius: 0.5,
    ssao_bias: 0.01,
    ssao_samples: 8,
    ssao_threshold: 5,
    ssao_strength: 1.0,
    shininess: 32.0,
    specular_strength: 0.5,
    ambient1: 0.2,
    ambient2: 0.1,
    toon_bands: 4.0,
    background_color: [0.8, 0.85, 0.9, 1.0],
    outline_width: 1,
    outline_depth_threshold: 0.1,
    outline_normal_threshold: 0.8,
    outline_color: [0.0, 0.0, 0.0, 1.0],
};

// ---------------------------------------------------------------------------------------------------------------
// Shaders: `#include` expanded by the library, parsed and validated by naga, handed to wgpu as naga IR (wgpu is
// built without its WGSL front end).
// ---------------------------------------------------------------------------------------------------------------

fn parse_wgsl(label: &str, text: &str) -> Result<naga::Module> {
    let module = naga::front::wgsl::parse_str(text).map_err(|e| anyhow!("{}", e.emit_to_string(text)))?;
    naga::valid::Validator::new(naga::valid::ValidationFlags::all(), naga::valid::Capabilities::empty())
        .validate(&module)
        .map_err(|e| anyhow!("{label}: WGSL validation error: {}", e.emit_to_string(text)))?;
    Ok(module)
}

fn load_shader(root: &Path, file: &str) -> Result<naga::Module> {
    let sources = pipewright::diag::Sources::new();
    let expanded = pipewright::shader::expand(&sources, &root.join("shaders").join(file), None)
        .map_err(|e| anyhow!("shaders/{file}: {e}"))?;
    parse_wgsl(file, &expanded.text)
}

fn shader_module(device: &wgpu::Device, label: &str, module: naga::Module) -> wgpu::ShaderModule {
    device.create_shader_module(wgpu::ShaderModuleDescriptor {
        label: Some(label),
        source: wgpu::ShaderSource::Naga(Cow::Owned(module)),
    })
}

// ---------------------------------------------------------------------------------------------------------------
// One frame's measurements, the same for both paths.
// ---------------------------------------------------------------------------------------------------------------

#[derive(Clone, Copy, Debug)]
struct Sample {
    /// GPU milliseconds per pass, in [`PASSES`] order (timestamp queries; the blur's 10 iterations together).
    passes: [f64; PASSES.len()],
    /// Start of the uniform writes → after `queue.submit`.
    cpu_encode_ms: f64,
    /// The part of `cpu_encode_ms` spent computing and writing uniforms (hand-written path only: the harness does
    /// not expose it).
    uniforms_ms: f64,
    /// Start of the uniform writes → timestamps read back (submit and wait included).
    wall_ms: f64,
}

impl Sample {
    fn gpu_total(&self) -> f64 {
        self.passes.iter().sum()
    }
}

// ---------------------------------------------------------------------------------------------------------------
// The hand-written pipeline.
// ---------------------------------------------------------------------------------------------------------------

struct Target {
    texture: wgpu::Texture,
    view: wgpu::TextureView,
}

/// A render target at the output size, read by later passes (`TEXTURE_BINDING`) unless it is the depth buffer.
fn target(device: &wgpu::Device, label: &str, format: wgpu::TextureFormat, size: (u32, u32)) -> Target {
    let usage = match label {
        "depth" => wgpu::TextureUsages::RENDER_ATTACHMENT,
        // Read back for the comparison.
        "final" => wgpu::TextureUsages::RENDER_ATTACHMENT | wgpu::TextureUsages::COPY_SRC,
        _ => wgpu::TextureUsages::RENDER_ATTACHMENT | wgpu::TextureUsages::TEXTURE_BINDING,
    };
    let texture = device.create_texture(&wgpu::TextureDescriptor {
        label: Some(label),
        size: wgpu::Extent3d { width: size.0, height: size.1, depth_or_array_layers: 1 },
        mip_level_count: 1,
        sample_count: 1,
        dimension: wgpu::TextureDimension::D2,
        format,
        usage,
        view_formats: &[],
    });
    let view = texture.create_view(&wgpu::TextureViewDescriptor::default());
    Target { texture, view }
}

/// A texture read with `textureLoad` only (no sampler), so unfilterable formats such as R32Float are fine.
fn texture_entry(binding: u32) -> wgpu::BindGroupLayoutEntry {
    wgpu::BindGroupLayoutEntry {
        binding,
        visibility: wgpu::ShaderStages::FRAGMENT,
        ty: wgpu::BindingType::Texture {
            sample_type: wgpu::TextureSampleType::Float { filterable: false },
            view_dimension: wgpu::TextureViewDimension::D2,
            multisampled: false,
        },
        count: None,
    }
}

fn uniform_entry(
    binding: u32,
    visibility: wgpu::ShaderStages,
    size: usize,
    dynamic: bool,
) -> wgpu::BindGroupLayoutEntry {
    wgpu::BindGroupLayoutEntry {
        binding,
        visibility,
        ty: wgpu::BindingType::Buffer {
            ty: wgpu::BufferBindingType::Uniform,
            has_dynamic_offset: dynamic,
            min_binding_size: NonZeroU64::new(size as u64),
        },
        count: None,
    }
}

fn uniform_buffer(device: &wgpu::Device, label: &str, size: u64) -> wgpu::Buffer {
    device.create_buffer(&wgpu::BufferDescriptor {
        label: Some(label),
        size,
        usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
        mapped_at_creation: false,
    })
}

fn layout(device: &wgpu::Device, label: &str, entries: &[wgpu::BindGroupLayoutEntry]) -> wgpu::BindGroupLayout {
    device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor { label: Some(label), entries })
}

fn bind_group(
    device: &wgpu::Device,
    label: &str,
    layout: &wgpu::BindGroupLayout,
    resources: &[wgpu::BindingResource],
) -> wgpu::BindGroup {
    let entries: Vec<wgpu::BindGroupEntry> = resources
        .iter()
        .enumerate()
        .map(|(binding, resource)| wgpu::BindGroupEntry { binding: binding as u32, resource: resource.clone() })
        .collect();
    device.create_bind_group(&wgpu::BindGroupDescriptor { label: Some(label), layout, entries: &entries })
}

/// A fullscreen pass: the shared triangle vertex shader, the file's `fs_main`, one colour target, no blending.
fn fullscreen_pipeline(
    device: &wgpu::Device,
    label: &str,
    vs: &wgpu::ShaderModule,
    fs: &wgpu::ShaderModule,
    layout: &wgpu::BindGroupLayout,
    format: wgpu::TextureFormat,
) -> wgpu::RenderPipeline {
    let pipeline_layout = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
        label: Some(label),
        bind_group_layouts: &[Some(layout)],
        immediate_size: 0,
    });
    device.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
        label: Some(label),
        layout: Some(&pipeline_layout),
        vertex: wgpu::VertexState {
            module: vs,
            entry_point: Some("fullscreen_vs"),
            compilation_options: Default::default(),
            buffers: &[],
        },
        primitive: wgpu::PrimitiveState::default(),
        depth_stencil: None,
        multisample: wgpu::MultisampleState::default(),
        fragment: Some(wgpu::FragmentState {
            module: fs,
            entry_point: Some("fs_main"),
            compilation_options: Default::default(),
            targets: &[Some(format.into())],
        }),
        multiview_mask: None,
        cache: None,
    })
}

struct SceneMesh {
    positions: wgpu::Buffer,
    normals: wgpu::Buffer,
    indices: wgpu::Buffer,
    index_count: u32,
}

/// Timestamp queries: a begin and an end per pass, resolved and copied to a mappable buffer every frame.
struct Timestamps {
    queries: wgpu::QuerySet,
    resolve: wgpu::Buffer,
    readback: wgpu::Buffer,
    period_ns: f64,
}

impl Timestamps {
    const COUNT: u32 = 2 * PASSES.len() as u32;

    fn new(gpu: &Gpu) -> Self {
        let buffer = |label, usage| {
            gpu.device().create_buffer(&wgpu::BufferDescriptor {
                label: Some(label),
                size: u64::from(Self::COUNT) * 8,
                usage,
                mapped_at_creation: false,
            })
        };
        Self {
            queries: gpu.device().create_query_set(&wgpu::QuerySetDescriptor {
                label: Some("pass timestamps"),
                ty: wgpu::QueryType::Timestamp,
                count: Self::COUNT,
            }),
            resolve: buffer("timestamp resolve", wgpu::BufferUsages::QUERY_RESOLVE | wgpu::BufferUsages::COPY_SRC),
            readback: buffer("timestamp readback", wgpu::BufferUsages::COPY_DST | wgpu::BufferUsages::MAP_READ),
            period_ns: f64::from(gpu.queue().get_timestamp_period()),
        }
    }

    /// Pass `p`'s writes for one render pass: the begin on its first iteration, the end on its last (wgpu refuses a
    /// timestamp write with neither, so middle iterations of a repeated pass get `None`).
    fn writes(&self, p: usize, first: bool, last: bool) -> Option<wgpu::RenderPassTimestampWrites<'_>> {
        (first || last).then(|| wgpu::RenderPassTimestampWrites {
            query_set: &self.queries,
            beginning_of_pass_write_index: first.then_some(2 * p as u32),
            end_of_pass_write_index: last.then_some(2 * p as u32 + 1),
        })
    }

    /// Waits for the frame and returns milliseconds per pass.
    fn read(&self, gpu: &Gpu) -> Result<[f64; PASSES.len()]> {
        let mapped = map_read(gpu, &self.readback)?;
        let ticks: Vec<u64> =
            mapped.chunks_exact(8).map(|c| u64::from_le_bytes(c.try_into().unwrap_or_default())).collect();
        drop(mapped);
        self.readback.unmap();
        Ok(std::array::from_fn(|p| ticks[2 * p + 1].saturating_sub(ticks[2 * p]) as f64 * self.period_ns / 1e6))
    }
}

/// Maps `buffer` for reading and waits until it is.
fn map_read(gpu: &Gpu, buffer: &wgpu::Buffer) -> Result<wgpu::BufferView> {
    let (sender, receiver) = std::sync::mpsc::channel();
    buffer.map_async(wgpu::MapMode::Read, .., move |r| {
        let _ = sender.send(r);
    });
    gpu.device().poll(wgpu::PollType::wait_indefinitely()).map_err(|e| anyhow!("device poll: {e}"))?;
    receiver.recv().context("map callback dropped")?.map_err(|e| anyhow!("buffer map: {e}"))?;
    buffer.slice(..).get_mapped_range().map_err(|e| anyhow!("mapped range: {e}"))
}

struct HandWritten {
    size: (u32, u32),
    scene: Scene,
    meshes: Vec<SceneMesh>,
    // Targets the frame renders into (the bind groups hold the views they read).
    depth: Target,
    view_depth: Target,
    normals: Target,
    albedo: Target,
    /// The AO and its ping-pong twin: ssao writes [0], blur iteration i reads [i % 2] and writes the other.
    ao: [Target; 2],
    lit: Target,
    final_: Target,
    // Uniform buffers, rewritten every frame.
    frame_buffer: wgpu::Buffer,
    object_buffer: wgpu::Buffer,
    object_stride: u64,
    object_bytes: Vec<u8>,
    ssao_buffer: wgpu::Buffer,
    lighting_buffer: wgpu::Buffer,
    outline_buffer: wgpu::Buffer,
    // Pipelines and their bind groups.
    gbuffer: (wgpu::RenderPipeline, wgpu::BindGroup),
    ssao: (wgpu::RenderPipeline, wgpu::BindGroup),
    /// Bind group [k] reads `ao[k]`.
    blur: (wgpu::RenderPipeline, [wgpu::BindGroup; 2]),
    lighting: (wgpu::RenderPipeline, wgpu::BindGroup),
    outline: (wgpu::RenderPipeline, wgpu::BindGroup),
    timestamps: Timestamps,
}

impl HandWritten {
    fn new(gpu: &Gpu, root: &Path, scene: Scene, size: (u32, u32)) -> Result<Self> {
        use wgpu::TextureFormat as F;
        use wgpu::util::DeviceExt;
        let device = gpu.device();
        // One scope around the whole setup: wgpu reports validation errors asynchronously.
        let scope = device.push_error_scope(wgpu::ErrorFilter::Validation);

        // Shaders, and their uniform structs checked against ours.
        let gbuffer_ir = load_shader(root, "gbuffer.wgsl")?;
        check_layout(&gbuffer_ir, "gbuffer.wgsl", "Frame", layout!(GbufferFrame: proj))?;
        check_layout(
            &gbuffer_ir,
            "gbuffer.wgsl",
            "Object",
            layout!(GbufferObject: model_view, normal_view, base_color),
        )?;
        let ssao_ir = load_shader(root, "ssao_paper.wgsl")?;
        check_layout(
            &ssao_ir,
            "ssao_paper.wgsl",
            "Params",
            layout!(SsaoParams: proj, inv_proj, resolution, ssao_radius, ssao_bias, ssao_samples, ssao_threshold,
                ssao_strength),
        )?;
        let blur_ir = load_shader(root, "blur_gauss3x3.wgsl")?;
        let lighting_ir = load_shader(root, "toon_lighting.wgsl")?;
        check_layout(
            &lighting_ir,
            "toon_lighting.wgsl",
            "Params",
            layout!(LightingParams: inv_proj, resolution, light_direction_view, light_color, shininess,
                specular_strength, ambient1, ambient2, toon_bands, background_color),
        )?;
        let outline_ir = load_shader(root, "outline_paper.wgsl")?;
        check_layout(
            &outline_ir,
            "outline_paper.wgsl",
            "Params",
            layout!(OutlineParams: resolution, outline_width, outline_depth_threshold, outline_normal_threshold,
                outline_color),
        )?;
        let fullscreen_vs = shader_module(device, "fullscreen_vs", parse_wgsl("fullscreen_vs", FULLSCREEN_VS)?);
        let gbuffer_fs = shader_module(device, "gbuffer.wgsl", gbuffer_ir);
        let ssao_fs = shader_module(device, "ssao_paper.wgsl", ssao_ir);
        let blur_fs = shader_module(device, "blur_gauss3x3.wgsl", blur_ir);
        let lighting_fs = shader_module(device, "toon_lighting.wgsl", lighting_ir);
        let outline_fs = shader_module(device, "outline_paper.wgsl", outline_ir);

        // Textures: the formats `pipewright plan pipelines/ssao_toon.ron` prints, all at the output size but the
        // 4x4 noise. No aliasing: every texture's lifetime overlaps another's of the same format in this chain.
        let depth = target(device, "depth", F::Depth32Float, size);
        let view_depth = target(device, "view_depth", F::R32Float, size);
        let normals = target(device, "normals", F::Rgba16Float, size);
        let albedo = target(device, "albedo", F::Rgba8Unorm, size);
        let ao = [target(device, "ao", F::R16Float, size), target(device, "ao#1", F::R16Float, size)];
        let lit = target(device, "lit", F::Rgba8Unorm, size);
        let final_ = target(device, "final", F::Rgba8Unorm, size);
        // The noise: unit vectors from the same generator as `RandomVectors(seed: 1)`, stored as f16.
        let noise_texels = pipewright::gpu::formats::init_texels(&TextureInit::RandomVectors { seed: 1 }, 4, 4);
        let noise_bytes: Vec<u8> =
            noise_texels.iter().flatten().flat_map(|c| f16::from_f32(*c).to_le_bytes()).collect();
        let noise = device.create_texture_with_data(
            gpu.queue(),
            &wgpu::TextureDescriptor {
                label: Some("noise"),
                size: wgpu::Extent3d { width: 4, height: 4, depth_or_array_layers: 1 },
                mip_level_count: 1,
                sample_count: 1,
                dimension: wgpu::TextureDimension::D2,
                format: F::Rgba16Float,
                usage: wgpu::TextureUsages::TEXTURE_BINDING | wgpu::TextureUsages::COPY_DST,
                view_formats: &[],
            },
            wgpu::util::TextureDataOrder::LayerMajor,
            &noise_bytes,
        );
        let noise_view = noise.create_view(&wgpu::TextureViewDescriptor::default());

        // Scene geometry: one vertex buffer per attribute (location 0 position, 1 normal), one index buffer.
        let meshes = scene
            .meshes
            .iter()
            .map(|mesh| {
                let buffer = |label: &str, contents: &[u8], usage| {
                    device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
                        label: Some(&format!("{} {label}", mesh.name)),
                        contents,
                        usage,
                    })
                };
                SceneMesh {
                    positions: buffer("positions", bytemuck::cast_slice(&mesh.positions), wgpu::BufferUsages::VERTEX),
                    normals: buffer("normals", bytemuck::cast_slice(&mesh.normals), wgpu::BufferUsages::VERTEX),
                    indices: buffer("indices", bytemuck::cast_slice(&mesh.indices), wgpu::BufferUsages::INDEX),
                    index_count: mesh.indices.len() as u32,
                }
            })
            .collect();

        // Uniform buffers. Objects share one buffer, one copy each at a dynamic offset aligned as the device asks.
        let align = u64::from(device.limits().min_uniform_buffer_offset_alignment);
        let object_stride = (size_of::<GbufferObject>() as u64).div_ceil(align) * align;
        let object_count = scene.objects.len().max(1) as u64;
        let frame_buffer = uniform_buffer(device, "gbuffer Frame", size_of::<GbufferFrame>() as u64);
        let object_buffer = uniform_buffer(device, "gbuffer Object", object_stride * object_count);
        let ssao_buffer = uniform_buffer(device, "ssao Params", size_of::<SsaoParams>() as u64);
        let lighting_buffer = uniform_buffer(device, "lighting Params", size_of::<LightingParams>() as u64);
        let outline_buffer = uniform_buffer(device, "outline Params", size_of::<OutlineParams>() as u64);

        // gbuffer: a scene pass into three targets with reversed-Z depth (cleared to 0, `Greater` passes).
        let gbuffer_layout = layout(
            device,
            "gbuffer",
            &[
                uniform_entry(0, wgpu::ShaderStages::VERTEX, size_of::<GbufferFrame>(), false),
                uniform_entry(1, wgpu::ShaderStages::VERTEX_FRAGMENT, size_of::<GbufferObject>(), true),
            ],
        );
        let gbuffer_pipeline_layout = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
            label: Some("gbuffer"),
            bind_group_layouts: &[Some(&gbuffer_layout)],
            immediate_size: 0,
        });
        const POSITION: [wgpu::VertexAttribute; 1] = wgpu::vertex_attr_array![0 => Float32x3];
        const NORMAL: [wgpu::VertexAttribute; 1] = wgpu::vertex_attr_array![1 => Float32x3];
        let vertex_buffers = [&POSITION[..], &NORMAL[..]].map(|attributes| {
            Some(wgpu::VertexBufferLayout { array_stride: 12, step_mode: wgpu::VertexStepMode::Vertex, attributes })
        });
        let gbuffer_pipeline = device.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
            label: Some("gbuffer"),
            layout: Some(&gbuffer_pipeline_layout),
            vertex: wgpu::VertexState {
                module: &gbuffer_fs,
                entry_point: Some("vs_main"),
                compilation_options: Default::default(),
                buffers: &vertex_buffers,
            },
            // Counter-clockwise fronts, back faces culled (the RON default `cull: Back`).
            primitive: wgpu::PrimitiveState { cull_mode: Some(wgpu::Face::Back), ..Default::default() },
            depth_stencil: Some(wgpu::DepthStencilState {
                format: F::Depth32Float,
                depth_write_enabled: Some(true),
                depth_compare: Some(wgpu::CompareFunction::Greater),
                stencil: wgpu::StencilState::default(),
                bias: wgpu::DepthBiasState::default(),
            }),
            multisample: wgpu::MultisampleState::default(),
            fragment: Some(wgpu::FragmentState {
                module: &gbuffer_fs,
                entry_point: Some("fs_main"),
                compilation_options: Default::default(),
                targets: &[Some(F::R32Float.into()), Some(F::Rgba16Float.into()), Some(F::Rgba8Unorm.into())],
            }),
            multiview_mask: None,
            cache: None,
        });
        let gbuffer_group = bind_group(
            device,
            "gbuffer",
            &gbuffer_layout,
            &[
                frame_buffer.as_entire_binding(),
                wgpu::BindingResource::Buffer(wgpu::BufferBinding {
                    buffer: &object_buffer,
                    offset: 0,
                    size: NonZeroU64::new(size_of::<GbufferObject>() as u64),
                }),
            ],
        );

        // Fullscreen passes: a uniform block (binding 0, when there is one) and the textures they read, in order.
        let fs_uniform = |size| uniform_entry(0, wgpu::ShaderStages::FRAGMENT, size, false);
        let tex = wgpu::BindingResource::TextureView;

        let ssao_layout =
            layout(device, "ssao", &[fs_uniform(size_of::<SsaoParams>()), texture_entry(1), texture_entry(2)]);
        let ssao_pipeline = fullscreen_pipeline(device, "ssao", &fullscreen_vs, &ssao_fs, &ssao_layout, F::R16Float);
        let ssao_group = bind_group(
            device,
            "ssao",
            &ssao_layout,
            &[ssao_buffer.as_entire_binding(), tex(&view_depth.view), tex(&noise_view)],
        );

        let blur_layout = layout(device, "blur", &[texture_entry(0)]);
        let blur_pipeline = fullscreen_pipeline(device, "blur", &fullscreen_vs, &blur_fs, &blur_layout, F::R16Float);
        let blur_groups = [0, 1].map(|k| bind_group(device, "blur", &blur_layout, &[tex(&ao[k].view)]));

        let lighting_layout = layout(
            device,
            "lighting",
            &[
                fs_uniform(size_of::<LightingParams>()),
                texture_entry(1),
                texture_entry(2),
                texture_entry(3),
                texture_entry(4),
            ],
        );
        let lighting_pipeline =
            fullscreen_pipeline(device, "lighting", &fullscreen_vs, &lighting_fs, &lighting_layout, F::Rgba8Unorm);
        // After an even number of blur iterations the blurred AO is back in ao[0].
        let blurred = &ao[(BLUR_REPEAT % 2) as usize];
        let lighting_group = bind_group(
            device,
            "lighting",
            &lighting_layout,
            &[
                lighting_buffer.as_entire_binding(),
                tex(&view_depth.view),
                tex(&normals.view),
                tex(&albedo.view),
                tex(&blurred.view),
            ],
        );

        let outline_layout = layout(
            device,
            "outline",
            &[fs_uniform(size_of::<OutlineParams>()), texture_entry(1), texture_entry(2), texture_entry(3)],
        );
        let outline_pipeline =
            fullscreen_pipeline(device, "outline", &fullscreen_vs, &outline_fs, &outline_layout, F::Rgba8Unorm);
        let outline_group = bind_group(
            device,
            "outline",
            &outline_layout,
            &[outline_buffer.as_entire_binding(), tex(&view_depth.view), tex(&normals.view), tex(&lit.view)],
        );

        let timestamps = Timestamps::new(gpu);
        if let Some(error) = pollster::block_on(scope.pop()) {
            bail!("hand-written setup failed GPU validation: {error}");
        }
        Ok(Self {
            size,
            scene,
            meshes,
            depth,
            view_depth,
            normals,
            albedo,
            ao,
            lit,
            final_,
            frame_buffer,
            object_buffer,
            object_stride,
            object_bytes: vec![0; (object_stride * object_count) as usize],
            ssao_buffer,
            lighting_buffer,
            outline_buffer,
            gbuffer: (gbuffer_pipeline, gbuffer_group),
            ssao: (ssao_pipeline, ssao_group),
            blur: (blur_pipeline, blur_groups),
            lighting: (lighting_pipeline, lighting_group),
            outline: (outline_pipeline, outline_group),
            timestamps,
        })
    }

    /// Every frame: the camera matrices, the light in view space, the sizes and the settings, written
    /// unconditionally (an application that moves its camera would, and it is the obvious code).
    fn write_uniforms(&mut self, queue: &wgpu::Queue) {
        let (w, h) = self.size;
        let resolution = [w as f32, h as f32];
        let camera = self.scene.camera;
        let view = camera.view();
        let proj = camera.proj(w as f32 / h.max(1) as f32);
        let inv_proj = proj.inverse();
        let s = &SETTINGS;

        queue.write_buffer(&self.frame_buffer, 0, bytemuck::bytes_of(&GbufferFrame { proj: proj.to_cols_array() }));
        for (i, object) in self.scene.objects.iter().enumerate() {
            let model_view = view * object.model;
            let block = GbufferObject {
                model_view: model_view.to_cols_array(),
                normal_view: model_view.inverse().transpose().to_cols_array(),
                base_color: object.color.to_array(),
            };
            let at = i * self.object_stride as usize;
            self.object_bytes[at..at + size_of::<GbufferObject>()].copy_from_slice(bytemuck::bytes_of(&block));
        }
        queue.write_buffer(&self.object_buffer, 0, &self.object_bytes);
        let ssao = SsaoParams {
            proj: proj.to_cols_array(),
            inv_proj: inv_proj.to_cols_array(),
            resolution,
            ssao_radius: s.ssao_radius,
            ssao_bias: s.ssao_bias,
            ssao_samples: s.ssao_samples,
            ssao_threshold: s.ssao_threshold,
            ssao_strength: s.ssao_strength,
            _pad: 0.0,
        };
        queue.write_buffer(&self.ssao_buffer, 0, bytemuck::bytes_of(&ssao));
        let light_view: Vec3 = view.transform_vector3(self.scene.towards_light).normalize_or_zero();
        let lighting = LightingParams {
            inv_proj: inv_proj.to_cols_array(),
            resolution,
            _pad0: [0.0; 2],
            light_direction_view: light_view.to_array(),
            _pad1: 0.0,
            light_color: self.scene.light_color.to_array(),
            shininess: s.shininess,
            specular_strength: s.specular_strength,
            ambient1: s.ambient1,
            ambient2: s.ambient2,
            toon_bands: s.toon_bands,
            background_color: s.background_color,
        };
        queue.write_buffer(&self.lighting_buffer, 0, bytemuck::bytes_of(&lighting));
        let outline = OutlineParams {
            resolution,
            outline_width: s.outline_width,
            outline_depth_threshold: s.outline_depth_threshold,
            outline_normal_threshold: s.outline_normal_threshold,
            _pad: [0.0; 3],
            outline_color: s.outline_color,
        };
        queue.write_buffer(&self.outline_buffer, 0, bytemuck::bytes_of(&outline));
    }

    /// One frame: uniforms, one encoder, five passes (the blur ten times), timestamps resolved, one submit; then
    /// waits for the timestamps.
    fn frame(&mut self, gpu: &Gpu) -> Result<Sample> {
        let started = Instant::now();
        self.write_uniforms(gpu.queue());
        let uniforms_ms = started.elapsed().as_secs_f64() * 1e3;
        let mut encoder = gpu.device().create_command_encoder(&wgpu::CommandEncoderDescriptor { label: Some("frame") });
        let ts = &self.timestamps;

        {
            let clear = |view| {
                Some(wgpu::RenderPassColorAttachment {
                    view,
                    depth_slice: None,
                    resolve_target: None,
                    // view_depth 0 and normals.w 0 mark the background.
                    ops: wgpu::Operations {
                        load: wgpu::LoadOp::Clear(wgpu::Color::TRANSPARENT),
                        store: wgpu::StoreOp::Store,
                    },
                })
            };
            let mut pass = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
                label: Some("gbuffer"),
                color_attachments: &[clear(&self.view_depth.view), clear(&self.normals.view), clear(&self.albedo.view)],
                depth_stencil_attachment: Some(wgpu::RenderPassDepthStencilAttachment {
                    view: &self.depth.view,
                    depth_ops: Some(wgpu::Operations { load: wgpu::LoadOp::Clear(0.0), store: wgpu::StoreOp::Store }),
                    stencil_ops: None,
                }),
                timestamp_writes: ts.writes(0, true, true),
                occlusion_query_set: None,
                multiview_mask: None,
            });
            pass.set_pipeline(&self.gbuffer.0);
            for (i, object) in self.scene.objects.iter().enumerate() {
                pass.set_bind_group(0, &self.gbuffer.1, &[(i as u64 * self.object_stride) as u32]);
                let mesh = &self.meshes[object.mesh.0];
                pass.set_vertex_buffer(0, mesh.positions.slice(..));
                pass.set_vertex_buffer(1, mesh.normals.slice(..));
                pass.set_index_buffer(mesh.indices.slice(..), wgpu::IndexFormat::Uint32);
                pass.draw_indexed(0..mesh.index_count, 0, 0..1);
            }
        }

        fullscreen(&mut encoder, "ssao", &self.ssao.0, &self.ssao.1, &self.ao[0].view, ts.writes(1, true, true));
        for i in 0..BLUR_REPEAT {
            let (read, write) = ((i % 2) as usize, ((i + 1) % 2) as usize);
            let writes = ts.writes(2, i == 0, i + 1 == BLUR_REPEAT);
            fullscreen(&mut encoder, "blur", &self.blur.0, &self.blur.1[read], &self.ao[write].view, writes);
        }
        fullscreen(
            &mut encoder,
            "lighting",
            &self.lighting.0,
            &self.lighting.1,
            &self.lit.view,
            ts.writes(3, true, true),
        );
        fullscreen(
            &mut encoder,
            "outline",
            &self.outline.0,
            &self.outline.1,
            &self.final_.view,
            ts.writes(4, true, true),
        );

        encoder.resolve_query_set(&ts.queries, 0..Timestamps::COUNT, &ts.resolve, 0);
        encoder.copy_buffer_to_buffer(&ts.resolve, 0, &ts.readback, 0, u64::from(Timestamps::COUNT) * 8);
        gpu.queue().submit([encoder.finish()]);
        let cpu_encode_ms = started.elapsed().as_secs_f64() * 1e3;
        let passes = ts.read(gpu)?;
        Ok(Sample { passes, cpu_encode_ms, uniforms_ms, wall_ms: started.elapsed().as_secs_f64() * 1e3 })
    }

    /// The output as RGBA8 bytes, row-major (rows unpadded from wgpu's 256-byte copy alignment).
    fn read_final(&self, gpu: &Gpu) -> Result<Vec<u8>> {
        let (w, h) = self.size;
        let row = w * 4;
        let padded = row.div_ceil(wgpu::COPY_BYTES_PER_ROW_ALIGNMENT) * wgpu::COPY_BYTES_PER_ROW_ALIGNMENT;
        let buffer = gpu.device().create_buffer(&wgpu::BufferDescriptor {
            label: Some("final readback"),
            size: u64::from(padded) * u64::from(h),
            usage: wgpu::BufferUsages::COPY_DST | wgpu::BufferUsages::MAP_READ,
            mapped_at_creation: false,
        });
        let mut encoder =
            gpu.device().create_command_encoder(&wgpu::CommandEncoderDescriptor { label: Some("readback") });
        encoder.copy_texture_to_buffer(
            self.final_.texture.as_image_copy(),
            wgpu::TexelCopyBufferInfo {
                buffer: &buffer,
                layout: wgpu::TexelCopyBufferLayout { offset: 0, bytes_per_row: Some(padded), rows_per_image: Some(h) },
            },
            wgpu::Extent3d { width: w, height: h, depth_or_array_layers: 1 },
        );
        gpu.queue().submit([encoder.finish()]);
        let mapped = map_read(gpu, &buffer)?;
        let bytes = mapped.chunks_exact(padded as usize).flat_map(|line| &line[..row as usize]).copied().collect();
        drop(mapped);
        buffer.unmap();
        Ok(bytes)
    }
}

/// A fullscreen triangle into one colour target.
fn fullscreen(
    encoder: &mut wgpu::CommandEncoder,
    label: &str,
    pipeline: &wgpu::RenderPipeline,
    group: &wgpu::BindGroup,
    target: &wgpu::TextureView,
    timestamp_writes: Option<wgpu::RenderPassTimestampWrites>,
) {
    let mut pass = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
        label: Some(label),
        color_attachments: &[Some(wgpu::RenderPassColorAttachment {
            view: target,
            depth_slice: None,
            resolve_target: None,
            // Clear, not load, as the harness does: the triangle covers every pixel either way.
            ops: wgpu::Operations { load: wgpu::LoadOp::Clear(wgpu::Color::TRANSPARENT), store: wgpu::StoreOp::Store },
        })],
        depth_stencil_attachment: None,
        timestamp_writes,
        occlusion_query_set: None,
        multiview_mask: None,
    });
    pass.set_pipeline(pipeline);
    pass.set_bind_group(0, group, &[]);
    pass.draw(0..3, 0..1);
}

// ---------------------------------------------------------------------------------------------------------------
// The harness: the RON file through load → compile → Renderer, timed the same way.
// ---------------------------------------------------------------------------------------------------------------

struct Harness {
    renderer: pipewright::Renderer,
}

impl Harness {
    fn new(gpu: &Gpu, root: &Path, size: (u32, u32)) -> Result<Self> {
        let pipeline = pipewright::load(&root.join(PIPELINE))?;
        let compiled = pipeline.compile(&CompileOptions::new(size.0, size.1))?;
        let names: Vec<&str> = compiled.plan.passes.iter().map(|p| p.name.as_str()).collect();
        ensure!(names == PASSES, "{PIPELINE} plans passes {names:?}; this bench writes {PASSES:?} by hand");
        Ok(Self { renderer: pipewright::Renderer::new(gpu, &pipeline, compiled.plan)? })
    }

    fn frame(&mut self, gpu: &Gpu) -> Result<Sample> {
        let started = Instant::now();
        let timings = self.renderer.executor.render(gpu, true)?.context("the harness returned no timings")?;
        let wall_ms = started.elapsed().as_secs_f64() * 1e3;
        ensure!(timings.passes.len() == PASSES.len(), "the harness timed {} passes", timings.passes.len());
        Ok(Sample {
            passes: std::array::from_fn(|p| timings.passes[p].ms),
            cpu_encode_ms: timings.cpu_encode_ms,
            uniforms_ms: f64::NAN,
            wall_ms,
        })
    }

    fn read_final(&self, gpu: &Gpu) -> Result<Vec<u8>> {
        let data = self.renderer.read_output(gpu)?;
        // Rgba8Unorm read back as byte / 255: round-trips exactly.
        Ok(data.texels.iter().flatten().map(|v| (v * 255.0).round().clamp(0.0, 255.0) as u8).collect())
    }
}

// ---------------------------------------------------------------------------------------------------------------
// Correctness: the same pipeline must give the same picture.
// ---------------------------------------------------------------------------------------------------------------

struct Match {
    differing_bytes: usize,
    differing_pixels: usize,
    max_abs: u8,
    flip_mean: f32,
}

impl Match {
    fn describe(&self, pixels: usize) -> String {
        if self.differing_bytes == 0 {
            format!("bit-identical ({pixels} pixels)")
        } else {
            format!(
                "{} of {pixels} pixels differ, max abs difference {}/255, FLIP mean {:.5}",
                self.differing_pixels, self.max_abs, self.flip_mean
            )
        }
    }
}

fn compare(hand: &[u8], harness: &[u8], size: (u32, u32)) -> Result<Match> {
    ensure!(hand.len() == harness.len(), "outputs have {} and {} bytes", hand.len(), harness.len());
    let differing_bytes = hand.iter().zip(harness).filter(|(a, b)| a != b).count();
    let differing_pixels = hand.chunks_exact(4).zip(harness.chunks_exact(4)).filter(|(a, b)| a != b).count();
    let max_abs = hand.iter().zip(harness).map(|(a, b)| a.abs_diff(*b)).max().unwrap_or(0);
    let flip_mean = if differing_bytes == 0 {
        0.0
    } else {
        let rgb = |rgba: &[u8]| rgba.chunks_exact(4).flat_map(|p| [p[0], p[1], p[2]]).collect::<Vec<u8>>();
        let (stats, _) = pipewright::bench::metrics::flip_rgb8(&rgb(harness), &rgb(hand), size.0, size.1)
            .map_err(|e| anyhow!("FLIP: {e}"))?;
        stats.mean
    };
    Ok(Match { differing_bytes, differing_pixels, max_abs, flip_mean })
}

// ---------------------------------------------------------------------------------------------------------------
// Timing: rounds alternate which path goes first, so drift (thermal, the other tenants of a shared CPU) lands on
// both; each round gives one ratio per figure.
// ---------------------------------------------------------------------------------------------------------------

#[derive(Default)]
struct Samples {
    hand: Vec<Vec<Sample>>,
    harness: Vec<Vec<Sample>>,
}

fn run_frames(frames: u32, warmup: u32, mut frame: impl FnMut() -> Result<Sample>) -> Result<Vec<Sample>> {
    for _ in 0..warmup {
        frame()?;
    }
    (0..frames).map(|_| frame()).collect()
}

fn measure(gpu: &Gpu, hand: &mut HandWritten, harness: &mut Harness, args: &Args) -> Result<Samples> {
    let mut samples = Samples::default();
    for round in 0..args.rounds {
        for path in 0..2 {
            if (round + path) % 2 == 0 {
                samples.hand.push(run_frames(args.frames, args.warmup, || hand.frame(gpu))?);
            } else {
                samples.harness.push(run_frames(args.frames, args.warmup, || harness.frame(gpu))?);
            }
        }
        eprintln!("round {}/{} done", round + 1, args.rounds);
    }
    Ok(samples)
}

fn med(samples: &[Sample], f: impl Fn(&Sample) -> f64) -> f64 {
    median(samples.iter().map(f).collect())
}

/// One figure of a frame (GPU total, CPU encode, wall).
type Figure = fn(&Sample) -> f64;

struct Ratio {
    median: f64,
    min: f64,
    max: f64,
}

/// harness / hand-written of a figure's per-round medians: the median over rounds and the range.
fn ratio(samples: &Samples, f: impl Fn(&Sample) -> f64 + Copy) -> Ratio {
    let per_round: Vec<f64> = samples.harness.iter().zip(&samples.hand).map(|(h, m)| med(h, f) / med(m, f)).collect();
    Ratio {
        median: median(per_round.clone()),
        min: per_round.iter().copied().fold(f64::INFINITY, f64::min),
        max: per_round.iter().copied().fold(f64::NEG_INFINITY, f64::max),
    }
}

// ---------------------------------------------------------------------------------------------------------------
// Report
// ---------------------------------------------------------------------------------------------------------------

fn report(gpu: &Gpu, args: &Args, matched: &Match, samples: &Samples, harness: &Harness) -> String {
    let hand: Vec<Sample> = samples.hand.concat();
    let harn: Vec<Sample> = samples.harness.concat();
    let (w, h) = args.size;
    let mut md = String::new();
    let _ = writeln!(md, "# Harness overhead: hand-written wgpu vs pipewright ({PIPELINE})\n");
    let args_text: Vec<String> = std::env::args().skip(1).filter(|a| a != "--bench").collect();
    let _ = writeln!(
        md,
        "Generated by `benches/handwritten.rs`; do not edit by hand. Regenerate (on a quiet machine: lavapipe's \
         \"GPU\" is the CPU, so other load moves both paths) with `cargo bench --bench handwritten -- {}`.\n",
        args_text.join(" ")
    );
    let conditions = gpu.timing_conditions();
    let _ = writeln!(md, "- timed on: {} (the harness)", conditions.line());
    let _ = writeln!(md, "- hand-written path: uniform blocks bound as uniform, {} build", conditions.profile);
    let _ = writeln!(md, "- size: {w}×{h}");
    let _ = writeln!(
        md,
        "- frames: {} × {} rounds per path ({} warm-up frames per path per round; rounds alternate which path goes first)",
        args.frames, args.rounds, args.warmup
    );
    let _ = writeln!(md, "- outputs: {}\n", matched.describe(w as usize * h as usize));

    // Medians over every timed frame of all rounds.
    let both = |f: &dyn Fn(&Sample) -> f64| (format!("{:.3}", med(&hand, f)), format!("{:.3}", med(&harn, f)));
    let mut rows = vec![("GPU total".to_owned(), both(&|s| s.gpu_total()))];
    for (p, name) in PASSES.iter().enumerate() {
        let label = if *name == "blur" { format!("  {name} (×{BLUR_REPEAT})") } else { format!("  {name}") };
        rows.push((label, both(&|s| s.passes[p])));
    }
    rows.push(("CPU encode".to_owned(), both(&|s| s.cpu_encode_ms)));
    let hand_writes = med(&hand, |s| s.uniforms_ms);
    let hand_rest = med(&hand, |s| s.cpu_encode_ms - s.uniforms_ms);
    rows.push(("  of which uniform writes".to_owned(), (format!("{hand_writes:.3}"), "(not split)".to_owned())));
    rows.push(("  of which the rest".to_owned(), (format!("{hand_rest:.3}"), "(not split)".to_owned())));
    rows.push(("wall frame".to_owned(), both(&|s| s.wall_ms)));
    let _ = writeln!(md, "| median, ms | hand-written | harness |");
    let _ = writeln!(md, "|---|---:|---:|");
    for (name, (a, b)) in rows {
        let _ = writeln!(md, "| {name} | {a} | {b} |");
    }

    if conditions.uniforms == UniformBinding::Uniform {
        let _ = writeln!(md, "\n| harness / hand-written | median of per-round ratios | range over rounds |");
        let _ = writeln!(md, "|---|---:|---:|");
        let figures: [(&str, Figure); 3] =
            [("GPU total", |s| s.gpu_total()), ("CPU encode", |s| s.cpu_encode_ms), ("wall frame", |s| s.wall_ms)];
        for (name, f) in figures {
            let r = ratio(samples, f);
            let _ = writeln!(md, "| {name} | {:.3} | {:.3}–{:.3} |", r.median, r.min, r.max);
        }
    } else {
        // The two paths ran different shaders' binding code: a ratio would measure the workaround, not the harness.
        let _ = writeln!(
            md,
            "\n**No ratio:** the harness bound uniform blocks as read-only storage (the lavapipe workaround of \
             `src/gpu/workaround.rs`) and the hand-written path as uniforms, so the two columns were timed under \
             different conditions. Run on a driver without the workaround (Mesa >= 23.1) or with \
             `PIPEWRIGHT_STORAGE_UNIFORMS=0` for a ratio."
        );
    }

    // What the CPU figures are made of: the harness skips unchanged uniform writes but does more bookkeeping.
    let stats = harness.renderer.executor.stats();
    let hand_frames = hand.len() as u64 + u64::from(args.rounds * args.warmup) + 1;
    let harness_encode = med(&harn, |s| s.cpu_encode_ms);
    let _ = writeln!(
        md,
        "\nUniform writes: the harness made {} `write_buffer` calls ({} bytes) in {} frames: it fills every block each \
         frame but writes only blocks whose bytes changed, so a static frame writes nothing. The hand-written path \
         writes its 5 buffers every frame ({} frames, median {hand_writes:.3} ms a frame including the matrix maths).",
        stats.uniform_writes, stats.uniform_bytes_written, stats.frames, hand_frames
    );
    let _ = writeln!(
        md,
        "Against the hand-written encode without its uniform writes ({hand_rest:.3} ms), the harness's \
         {harness_encode:.3} ms is {:.2}×: per frame it fills uniform blocks field by field from the plan (a match \
         per field, matrices recomputed per block and per object), compares them with the last bytes written, pushes \
         and pops a validation error scope around the frame, and walks the plan (per-iteration targets, bind-group \
         sets, dynamic offsets for every block of every object).",
        harness_encode / hand_rest
    );
    md
}

// ---------------------------------------------------------------------------------------------------------------

fn run() -> Result<bool> {
    let args = parse_args()?;
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let gpu = Gpu::new()?;
    ensure!(gpu.timestamps, "{} has no timestamp queries; this bench compares per-pass GPU times", gpu.describe());
    eprintln!("adapter: {}", gpu.describe());

    // The scene: data both paths share, loaded with the attributes gbuffer.wgsl reads (position, normal).
    let sources = pipewright::diag::Sources::new();
    let scene_source = pipewright::spec::load_scene_file(&sources, &root.join(SCENE), None)?;
    let scene = build_scene(&scene_source, AttributeNeeds { normals: true, uvs: false }, &sources)?;

    if let Some(path) = args.memory {
        return memory(&gpu, root, scene, &args, path);
    }
    let mut hand = HandWritten::new(&gpu, root, scene, args.size)?;
    let mut harness = Harness::new(&gpu, root, args.size)?;

    // Correctness first.
    hand.frame(&gpu)?;
    harness.frame(&gpu)?;
    if let Ok(errors) = gpu.uncaptured.lock()
        && !errors.is_empty()
    {
        bail!("GPU validation errors while rendering: {}", errors.join("; "));
    }
    let matched = compare(&hand.read_final(&gpu)?, &harness.read_final(&gpu)?, args.size)?;
    eprintln!("outputs: {}", matched.describe(args.size.0 as usize * args.size.1 as usize));
    if matched.flip_mean > FLIP_LIMIT {
        eprintln!("error: the outputs differ beyond FLIP mean {FLIP_LIMIT}: the two paths are not the same pipeline");
        return Ok(false);
    }

    let samples = measure(&gpu, &mut hand, &mut harness, &args)?;
    let md = report(&gpu, &args, &matched, &samples, &harness);
    println!("{md}");
    if let Some(out) = &args.out {
        std::fs::write(out, &md).with_context(|| format!("cannot write {}", out.display()))?;
        eprintln!("wrote {}", out.display());
    }
    Ok(true)
}

/// Resident set of this process now, KiB (`VmRSS` of /proc/self/status; 0 where there is none).
fn rss_kib() -> u64 {
    std::fs::read_to_string("/proc/self/status")
        .ok()
        .and_then(|s| {
            s.lines()
                .find_map(|l| l.strip_prefix("VmRSS:"))
                .and_then(|v| v.trim().trim_end_matches("kB").trim().parse().ok())
        })
        .unwrap_or(0)
}

/// `--memory`: one path, `args.frames` frames (each waits for its timestamps, as in the timing runs), resident memory
/// and wgpu-hal's counters printed after 20 frames and every 100 after; the growth per frame at the end. Tells a
/// leak of the harness (only `harness` grows) from one of the driver (both grow).
fn memory(gpu: &Gpu, root: &Path, scene: Scene, args: &Args, path: MemoryPath) -> Result<bool> {
    let mut hand = None;
    let mut harness = None;
    match path {
        MemoryPath::Hand => hand = Some(HandWritten::new(gpu, root, scene, args.size)?),
        MemoryPath::Harness => harness = Some(Harness::new(gpu, root, args.size)?),
    }
    let mut frame = |gpu: &Gpu| -> Result<Sample> {
        match (&mut hand, &mut harness) {
            (Some(h), _) => h.frame(gpu),
            (_, Some(h)) => h.frame(gpu),
            _ => bail!("no path"),
        }
    };
    let mut at_20 = None;
    for n in 1..=args.frames {
        frame(gpu)?;
        if n == 20 || n % 100 == 0 || n == args.frames {
            let c = gpu.counters();
            let rss = rss_kib();
            println!(
                "{path:?} frame {n}: RSS {rss} KiB, hal buffers {} ({} B), textures {} ({} B), command encoders {}, \
                 allocations {}",
                c.buffers, c.buffer_memory, c.textures, c.texture_memory, c.command_encoders, c.memory_allocations
            );
            if n == 20 {
                at_20 = Some(rss);
            }
        }
    }
    if let Some(start) = at_20 {
        let grown = rss_kib().saturating_sub(start);
        let per_frame = grown as f64 / f64::from(args.frames.saturating_sub(20).max(1));
        println!(
            "{path:?}: RSS grew {grown} KiB from frame 20 to frame {} ({per_frame:.1} KiB per frame)",
            args.frames
        );
    }
    Ok(true)
}

fn main() -> ExitCode {
    env_logger::init();
    match run() {
        Ok(true) => ExitCode::SUCCESS,
        Ok(false) => ExitCode::FAILURE,
        Err(e) => {
            eprintln!("error: {e:#}");
            ExitCode::FAILURE
        }
    }
}
