//! The bench's data model: one row ([`BenchPoint`]: a measured configuration or the "no AO" baseline), its error
//! on each scene ([`SceneError`]), what a speed comparison counts as cost ([`Cost`]), and the rules every consumer
//! reads a point by (the scenes its headline is pooled over, its worst scene). `run` makes points; `pareto` ranks
//! them; `report` and `summary` write them.

use super::metrics::AoError;
use crate::gpu::conditions::TimingConditions;
pub use crate::spec::scene_set::Split;

/// One row of a bench: a measured configuration, or the "no AO" baseline.
#[derive(Clone, Debug, PartialEq)]
pub struct BenchPoint {
    /// Short unique name, e.g. `"ssao_toon ssao_samples=4"`.
    pub label: String,
    /// Pipeline file stem, e.g. `"ssao_toon"`.
    pub pipeline: String,
    /// What the sweep set, in the order it set them, e.g. `[("ssao_samples", "4"), ("scale", "0.5")]`.
    pub settings: Vec<(String, String)>,
    /// The paper's own configuration (marked specially in the table and plot; the summary compares against the first
    /// such point).
    pub is_paper: bool,
    /// The "do nothing" baseline: a constant AO of 1 judged like every configuration. It has no time of its own, is
    /// never on the Pareto front, and is listed in every table.
    pub is_no_ao: bool,
    /// GPU time of the frame, milliseconds: the median over interleaved rounds of each round's median frame.
    pub gpu_ms: f64,
    /// The lowest and highest round median, milliseconds: the spread a ranking claim must clear.
    pub gpu_ms_spread: (f64, f64),
    /// The passes whose time is the AO's cost: those the pipeline runs that the same pipeline fed its AO from
    /// outside does not (the AO passes and what only they read, such as a depth prefilter; not the G-buffer).
    pub ao_passes: Vec<String>,
    /// GPU time of [`BenchPoint::ao_passes`], milliseconds: the median over the rounds of each round's sum.
    pub ao_ms: f64,
    /// The lowest and highest round's sum of the AO passes.
    pub ao_ms_spread: (f64, f64),
    /// Timed rounds (interleaved with every other configuration: A B C A B C ...).
    pub rounds: u32,
    /// Process CPU time per frame, milliseconds (median over rounds), where the adapter is the CPU (lavapipe: the
    /// "GPU" work runs on the process's own threads, so this is the work done, less sensitive to other load).
    pub cpu_ms: Option<f64>,
    /// Per-pass median GPU time, milliseconds, in execution order.
    pub passes: Vec<(String, f64)>,
    /// How the times were taken: `"timestamps"` or `"cpu (fallback)"`.
    pub timing_source: String,
    /// The adapter, driver, uniform binding and build the times were taken under; `None` for a point never timed
    /// (the "no AO" row). Points whose conditions differ are never ranked against each other.
    pub conditions: Option<TimingConditions>,
    /// The AO against the reference (unfitted headline, occluded pixels, no-AO baseline, skill, the fit), pooled
    /// over every scene of the set ([`AoError::pooled`]); with a validation split, over the validation scenes only
    /// (the headline is a figure the settings were not chosen on).
    pub ao: AoError,
    /// With a validation split, the same pooled over the train split; `None` without a split ([`BenchPoint::ao`] is
    /// then the whole set's).
    pub train: Option<AoError>,
    /// The same per scene, in the set's order, train split first (one entry when the bench ran on one scene).
    pub per_scene: Vec<SceneError>,
    /// The same for the raw AO, before the blur, when the bench was asked for it (the validation split's, with one).
    pub raw_ao: Option<AoError>,
    /// Mean FLIP error of the toon image against the same toon pass fed ground-truth AO (over the validation split,
    /// with one); `None` without a toon pass.
    pub flip_mean: Option<f64>,
    /// 99th percentile of the same FLIP error map.
    pub flip_p99: Option<f64>,
}

