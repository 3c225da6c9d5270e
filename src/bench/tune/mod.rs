//! `pipewright tune PIPELINE`: searches what the file declares it may change ([`space`]) for the lowest pooled
//! unfitted MSE of its AO on the train split of a scene set, keeping the AO passes' time (`BenchPoint::ao_ms`, as
//! the bench measures it) within a budget, with a coordinate search ([`search`]). Every evaluation is one bench point
//! on the train scenes, against references traced once per scene and kept on disk ([`super::references`]). The
//! chosen point and the file as written are then judged on the validation split, which the search never saw, and
//! the file's text with only the changed values edited in (comments and layout kept, as the live panel's
//! save-beside does: [`crate::spec::edit`]) is written beside it as `NAME.tuned.ron`, the first free name, never
//! over a file.

pub mod search;
pub mod space;

use crate::bench::BenchError;
use std::collections::HashMap;
use std::path::{Path, PathBuf};

use self::search::{Outcome, compare};
use self::space::Dim;
use super::metrics::AoError;
use super::point::BenchPoint;
use super::references::References;
use super::report::table::sig;
use super::run::{BenchOptions, run_configured};
use super::sweep::Point;
use crate::gpu::Gpu;
use crate::graph::CompileOptions;
use crate::spec::{Document, PipelineSpec, UniformSpec};
use crate::{Error, Pipeline};

/// What to tune and how.
#[derive(Clone, Debug)]
pub struct TuneOptions {
    /// The pipeline file.
    pub pipeline: PathBuf,
    /// The scenes the search fits on.
    pub train: Vec<PathBuf>,
    /// The scenes the chosen point and the file are judged on afterwards (may be empty).
    pub validation: Vec<PathBuf>,
    /// Output size.
    pub size: (u32, u32),
    /// The most the AO passes may take, milliseconds (median over the timing rounds); `None`: no bound.
    pub budget_ms: Option<f64>,
    /// The most points evaluated, the file as written included.
    pub evaluations: usize,
    /// Timed frames per round and evaluation.
    pub frames: u32,
    /// Timing rounds per evaluation.
    pub rounds: u32,
    /// The AO texture judged (as `bench --ao`).
    pub ao: String,
    /// Reference samples per pixel.
    pub spp: u32,
    /// Reference AO radius, world units.
    pub radius: f32,
    /// Reference seed.
    pub seed: u64,
    /// Where references are kept across runs; `None`: this run only.
    pub reference_cache: Option<PathBuf>,
    /// Progress lines and tracing bars from the bench runs of the file as written and of the validation.
    pub progress: bool,
}

/// One evaluation on the path the search took.
#[derive(Clone, Debug)]
pub struct Evaluation {
    /// 1-based, in the order made.
    pub number: usize,
    /// What differs from the file (`bench --sweep` names); empty for the file as written.
    pub settings: Vec<(String, String)>,
    /// The error pooled over the train split; `None` when the evaluation failed.
    pub train: Option<AoError>,
    /// The AO passes' time, milliseconds.
    pub ao_ms: f64,
    /// Why it failed, if it did.
    pub failure: Option<String>,
    /// Whether it was the best point so far when made.
    pub best_so_far: bool,
    /// Whether it kept to the budget.
    pub within_budget: bool,
}

impl Evaluation {
    fn outcome(&self) -> Outcome {
        Outcome { error: self.train.map_or(f64::NAN, |t| t.rmse * t.rmse), cost: self.ao_ms }
    }

    /// The settings as `NAME=VALUE, ...`, or `the file as written`.
    pub fn settings_text(&self) -> String {
        match self.settings.is_empty() {
            true => "the file as written".to_owned(),
            false => self.settings.iter().map(|(k, v)| format!("{k}={v}")).collect::<Vec<_>>().join(", "),
        }
    }

    /// One line of the path: number, settings, train RMSE (and MSE), AO time, marks.
    pub fn line(&self) -> String {
        let figures = match (&self.train, &self.failure) {
            (Some(t), _) => format!("train RMSE {} (MSE {})", sig(t.rmse, 4), sig(t.rmse * t.rmse, 4)),
            (None, Some(why)) => format!("failed: {why}"),
            (None, None) => "failed".to_owned(),
        };
        let budget = if self.within_budget { "" } else { ", over budget" };
        let best = if self.best_so_far { "  ← best so far" } else { "" };
        format!(
            "{:>3}. {}: {figures}, AO passes {} ms{budget}{best}",
            self.number,
            self.settings_text(),
            sig(self.ao_ms, 3)
        )
    }
}

