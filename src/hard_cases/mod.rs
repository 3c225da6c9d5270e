//! The hard-case suite: every pipeline file × every scene built to break it (`assets/scenes/hard/`), checked for
//! non-finite values, AO range, occlusion and outlines on open planes, depth error, toon band flips, resolution and
//! scale invariance and determinism. [`run_suite`] returns a [`SuiteReport`] whose `Display` is the markdown of
//! `docs/hard-cases.md` (`pipewright hard-cases --out docs/hard-cases.md`).
//!
//! - [`scenes`]: the scene list, what each provokes, the in-memory variants (scaled, translated).
//! - [`checks`]: the checks, their bounds and the image measurements.
//! - [`table`]: the markdown report.
//! - [`contract`]: what the suite reads from a pipeline by name (its AO, shaded and depth textures, its length
//!   uniforms), from `assets/hard-cases.ron`.
//!
//! Failures that are properties of the paper's method are listed in the contract
//! ([`Contract::known_properties`], data in `assets/hard-cases.ron`), each by the shader that has it and the shader
//! that fixes it, matched against the shaders each case's plan runs (never against pipeline file names); everything
//! else must pass.

pub mod checks;
pub mod contract;
mod error;
pub mod scenes;
pub mod table;

use std::path::{Path, PathBuf};

use crate::gpu::{Gpu, TextureData};
use crate::graph::{CompileOptions, ShaderCache};
use crate::scene::Camera;
use crate::{Error, Pipeline, Renderer};
pub use checks::Check;
pub use contract::{Contract, KnownProperty};
pub use error::HardCaseError;
pub use scenes::{HARD_SCENES, HardScene, Variant};

/// What to run.
#[derive(Clone, Debug)]
pub struct SuiteOptions {
    /// Output size of the base renders (the 2× check renders twice that).
    pub size: (u32, u32),
    /// Pipeline files (default: every `pipelines/*.ron`).
    pub pipelines: Vec<PathBuf>,
    /// Scene names to run (default: all of [`HARD_SCENES`] that the models folder allows).
    pub scenes: Vec<&'static HardScene>,
    /// The shared models folder (`PIPEWRIGHT_MODELS`); scenes that need it are skipped when `None`.
    pub models: Option<PathBuf>,
    /// Which textures and uniforms of a pipeline the checks read ([`contract::CONTRACT_FILE`]).
    pub contract: Contract,
}

/// Default base size: small enough for the whole suite to run in CI on lavapipe, large enough for 12-px margins.
pub const DEFAULT_SIZE: (u32, u32) = (160, 90);

impl SuiteOptions {
    /// Every pipeline under `root/pipelines`, the contract of `root`, every scene (those needing models only when `models` is given; a
    /// relative `models` is taken relative to the current directory).
    pub fn all(root: &Path, models: Option<PathBuf>) -> Result<Self, HardCaseError> {
        let dir = root.join("pipelines");
        let entries = std::fs::read_dir(&dir).map_err(|source| HardCaseError::Io { path: dir.clone(), source })?;
        let mut pipelines: Vec<PathBuf> = entries
            .filter_map(|e| e.ok().map(|e| e.path()))
            .filter(|p| p.extension().is_some_and(|e| e == "ron"))
            .filter(|p| !p.file_name().is_some_and(|n| n.to_string_lossy().starts_with('.')))
            .collect();
        pipelines.sort();
        let scenes = HARD_SCENES.iter().filter(|s| models.is_some() || !s.needs_models).collect();
        // A relative folder (`PIPEWRIGHT_MODELS=../shared/models`) means relative to where the command runs, not to
        // the scene file the prefix is substituted into.
        let models = models.map(|m| std::path::absolute(&m).unwrap_or(m));
        let contract = Contract::load(root)?;
        Ok(Self { size: DEFAULT_SIZE, pipelines, scenes, models, contract })
    }
}

/// How a check came out.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Status {
    /// Within its bound.
    Pass,
    /// Outside its bound, and not a known property.
    Fail,
    /// Outside its bound as a documented property of the paper's method ([`Contract::known_properties`]).
    Known,
    /// The check does not apply (no AO texture, no outline pass, no plane in the scene).
    NotApplicable,
}

/// What a check measured.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Measure {
    /// A figure (see [`Check::measures`]); a NaN figure is a failure, never "not applicable".
    Value(f64),
    /// The check does not apply to this case, and why (no AO texture, no outline pass, no plane in the scene...).
    NotApplicable(&'static str),
    /// The scene has a plane but no pixel of it was left to measure over: a failure (the scene or the mask is
    /// wrong), not a pass.
    EmptyRegion,
}

