//! [`Executor::new`]: checks the plan against the device, then builds what it needs, one function per kind of object
//! (textures and views, samplers, meshes, shader modules, passes in `pass.rs`, the timing ring), each object inside
//! an error scope and labelled. A pass is built in `pass` (layouts, uniform blocks, bind groups) with its pipeline by
//! kind (`raster`, `compute`); storage buffers in `buffers`, the objects' albedo textures in `albedo`.

mod albedo;
mod buffers;
mod compute;
mod pass;
mod raster;

use std::collections::{BTreeSet, HashMap, VecDeque};

use self::pass::{ShaderModules, build_pass};
use super::meshes::{GpuMesh, MeshBuffers, upload_meshes};
use super::objects::{
    BlockBinding, Executor, FULLSCREEN_VS, FrameStats, GpuPass, MAX_FRAMES_IN_FLIGHT, ResourceReport, Shared,
    default_camera,
};
use super::views::{Made, TextureViews};
use crate::gpu::context::{Gpu, GpuError};
use crate::gpu::formats::{encode_texels, init_texels, wgpu_format};
use crate::gpu::timings::TimestampRing;
use crate::graph::{PhysicalTexture, Plan, dimension, level_size};
use crate::scene::Scene;
use crate::spec::{AddressMode, Compare, Dimension, Filter, TextureInit};
use crate::texture_data::downsample;

impl Executor {
    /// Allocates and builds everything `plan` needs. `scene` must be given when the plan draws it.
    pub fn new(gpu: &Gpu, plan: Plan, scene: Option<Scene>) -> Result<Self, GpuError> {
        Self::with_meshes(gpu, plan, scene, None)
    }

    /// As [`Executor::new`], drawing from `meshes` (another executor's, see [`Executor::mesh_buffers`]) instead of
    /// uploading the scene again, when they were made from this scene with the attributes this plan reads. The
    /// caller promises `scene` is the scene those buffers came from (unchanged files); mesh and index counts are
    /// checked, and anything that does not fit is uploaded anew.
    pub fn with_meshes(
        gpu: &Gpu,
        plan: Plan,
        scene: Option<Scene>,
        meshes: Option<MeshBuffers>,
    ) -> Result<Self, GpuError> {
        check_limits(gpu, &plan)?;
        if plan.draws_scene && scene.is_none() {
            return Err(GpuError::Unsupported("the plan draws a scene but none was loaded".into()));
        }
        let (textures, views) = create_textures(gpu, &plan)?;
        let samplers = create_samplers(gpu, &plan)?;
        let buffers = buffers::create_buffers(gpu, &plan)?;
        let meshes = match (&scene, meshes) {
            (Some(scene), Some(given)) if plan.draws_scene && given.fits(scene, &plan.attributes) => given.meshes,
            (Some(scene), _) if plan.draws_scene => upload_meshes(gpu, scene, &plan.attributes)?,
            _ => Vec::new(),
        };
        let instances = match &scene {
            Some(scene) if plan.draws_scene => super::meshes::upload_instances(gpu, scene, &plan.attributes)?,
            _ => Vec::new(),
        };
        let fullscreen_vs = gpu.builtin_shader("fullscreen_vs", FULLSCREEN_VS)?;
        let object_albedo = match &scene {
            Some(scene) if plan.reads_albedo() => albedo::object_albedo_views(gpu, scene)?,
            _ => Vec::new(),
        };
        let shared = Shared {
            gpu,
            plan: &plan,
            views: &views,
            samplers: &samplers,
            buffers: &buffers,
            fullscreen_vs: &fullscreen_vs,
            binding: BlockBinding::for_device(gpu),
            object_count: scene.as_ref().map_or(1, |s| s.objects.len().max(1)) as u64,
            object_albedo: &object_albedo,
        };
        let mut modules = ShaderModules::default();
        let mut passes = Vec::with_capacity(plan.passes.len());
        for pass in &plan.passes {
            passes.push(build_pass(&shared, pass, &mut modules)?);
        }
        let timer = if gpu.timestamps && !plan.passes.is_empty() {
            Some(TimestampRing::new(gpu, plan.passes.iter().map(|p| p.name.clone()).collect())?)
        } else {
            None
        };
        Ok(Self {
            uniform_values: plan.uniforms.iter().map(|u| u.spec.clone()).collect(),
            camera: scene.as_ref().map_or_else(default_camera, |s| s.camera),
            resources: resource_report(&plan, &passes, &meshes, &instances),
            labels: pass_labels(&plan),
            captures: Vec::new(),
            plan,
            textures,
            views,
            buffers,
            passes,
            meshes,
            instances,
            scene,
            timer,
            in_flight: VecDeque::with_capacity(MAX_FRAMES_IN_FLIGHT),
            collected: Vec::new(),
            frame: 0,
            time: 0.0,
            time_delta: 0.0,
            date: None,
            mouse: [0.0; 4],
            stats: FrameStats::default(),
            // Written by the first frame, on the thread that renders: a queue write here would wait for the frame
            // another thread has in flight (lavapipe runs a submission inside `submit`), so a reload built beside a
            // running frame would take a frame longer.
            init_pending: std::sync::atomic::AtomicBool::new(true),
        })
    }
}

