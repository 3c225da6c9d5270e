//! Running a bench: every sweep point is built and rendered once, its AO compared with the ray-traced reference for
//! the same pixels and camera, and its final image compared with the same pipeline fed ground-truth AO. Then every
//! point is timed in interleaved rounds (A B C … A B C …), so a burst of load on a shared machine hits every
//! configuration alike; each point reports the median of its round medians and the spread (lowest and highest round),
//! and, on a CPU adapter, the process CPU time per frame. A "no AO" row (a constant AO of 1) is judged against every
//! reference the bench traced.

use std::path::{Path, PathBuf};

use super::BenchError;
use super::metrics::{AoError, ao_error, flip_rgb8};
use super::point::{BenchPoint, SceneError, Split};
use super::pool::{no_ao_rows, pool_scenes};
use super::references::{ReferenceKey, References, key_of};
use super::sweep::{self, Point, Sweep};
use crate::gpu::{FrameTimings, Gpu, TextureData, TimingSource, median};
use crate::graph::{CompileOptions, Plan};
use crate::process::process_cpu_time;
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
    /// Timed frames per point and round, after one warm-up frame.
    pub frames: u32,
    /// Interleaved timing rounds (every point once per round); the spread over rounds decides ranking claims.
    pub rounds: u32,
    /// The scene set: every point is judged on each of these scene files (in place of the pipeline's own scene) and
    /// its error pooled over them; empty: each pipeline's own scene. Times are taken on the first scene. With a
    /// validation split, this is the train split.
    pub scenes: Vec<PathBuf>,
    /// The validation split of the set (`--scenes SET`): every point is also judged on these scene files, apart; its
    /// error pooled over them is the headline ([`BenchPoint::ao`]) and the train split's stands beside it
    /// ([`BenchPoint::train`]). Empty: no split.
    pub validation: Vec<PathBuf>,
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
    /// Show progress: a line per point and timing round, bars while tracing.
    pub progress: bool,
    /// The folder where traced references are kept across runs ([`super::references`]); `None`: this run only.
    pub reference_cache: Option<PathBuf>,
    /// Keep each point's judged AO on each scene, for its error map (`bench --error-maps`; off: nothing is kept).
    pub error_maps: bool,
}

/// One point's AO as judged on one scene, kept for its error map ([`BenchOptions::error_maps`]).
#[derive(Clone, Debug)]
pub struct JudgedAo {
    /// The point's label.
    pub label: String,
    /// The reference it was judged against (a name of [`BenchResult::references`]).
    pub reference: String,
    /// The AO as judged (at the reference's size), one value a pixel.
    pub ao: Vec<f32>,
}

/// A finished bench.
pub struct BenchResult {
    /// One per point, in sweep order.
    pub points: Vec<BenchPoint>,
    /// The references traced: per scene file and size, named `SCENE-WxH` (the scene file's stem).
    pub references: Vec<(String, ReferenceImage)>,
    /// Things worth saying that did not stop the bench (an AO texture of another size, ...).
    pub notes: Vec<String>,
    /// Each point's AO per scene, when [`BenchOptions::error_maps`] asked for them.
    pub error_maps: Vec<JudgedAo>,
}

fn scaled(size: (u32, u32), scale: f32) -> (u32, u32) {
    let s = |v: u32| ((v as f32 * scale).round() as u32).max(1);
    (s(size.0), s(size.1))
}

/// A point built and judged, waiting for its timing rounds.
struct Prepared {
    renderer: Renderer,
    point: BenchPoint,
    /// The AO judged per scene (only with `error_maps`).
    judged_ao: Vec<JudgedAo>,
}

/// Runs every point of `options` on `gpu` (references in memory, and in `options.reference_cache`).
pub fn run(gpu: &Gpu, options: &BenchOptions) -> Result<BenchResult, Error> {
    let mut references = References::new(options.reference_cache.clone());
    let configured = configure(options)?;
    run_configured(gpu, &configured, options, &mut references)
}

