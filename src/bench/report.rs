//! What `pipewright bench` writes once a sweep is measured: a markdown table, a CSV, an SVG plot of GPU time against
//! AO error with the Pareto front marked, and a few sentences comparing everything with the paper's configuration.
//!
//! Nothing here measures or renders; it only formats [`BenchPoint`]s. A point whose time or error is not finite (a
//! failed or skipped measurement) is still listed in the table and the CSV, so it cannot vanish unnoticed, but it is
//! never on the Pareto front, never picked as the cheapest, and not drawn (the plot says how many were left out).

use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::ops::Range;
use std::path::Path;

use plotters::coord::Shift;
use plotters::coord::ranged1d::{AsRangedCoord, ValueFormatter};
use plotters::prelude::*;

use super::metrics::AoError;
use super::pareto;
use super::run::{BenchOptions, BenchResult};
use crate::gpu::conditions::{MixedConditions, TimingConditions, same_conditions};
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

/// `Ok` when every timed point was timed under the same conditions; else the first pair that differs.
pub fn comparable(points: &[BenchPoint]) -> Result<(), MixedConditions> {
    same_conditions(points.iter().map(|p| (p.label.as_str(), p.conditions.as_ref())))
}

/// Indices of the points no other point dominates in (lower `gpu_ms`, lower unfitted AO RMSE), sorted by time.
///
/// Of several points at one time only the lowest error stays, of several at one error only the cheapest; exact
/// duplicates all stay. Points with a non-finite time or error are never on the front.
pub fn pareto_front(points: &[BenchPoint]) -> Vec<usize> {
    pareto::front(&pairs(points))
}

/// The point cheapest in `cost` with an unfitted AO RMSE `<= max_error` (ties on time: lower error, then earlier
/// point); `None` when no finite point qualifies.
pub fn best_at_error(points: &[BenchPoint], max_error: f64, cost: Cost) -> Option<usize> {
    let pairs: Vec<(f64, f64)> = points.iter().map(|p| (p.cost(cost).0, p.ao.rmse)).collect();
    pareto::cheapest_within(&pairs, max_error)
}

/// Indices of the measured points the plot leaves out: non-finite time or error (the "no AO" row is drawn as a
/// line, not a point, and is not counted). Lets the caller warn on the console too.
pub fn unplottable(points: &[BenchPoint]) -> Vec<usize> {
    (0..points.len()).filter(|&i| !points[i].is_no_ao && !pareto::is_finite_pair(pair(&points[i]))).collect()
}

/// What the front and the picks rank by: GPU time and the unfitted AO RMSE (the error a user gets).
fn pair(point: &BenchPoint) -> (f64, f64) {
    (point.gpu_ms, point.ao.rmse)
}

fn pairs(points: &[BenchPoint]) -> Vec<(f64, f64)> {
    points.iter().map(pair).collect()
}

/// Indices sorted by time; non-finite times last, then by label so the order is stable across runs.
fn by_time(points: &[BenchPoint]) -> Vec<usize> {
    let mut order: Vec<usize> = (0..points.len()).collect();
    order.sort_by(|&a, &b| {
        let (pa, pb) = (&points[a], &points[b]);
        (!pa.gpu_ms.is_finite())
            .cmp(&!pb.gpu_ms.is_finite())
            .then(pa.gpu_ms.total_cmp(&pb.gpu_ms))
            .then(pa.label.cmp(&pb.label))
            .then(a.cmp(&b))
    });
    order
}

/// `x` to `digits` significant digits, without exponent; non-finite values as Rust prints them (`NaN`, `inf`) so
/// a failed measurement stays visible.
pub(super) fn sig(x: f64, digits: i32) -> String {
    if !x.is_finite() {
        return format!("{x}");
    }
    if x == 0.0 {
        return "0".to_string();
    }
    let magnitude = x.abs().log10().floor() as i32;
    // Capped so a stray 1e-12 prints as zeros rather than a wall of digits.
    let decimals = (digits - 1 - magnitude).clamp(0, 9) as usize;
    format!("{x:.decimals$}")
}

/// Like [`sig`] with an explicit `+` on positive values (biases).
pub(super) fn signed(x: f64, digits: i32) -> String {
    if x > 0.0 { format!("+{}", sig(x, digits)) } else { sig(x, digits) }
}

/// A "how many times" factor: two significant digits, three near 1 where "1.0×" would say nothing.
pub(super) fn ratio(x: f64) -> String {
    if x < 1.1 { sig(x, 3) } else { sig(x, 2) }
}

/// An axis tick: two significant digits without trailing zeros ("2", "0.08"), so round ticks read as round.
fn tick(x: f64) -> String {
    let text = sig(x, 2);
    if text.contains('.') { text.trim_end_matches('0').trim_end_matches('.').to_string() } else { text }
}

fn optional(x: Option<f64>) -> String {
    x.map_or_else(|| "—".to_string(), |v| sig(v, 3))
}

/// Keeps a cell on one line and its pipes from splitting the row.
pub(super) fn md_cell(text: &str) -> String {
    text.replace('|', "\\|").replace(['\n', '\r'], " ")
}

fn settings_text(point: &BenchPoint) -> String {
    if point.settings.is_empty() {
        return "—".to_string();
    }
    point.settings.iter().map(|(k, v)| format!("{k}={v}")).collect::<Vec<_>>().join(", ")
}