impl Measure {
    /// The outcome of this measure of `check` on `scene` for a pipeline whose plan runs `shaders`, with the known
    /// properties of `contract`.
    pub fn status(self, contract: &Contract, shaders: &[String], scene: &str, check: Check) -> Status {
        match self {
            Measure::NotApplicable(_) => Status::NotApplicable,
            Measure::EmptyRegion => Status::Fail,
            Measure::Value(value) if value <= check.bound() => Status::Pass,
            Measure::Value(value) if !value.is_nan() && contract.known_property(shaders, scene, check).is_some() => {
                Status::Known
            }
            Measure::Value(_) => Status::Fail,
        }
    }
}

impl std::fmt::Display for Measure {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Measure::Value(value) => write!(f, "{value}"),
            Measure::NotApplicable(why) => write!(f, "n/a ({why})"),
            Measure::EmptyRegion => f.write_str("empty plane region"),
        }
    }
}

/// One check of one case.
#[derive(Clone, Debug)]
pub struct CheckResult {
    /// Which check.
    pub check: Check,
    /// What it measured.
    pub value: Measure,
    /// Outcome.
    pub status: Status,
}

/// One pipeline on one scene.
#[derive(Clone, Debug)]
pub struct CaseReport {
    /// Pipeline file stem.
    pub pipeline: String,
    /// Hard scene name.
    pub scene: String,
    /// Pixels the plane checks measured over (0 when the scene has no plane).
    pub plane_pixels: usize,
    /// The shaders its plan runs (file names, in pass order, each once): what [`Contract::known_properties`] match.
    pub shaders: Vec<String>,
    /// The results, in [`Check::ALL`] order.
    pub checks: Vec<CheckResult>,
}

impl CaseReport {
    /// The result of `check`.
    pub fn get(&self, check: Check) -> Option<&CheckResult> {
        self.checks.iter().find(|c| c.check == check)
    }
}

/// The whole run.
#[derive(Clone, Debug)]
pub struct SuiteReport {
    /// Base size.
    pub size: (u32, u32),
    /// Every case, scene-major.
    pub cases: Vec<CaseReport>,
    /// Scenes skipped (needing models without a models folder).
    pub skipped: Vec<&'static str>,
    /// Wall time of the run, seconds.
    pub seconds: f64,
    /// The contract the run read.
    pub contract: Contract,
}

impl SuiteReport {
    /// Results that failed without being a known property: `(pipeline, scene, check, value)`.
    pub fn failures(&self) -> Vec<(&str, &str, Check, Measure)> {
        self.cases
            .iter()
            .flat_map(|case| {
                case.checks
                    .iter()
                    .filter(|c| c.status == Status::Fail)
                    .map(move |c| (case.pipeline.as_str(), case.scene.as_str(), c.check, c.value))
            })
            .collect()
    }

    /// The case of `pipeline` on `scene`.
    pub fn case(&self, pipeline: &str, scene: &str) -> Option<&CaseReport> {
        self.cases.iter().find(|c| c.pipeline == pipeline && c.scene == scene)
    }
}

/// Runs every pipeline of `options` on every scene of `options` (scene files under `root`).
pub fn run_suite(gpu: &Gpu, root: &Path, options: &SuiteOptions) -> Result<SuiteReport, HardCaseError> {
    let started = std::time::Instant::now();
    let mut cache = ShaderCache::default();
    let mut cases = Vec::new();
    let skipped =
        HARD_SCENES.iter().filter(|s| s.needs_models && options.models.is_none()).map(|s| s.name).collect::<Vec<_>>();
    for scene in &options.scenes {
        if scene.needs_models && options.models.is_none() {
            continue;
        }
        for pipeline in &options.pipelines {
            cases.push(run_case(gpu, root, pipeline, scene, options, &mut cache)?);
        }
    }
    let seconds = started.elapsed().as_secs_f64();
    Ok(SuiteReport { size: options.size, cases, skipped, seconds, contract: options.contract.clone() })
}

/// A render with the textures the checks read.
struct Rendered {
    output: TextureData,
    /// Non-finite texels over every GPU texture of the plan.
    non_finite: usize,
    /// AO texels outside [0, 1] over the contract's `ao_range` textures; `None` without any.
    ao_outside: Option<usize>,
    ao: Option<TextureData>,
    /// The shaded image before any outline (the contract's `shaded` texture).
    shaded: Option<TextureData>,
    /// `shaded` when something after it produced the output (an outline pass).
    lit: Option<TextureData>,
    view_depth: Option<TextureData>,
    camera: Option<Camera>,
    /// The shaders the plan runs (file names, in pass order, each once).
    shaders: Vec<String>,
}