/// Every point of `options`' sweeps over its pipelines, each with its pipeline loaded and the point's settings
/// applied (the file as written first).
pub fn configure(options: &BenchOptions) -> Result<Vec<(Point, Pipeline)>, Error> {
    let mut loaded = Vec::new();
    for path in &options.pipelines {
        loaded.push((path.clone(), crate::load(path)?));
    }
    let points = sweep::points(&loaded, &options.sweeps)?;
    let mut configured = Vec::new();
    for point in points {
        let mut pipeline = loaded
            .iter()
            .find(|(p, _)| p == &point.pipeline)
            .map(|(_, p)| p.clone())
            .ok_or_else(|| BenchError::NotLoaded { label: point.label() })?;
        sweep::apply(&mut pipeline, &point.settings)?;
        configured.push((point, pipeline));
    }
    Ok(configured)
}

/// The scenes every point is judged on, with their split: the set's (train split first), or the pipeline's own.
fn scene_splits(options: &BenchOptions) -> Vec<(Option<&PathBuf>, Split)> {
    let mut scenes: Vec<(Option<&PathBuf>, Split)> = options.scenes.iter().map(|s| (Some(s), Split::Train)).collect();
    if scenes.is_empty() {
        scenes.push((None, Split::Train));
    }
    scenes.extend(options.validation.iter().map(|s| (Some(s), Split::Validation)));
    scenes
}

/// Benches `configured` points (each with its pipeline as it is to be measured: settings applied) as [`run`] does,
/// judging against `references`, which keeps what it traces for later calls (a tune's every evaluation).
pub fn run_configured(
    gpu: &Gpu,
    configured: &[(Point, Pipeline)],
    options: &BenchOptions,
    references: &mut References,
) -> Result<BenchResult, Error> {
    // The references in the order points first used them: the no-AO rows follow that order (the paper's first).
    let mut used: Vec<(ReferenceKey, Split)> = Vec::new();
    let mut notes = Vec::new();
    let mut prepared = Vec::new();
    let scenes = scene_splits(options);
    for (index, (point, pipeline)) in configured.iter().enumerate() {
        if options.progress {
            eprintln!("[{}/{}] {}", index + 1, configured.len(), point.label());
        }
        let mut pipeline = pipeline.clone();
        let mut renderer = None;
        let mut judged = Vec::new();
        let mut judged_ao = Vec::new();
        for (scene, split) in &scenes {
            if let Some(scene) = scene {
                pipeline.replace_scene(scene)?;
            }
            let (ready, key) = prepare(gpu, &pipeline, (point, *split), options, references, &mut notes)?;
            if !used.contains(&(key.clone(), *split)) {
                used.push((key, *split));
            }
            // The first scene's renderer is the one timed.
            renderer.get_or_insert(ready.renderer);
            judged.push(ready.point);
            judged_ao.extend(ready.judged_ao);
        }
        let Some(renderer) = renderer else { unreachable!("every point is judged on at least one scene") };
        prepared.push(Prepared { renderer, point: pool_scenes(judged), judged_ao });
    }
    time_rounds(gpu, &mut prepared, options)?;
    let error_maps = prepared.iter_mut().flat_map(|p| std::mem::take(&mut p.judged_ao)).collect();
    let mut points: Vec<BenchPoint> = prepared.into_iter().map(|p| p.point).collect();
    points.extend(no_ao_rows(&used, references)?);
    let mut traced: Vec<(String, ReferenceImage)> = Vec::new();
    for (key, _) in &used {
        if let Some(image) = references.get(key)
            && !traced.iter().any(|(name, _)| *name == key.label())
        {
            traced.push((key.label(), image.clone()));
        }
    }
    traced.sort_by(|a, b| a.0.cmp(&b.0));
    Ok(BenchResult { points, references: traced, notes, error_maps })
}