/// A finished tune.
#[derive(Clone, Debug)]
pub struct Tuned {
    /// What was searched.
    pub dims: Vec<Dim>,
    /// Ranged uniforms left out, and why.
    pub notes: Vec<String>,
    /// Every evaluation, in order; the file as written first.
    pub path: Vec<Evaluation>,
    /// The index in `path` of the chosen point.
    pub chosen: usize,
    /// Whether the search converged (no single step improves) rather than stopping at the evaluation limit.
    pub converged: bool,
    /// The budget it kept to.
    pub budget_ms: Option<f64>,
    /// The file as written and the chosen point judged on the validation split (`None` without one).
    pub validation: Option<(BenchPoint, BenchPoint)>,
    /// Where the tuned file was written.
    pub written: PathBuf,
}

/// What the caller hears while a tune runs (the CLI draws a progress bar from it).
pub trait Observer {
    /// The search starts over `dims`, for at most `evaluations` points (the file as written is the first, done).
    fn searching(&mut self, dims: &[Dim], evaluations: usize);
    /// An evaluation finished (the file as written included).
    fn evaluated(&mut self, evaluation: &Evaluation);
    /// The search is over; the validation split is being judged.
    fn judging(&mut self);
}

/// Tunes `options.pipeline` on `gpu` (see the module).
pub fn tune(gpu: &Gpu, options: &TuneOptions, observer: &mut dyn Observer) -> Result<Tuned, Error> {
    let base = crate::load(&options.pipeline)?;
    if options.train.is_empty() {
        return Err(BenchError::NoTrainScene.into());
    }
    let mut references = References::new(options.reference_cache.clone());
    let loud = bench_options(options, &options.train, options.progress);
    let file = evaluate(gpu, (&base, &options.pipeline, &[]), &loud, &mut references)?;
    let plan = base.compile(&CompileOptions::new(options.size.0, options.size.1))?.plan;
    let (dims, notes) = space::dims(&base, &plan, &options.ao, &file.ao_passes);
    if dims.is_empty() {
        return Err(BenchError::NothingToTune {
            pipeline: options.pipeline.clone(),
            passes: file.ao_passes.join(", "),
        }
        .into());
    }
    let first = evaluation(1, Vec::new(), Ok(file), options.budget_ms, None);
    observer.searching(&dims, options.evaluations.max(1));
    observer.evaluated(&first);
    let quiet = bench_options(options, &options.train, false);
    let mut path = vec![first];
    let mut done: HashMap<Vec<(String, String)>, usize> = HashMap::from([(Vec::new(), 0)]);
    let levels: Vec<usize> = dims.iter().map(|d| d.levels).collect();
    let start: Vec<usize> = dims.iter().map(|d| d.start).collect();
    let spec = &base.loaded.doc.value;
    let result = search::search(&levels, &start, options.budget_ms, options.evaluations.max(1), |x| {
        let settings = space::settings(&dims, x, spec);
        if let Some(&at) = done.get(&settings) {
            return path[at].outcome();
        }
        let measured = space::apply(&base, &settings)
            .and_then(|pipeline| evaluate(gpu, (&pipeline, &options.pipeline, &settings), &quiet, &mut references));
        let best = path.iter().map(Evaluation::outcome).reduce(|a, b| match compare(&a, &b, options.budget_ms) {
            std::cmp::Ordering::Greater => b,
            _ => a,
        });
        let next = evaluation(path.len() + 1, settings.clone(), measured, options.budget_ms, best);
        observer.evaluated(&next);
        done.insert(settings, path.len());
        path.push(next);
        path[path.len() - 1].outcome()
    });
    let chosen_settings = space::settings(&dims, &result.steps[result.best].x, spec);
    let mut chosen = done.get(&chosen_settings).copied().unwrap_or(0);
    // The file as written may lie off the lattice the search walked: it is chosen when nothing found beats it.
    if compare(&path[0].outcome(), &path[chosen].outcome(), options.budget_ms) == std::cmp::Ordering::Less {
        chosen = 0;
    }
    let chosen_settings = path[chosen].settings.clone();
    let tuned = space::apply(&base, &chosen_settings)?;
    let validation = match options.validation.is_empty() {
        true => None,
        false => {
            observer.judging();
            Some(judge_validation(gpu, options, (&base, &tuned, &chosen_settings), &mut references)?)
        }
    };
    let text = tuned_text(&base, &tuned, &chosen_settings)?;
    let written = write_beside(&options.pipeline, &text)?;
    Ok(Tuned {
        dims,
        notes,
        path,
        chosen,
        converged: result.converged,
        budget_ms: options.budget_ms,
        validation,
        written,
    })
}