/// Refuses a plan whose textures exceed the device's size limit, naming the texture.
fn check_limits(gpu: &Gpu, plan: &Plan) -> Result<(), GpuError> {
    let limits = gpu.device.limits();
    let (max, max_layers, max_3d) =
        (limits.max_texture_dimension_2d, limits.max_texture_array_layers, limits.max_texture_dimension_3d);
    for physical in &plan.physical {
        let layers = dimension::layers(physical.dimension);
        let over = match physical.dimension {
            Dimension::D3(_) => physical.size.0.max(physical.size.1).max(layers) > max_3d,
            _ => layers > max_layers,
        };
        if over {
            return Err(GpuError::Unsupported(format!(
                "texture `{}` ({}) is over this device's limits ({max_layers} layers, 3D sides of {max_3d})",
                physical.label,
                dimension::written(physical.dimension)
            )));
        }
        if physical.size.0.max(physical.size.1) > max {
            return Err(GpuError::Unsupported(format!(
                "texture `{}` is {}×{}, above this device's limit of {max} pixels per side",
                physical.label, physical.size.0, physical.size.1
            )));
        }
    }
    Ok(())
}

/// Render-pass labels, per pass and iteration, made once so a frame formats nothing.
fn pass_labels(plan: &Plan) -> Vec<Vec<String>> {
    plan.passes
        .iter()
        .map(|pass| match pass.repeat {
            1 => vec![pass.name.clone()],
            n => (0..n).map(|i| format!("{} #{i}", pass.name)).collect(),
        })
        .collect()
}

/// The allocation a GPU texture lives in (its own when the plan aliases nothing).
fn allocation_of(plan: &Plan, index: usize) -> usize {
    plan.allocation.get(index).copied().unwrap_or(usize::MAX - index)
}