/// Times every prepared point in `options.rounds` interleaved rounds and fills in its time, spread and CPU time.
fn time_rounds(gpu: &Gpu, prepared: &mut [Prepared], options: &BenchOptions) -> Result<(), Error> {
    let rounds = options.rounds.max(1);
    let frames = options.frames.max(1) + 1;
    let mut measured: Vec<Vec<(FrameTimings, Option<f64>)>> = (0..prepared.len()).map(|_| Vec::new()).collect();
    for round in 0..rounds {
        if options.progress {
            eprintln!("timing round {}/{rounds} ({} points × {frames} frames)", round + 1, prepared.len());
        }
        for (ready, rounds_of_point) in prepared.iter_mut().zip(&mut measured) {
            let cpu_start = process_cpu_time();
            let timings = ready.renderer.render(gpu, frames, true)?;
            let cpu_ms = match (cpu_start, process_cpu_time()) {
                (Some(start), Some(end)) => Some((end - start).as_secs_f64() * 1e3 / f64::from(frames)),
                _ => None,
            };
            if let Some(timings) = timings {
                rounds_of_point.push((timings, cpu_ms));
            }
        }
    }
    for (ready, rounds_of_point) in prepared.iter_mut().zip(measured) {
        fill_timing(&mut ready.point, &rounds_of_point, gpu.is_cpu());
        ready.point.conditions = Some(gpu.timing_conditions());
    }
    Ok(())
}

/// The median of the round medians, their spread, the per-pass medians and (on a CPU adapter) the CPU time.
fn fill_timing(point: &mut BenchPoint, rounds: &[(FrameTimings, Option<f64>)], cpu_adapter: bool) {
    let Some((first, _)) = rounds.first() else {
        // Timing was off (no timestamps and no fallback): the point keeps NaN times and stays off the front.
        point.timing_source = "none".to_owned();
        return;
    };
    let totals: Vec<f64> = rounds.iter().map(|(t, _)| t.total_ms()).collect();
    point.gpu_ms = median(totals.clone());
    point.gpu_ms_spread = spread(&totals);
    point.rounds = rounds.len() as u32;
    point.passes = first
        .passes
        .iter()
        .enumerate()
        .map(|(i, pass)| {
            (pass.name.clone(), median(rounds.iter().filter_map(|(t, _)| t.passes.get(i).map(|p| p.ms)).collect()))
        })
        .collect();
    let ao_totals: Vec<f64> = rounds
        .iter()
        .map(|(t, _)| t.passes.iter().filter(|p| point.ao_passes.contains(&p.name)).map(|p| p.ms).sum())
        .collect();
    if !point.ao_passes.is_empty() {
        point.ao_ms = median(ao_totals.clone());
        point.ao_ms_spread = spread(&ao_totals);
    }
    point.timing_source = match first.source {
        TimingSource::GpuTimestamps => "timestamps".to_owned(),
        TimingSource::CpuFallback => "cpu (fallback)".to_owned(),
    };
    let cpu: Vec<f64> = rounds.iter().filter_map(|(_, c)| *c).collect();
    point.cpu_ms = (cpu_adapter && cpu.len() == rounds.len()).then(|| median(cpu));
}

/// The lowest and the highest of `values`.
fn spread(values: &[f64]) -> (f64, f64) {
    (values.iter().copied().fold(f64::INFINITY, f64::min), values.iter().copied().fold(0.0, f64::max))
}