/// The evaluation numbered `number` from what the bench measured (or why it failed), marked against `best` (the
/// best outcome before it; `None` for the first).
fn evaluation(
    number: usize,
    settings: Vec<(String, String)>,
    measured: Result<BenchPoint, Error>,
    budget: Option<f64>,
    best: Option<Outcome>,
) -> Evaluation {
    let (train, ao_ms, failure) = match measured {
        Ok(point) => (Some(*point.train_error()), point.ao_ms, None),
        Err(error) => (None, f64::NAN, Some(error.to_string().lines().next().unwrap_or_default().to_owned())),
    };
    let mut evaluation =
        Evaluation { number, settings, train, ao_ms, failure, best_so_far: false, within_budget: true };
    let outcome = evaluation.outcome();
    evaluation.within_budget = search::within_budget(&outcome, budget);
    evaluation.best_so_far =
        !outcome.error.is_nan() && best.is_none_or(|best| compare(&outcome, &best, budget) == std::cmp::Ordering::Less);
    evaluation
}

/// The bench options of one evaluation on `scenes` (no sweeps, no split: the pooled error is the split's).
fn bench_options(options: &TuneOptions, scenes: &[PathBuf], progress: bool) -> BenchOptions {
    BenchOptions {
        pipelines: vec![options.pipeline.clone()],
        sweeps: Vec::new(),
        size: options.size,
        frames: options.frames,
        rounds: options.rounds,
        scenes: scenes.to_vec(),
        validation: Vec::new(),
        ao: options.ao.clone(),
        raw_ao: None,
        baseline: options.pipeline.clone(),
        spp: options.spp,
        radius: options.radius,
        seed: options.seed,
        progress,
        reference_cache: options.reference_cache.clone(),
        error_maps: false,
    }
}

/// Benches `pipeline` (the file at `path` with `settings` applied) as one point on `bench`'s scenes.
fn evaluate(
    gpu: &Gpu,
    (pipeline, path, settings): (&Pipeline, &Path, &[(String, String)]),
    bench: &BenchOptions,
    references: &mut References,
) -> Result<BenchPoint, Error> {
    let point = Point { pipeline: path.to_path_buf(), settings: settings.to_vec(), scale: 1.0, frames: 1 };
    let result = run_configured(gpu, &[(point, pipeline.clone())], bench, references)?;
    result.points.into_iter().find(|p| !p.is_no_ao).ok_or(BenchError::NoPoint.into())
}

/// The file as written and the chosen point on the validation split, timed in the same rounds.
fn judge_validation(
    gpu: &Gpu,
    options: &TuneOptions,
    (base, tuned, settings): (&Pipeline, &Pipeline, &[(String, String)]),
    references: &mut References,
) -> Result<(BenchPoint, BenchPoint), Error> {
    let bench = bench_options(options, &options.validation, options.progress);
    let point = |settings: &[(String, String)]| Point {
        pipeline: options.pipeline.clone(),
        settings: settings.to_vec(),
        scale: 1.0,
        frames: 1,
    };
    let configured = vec![(point(&[]), base.clone()), (point(settings), tuned.clone())];
    let mut points = run_configured(gpu, &configured, &bench, references)?.points.into_iter();
    match (points.next(), points.next()) {
        (Some(file), Some(chosen)) => Ok((file, chosen)),
        _ => Err(BenchError::FewValidationPoints.into()),
    }
}

