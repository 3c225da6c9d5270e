//! Running a bench: every sweep point is rendered (warm-up, then timed frames), its AO compared with the ray-traced
//! reference for the same pixels and camera, and its final image compared with the same pipeline fed ground-truth AO.

use std::collections::HashMap;
use std::path::{Path, PathBuf};

use super::metrics::{AoError, ao_error, flip_rgb8};
use super::report::BenchPoint;
use super::sweep::{self, Point, Sweep};
use crate::gpu::{Gpu, TextureData, TimingSource};
use crate::graph::{CompileOptions, PlannedPassKind};
use crate::reference::{AoParams, ReferenceImage, reference_camera, reference_scene, trace_ao};
use crate::spec::{Cull, TextureInit};
use crate::{Error, Pipeline, Renderer};

/// What to bench and how.
#[derive(Clone, Debug)]
pub struct BenchOptions {
    /// Pipeline files (variants as whole files); the first is the baseline unless `baseline` says otherwise.
    pub pipelines: Vec<PathBuf>,
    /// Sweeps, crossed.
    pub sweeps: Vec<Sweep>,
    /// Output size at scale 1.
    pub size: (u32, u32),
    /// Timed frames per point, after one warm-up frame.
    pub frames: u32,
    /// The texture whose final version is the AO to judge (`ao`), or `NAME@PASS` for it right after a pass.
    pub ao: String,
    /// A second AO texture to judge too, typically the raw AO before the blur (`ao@ssao`).
    pub raw_ao: Option<String>,
    /// The configuration marked as the paper's: this file as written.
    pub baseline: PathBuf,
    /// Reference samples per pixel.
    pub spp: u32,
    /// Reference AO radius, world units.
    pub radius: f32,
    /// Reference seed.
    pub seed: u64,
    /// Show progress bars while tracing.
    pub progress: bool,
}

/// A finished bench.
pub struct BenchResult {
    /// One per point, in sweep order.
    pub points: Vec<BenchPoint>,
    /// The references traced: per scene file and size, named `SCENE-WxH` (the scene file's stem).
    pub references: Vec<(String, ReferenceImage)>,
    /// Things worth saying that did not stop the bench (an AO texture of another size, ...).
    pub notes: Vec<String>,
}

/// A traced reference is reused for every point with the same scene file (by stem) and size.
type ReferenceKey = (String, (u32, u32));

fn scaled(size: (u32, u32), scale: f32) -> (u32, u32) {
    let s = |v: u32| ((v as f32 * scale).round() as u32).max(1);
    (s(size.0), s(size.1))
}

/// Runs every point of `options` on `gpu`.
pub fn run(gpu: &Gpu, options: &BenchOptions) -> Result<BenchResult, Error> {
    let mut loaded = Vec::new();
    for path in &options.pipelines {
        loaded.push((path.clone(), crate::load(path)?));
    }
    let points = sweep::points(&loaded, &options.sweeps).map_err(Error::Usage)?;
    let mut references: HashMap<ReferenceKey, ReferenceImage> = HashMap::new();
    let mut result = BenchResult { points: Vec::new(), references: Vec::new(), notes: Vec::new() };
    for (index, point) in points.iter().enumerate() {
        eprintln!("[{}/{}] {}", index + 1, points.len(), point.label());
        let Some(mut pipeline) = loaded.iter().find(|(p, _)| p == &point.pipeline).map(|(_, p)| p.clone()) else {
            continue;
        };
        sweep::apply(&mut pipeline, &point.settings).map_err(Error::Usage)?;
        let measured = measure(gpu, &pipeline, point, options, &mut references, &mut result.notes)?;
        result.points.push(measured);
    }
    let mut traced: Vec<_> = references.into_iter().collect();
    traced.sort_by(|a, b| a.0.cmp(&b.0));
    result.references =
        traced.into_iter().map(|((scene, size), image)| (format!("{scene}-{}x{}", size.0, size.1), image)).collect();
    Ok(result)
}