/// Builds `point`, renders it once and judges its AO (and the toon image fed ground truth); the time comes later.
fn prepare(
    gpu: &Gpu,
    pipeline: &Pipeline,
    (point, split): (&Point, Split),
    options: &BenchOptions,
    references: &mut References,
    notes: &mut Vec<String>,
) -> Result<(Prepared, ReferenceKey), Error> {
    let size = scaled(options.size, point.scale);
    let stem = point.pipeline.file_stem().map_or_else(String::new, |s| s.to_string_lossy().into_owned());
    let drawn = draw(gpu, pipeline, point, size, &stem, options, notes)?;
    let label = point.label();
    let (key, reference) = reference_for(pipeline, &drawn, size, &label, options, references)?;

    let ao = read_ao(gpu, pipeline, &drawn.renderer, &options.ao, (size, point.frames))?;
    let ao = at_output_size(ao, size, &stem, &options.ao, notes);
    let error = judge(&ao, reference, &label, &options.ao, notes)?;
    let judged_ao = match options.error_maps {
        true => vec![JudgedAo { label: label.clone(), reference: key.label(), ao: ao.channel(0) }],
        false => Vec::new(),
    };
    let raw_ao = match &options.raw_ao {
        Some(name) if has_pass_of(pipeline, name) => {
            let raw = read_ao(gpu, pipeline, &drawn.renderer, name, (size, point.frames))?;
            let raw = at_output_size(raw, size, &stem, name, notes);
            Some(judge(&raw, reference, &label, name, notes)?)
        }
        Some(name) => {
            note_once(notes, format!("{label}: no raw AO (`{name}` names a pass this file does not have)"));
            None
        }
        None => None,
    };
    let flip = match fed_ground_truth(gpu, drawn.fed, &options.ao, size, reference) {
        Ok(Some(truth)) => {
            let (stats, _) = flip_rgb8(&rgb8(&truth), &rgb8(&drawn.output), size.0, size.1)?;
            Some(stats)
        }
        Ok(None) => None,
        Err(error) => {
            note_once(notes, format!("{stem}: no toon comparison with ground-truth AO: {error}"));
            None
        }
    };
    let point = BenchPoint {
        label,
        pipeline: stem,
        settings: point.settings.clone(),
        is_paper: same_file(&point.pipeline, &options.baseline) && point.settings.is_empty(),
        is_no_ao: false,
        // Filled in by the timing rounds.
        gpu_ms: f64::NAN,
        gpu_ms_spread: (f64::NAN, f64::NAN),
        ao_passes: drawn.ao_passes,
        ao_ms: f64::NAN,
        ao_ms_spread: (f64::NAN, f64::NAN),
        rounds: 0,
        cpu_ms: None,
        passes: Vec::new(),
        timing_source: "none".to_owned(),
        conditions: None,
        ao: error,
        train: None,
        per_scene: vec![SceneError { scene: key.name.clone(), split, error }],
        raw_ao,
        flip_mean: flip.map(|f| f64::from(f.mean)),
        flip_p99: flip.map(|f| f64::from(f.p99)),
    };
    Ok((Prepared { renderer: drawn.renderer, point, judged_ao }, key))
}

/// A point built and rendered once, before it is judged.
struct Drawn {
    renderer: Renderer,
    /// The frame's output image.
    output: TextureData,
    /// The same file with its AO fed from outside (for the toon comparison), when it can be.
    fed: Option<(Pipeline, Plan)>,
    /// The passes whose time is the AO's.
    ao_passes: Vec<String>,
    /// The scene's face culling, which the reference's camera follows.
    cull: Cull,
}

/// Compiles `pipeline` at `size` keeping the AO textures to read back, and renders `point.frames` frames.
fn draw(
    gpu: &Gpu,
    pipeline: &Pipeline,
    point: &Point,
    size: (u32, u32),
    stem: &str,
    options: &BenchOptions,
    notes: &mut Vec<String>,
) -> Result<Drawn, Error> {
    // `--ao NAME` / `--raw-ao NAME` are read after the frame: retain them (`NAME@PASS` renders a probe of its own).
    let read_back = [Some(&options.ao), options.raw_ao.as_ref()].into_iter().flatten().filter(|n| !n.contains('@'));
    let plan = pipeline.compile(&CompileOptions::new(size.0, size.1).retaining(read_back))?.plan;
    let cull = plan.scene_cull().unwrap_or(Cull::Back);
    // A file that cannot be fed its AO from outside still gets its error judged (a missing AO texture fails below,
    // where it is read); it loses the FLIP comparison and counts the AO's writers as its AO passes.
    let fed = without_ao(pipeline, &options.ao, size).unwrap_or_else(|error| {
        note_once(notes, format!("{stem}: no toon comparison with ground-truth AO: {error}"));
        None
    });
    let ao_passes = ao_passes(&plan, fed.as_ref().map(|(_, plan)| plan), &options.ao)?;
    let mut renderer = Renderer::new(gpu, pipeline, plan)?;
    renderer.render(gpu, point.frames.max(1), false)?;
    let output = renderer.read_output(gpu)?;
    Ok(Drawn { renderer, output, fed, ao_passes, cull })
}