/// The original text of `base` with the values `tuned` changed (`settings`) edited in; checked to read back as
/// exactly `tuned`'s file.
fn tuned_text(base: &Pipeline, tuned: &Pipeline, settings: &[(String, String)]) -> Result<String, Error> {
    let doc = &base.loaded.doc;
    let text = base.loaded.sources.text(doc.file);
    let spec = &tuned.loaded.doc.value;
    let values: Vec<(String, UniformSpec)> =
        settings.iter().filter_map(|(name, _)| spec.uniforms.get(name).map(|u| (name.clone(), u.clone()))).collect();
    let failed = |reason: String| BenchError::Edit { path: doc.path.clone(), reason };
    let edited = crate::spec::edit::edit_text(&text, &doc.path, &spec.passes, &values).map_err(failed)?;
    let scales: Vec<(String, f32)> = settings
        .iter()
        .filter_map(|(name, value)| Some((name.strip_suffix(".scale")?.to_owned(), value.parse().ok()?)))
        .collect();
    let edited = crate::spec::edit::edit_relative_sizes(&edited, &doc.path, &scales).map_err(|e| failed(e.reason))?;
    let reread: Document<PipelineSpec> =
        crate::spec::parse_document(0, &doc.path, &edited).map_err(|e| failed(e.to_string()))?;
    if reread.value != *spec {
        return Err(failed("the edited text does not read back as the tuned values".into()).into());
    }
    Ok(edited)
}

/// Writes `text` beside `original` as `NAME.tuned.ron`, or `NAME.tuned-N.ron` for the first N not taken.
pub fn write_beside(original: &Path, text: &str) -> Result<PathBuf, Error> {
    let stem = original.file_stem().map_or_else(|| "pipeline".into(), |s| s.to_string_lossy().into_owned());
    let dir = original.parent().filter(|d| !d.as_os_str().is_empty()).unwrap_or(Path::new("."));
    let first = std::iter::once(dir.join(format!("{stem}.tuned.ron")));
    let candidates = first.chain((2..=1000).map(|n| dir.join(format!("{stem}.tuned-{n}.ron"))));
    Ok(crate::fsio::write_new(dir, candidates, text.as_bytes())?)
}

impl Tuned {
    /// The chosen evaluation.
    pub fn chosen(&self) -> &Evaluation {
        &self.path[self.chosen]
    }

    /// The lines printed after the path: the chosen point, the file against it on train and validation, where the
    /// tuned file went.
    pub fn summary(&self) -> Vec<String> {
        let chosen = self.chosen();
        let how = if self.converged { "converged: no single step improves" } else { "stopped at the evaluation limit" };
        let mut lines = vec![format!(
            "chosen: evaluation {} of {} ({how}): {}",
            chosen.number,
            self.path.len(),
            chosen.settings_text()
        )];
        if let Some(budget) = self.budget_ms
            && !chosen.within_budget
        {
            lines.push(format!("no point evaluated kept the AO passes within {budget} ms; the cheapest is chosen"));
        }
        let file = &self.path[0];
        let rmse = |e: Option<AoError>| e.map_or_else(|| "—".to_owned(), |e| sig(e.rmse, 4));
        lines.push(format!("{:<8} {:>12} {:>16} {:>14}", "", "train RMSE", "validation RMSE", "AO passes ms"));
        let validation = self.validation.as_ref().map(|(f, c)| (f.ao, c.ao));
        for (name, e, v) in [("file", file, validation.map(|v| v.0)), ("tuned", chosen, validation.map(|v| v.1))] {
            lines.push(format!("{name:<8} {:>12} {:>16} {:>14}", rmse(e.train), rmse(v), sig(e.ao_ms, 3)));
        }
        match validation {
            Some((f, c)) if f.rmse.is_finite() && c.rmse.is_finite() && f.rmse > 0.0 => {
                let change = (c.rmse / f.rmse - 1.0) * 100.0;
                let word = if change <= 0.0 { "lower" } else { "higher" };
                lines.push(format!(
                    "on the validation split the tuned file's RMSE is {}% {word} than the file's ({} against {})",
                    sig(change.abs(), 2),
                    sig(c.rmse, 4),
                    sig(f.rmse, 4)
                ));
            }
            Some(_) => lines.push("validation: no finite error to compare".to_owned()),
            None => lines.push(
                "validation: the set has no validation split, so the train error above is the only figure (a fitted \
                 one)"
                    .to_owned(),
            ),
        }
        lines.push(format!("wrote {}", self.written.display()));
        lines
    }
}