/// One scene's error of a point.
#[derive(Clone, Debug, PartialEq)]
pub struct SceneError {
    /// The scene file's stem.
    pub scene: String,
    /// Which split of the set it is in ([`Split::Train`] for every scene of a bench without a split).
    pub split: Split,
    /// The error on it.
    pub error: AoError,
}

impl SceneError {
    /// A scene of the train split (or of a bench without a split).
    pub fn train(scene: &str, error: AoError) -> Self {
        SceneError { scene: scene.to_owned(), split: Split::Train, error }
    }
}

impl BenchPoint {
    /// The error on the train split: [`BenchPoint::train`] with a split, else [`BenchPoint::ao`] (the whole set is
    /// the train split).
    pub fn train_error(&self) -> &AoError {
        self.train.as_ref().unwrap_or(&self.ao)
    }

    /// The "no AO" row for `error` (a constant AO of 1 judged against the reference).
    pub fn no_ao(error: AoError) -> Self {
        BenchPoint {
            label: NO_AO.to_string(),
            pipeline: String::new(),
            settings: Vec::new(),
            is_paper: false,
            is_no_ao: true,
            gpu_ms: f64::NAN,
            gpu_ms_spread: (f64::NAN, f64::NAN),
            ao_passes: Vec::new(),
            ao_ms: f64::NAN,
            ao_ms_spread: (f64::NAN, f64::NAN),
            rounds: 0,
            cpu_ms: None,
            passes: Vec::new(),
            timing_source: "none".to_string(),
            conditions: None,
            ao: error,
            train: None,
            per_scene: Vec::new(),
            raw_ao: None,
            flip_mean: None,
            flip_p99: None,
        }
    }

    /// The median and the spread over rounds of what `cost` counts.
    pub fn cost(&self, cost: Cost) -> (f64, (f64, f64)) {
        match cost {
            Cost::Frame => (self.gpu_ms, self.gpu_ms_spread),
            Cost::AoPasses => (self.ao_ms, self.ao_ms_spread),
        }
    }

    /// Whether this point's `cost` is clearly below `other`'s: both were timed in at least [`MIN_ROUNDS_TO_RANK`]
    /// rounds and this one's slowest round is faster than `other`'s fastest.
    /// Points timed under different [`TimingConditions`] are never clearly faster than each other.
    pub fn clearly_faster_than(&self, other: &BenchPoint, cost: Cost) -> bool {
        self.conditions == other.conditions
            && self.rounds.min(other.rounds) >= MIN_ROUNDS_TO_RANK
            && self.cost(cost).1.1 < other.cost(cost).1.0
    }
}

/// What a speed comparison counts as a configuration's cost.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Cost {
    /// The whole frame's GPU time.
    Frame,
    /// The GPU time of the AO passes only ([`BenchPoint::ao_passes`]): the AO technique's own cost, without the
    /// G-buffer, lighting and outlines that differ between files for reasons of their own.
    AoPasses,
}

/// Fewer rounds than this give no spread worth the name: no speed ranking is claimed from them.
pub const MIN_ROUNDS_TO_RANK: u32 = 3;

/// The label of the "no AO" row.
pub const NO_AO: &str = "no AO (constant 1)";

/// The timing source that needs no footnote.
pub(super) const TIMESTAMPS: &str = "timestamps";

/// The scenes a point's headline is pooled over: the validation split's, with one, else every scene.
pub fn headline_scenes(p: &BenchPoint) -> Vec<&SceneError> {
    let split = p.train.is_some() || p.per_scene.iter().any(|s| s.split == Split::Validation);
    p.per_scene.iter().filter(|s| !split || s.split == Split::Validation).collect()
}

/// The scene with the lowest skill among those the headline is pooled over ([`headline_scenes`]); `None` when
/// that is a single scene.
pub fn worst_scene(p: &BenchPoint) -> Option<(&str, &AoError)> {
    let scenes = headline_scenes(p);
    if scenes.len() < 2 {
        return None;
    }
    scenes
        .into_iter()
        .filter(|s| s.error.skill.is_finite())
        .min_by(|a, b| a.error.skill.total_cmp(&b.error.skill))
        .map(|s| (s.scene.as_str(), &s.error))
}