/// The reference `drawn` is judged against, traced (and kept in `references`) the first time it is asked for.
fn reference_for<'r>(
    pipeline: &Pipeline,
    drawn: &Drawn,
    size: (u32, u32),
    label: &str,
    options: &BenchOptions,
    references: &'r mut References,
) -> Result<(ReferenceKey, &'r ReferenceImage), Error> {
    let no_scene = || BenchError::NoScene { label: label.to_owned(), to_judge: true };
    let scene = drawn.renderer.executor.scene().ok_or_else(no_scene)?;
    let source = pipeline.loaded.scene.as_ref().ok_or_else(no_scene)?;
    let key = reference_key(pipeline, source, scene, size, options, drawn.cull)?;
    let (reference, _) = references.get_or_trace(&key, || {
        if options.progress {
            eprintln!(
                "tracing the reference at {}×{} ({} spp, radius {})",
                size.0, size.1, options.spp, options.radius
            );
        }
        let camera = reference_camera(&scene.camera, size, drawn.cull);
        Ok(trace_ao(&reference_scene(scene)?, &camera, &params_of(options), options.progress))
    })?;
    Ok((key, reference))
}

/// Adds `note` unless it is there already.
fn note_once(notes: &mut Vec<String>, note: String) {
    if !notes.contains(&note) {
        notes.push(note);
    }
}

fn params_of(options: &BenchOptions) -> AoParams {
    AoParams { samples_per_pixel: options.spp, radius: options.radius, seed: options.seed }
}

/// The key of the reference a point drawing `scene` (built from `source`) at `size` is judged against: pipelines that draw different
/// scene files get references of their own, and a scene's reference is traced again only when its content or the
/// tracing changed ([`key_of`]).
fn reference_key(
    pipeline: &Pipeline,
    source: &crate::spec::SceneSource,
    scene: &crate::scene::Scene,
    size: (u32, u32),
    options: &BenchOptions,
    cull: Cull,
) -> Result<ReferenceKey, Error> {
    let path = pipeline.loaded.sources.path(source.file);
    let name = path.file_stem().map_or_else(|| path.display().to_string(), |s| s.to_string_lossy().into_owned());
    key_of(source, scene, &name, size, &params_of(options), cull)
}

/// Whether `NAME@PASS` names a pass of `pipeline` (a plain `NAME` always applies): a raw-AO probe such as
/// `ao@ssao` means nothing for a file without an `ssao` pass, which then gets a note instead of failing the bench.
fn has_pass_of(pipeline: &Pipeline, name: &str) -> bool {
    match name.split_once('@') {
        Some((_, pass)) => pipeline.loaded.doc.value.passes.iter().any(|p| p.common.name == pass),
        None => true,
    }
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
    let error = ao_error(&values, reference)
        .map_err(|e| BenchError::At { label: format!("{label}: `{name}`"), source: Box::new(e.into()) })?;
    if error.non_finite > 0 {
        notes.push(format!("{label}: `{name}` has {} NaN or infinite geometry pixels (left out)", error.non_finite));
    }
    Ok(error)
}

/// The AO texture `name` (`NAME` at the end of the last frame, or `NAME@PASS`: a probe renders the same number of
/// frames) at `size`.
fn read_ao(
    gpu: &Gpu,
    pipeline: &Pipeline,
    renderer: &Renderer,
    name: &str,
    (size, frames): ((u32, u32), u32),
) -> Result<TextureData, Error> {
    let data = if name.contains('@') {
        let plan = pipeline.compile(&CompileOptions::new(size.0, size.1).showing(name))?.plan;
        let mut probe = Renderer::new(gpu, pipeline, plan)?;
        probe.render(gpu, frames.max(1), false)?;
        probe.read_output(gpu)?
    } else {
        let plan = renderer.executor.plan();
        let id = plan.texture_by_name(name).ok_or_else(|| BenchError::NoTexture { name: name.to_owned() })?;
        renderer.executor.read(gpu, id)?
    };
    Ok(data)
}