/// One wgpu texture per allocation; GPU textures that alias share its handle (wgpu handles are reference counted).
fn create_textures(gpu: &Gpu, plan: &Plan) -> Result<(Vec<wgpu::Texture>, TextureViews), GpuError> {
    let mut allocations: HashMap<usize, (wgpu::Texture, Made)> = HashMap::new();
    let mut textures = Vec::with_capacity(plan.physical.len());
    let mut views = TextureViews::with_capacity(plan.physical.len());
    for (index, physical) in plan.physical.iter().enumerate() {
        let allocation = allocation_of(plan, index);
        if let Some((texture, made)) = allocations.get(&allocation) {
            textures.push(texture.clone());
            views.push(made.clone());
            continue;
        }
        let label = plan
            .physical
            .iter()
            .enumerate()
            .filter(|(i, _)| allocation_of(plan, *i) == allocation)
            .map(|(_, p)| p.label.as_str())
            .collect::<Vec<_>>()
            .join("+");
        let mut usage =
            wgpu::TextureUsages::TEXTURE_BINDING | wgpu::TextureUsages::COPY_SRC | wgpu::TextureUsages::COPY_DST;
        if physical.format.is_color_renderable() || physical.format.is_depth() {
            usage |= wgpu::TextureUsages::RENDER_ATTACHMENT;
        }
        // Only where a compute pass binds it: most formats (sRGB, depth, 16-bit single-channel) cannot be storage.
        let storage = plan.physical.iter().enumerate().any(|(i, p)| p.storage && allocation_of(plan, i) == allocation);
        if storage {
            usage |= wgpu::TextureUsages::STORAGE_BINDING;
        }
        let (texture, made) = gpu.scoped(&format!("texture `{label}`"), |d| {
            let (width, height) = physical.size;
            let depth_or_array_layers = dimension::layers(physical.dimension);
            let texture = d.create_texture(&wgpu::TextureDescriptor {
                label: Some(&label),
                size: wgpu::Extent3d { width, height, depth_or_array_layers },
                mip_level_count: physical.mip_levels.max(1),
                sample_count: 1,
                dimension: match physical.dimension {
                    Dimension::D3(_) => wgpu::TextureDimension::D3,
                    _ => wgpu::TextureDimension::D2,
                },
                format: wgpu_format(physical.format),
                usage,
                view_formats: &[],
            });
            let made = TextureViews::make(&texture, &label, physical.mip_levels, physical.dimension);
            (texture, made)
        })?;
        allocations.insert(allocation, (texture.clone(), made.clone()));
        views.push(made);
        textures.push(texture);
    }
    Ok((textures, views))
}

/// One sampler per sampler of the plan, labelled with its name.
fn create_samplers(gpu: &Gpu, plan: &Plan) -> Result<Vec<wgpu::Sampler>, GpuError> {
    let mut samplers = Vec::with_capacity(plan.samplers.len());
    for (name, spec) in &plan.samplers {
        let filter = match spec.filter {
            Filter::Linear => wgpu::FilterMode::Linear,
            Filter::Nearest => wgpu::FilterMode::Nearest,
        };
        let address = match spec.address {
            AddressMode::ClampToEdge => wgpu::AddressMode::ClampToEdge,
            AddressMode::Repeat => wgpu::AddressMode::Repeat,
            AddressMode::MirrorRepeat => wgpu::AddressMode::MirrorRepeat,
        };
        let sampler = gpu.scoped(&format!("sampler `{name}`"), |d| {
            d.create_sampler(&wgpu::SamplerDescriptor {
                label: Some(name),
                address_mode_u: address,
                address_mode_v: address,
                address_mode_w: address,
                mag_filter: filter,
                min_filter: filter,
                compare: spec.compare.map(compare_function),
                ..Default::default()
            })
        })?;
        samplers.push(sampler);
    }
    Ok(samplers)
}

/// A comparison sampler's function as wgpu names it.
fn compare_function(compare: Compare) -> wgpu::CompareFunction {
    match compare {
        Compare::Never => wgpu::CompareFunction::Never,
        Compare::Less => wgpu::CompareFunction::Less,
        Compare::LessEqual => wgpu::CompareFunction::LessEqual,
        Compare::Equal => wgpu::CompareFunction::Equal,
        Compare::GreaterEqual => wgpu::CompareFunction::GreaterEqual,
        Compare::Greater => wgpu::CompareFunction::Greater,
        Compare::NotEqual => wgpu::CompareFunction::NotEqual,
        Compare::Always => wgpu::CompareFunction::Always,
    }
}