/// A markdown table of all points sorted by GPU time, the "no AO" row last: label, settings, GPU ms with its spread
/// over rounds, CPU ms per frame, per-pass breakdown, then the AO figures: the unfitted RMSE (what the front ranks
/// by), the RMSE over occluded pixels, the skill against doing nothing, the bias, the raw AO's unfitted RMSE, and, as a
/// secondary labelled column, the RMSE after a least-squares fit to the reference with its a / b; FLIP mean / p99,
/// Pareto (★) and paper markers. The paper's row has its label in bold. Times not taken from GPU timestamps carry a
/// `†` and a footnote under the table naming their source.
pub fn markdown_table(points: &[BenchPoint]) -> String {
    let front = pareto_front(points);
    let split = has_split(points);
    let mut out = String::new();
    let (ao, train) = if split { ("validation AO RMSE", " train AO RMSE |") } else { ("AO RMSE", "") };
    let _ = writeln!(
        out,
        "| Configuration | Settings | GPU ms (spread) | AO passes ms (spread) | CPU ms | Passes (ms) | {ao} |{train} \
         occluded RMSE | skill | AO bias | raw AO RMSE | fitted RMSE (a / b) | FLIP mean / p99 | Pareto | Paper |",
    );
    out.push_str(if split {
        "|---|---|--:|--:|--:|---|--:|--:|--:|--:|--:|--:|--:|--:|:-:|:-:|\n"
    } else {
        "|---|---|--:|--:|--:|---|--:|--:|--:|--:|--:|--:|--:|:-:|:-:|\n"
    });
    let mut fallback_sources: Vec<&str> = Vec::new();
    let mut order = by_time(points);
    order.sort_by_key(|&i| points[i].is_no_ao);
    for i in order {
        let p = &points[i];
        if !p.is_no_ao && p.timing_source != TIMESTAMPS && !fallback_sources.contains(&p.timing_source.as_str()) {
            fallback_sources.push(&p.timing_source);
        }
        out.push_str(&table_row(p, front.contains(&i), split));
    }
    if !fallback_sources.is_empty() {
        let sources = fallback_sources.iter().map(|s| format!("`{}`", md_cell(s))).collect::<Vec<_>>().join(", ");
        let _ = writeln!(
            out,
            "\n† Not GPU timestamps ({sources}): includes submission and readback overhead; compare only with care."
        );
    }
    out
}

/// The scene set: one row per configuration (sorted by GPU time, the "no AO" rows last), one column per scene with
/// the unfitted RMSE, the occluded RMSE and the skill (with a validation split, each column names its split), and
/// the worst scene (lowest skill; of the validation split, with one) at the end. Empty when every point was judged
/// on a single scene.
pub fn scene_table(points: &[BenchPoint]) -> String {
    let mut scenes: Vec<(&str, Split)> = Vec::new();
    for p in points {
        for s in &p.per_scene {
            if !scenes.contains(&(s.scene.as_str(), s.split)) {
                scenes.push((s.scene.as_str(), s.split));
            }
        }
    }
    if scenes.len() < 2 {
        return String::new();
    }
    let split = scenes.iter().any(|(_, split)| *split == Split::Validation);
    let mut out = String::from("| Configuration |");
    for (scene, of) in &scenes {
        match split {
            true => {
                let _ = write!(out, " {} ({}) |", md_cell(scene), of.name());
            }
            false => {
                let _ = write!(out, " {} |", md_cell(scene));
            }
        }
    }
    out.push_str(" worst scene (skill) |\n|---|");
    out.push_str(&"--:|".repeat(scenes.len()));
    out.push_str("---|\n");
    let mut order = by_time(points);
    order.sort_by_key(|&i| points[i].is_no_ao);
    for i in order {
        let p = &points[i];
        let label = if p.is_paper { format!("**{}**", md_cell(&p.label)) } else { md_cell(&p.label) };
        let _ = write!(out, "| {label} |");
        for (scene, of) in &scenes {
            match p.per_scene.iter().find(|s| s.scene == *scene && s.split == *of).map(|s| &s.error) {
                Some(e) => {
                    let _ = write!(out, " {} / {} / {} |", sig(e.rmse, 3), sig(e.rmse_occluded, 3), sig(e.skill, 3));
                }
                None => out.push_str(" — |"),
            }
        }
        match worst_scene(p) {
            Some((scene, e)) if !p.is_no_ao => {
                let _ = writeln!(out, " {} ({}) |", md_cell(scene), sig(e.skill, 3));
            }
            _ => out.push_str(" — |\n"),
        }
    }
    out.push_str("\nEach cell: unfitted RMSE / RMSE over occluded pixels / skill (1 − MSE / MSE of no AO).\n");
    out
}

/// `median (min–max)` over a point's rounds of what `cost` counts; a dash for the "no AO" row (and for AO passes
/// where none were found).
pub(super) fn time_cell(p: &BenchPoint, cost: Cost) -> String {
    if p.is_no_ao || (cost == Cost::AoPasses && p.ao_passes.is_empty()) {
        return "—".to_string();
    }
    let (median, (low, high)) = p.cost(cost);
    let mut ms =
        if p.rounds > 1 { format!("{} ({}–{})", sig(median, 3), sig(low, 3), sig(high, 3)) } else { sig(median, 3) };
    if p.timing_source != TIMESTAMPS {
        ms.push('†');
    }
    ms
}

/// Whether the points were judged on a set with a validation split (the headline is then the validation error).
pub fn has_split(points: &[BenchPoint]) -> bool {
    points.iter().any(|p| p.train.is_some())
}