fn stem(path: &Path) -> String {
    path.file_stem().map(|s| s.to_string_lossy().into_owned()).unwrap_or_default()
}

/// `loaded` is the pipeline file with the hard scene in place of its own, read once per case; each variant edits a
/// copy.
#[allow(clippy::too_many_arguments)] // one call site; a struct would only rename the arguments
fn render(
    gpu: &Gpu,
    loaded: &Pipeline,
    pipeline_path: &Path,
    scene: &HardScene,
    variant: Variant,
    size: (u32, u32),
    options: &SuiteOptions,
    cache: &mut ShaderCache,
) -> Result<Rendered, HardCaseError> {
    let wrap = |source: Error| HardCaseError::Render {
        pipeline: stem(pipeline_path),
        scene: format!("{} ({})", scene.name, variant.label()),
        source: Box::new(source),
    };
    let mut pipeline = loaded.clone();
    let mut camera = None;
    if let Some(source) = pipeline.loaded.scene.as_mut() {
        scenes::resolve_models(&mut source.spec, scene.name, options.models.as_deref())?;
        variant.apply(&mut source.spec);
        camera = Some(Camera::from_spec(&source.spec.camera));
    }
    let contract = &options.contract;
    scenes::scale_length_uniforms(
        &mut pipeline.loaded.doc.value.uniforms,
        &contract.length_uniforms,
        scene.length_scale * variant.length_factor(),
    );
    let mut compile = CompileOptions::new(size.0, size.1);
    // No aliasing: every GPU texture keeps what was last written to it, so all of them can be scanned afterwards.
    compile.reuse = false;
    let plan = pipeline.compile_with_cache(&compile, cache).map_err(wrap)?.plan;
    let mut renderer = Renderer::new(gpu, &pipeline, plan).map_err(wrap)?;
    renderer.render(gpu, 1, false).map_err(wrap)?;
    let executor = &renderer.executor;
    let plan = executor.plan();
    let mut shaders: Vec<String> = Vec::new();
    for pass in &plan.passes {
        let name = pass.shader.path.file_name().map_or_else(String::new, |n| n.to_string_lossy().into_owned());
        if !shaders.contains(&name) {
            shaders.push(name);
        }
    }
    let mut non_finite = 0;
    let mut ao_outside: Option<usize> = None;
    for (index, physical) in plan.physical.iter().enumerate() {
        let data = executor.read_physical(gpu, crate::graph::PhysicalId(index), 0).map_err(|e| wrap(e.into()))?;
        non_finite += checks::non_finite(&data);
        if contract.ao_range.contains(&plan.textures[physical.logical.0].name) {
            *ao_outside.get_or_insert(0) += checks::outside_unit(&data);
        }
    }
    let read = |name: &str| -> Result<Option<TextureData>, HardCaseError> {
        match plan.texture_by_name(name) {
            Some(id) if plan.textures[id.0].last.is_some() => {
                Ok(Some(executor.read(gpu, id).map_err(|e| wrap(e.into()))?))
            }
            _ => Ok(None),
        }
    };
    let output = renderer.read_output(gpu).map_err(wrap)?;
    let output_name = &plan.textures[plan.output.0.0].name;
    let shaded = read(&contract.shaded)?;
    // The shaded image only counts as "before the outline" when something after it produced the output.
    let lit = if *output_name == contract.shaded { None } else { shaded.clone() };
    Ok(Rendered {
        non_finite,
        ao_outside,
        // An AO smaller than the output (lighting upsamples it) is checked as lighting reads it.
        ao: read(&contract.ao)?.map(|ao| ao.read_as_lighting((output.width, output.height))),
        shaded,
        lit,
        view_depth: read(&contract.view_depth)?,
        output,
        camera,
        shaders,
    })
}