fn measure(
    gpu: &Gpu,
    pipeline: &Pipeline,
    point: &Point,
    options: &BenchOptions,
    references: &mut HashMap<ReferenceKey, ReferenceImage>,
    notes: &mut Vec<String>,
) -> Result<BenchPoint, Error> {
    let size = scaled(options.size, point.scale);
    // `--ao NAME` / `--raw-ao NAME` are read after the frame: retain them (`NAME@PASS` renders a probe of its own).
    let read_back = [Some(&options.ao), options.raw_ao.as_ref()].into_iter().flatten().filter(|n| !n.contains('@'));
    let plan = pipeline.compile(&CompileOptions::new(size.0, size.1).retaining(read_back))?.plan;
    let cull = plan
        .passes
        .iter()
        .find_map(|p| match p.kind {
            PlannedPassKind::Scene { cull, .. } => Some(cull),
            PlannedPassKind::Fullscreen => None,
        })
        .unwrap_or(Cull::Back);
    let mut renderer = Renderer::new(gpu, pipeline, plan)?;
    let timings = renderer.render(gpu, options.frames.max(1) + 1, true)?;
    let output = renderer.read_output(gpu)?;
    let label = point.label();

    // Pipelines that draw different scene files get references of their own.
    let scene_name = match &pipeline.loaded.scene {
        Some(source) => {
            let path = pipeline.loaded.sources.path(source.file);
            path.file_stem().map_or_else(|| path.display().to_string(), |s| s.to_string_lossy().into_owned())
        }
        None => String::from("no-scene"),
    };
    let reference = match references.entry((scene_name, size)) {
        std::collections::hash_map::Entry::Occupied(traced) => traced.into_mut(),
        std::collections::hash_map::Entry::Vacant(slot) => {
            let Some(scene) = renderer.executor.scene() else {
                return Err(Error::Usage(format!("{label}: the pipeline draws no scene, so there is no AO to judge")));
            };
            eprintln!(
                "tracing the reference at {}×{} ({} spp, radius {})",
                size.0, size.1, options.spp, options.radius
            );
            let camera = reference_camera(&scene.camera, size, cull);
            let params = AoParams { samples_per_pixel: options.spp, radius: options.radius, seed: options.seed };
            slot.insert(trace_ao(&reference_scene(scene), &camera, &params, options.progress))
        }
    };
    let reference: &ReferenceImage = reference;

    let ao = read_ao(gpu, pipeline, &renderer, &options.ao, size)?;
    let error = judge(&ao, reference, &label, &options.ao, notes)?;
    let raw = match &options.raw_ao {
        Some(name) => {
            let raw = read_ao(gpu, pipeline, &renderer, name, size)?;
            Some(judge(&raw, reference, &label, name, notes)?.rmse)
        }
        None => None,
    };
    let flip = match fed_ground_truth(gpu, pipeline, &options.ao, size, reference) {
        Ok(Some(truth)) => {
            let (stats, _) = flip_rgb8(&rgb8(&truth), &rgb8(&output), size.0, size.1).map_err(Error::Usage)?;
            Some(stats)
        }
        Ok(None) => None,
        Err(error) => {
            notes.push(format!("{label}: no toon comparison with ground-truth AO: {error}"));
            None
        }
    };
    let (passes, source, gpu_ms) = match &timings {
        Some(t) => (
            t.passes.iter().map(|p| (p.name.clone(), p.ms)).collect(),
            match t.source {
                TimingSource::GpuTimestamps => "timestamps".to_owned(),
                TimingSource::CpuFallback => "cpu (fallback)".to_owned(),
            },
            t.total_ms(),
        ),
        None => (Vec::new(), "none".to_owned(), f64::NAN),
    };
    let pipeline_name = point.pipeline.file_stem().map_or_else(String::new, |s| s.to_string_lossy().into_owned());
    Ok(BenchPoint {
        label,
        pipeline: pipeline_name,
        settings: point.settings.clone(),
        is_paper: same_file(&point.pipeline, &options.baseline) && point.settings.is_empty(),
        gpu_ms,
        passes,
        timing_source: source,
        ao_rmse: error.rmse,
        ao_rmse_unfitted: error.rmse_unfitted,
        raw_ao_rmse: raw,
        ao_bias: error.bias,
        remap: error.remap,
        flip_mean: flip.map(|f| f64::from(f.mean)),
        flip_p99: flip.map(|f| f64::from(f.p99)),
    })
}