fn table_row(p: &BenchPoint, on_front: bool, split: bool) -> String {
    let label = if p.is_paper { format!("**{}**", md_cell(&p.label)) } else { md_cell(&p.label) };
    let passes = if p.passes.is_empty() {
        "—".to_string()
    } else {
        p.passes.iter().map(|(name, ms)| format!("{} {}", md_cell(name), sig(*ms, 2))).collect::<Vec<_>>().join(" · ")
    };
    let flip = match (p.flip_mean, p.flip_p99) {
        (None, None) => "—".to_string(),
        (mean, p99) => format!("{} / {}", optional(mean), optional(p99)),
    };
    let fitted = format!("{} ({} / {})", sig(p.ao.rmse_fitted, 3), sig(p.ao.remap.0, 3), signed(p.ao.remap.1, 2));
    let train = if split { format!(" {} |", optional(p.train.map(|t| t.rmse))) } else { String::new() };
    format!(
        "| {label} | {} | {} | {} | {} | {passes} | {} |{train} {} | {} | {} | {} | {fitted} | {flip} | {} | {} |\n",
        md_cell(&settings_text(p)),
        time_cell(p, Cost::Frame),
        time_cell(p, Cost::AoPasses),
        optional(p.cpu_ms),
        sig(p.ao.rmse, 3),
        sig(p.ao.rmse_occluded, 3),
        sig(p.ao.skill, 3),
        signed(p.ao.bias, 2),
        optional(p.raw_ao.map(|r| r.rmse)),
        if on_front { "★" } else { "" },
        if p.is_paper { "paper" } else { "" },
    )
}

/// RFC 4180 quoting: a field with a comma, quote, CR or LF (or edge whitespace, which some readers trim) is wrapped
/// in quotes with its quotes doubled.
fn csv_field(text: &str) -> String {
    let needs_quotes = text.contains([',', '"', '\n', '\r']) || text.starts_with(' ') || text.ends_with(' ');
    if needs_quotes { format!("\"{}\"", text.replace('"', "\"\"")) } else { text.to_string() }
}

fn csv_number(x: f64) -> String {
    // `{}` is the shortest text that reads back to the same f64; NaN and inf print as `NaN` / `inf`.
    format!("{x}")
}

fn csv_row(out: &mut String, fields: impl IntoIterator<Item = String>) {
    let fields: Vec<String> = fields.into_iter().map(|f| csv_field(&f)).collect();
    out.push_str(&fields.join(","));
    // RFC 4180 line ending.
    out.push_str("\r\n");
}

/// The CSV [`write_csv`] writes, as a string: one header row, then one row per point in the given (sweep) order.
///
/// Columns: `label, pipeline, settings, is_paper, is_no_ao, pareto, gpu_ms, gpu_ms_min, gpu_ms_max, ao_ms, ao_ms_min,
/// ao_ms_max, ao_passes (space-separated names), rounds, cpu_ms,
/// timing_source, uniforms (`uniform` or `storage`), driver, profile, ao_rmse (unfitted), ao_rmse_occluded,
/// ao_skill, ao_bias, ao_rmse_no_ao, ao_rmse_occluded_no_ao, raw_ao_rmse, ao_rmse_fitted, remap_a, remap_b, pixels,
/// occluded_pixels, flip_mean, flip_p99, train_ao_rmse, train_ao_skill` (the `ao_*` figures are the validation
/// split's with a split, the `train_*` empty without), then `set.<name>` for every setting name any point has and
/// `pass_ms.<name>` for every pass
/// name any point has (in order of first appearance), empty where a point lacks it. A pass listed twice in one point
/// is summed. Numbers are written at full precision; absent FLIP values are empty.
pub fn csv_string(points: &[BenchPoint]) -> String {
    let front = pareto_front(points);
    let mut setting_names: Vec<&str> = Vec::new();
    let mut pass_names: Vec<&str> = Vec::new();
    for p in points {
        for (name, _) in &p.settings {
            if !setting_names.contains(&name.as_str()) {
                setting_names.push(name);
            }
        }
        for (name, _) in &p.passes {
            if !pass_names.contains(&name.as_str()) {
                pass_names.push(name);
            }
        }
    }
    let mut out = String::new();
    let fixed = [
        "label",
        "pipeline",
        "settings",
        "is_paper",
        "is_no_ao",
        "pareto",
        "gpu_ms",
        "gpu_ms_min",
        "gpu_ms_max",
        "ao_ms",
        "ao_ms_min",
        "ao_ms_max",
        "ao_passes",
        "rounds",
        "cpu_ms",
        "timing_source",
        "uniforms",
        "driver",
        "profile",
        "ao_rmse",
        "ao_rmse_occluded",
        "ao_skill",
        "ao_bias",
        "ao_rmse_no_ao",
        "ao_rmse_occluded_no_ao",
        "raw_ao_rmse",
        "ao_rmse_fitted",
        "remap_a",
        "remap_b",
        "pixels",
        "occluded_pixels",
        "flip_mean",
        "flip_p99",
        "train_ao_rmse",
        "train_ao_skill",
    ];
    csv_row(
        &mut out,
        fixed
            .iter()
            .map(|s| s.to_string())
            .chain(setting_names.iter().map(|n| format!("set.{n}")))
            .chain(pass_names.iter().map(|n| format!("pass_ms.{n}"))),
    );
    for (i, p) in points.iter().enumerate() {
        let settings_joined = p.settings.iter().map(|(k, v)| format!("{k}={v}")).collect::<Vec<_>>().join("; ");
        let mut pass_ms: BTreeMap<&str, f64> = BTreeMap::new();
        for (name, ms) in &p.passes {
            *pass_ms.entry(name).or_insert(0.0) += ms;
        }
        let row = vec![
            p.label.clone(),
            p.pipeline.clone(),
            settings_joined,
            p.is_paper.to_string(),
            p.is_no_ao.to_string(),
            front.contains(&i).to_string(),
            csv_number(p.gpu_ms),
            csv_number(p.gpu_ms_spread.0),
            csv_number(p.gpu_ms_spread.1),
            csv_number(p.ao_ms),
            csv_number(p.ao_ms_spread.0),
            csv_number(p.ao_ms_spread.1),
            p.ao_passes.join(" "),
            p.rounds.to_string(),
            p.cpu_ms.map(csv_number).unwrap_or_default(),
            p.timing_source.clone(),
            p.conditions.as_ref().map(|c| c.uniforms.name().to_owned()).unwrap_or_default(),
            p.conditions.as_ref().map(|c| c.driver.clone()).unwrap_or_default(),
            p.conditions.as_ref().map(|c| c.profile.to_owned()).unwrap_or_default(),
            csv_number(p.ao.rmse),
            csv_number(p.ao.rmse_occluded),
            csv_number(p.ao.skill),
            csv_number(p.ao.bias),
            csv_number(p.ao.rmse_no_ao),
            csv_number(p.ao.rmse_occluded_no_ao),
            p.raw_ao.map(|r| csv_number(r.rmse)).unwrap_or_default(),
            csv_number(p.ao.rmse_fitted),
            csv_number(p.ao.remap.0),
            csv_number(p.ao.remap.1),
            p.ao.pixels.to_string(),
            p.ao.occluded_pixels.to_string(),
            p.flip_mean.map(csv_number).unwrap_or_default(),
            p.flip_p99.map(csv_number).unwrap_or_default(),
            p.train.map(|t| csv_number(t.rmse)).unwrap_or_default(),
            p.train.map(|t| csv_number(t.skill)).unwrap_or_default(),
        ];
        let settings_cols = setting_names
            .iter()
            .map(|name| p.settings.iter().find(|(k, _)| k == name).map(|(_, v)| v.clone()).unwrap_or_default());
        let pass_cols = pass_names.iter().map(|name| pass_ms.get(name).map(|ms| csv_number(*ms)).unwrap_or_default());
        csv_row(&mut out, row.into_iter().chain(settings_cols).chain(pass_cols));
    }
    out
}