/// Uploads the initial content (`init:`) of every texture that has one, into every mip level: an image's levels
/// are its box-filtered reductions (`texture_data::downsample`), other content is made at each level's size.
pub(super) fn upload_init_content(gpu: &Gpu, plan: &Plan, textures: &[wgpu::Texture]) -> Result<(), GpuError> {
    for (index, physical) in plan.physical.iter().enumerate() {
        let Some(init) = &physical.init else {
            // wgpu counts a render pass into one slice of a 3D texture as initialising the whole level, so the slices
            // no pass writes would keep whatever the memory held: zero them once (a 3D texture has one level).
            if let Dimension::D3(depth) = physical.dimension {
                let zeros = vec![[0.0; 4]; (physical.size.0 * physical.size.1 * depth) as usize];
                upload_texels(gpu, physical, &textures[index], (0, physical.size), &zeros, false)?;
            }
            continue;
        };
        let signed = matches!(init, TextureInit::RandomVectors { .. });
        // Layers lie one after the other, as rows of one image `layers` times as tall (an image has its layers too).
        let layers = dimension::layers(physical.dimension);
        let mut texels = match &physical.image {
            Some(image) => image.texels.clone(),
            None => init_texels(init, physical.size.0, physical.size.1 * layers),
        };
        for level in 0..physical.mip_levels.max(1) {
            let size = level_size(physical.size, level);
            if level > 0 {
                texels = match &physical.image {
                    Some(_) => downsample_layers(&texels, level_size(physical.size, level - 1), size, layers),
                    None => init_texels(init, size.0, size.1 * layers),
                };
            }
            upload_texels(gpu, physical, &textures[index], (level, size), &texels, signed)?;
        }
    }
    Ok(())
}

/// [`downsample`] of each of `layers` layers (one after the other) from `from` to `to`.
fn downsample_layers(texels: &[[f32; 4]], from: (u32, u32), to: (u32, u32), layers: u32) -> Vec<[f32; 4]> {
    let per_layer = (from.0 * from.1) as usize;
    texels.chunks(per_layer.max(1)).take(layers as usize).flat_map(|layer| downsample(layer, from, to)).collect()
}

/// Writes RGBA f32 `texels` into mip level `level` (of `size`) of `texture`, in its format: every layer, one after
/// the other.
pub(super) fn upload_texels(
    gpu: &Gpu,
    physical: &PhysicalTexture,
    texture: &wgpu::Texture,
    (level, size): (u32, (u32, u32)),
    texels: &[[f32; 4]],
    signed: bool,
) -> Result<(), GpuError> {
    let bytes = encode_texels(physical.format, texels, signed)
        .map_err(|reason| GpuError::Unsupported(format!("texture `{}`: {reason}", physical.label)))?;
    gpu.queue.write_texture(
        wgpu::TexelCopyTextureInfo {
            texture,
            mip_level: level,
            origin: wgpu::Origin3d::ZERO,
            aspect: wgpu::TextureAspect::All,
        },
        &bytes,
        wgpu::TexelCopyBufferLayout {
            offset: 0,
            bytes_per_row: Some(size.0 * physical.format.bytes_per_texel()),
            rows_per_image: Some(size.1),
        },
        wgpu::Extent3d { width: size.0, height: size.1, depth_or_array_layers: dimension::layers(physical.dimension) },
    );
    Ok(())
}

/// Counts what [`Executor::new`] made (its own records, not the driver's).
fn resource_report(plan: &Plan, passes: &[GpuPass], meshes: &[GpuMesh], instances: &[wgpu::Buffer]) -> ResourceReport {
    let mut distinct = BTreeSet::new();
    let mut report = ResourceReport::default();
    for (index, physical) in plan.physical.iter().enumerate() {
        if distinct.insert(allocation_of(plan, index)) {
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
    report.vertex_buffers += instances.len();
    report.vertex_bytes += instances.iter().map(wgpu::Buffer::size).sum::<u64>();
    for pass in passes {
        report.pipelines += 1;
        report.uniform_buffers += pass.blocks.len();
        report.uniform_bytes += pass.blocks.iter().map(|b| b.buffer.size()).sum::<u64>();
        report.bind_groups += pass.bind_groups.iter().map(Vec::len).sum::<usize>();
    }
    report
}