/// `data` at the output `size`: as it is, or, for an AO of another size (a half-resolution AO that lighting
/// upsamples itself), as lighting reads it ([`TextureData::read_as_lighting`]), with a note (once per file) saying so.
fn at_output_size(data: TextureData, size: (u32, u32), file: &str, name: &str, notes: &mut Vec<String>) -> TextureData {
    if (data.width, data.height) != size {
        let note = format!(
            "{file}: `{name}` is {}×{}; judged at {}×{} as lighting reads it (bilinear, clamp-to-edge: `load_ao`)",
            data.width, data.height, size.0, size.1
        );
        if !notes.contains(&note) {
            notes.push(note);
        }
    }
    data.read_as_lighting(size)
}

/// The pipeline with every pass that writes the AO texture (`ao`, or the `NAME` of `NAME@PASS`) disabled, and the
/// texture given initial content so that reading it without a writer is legal and the executor does not alias it:
/// the same pipeline ready to be fed an AO from outside, with its plan at `size`. `None` when the output *is* the AO.
fn without_ao(pipeline: &Pipeline, ao: &str, size: (u32, u32)) -> Result<Option<(Pipeline, Plan)>, Error> {
    let name = ao.split('@').next().unwrap_or(ao);
    let mut fed = pipeline.clone();
    let spec = &mut fed.loaded.doc.value;
    if spec.output == name {
        return Ok(None);
    }
    let Some(texture) = spec.textures.get_mut(name) else {
        return Err(BenchError::NoTexture { name: name.to_owned() }.into());
    };
    texture.init = Some(TextureInit::Constant([1.0; 4]));
    for pass in &mut spec.passes {
        if pass.common.writes.iter().any(|w| w == name) {
            pass.common.enabled = false;
        }
    }
    let plan = fed.compile(&CompileOptions::new(size.0, size.1))?.plan;
    Ok(Some((fed, plan)))
}

/// The passes a point's AO costs: those of its `plan` that the plan of the same pipeline fed its AO from outside
/// (`fed`, see [`without_ao`]; compiled and culled) does not run, so a depth prefilter that only the AO reads counts,
/// and the G-buffer, which lighting reads too, does not. Without a fed plan (the output is the AO itself, or the file
/// cannot be fed), the passes that write the AO.
fn ao_passes(plan: &Plan, fed: Option<&Plan>, ao: &str) -> Result<Vec<String>, Error> {
    let Some(fed) = fed else {
        let name = ao.split('@').next().unwrap_or(ao);
        let id = plan.texture_by_name(name).ok_or_else(|| BenchError::NoTexture { name: name.to_owned() })?;
        return Ok(plan.passes.iter().filter(|p| p.writes.contains(&id)).map(|p| p.name.clone()).collect());
    };
    let kept: Vec<&str> = fed.passes.iter().map(|p| p.name.as_str()).collect();
    Ok(plan.passes.iter().filter(|p| !kept.contains(&p.name.as_str())).map(|p| p.name.clone()).collect())
}

/// The output of `fed` (see [`without_ao`]) with the reference AO uploaded in place of the AO: the same lighting and
/// outlines, fed ground truth. `None` when there is nothing to compare (the output is the AO, or nothing reads it).
fn fed_ground_truth(
    gpu: &Gpu,
    fed: Option<(Pipeline, Plan)>,
    ao: &str,
    size: (u32, u32),
    reference: &ReferenceImage,
) -> Result<Option<TextureData>, Error> {
    let Some((fed, plan)) = fed else {
        return Ok(None);
    };
    let name = ao.split('@').next().unwrap_or(ao);
    let id = plan.texture_by_name(name).ok_or_else(|| BenchError::NoTexture { name: name.to_owned() })?;
    if plan.textures[id.0].physical.is_empty() {
        return Ok(None);
    }
    let texture_size = plan.textures[id.0].size;
    if texture_size != size {
        return Err(BenchError::StandInSize {
            name: name.to_owned(),
            texture: [texture_size.0, texture_size.1],
            reference: [size.0, size.1],
        }
        .into());
    }
    let mut renderer = Renderer::new(gpu, &fed, plan)?;
    renderer.executor.upload(gpu, id, &reference.ao_texels())?;
    renderer.render(gpu, 1, false)?;
    Ok(Some(renderer.read_output(gpu)?))
}

fn rgb8(data: &TextureData) -> Vec<u8> {
    crate::output::Rgb8::from_texture(data).pixels
}