/// Writes [`csv_string`] to `path` (the folder must exist).
pub fn write_csv(points: &[BenchPoint], path: &Path) -> Result<(), crate::Error> {
    Ok(crate::fsio::write_atomic(path, csv_string(points).as_bytes())?)
}

/// The markdown of `bench.md`: how it was made (`args`, the command line after `pipewright`), under which timing
/// conditions (`adapter`: [`TimingConditions::line`]),
/// the reference's parameters, the summary, the table, the per-scene table and the run's notes.
pub fn bench_markdown(result: &BenchResult, options: &BenchOptions, adapter: &str, args: &str) -> String {
    let mut text = format!(
        "Generated by `pipewright bench` (`src/bench/`); do not edit by hand. Regenerate with:\n\n```sh\ncargo run \
         --release -- {args}\n```\n\nTimed on: {adapter}.\n\nReference: {} spp, radius {}, seed {}; errors over \
         geometry pixels, unfitted unless a column says otherwise; AO texture `{}`{}.\n\n",
        options.spp,
        options.radius,
        options.seed,
        options.ao,
        options.raw_ao.as_ref().map(|r| format!(", raw `{r}`")).unwrap_or_default()
    );
    if !options.validation.is_empty() {
        let stems = |paths: &[std::path::PathBuf]| {
            let names: Vec<String> = paths
                .iter()
                .map(|p| p.file_stem().map_or_else(String::new, |s| s.to_string_lossy().into_owned()))
                .collect();
            names.join(", ")
        };
        text.push_str(&format!(
            "Scene set: train split {}; validation split {} (the headline figures).\n\n",
            stems(&options.scenes),
            stems(&options.validation)
        ));
    }
    text.push_str(&super::summary::summary(&result.points));
    text.push_str("\n\n");
    text.push_str(&markdown_table(&result.points));
    let scenes = scene_table(&result.points);
    if !scenes.is_empty() {
        text.push_str("\nPer scene (times above are on the first scene):\n\n");
        text.push_str(&scenes);
    }
    if !result.notes.is_empty() {
        text.push_str("\nNotes:\n");
        for note in &result.notes {
            text.push_str(&format!("- {note}\n"));
        }
    }
    text
}

const PLOT_SIZE: (u32, u32) = (1000, 680);
const FOOTER_PX: u32 = 26;
/// How far the x range must span before the axis goes logarithmic.
const LOG_SPAN: f64 = 10.0;

/// Plots AO RMSE against GPU time as an SVG at `path`: every point a dot with its label, the Pareto front as a
/// connected line, the paper's configuration a larger red marker named in the legend. The x axis is logarithmic when
/// the times span more than 10×. Points with a non-finite time or error are not drawn; a line under the chart says how
/// many and which (see also [`unplottable`]). Zero or one points give a valid, mostly empty chart.
pub fn plot_svg(points: &[BenchPoint], path: &Path, title: &str) -> Result<(), crate::Error> {
    // Drawn into memory, then written atomically: a failed plot never leaves a truncated file.
    let mut svg = String::new();
    draw_svg(points, path, title, &mut svg).map_err(|reason| crate::output::OutputError::Image {
        action: "draw",
        path: path.to_path_buf(),
        reason,
    })?;
    Ok(crate::fsio::write_atomic(path, svg.as_bytes())?)
}