fn run_case(
    gpu: &Gpu,
    root: &Path,
    pipeline_path: &Path,
    scene: &HardScene,
    options: &SuiteOptions,
    cache: &mut ShaderCache,
) -> Result<CaseReport, HardCaseError> {
    let size = options.size;
    let wrap = |source: Error| HardCaseError::Render {
        pipeline: stem(pipeline_path),
        scene: scene.name.to_owned(),
        source: Box::new(source),
    };
    let mut loaded: Pipeline = crate::load(pipeline_path).map_err(wrap)?;
    loaded.replace_scene(&scene.path(root)).map_err(wrap)?;
    let go = |variant: Variant, size: (u32, u32), cache: &mut ShaderCache| {
        render(gpu, &loaded, pipeline_path, scene, variant, size, options, cache)
    };
    let base = go(Variant::Base, size, cache)?;
    let again = go(Variant::Base, size, cache)?;
    let double = go(Variant::Base, (size.0 * 2, size.1 * 2), cache)?;
    let scaled = match scene.no_scale {
        None => Some((go(Variant::Scaled(1.0e-3), size, cache)?, go(Variant::Scaled(1.0e3), size, cache)?)),
        Some(_) => None,
    };
    let moved = match scene.no_translate {
        None => Some(go(Variant::Translated(scene.translate_by), size, cache)?),
        Some(_) => None,
    };

    let image = checks::Rgb8::from_texture(&base.output);
    let flip = |other: &Rendered| -> f64 {
        checks::flip_mean(&image, &checks::Rgb8::from_texture(&other.output)).map_or(f64::INFINITY, f64::from)
    };
    let value = Measure::Value;
    let mut values: Vec<(Check, Measure)> = vec![
        (Check::Finite, value(base.non_finite.max(again.non_finite) as f64)),
        (Check::AoRange, base.ao_outside.map_or(Measure::NotApplicable("no AO texture"), |n| value(n as f64))),
    ];

    // Plane checks over the analytic plane region (minus a margin next to anything else).
    let no_plane = Measure::NotApplicable("no plane in the scene");
    let mut plane_pixels = 0;
    let (mut plane_ao, mut plane_lines, mut plane_depth, mut band) = (no_plane, no_plane, no_plane, no_plane);
    if let (Some(region), Some(depth), Some(camera)) = (scene.plane, &base.view_depth, &base.camera) {
        let analytic = scenes::plane_depths(camera, &region, size);
        let mask = checks::region_mask(&analytic, depth, checks::PLANE_MARGIN_PX, checks::PLANE_SKY_MARGIN_PX);
        plane_pixels = checks::mask_count(&mask);
        let over_mask = |figure: Option<f64>| figure.map_or(Measure::EmptyRegion, Measure::Value);
        plane_depth = over_mask(checks::depth_error(&analytic, depth, &mask));
        plane_ao = match &base.ao {
            Some(ao) => over_mask(checks::occluded_fraction(ao, &mask)),
            None => Measure::NotApplicable("no AO texture"),
        };
        plane_lines = match &base.lit {
            Some(lit) => over_mask(checks::outlined_fraction(lit, &base.output, &mask)),
            None => Measure::NotApplicable("no outline pass after `lit`"),
        };
        band = match (scene.band_edge, &base.shaded) {
            (true, Some(shaded)) => over_mask(checks::flipped_fraction(&checks::Rgb8::from_texture(shaded), &mask)),
            (true, None) => Measure::NotApplicable("no shaded texture `lit`"),
            (false, _) => Measure::NotApplicable("not a band-edge scene"),
        };
    }
    values.push((Check::PlaneAo, plane_ao));
    values.push((Check::PlaneOutline, plane_lines));
    values.push((Check::PlaneDepth, plane_depth));
    values.push((Check::BandEdge, band));
    let halved = checks::Rgb8::from_texture(&double.output).downsample2();
    values.push((Check::Resolution, value(checks::flip_mean(&image, &halved).map_or(f64::INFINITY, f64::from))));
    let no_scale = Measure::NotApplicable(scene.no_scale.unwrap_or("the scene is not scaled"));
    values.push((Check::ScaleDown, scaled.as_ref().map_or(no_scale, |(down, _)| value(flip(down)))));
    values.push((Check::ScaleUp, scaled.as_ref().map_or(no_scale, |(_, up)| value(flip(up)))));
    let no_translate = Measure::NotApplicable(scene.no_translate.unwrap_or("the scene is not translated"));
    let moved_value = moved.as_ref().map_or(no_translate, |m| value(flip(m)));
    values.push((Check::Translate, moved_value));
    let differing = base.output.texels.iter().zip(&again.output.texels).filter(|(a, b)| a != b).count();
    values.push((Check::Determinism, value(differing as f64)));

    let pipeline = stem(pipeline_path);
    let checks = values
        .into_iter()
        .map(|(check, value)| CheckResult {
            check,
            value,
            status: value.status(&options.contract, &base.shaders, scene.name, check),
        })
        .collect();
    Ok(CaseReport { pipeline, scene: scene.name.to_owned(), plane_pixels, shaders: base.shaders, checks })
}