fn same_file(a: &Path, b: &Path) -> bool {
    match (std::fs::canonicalize(a), std::fs::canonicalize(b)) {
        (Ok(a), Ok(b)) => a == b,
        _ => a == b,
    }
}

fn judge(
    ao: &TextureData,
    reference: &ReferenceImage,
    label: &str,
    name: &str,
    notes: &mut Vec<String>,
) -> Result<AoError, Error> {
    let values: Vec<f32> = ao.texels.iter().map(|t| t[0]).collect();
    let error = ao_error(&values, reference).map_err(|e| Error::Usage(format!("{label}: `{name}`: {e}")))?;
    if error.non_finite > 0 {
        notes.push(format!("{label}: `{name}` has {} NaN or infinite geometry pixels (left out)", error.non_finite));
    }
    Ok(error)
}

/// The AO texture `name` (`NAME` at the end of the frame, or `NAME@PASS`) at `size`.
fn read_ao(
    gpu: &Gpu,
    pipeline: &Pipeline,
    renderer: &Renderer,
    name: &str,
    size: (u32, u32),
) -> Result<TextureData, Error> {
    let data = if name.contains('@') {
        let plan = pipeline.compile(&CompileOptions::new(size.0, size.1).showing(name))?.plan;
        let mut probe = Renderer::new(gpu, pipeline, plan)?;
        probe.render(gpu, 1, false)?;
        probe.read_output(gpu)?
    } else {
        let plan = renderer.executor.plan();
        let id = plan.texture_by_name(name).ok_or_else(|| Error::Usage(format!("no texture named `{name}`")))?;
        renderer.executor.read(gpu, id)?
    };
    if (data.width, data.height) != size {
        return Err(Error::Usage(format!(
            "`{name}` is {}×{}, the output {}×{}: only full-resolution AO is compared",
            data.width, data.height, size.0, size.1
        )));
    }
    Ok(data)
}

/// The pipeline's output with every pass that writes the AO texture disabled and the reference AO uploaded in its
/// place: the same lighting and outlines, fed ground truth. `None` when the output *is* the AO (nothing to compare).
fn fed_ground_truth(
    gpu: &Gpu,
    pipeline: &Pipeline,
    ao: &str,
    size: (u32, u32),
    reference: &ReferenceImage,
) -> Result<Option<TextureData>, Error> {
    let name = ao.split('@').next().unwrap_or(ao);
    let mut fed = pipeline.clone();
    let spec = &mut fed.loaded.doc.value;
    if spec.output == name {
        return Ok(None);
    }
    let Some(texture) = spec.textures.get_mut(name) else {
        return Err(Error::Usage(format!("no texture named `{name}`")));
    };
    // Initial content makes reading it without a writer legal, and keeps the executor from aliasing it.
    texture.init = Some(TextureInit::Constant([1.0; 4]));
    for pass in &mut spec.passes {
        if pass.common.writes.iter().any(|w| w == name) {
            pass.common.enabled = false;
        }
    }
    let plan = fed.compile(&CompileOptions::new(size.0, size.1))?.plan;
    let id = plan.texture_by_name(name).ok_or_else(|| Error::Usage(format!("no texture named `{name}`")))?;
    if plan.textures[id.0].physical.is_empty() {
        return Ok(None);
    }
    let renderer = Renderer::new(gpu, &fed, plan)?;
    renderer.executor.upload(gpu, id, &reference.ao_texels())?;
    let mut renderer = renderer;
    renderer.render(gpu, 1, false)?;
    Ok(Some(renderer.read_output(gpu)?))
}

fn rgb8(data: &TextureData) -> Vec<u8> {
    crate::output::Rgb8::from_texture(data).pixels
}