fn draw_svg(points: &[BenchPoint], path: &Path, title: &str, svg: &mut String) -> Result<(), String> {
    let skipped = unplottable(points);
    let drawn: Vec<usize> = (0..points.len()).filter(|&i| !skipped.contains(&i) && !points[i].is_no_ao).collect();
    let measured = points.iter().filter(|p| !p.is_no_ao).count();
    let no_ao = points.iter().find(|p| p.is_no_ao).map(|p| p.ao.rmse).filter(|e| e.is_finite());

    let root = SVGBackend::with_string(svg, PLOT_SIZE).into_drawing_area();
    root.fill(&WHITE).map_err(|e| e.to_string())?;
    let (chart_area, footer) = root.split_vertically(PLOT_SIZE.1 - FOOTER_PX);

    let mut note = if measured == 0 {
        "No configurations measured.".to_string()
    } else if skipped.is_empty() {
        format!("{measured} configurations; the line joins the Pareto front (none faster at lower error).")
    } else {
        let names: Vec<&str> = skipped.iter().map(|&i| points[i].label.as_str()).collect();
        format!(
            "{} of {measured} configurations not drawn (non-finite time or error): {}.",
            skipped.len(),
            names.join(", ")
        )
    };
    if no_ao.is_some() {
        note.push_str(" Dashed: no AO at all.");
    }
    let cpu_timed = points.iter().filter(|p| !p.is_no_ao && p.timing_source != TIMESTAMPS).count();
    if cpu_timed > 0 {
        let _ = write!(note, " {cpu_timed} timed without GPU timestamps: compare with care.");
    }
    footer
        .draw(&Text::new(note, (12, 6), ("sans-serif", 16).into_font().color(&BLACK.mix(0.75))))
        .map_err(|e| e.to_string())?;

    let xs: Vec<f64> = drawn.iter().map(|&i| points[i].gpu_ms).collect();
    let ys: Vec<f64> = drawn.iter().map(|&i| points[i].ao.rmse).chain(no_ao).collect();
    let (x_lo, x_hi) = min_max(&xs).unwrap_or((0.0, 1.0));
    let y_range = padded_y(&ys);
    let front: Vec<usize> = pareto_front(points);
    let plot = Plot { points, drawn: &drawn, front: &front, title, no_ao: no_ao.map(|e| (x_lo, x_hi, e)) };

    if x_lo > 0.0 && x_hi / x_lo > LOG_SPAN {
        // Multiplicative padding keeps the outermost dots and labels off the frame on a log axis.
        let x_range = (x_lo / 1.25..x_hi * 1.25).log_scale();
        plot.draw(&chart_area, x_range, y_range, "GPU time per frame (ms, log scale)")?;
    } else {
        plot.draw(&chart_area, padded_linear(x_lo, x_hi), y_range, "GPU time per frame (ms)")?;
    }
    root.present().map_err(|e| format!("writing {}: {e}", path.display()))
}

fn min_max(values: &[f64]) -> Option<(f64, f64)> {
    let lo = values.iter().copied().reduce(f64::min)?;
    let hi = values.iter().copied().reduce(f64::max)?;
    Some((lo, hi))
}

/// A non-empty range around `lo..hi` with room for labels; a single value gets ±10% (or ±1 at zero).
fn padded_linear(lo: f64, hi: f64) -> Range<f64> {
    let span = hi - lo;
    if span > 0.0 {
        return lo - span * 0.08..hi + span * 0.12;
    }
    let half = if lo == 0.0 { 1.0 } else { lo.abs() * 0.1 };
    lo - half..hi + half
}

/// Errors are non-negative, so the y axis starts at zero (an honest baseline) unless something is below it.
fn padded_y(values: &[f64]) -> Range<f64> {
    let (lo, hi) = min_max(values).unwrap_or((0.0, 0.0));
    let lo = lo.min(0.0);
    let hi = if hi > lo { hi + (hi - lo) * 0.12 } else { lo + 1.0 };
    lo..hi
}

struct Plot<'p> {
    points: &'p [BenchPoint],
    drawn: &'p [usize],
    front: &'p [usize],
    title: &'p str,
    /// The "no AO" error as a dashed line from the fastest to the slowest drawn time: `(x_lo, x_hi, error)`.
    no_ao: Option<(f64, f64, f64)>,
}

impl Plot<'_> {
    /// Generic over the x coordinate so the linear and the log axis share one drawing routine.
    fn draw<X>(
        &self,
        area: &DrawingArea<SVGBackend<'_>, Shift>,
        x_range: X,
        y_range: Range<f64>,
        x_desc: &str,
    ) -> Result<(), String>
    where
        X: AsRangedCoord<Value = f64>,
        X::CoordDescType: ValueFormatter<f64>,
    {
        let err = |e: DrawingAreaErrorKind<_>| e.to_string();
        let mut chart = ChartBuilder::on(area)
            .caption(self.title, ("sans-serif", 28))
            .margin(16)
            .x_label_area_size(48)
            .y_label_area_size(72)
            .build_cartesian_2d(x_range, y_range)
            .map_err(err)?;
        let x_fmt = |v: &f64| tick(*v);
        let y_fmt = |v: &f64| tick(*v);
        chart
            .configure_mesh()
            .x_desc(x_desc)
            .y_desc("AO RMSE vs ray-traced reference (no fit)")
            .x_label_formatter(&x_fmt)
            .y_label_formatter(&y_fmt)
            .light_line_style(BLACK.mix(0.04))
            .bold_line_style(BLACK.mix(0.15))
            .label_style(("sans-serif", 16))
            .draw()
            .map_err(err)?;

        let blue = RGBColor(31, 119, 180);
        let label_font = ("sans-serif", 14).into_font().color(&BLACK.mix(0.8));
        let at = |i: usize| (self.points[i].gpu_ms, self.points[i].ao.rmse);

        if let Some((lo, hi, error)) = self.no_ao {
            let grey = BLACK.mix(0.45);
            chart
                .draw_series(DashedLineSeries::new(vec![(lo, error), (hi, error)], 8, 5, grey.stroke_width(2)))
                .map_err(err)?
                .label(NO_AO)
                .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 18, y)], grey.stroke_width(2)));
        }

        // The front is drawn first so the dots sit on top of it.
        if !self.front.is_empty() {
            chart
                .draw_series(LineSeries::new(self.front.iter().map(|&i| at(i)), blue.mix(0.55).stroke_width(2)))
                .map_err(err)?
                .label("Pareto front")
                .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 18, y)], blue.mix(0.55).stroke_width(2)));
        }

        let others: Vec<usize> = self.drawn.iter().copied().filter(|&i| !self.points[i].is_paper).collect();
        let dots = chart
            .draw_series(others.iter().map(|&i| {
                let style = if self.front.contains(&i) { blue.filled() } else { blue.mix(0.45).filled() };
                EmptyElement::at(at(i))
                    + Circle::new((0, 0), 4, style)
                    + Text::new(self.points[i].label.clone(), (6, -12), label_font.clone())
            }))
            .map_err(err)?;
        if !others.is_empty() {
            dots.label("configuration").legend(move |(x, y)| Circle::new((x + 9, y), 4, blue.filled()));
        }

        let paper: Vec<usize> = self.drawn.iter().copied().filter(|&i| self.points[i].is_paper).collect();
        if let Some(&first) = paper.first() {
            let legend = format!("paper: {}", self.points[first].label);
            chart
                .draw_series(paper.iter().map(|&i| {
                    EmptyElement::at(at(i))
                        + Circle::new((0, 0), 8, RED.filled())
                        + Circle::new((0, 0), 8, BLACK.stroke_width(1))
                        + Text::new(self.points[i].label.clone(), (10, -16), ("sans-serif", 15).into_font().color(&RED))
                }))
                .map_err(err)?
                .label(legend)
                .legend(|(x, y)| Circle::new((x + 9, y), 7, RED.filled()));
        }

        if !self.drawn.is_empty() {
            chart
                .configure_series_labels()
                .position(SeriesLabelPosition::UpperRight)
                .background_style(WHITE.mix(0.9))
                .border_style(BLACK.mix(0.3))
                .label_font(("sans-serif", 16))
                .draw()
                .map_err(err)?;
        }
        Ok(())
    }
}

/// The scenes a point's headline is pooled over: the validation split's, with one, else every scene.
pub(super) fn headline_scenes(p: &BenchPoint) -> Vec<&SceneError> {
    let split = p.train.is_some() || p.per_scene.iter().any(|s| s.split == Split::Validation);
    p.per_scene.iter().filter(|s| !split || s.split == Split::Validation).collect()
}

/// The scene with the lowest skill among those the headline is pooled over ([`headline_scenes`]); `None` when
/// that is a single scene.
pub(super) fn worst_scene(p: &BenchPoint) -> Option<(&str, &AoError)> {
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

#[cfg(test)]
pub(super) mod tests {
    use super::*;

    /// An error whose figures are all derived from `rmse` in fixed ratios, so each column is recognisable.
    pub(crate) fn error(rmse: f64) -> AoError {
        AoError {
            pixels: 1000,
            non_finite: 0,
            rmse,
            bias: -0.01,
            occluded_pixels: 140,
            rmse_occluded: rmse * 3.0,
            rmse_no_ao: 0.25,
            rmse_occluded_no_ao: 0.5,
            skill: 1.0 - (rmse * rmse) / (0.25 * 0.25),
            rmse_fitted: rmse / 2.0,
            remap: (1.02, -0.003),
            fit_sums: crate::bench::metrics::FitSums::default(),
        }
    }

    pub(crate) fn point(label: &str, gpu_ms: f64, ao_rmse: f64) -> BenchPoint {
        BenchPoint {
            label: label.to_string(),
            pipeline: "ssao_toon".to_string(),
            settings: vec![("ssao_samples".to_string(), "4".to_string())],
            is_paper: false,
            is_no_ao: false,
            gpu_ms,
            gpu_ms_spread: (gpu_ms * 0.95, gpu_ms * 1.05),
            // Half the frame, apart from the `ssao` entry of `passes`, so a column that reads the wrong field shows.
            ao_passes: vec!["ssao".to_string()],
            ao_ms: gpu_ms * 0.5,
            ao_ms_spread: (gpu_ms * 0.45, gpu_ms * 0.55),
            rounds: 5,
            cpu_ms: Some(gpu_ms * 4.0),
            passes: vec![("gbuffer".to_string(), gpu_ms * 0.3), ("ssao".to_string(), gpu_ms * 0.7)],
            timing_source: TIMESTAMPS.to_string(),
            conditions: Some(test_conditions(crate::gpu::conditions::UniformBinding::Uniform)),
            ao: error(ao_rmse),
            train: None,
            per_scene: Vec::new(),
            raw_ao: None,
            flip_mean: Some(0.03),
            flip_p99: Some(0.21),
        }
    }

    pub(crate) fn test_conditions(uniforms: crate::gpu::conditions::UniformBinding) -> TimingConditions {
        TimingConditions {
            adapter: "llvmpipe (Cpu, Vulkan)".to_string(),
            driver: "llvmpipe Mesa 25.0.7".to_string(),
            uniforms,
            profile: "release",
        }
    }

    pub(crate) fn paper(label: &str, gpu_ms: f64, ao_rmse: f64) -> BenchPoint {
        BenchPoint { is_paper: true, ..point(label, gpu_ms, ao_rmse) }
    }

    pub(crate) fn sweep() -> Vec<BenchPoint> {
        vec![
            paper("paper", 2.0, 0.10),
            point("cheap", 0.5, 0.20),
            point("cheaper_same", 1.0, 0.09),
            point("dominated", 3.0, 0.12),
            point("accurate", 6.0, 0.04),
        ]
    }

    #[test]
    fn pareto_front_over_points() {
        assert!(pareto_front(&[]).is_empty());
        assert_eq!(pareto_front(&[point("only", 1.0, 0.1)]), vec![0]);
        assert_eq!(pareto_front(&sweep()), vec![1, 2, 4]);
        // Ties: same time keeps the lower error; exact duplicates both stay.
        let tied = [point("a", 1.0, 0.2), point("b", 1.0, 0.1), point("c", 1.0, 0.1)];
        assert_eq!(pareto_front(&tied), vec![1, 2]);
        // NaN never wins, even with "zero" error.
        let nan = [point("nan", f64::NAN, 0.0), point("ok", 1.0, 0.1)];
        assert_eq!(pareto_front(&nan), vec![1]);
    }

    #[test]
    fn best_at_error_over_points() {
        let points = sweep();
        assert_eq!(best_at_error(&points, 0.10, Cost::Frame), Some(2));
        assert_eq!(best_at_error(&points, 0.05, Cost::Frame), Some(4));
        assert_eq!(best_at_error(&points, 1.0, Cost::Frame), Some(1));
        assert_eq!(best_at_error(&points, 0.01, Cost::Frame), None);
        assert_eq!(best_at_error(&[], 1.0, Cost::Frame), None);
    }

    #[test]
    fn csv_quoting() {
        assert_eq!(csv_field("plain"), "plain");
        assert_eq!(csv_field("a,b"), "\"a,b\"");
        assert_eq!(csv_field("say \"hi\""), "\"say \"\"hi\"\"\"");
        assert_eq!(csv_field("two\nlines"), "\"two\nlines\"");
        assert_eq!(csv_field(" padded"), "\" padded\"");
        assert_eq!(csv_field(""), "");
    }

    #[test]
    fn csv_rows_and_pass_columns() {
        let mut a = point("ssao_toon ssao_samples=4, \"fast\"", 1.0, 0.1);
        a.settings.push(("scale".to_string(), "0.5".to_string()));
        let mut b = point("other", 2.0, 0.05);
        b.passes = vec![("toon".to_string(), 0.25)];
        b.flip_mean = None;
        b.flip_p99 = None;
        let csv = csv_string(&[a, b]);
        let lines: Vec<&str> = csv.split("\r\n").collect();
        assert_eq!(lines.len(), 4, "header, two rows, trailing empty: {csv:?}");
        assert_eq!(lines[3], "");
        assert!(
            lines[0].ends_with("set.ssao_samples,set.scale,pass_ms.gbuffer,pass_ms.ssao,pass_ms.toon"),
            "{}",
            lines[0]
        );
        assert!(
            lines[1].starts_with("\"ssao_toon ssao_samples=4, \"\"fast\"\"\",ssao_toon,ssao_samples=4; scale=0.5,")
        );
        // Row a has no toon pass; row b has only toon and no scale setting nor FLIP.
        assert!(lines[1].ends_with(",4,0.5,0.3,0.7,"), "{}", lines[1]);
        assert!(lines[2].ends_with(",4,,,,0.25"), "{}", lines[2]);
        // gpu 2 (1.9–2.1), AO passes 1 (0.9–1.1) in `ssao`, over 5 rounds, cpu 8, the timing conditions (binding,
        // driver, profile); rmse 0.05, occluded 0.15, skill 1 − 0.0025/0.0625 = 0.96, bias, the no-AO pair, no raw
        // AO, fitted 0.025 with its map, the pixel counts, no FLIP.
        assert!(
            lines[2].contains(
                ",false,true,2,1.9,2.1,1,0.9,1.1,ssao,5,8,timestamps,uniform,llvmpipe Mesa 25.0.7,release,0.05,"
            ),
            "{}",
            lines[2]
        );
        assert!(lines[2].contains(",0.96,-0.01,0.25,0.5,,0.025,1.02,-0.003,1000,140,,,"), "{}", lines[2]);

        let dir = tempfile::tempdir().expect("temp dir");
        let path = dir.path().join("bench.csv");
        write_csv(&sweep(), &path).expect("write csv");
        let written = std::fs::read_to_string(&path).expect("read csv");
        assert_eq!(written, csv_string(&sweep()));
    }

    #[test]
    fn markdown_table_sorted_and_marked() {
        let mut points = sweep();
        points[3].timing_source = "cpu (fallback)".to_string();
        points[3].label = "pipe|name".to_string();
        let table = markdown_table(&points);
        let rows: Vec<&str> =
            table.lines().filter(|l| l.starts_with("| ") && !l.starts_with("| Configuration")).collect();
        assert_eq!(rows.len(), 5);
        assert!(rows[0].starts_with("| cheap |"));
        assert!(rows[4].starts_with("| accurate |"));
        let paper_row = rows.iter().find(|r| r.contains("**paper**")).expect("paper row");
        assert!(paper_row.ends_with("|  | paper |"), "{paper_row}");
        assert!(rows[0].contains("| ★ |"));
        assert!(table.contains("pipe\\|name"));
        assert!(table.contains("3.00 (2.85–3.15)†"), "{table}");
        assert!(table.contains("`cpu (fallback)`"));
        assert!(table.contains("gbuffer 0.60 · ssao 1.4"), "{table}");
    }

    #[test]
    fn the_no_ao_row_is_listed_but_never_ranked() {
        let mut points = sweep();
        // Doing nothing "beats" every configuration's error here; it must still not be on the front or picked.
        points.push(BenchPoint::no_ao(error(0.01)));
        let no_ao = points.len() - 1;
        assert!(!pareto_front(&points).contains(&no_ao));
        assert_ne!(best_at_error(&points, 1.0, Cost::Frame), Some(no_ao));
        assert!(unplottable(&points).is_empty(), "the no-AO row is not a failed measurement");
        let table = markdown_table(&points);
        let last_row = table.lines().rfind(|l| l.starts_with("| ")).expect("rows");
        assert!(last_row.starts_with(&format!("| {NO_AO} | — | — | — | — | — | 0.0100 |")), "{last_row}");
        let text = crate::bench::summary::summary(&points);
        assert!(text.contains("Doing nothing (AO ≡ 1) scores RMSE 0.0100 (0.0300 over occluded pixels, 140 of 1000"));
        assert!(text.contains("is not on the Pareto front (3 of 5 configurations are)"), "{text}");
        assert!(csv_string(&points).lines().nth(6).expect("no-AO row").contains(",true,false,NaN,"));
    }

    #[test]
    fn the_scene_table_lists_every_scene_and_the_worst() {
        let mut a = paper("paper", 2.0, 0.10);
        a.per_scene = vec![SceneError::train("default", error(0.10)), SceneError::train("bunny", error(0.20))];
        let mut b = point("other", 1.0, 0.05);
        b.per_scene = vec![SceneError::train("default", error(0.05))];
        let mut none = BenchPoint::no_ao(error(0.25));
        none.per_scene = vec![SceneError::train("default", error(0.25)), SceneError::train("bunny", error(0.25))];
        let table = scene_table(&[a.clone(), b, none]);
        let rows: Vec<&str> = table.lines().filter(|l| l.starts_with("| ")).collect();
        assert_eq!(rows[0], "| Configuration | default | bunny | worst scene (skill) |");
        // skill of 0.2 against a no-AO RMSE of 0.25: 1 − 0.04 / 0.0625 = 0.36.
        assert_eq!(rows[2], "| **paper** | 0.100 / 0.300 / 0.840 | 0.200 / 0.600 / 0.360 | bunny (0.360) |");
        assert_eq!(rows[1], "| other | 0.0500 / 0.150 / 0.960 | — | — |", "judged on one scene: no worst");
        assert!(rows[3].starts_with(&format!("| {NO_AO} | 0.250 / 0.750 / 0 |")), "{}", rows[3]);
        assert!(
            crate::bench::summary::summary(&[a.clone()])
                .contains("Over the 2 scenes of the set its worst is **bunny** (RMSE 0.200, skill 0.360)")
        );
        a.per_scene.truncate(1);
        assert_eq!(scene_table(&[a]), "", "one scene: no scene table");
    }

    #[test]
    fn number_formatting() {
        assert_eq!(sig(1.23456, 3), "1.23");
        assert_eq!(sig(123.456, 3), "123");
        assert_eq!(sig(0.000412, 3), "0.000412");
        assert_eq!(sig(0.0, 3), "0");
        assert_eq!(sig(f64::NAN, 3), "NaN");
        assert_eq!(signed(0.012, 2), "+0.012");
        assert_eq!(signed(-0.012, 2), "-0.012");
        assert_eq!(ratio(1.02), "1.02");
        assert_eq!(ratio(2.345), "2.3");
        assert_eq!(tick(2.0), "2");
        assert_eq!(tick(0.080), "0.08");
        assert_eq!(tick(10.0), "10");
        assert_eq!(tick(0.0), "0");
    }

    fn assert_svg(path: &Path) -> String {
        let svg = std::fs::read_to_string(path).expect("read svg");
        let trimmed = svg.trim_start();
        assert!(trimmed.starts_with("<svg") || trimmed.starts_with("<?xml"), "{}", &svg[..svg.len().min(200)]);
        assert!(svg.contains("<svg"));
        assert!(svg.trim_end().ends_with("</svg>"));
        svg
    }

    #[test]
    fn plot_smoke() {
        let dir = tempfile::tempdir().expect("temp dir");
        let mut points = sweep();
        points.push(point("broken <&>", f64::INFINITY, 0.1));
        points.push(point("also broken", 1.0, f64::NAN));
        let path = dir.path().join("bench.svg");
        plot_svg(&points, &path, "AO error vs GPU time").expect("plot");
        let svg = assert_svg(&path);
        for label in ["paper", "cheap", "cheaper_same", "dominated", "accurate", "Pareto front", "AO error vs GPU time"]
        {
            assert!(svg.contains(label), "missing {label}");
        }
        assert!(svg.contains("paper: paper"));
        assert!(svg.contains("2 of 7 configurations not drawn"));
        assert!(svg.contains("broken &lt;&amp;&gt;"), "labels are escaped");
        // The sweep spans 12× in time: log axis. A 5× span stays linear.
        assert!(svg.contains("GPU time per frame (ms, log scale)"));
        let narrow = [point("fast", 1.0, 0.3), paper("slow", 5.0, 0.05)];
        plot_svg(&narrow, &path, "narrow").expect("plot narrow");
        let svg = assert_svg(&path);
        assert!(svg.contains("GPU time per frame (ms)") && !svg.contains("log scale"));
    }

    #[test]
    fn plot_degenerate_inputs() {
        let dir = tempfile::tempdir().expect("temp dir");
        let cases: Vec<(&str, Vec<BenchPoint>)> = vec![
            ("empty", vec![]),
            ("one", vec![point("one", 1.0, 0.1)]),
            ("zero", vec![point("zero", 0.0, 0.0)]),
            ("same", vec![point("a", 1.0, 0.1), point("b", 1.0, 0.1)]),
            ("all_nan", vec![paper("nan", f64::NAN, f64::NAN)]),
        ];
        for (name, points) in cases {
            let path = dir.path().join(format!("{name}.svg"));
            plot_svg(&points, &path, name).unwrap_or_else(|e| panic!("{name}: {e}"));
            let svg = assert_svg(&path);
            for p in &points {
                if p.gpu_ms.is_finite() && p.ao.rmse.is_finite() {
                    assert!(svg.contains(&p.label), "{name}: missing {}", p.label);
                }
            }
        }
    }
}
