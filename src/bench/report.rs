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

use super::pareto;

/// One measured configuration.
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
    /// Median GPU time of the frame, milliseconds.
    pub gpu_ms: f64,
    /// Per-pass median GPU time, milliseconds, in execution order.
    pub passes: Vec<(String, f64)>,
    /// How the times were taken: `"timestamps"` or `"cpu (fallback)"`.
    pub timing_source: String,
    /// RMSE of the (remapped) AO against the reference, over geometry pixels only.
    pub ao_rmse: f64,
    /// RMSE of the AO as it is (no remap), over geometry pixels.
    pub ao_rmse_unfitted: f64,
    /// RMSE (remapped) of the raw AO, before the blur, when the bench was asked for it.
    pub raw_ao_rmse: Option<f64>,
    /// `mean(ao - reference)` over geometry pixels.
    pub ao_bias: f64,
    /// Least-squares fit `reference ≈ a·ao + b`, as `(a, b)`.
    pub remap: (f64, f64),
    /// Mean FLIP error of the toon image against the same toon pass fed ground-truth AO; `None` without a toon pass.
    pub flip_mean: Option<f64>,
    /// 99th percentile of the same FLIP error map.
    pub flip_p99: Option<f64>,
}

/// The timing source that needs no footnote.
const TIMESTAMPS: &str = "timestamps";

/// Indices of the points no other point dominates in (lower `gpu_ms`, lower `ao_rmse`), sorted by time.
///
/// Of several points at one time only the lowest error stays, of several at one error only the cheapest; exact
/// duplicates all stay. Points with a non-finite time or error are never on the front.
pub fn pareto_front(points: &[BenchPoint]) -> Vec<usize> {
    pareto::front(&pairs(points))
}

/// The cheapest point with `ao_rmse <= max_error` (ties on time: lower error, then earlier point); `None` when no
/// finite point qualifies.
pub fn best_at_error(points: &[BenchPoint], max_error: f64) -> Option<usize> {
    pareto::cheapest_within(&pairs(points), max_error)
}

/// Indices of the points the plot leaves out: non-finite time or error. Lets the caller warn on the console too.
pub fn unplottable(points: &[BenchPoint]) -> Vec<usize> {
    (0..points.len()).filter(|&i| !pareto::is_finite_pair(pair(&points[i]))).collect()
}

fn pair(point: &BenchPoint) -> (f64, f64) {
    (point.gpu_ms, point.ao_rmse)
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
fn sig(x: f64, digits: i32) -> String {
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
fn signed(x: f64, digits: i32) -> String {
    if x > 0.0 { format!("+{}", sig(x, digits)) } else { sig(x, digits) }
}

/// A "how many times" factor: two significant digits, three near 1 where "1.0×" would say nothing.
fn ratio(x: f64) -> String {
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
fn md_cell(text: &str) -> String {
    text.replace('|', "\\|").replace(['\n', '\r'], " ")
}

fn settings_text(point: &BenchPoint) -> String {
    if point.settings.is_empty() {
        return "—".to_string();
    }
    point.settings.iter().map(|(k, v)| format!("{k}={v}")).collect::<Vec<_>>().join(", ")
}

/// A markdown table of all points sorted by GPU time: label, settings, GPU ms, per-pass breakdown, AO RMSE, bias,
/// remap a / b, FLIP mean / p99, Pareto (★) and paper markers. The paper's row has its label in bold. Times not taken
/// from GPU timestamps carry a `†` and a footnote under the table naming their source.
pub fn markdown_table(points: &[BenchPoint]) -> String {
    let front = pareto_front(points);
    let mut out = String::new();
    out.push_str(
        "| Configuration | Settings | GPU ms | Passes (ms) | AO RMSE | unfitted | raw AO | AO bias | Remap a / b \
         | FLIP mean / p99 | Pareto | Paper |\n",
    );
    out.push_str("|---|---|--:|---|--:|--:|--:|--:|--:|--:|:-:|:-:|\n");
    let mut fallback_sources: Vec<&str> = Vec::new();
    for i in by_time(points) {
        let p = &points[i];
        let label = if p.is_paper { format!("**{}**", md_cell(&p.label)) } else { md_cell(&p.label) };
        let mut ms = sig(p.gpu_ms, 3);
        if p.timing_source != TIMESTAMPS {
            ms.push('†');
            if !fallback_sources.contains(&p.timing_source.as_str()) {
                fallback_sources.push(&p.timing_source);
            }
        }
        let passes = if p.passes.is_empty() {
            "—".to_string()
        } else {
            p.passes
                .iter()
                .map(|(name, ms)| format!("{} {}", md_cell(name), sig(*ms, 2)))
                .collect::<Vec<_>>()
                .join(" · ")
        };
        let flip = match (p.flip_mean, p.flip_p99) {
            (None, None) => "—".to_string(),
            (mean, p99) => format!("{} / {}", optional(mean), optional(p99)),
        };
        let _ = writeln!(
            out,
            "| {label} | {} | {ms} | {passes} | {} | {} | {} | {} | {} / {} | {flip} | {} | {} |",
            md_cell(&settings_text(p)),
            sig(p.ao_rmse, 3),
            sig(p.ao_rmse_unfitted, 3),
            optional(p.raw_ao_rmse),
            signed(p.ao_bias, 2),
            sig(p.remap.0, 3),
            signed(p.remap.1, 2),
            if front.contains(&i) { "★" } else { "" },
            if p.is_paper { "paper" } else { "" },
        );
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
/// Columns: `label, pipeline, settings, is_paper, pareto, gpu_ms, timing_source, ao_rmse, ao_bias, remap_a, remap_b,
/// flip_mean, flip_p99`, then `set.<name>` for every setting name any point has and `pass_ms.<name>` for every pass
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
        "pareto",
        "gpu_ms",
        "timing_source",
        "ao_rmse",
        "ao_rmse_unfitted",
        "raw_ao_rmse",
        "ao_bias",
        "remap_a",
        "remap_b",
        "flip_mean",
        "flip_p99",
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
            front.contains(&i).to_string(),
            csv_number(p.gpu_ms),
            p.timing_source.clone(),
            csv_number(p.ao_rmse),
            csv_number(p.ao_rmse_unfitted),
            p.raw_ao_rmse.map(csv_number).unwrap_or_default(),
            csv_number(p.ao_bias),
            csv_number(p.remap.0),
            csv_number(p.remap.1),
            p.flip_mean.map(csv_number).unwrap_or_default(),
            p.flip_p99.map(csv_number).unwrap_or_default(),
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
pub fn write_csv(points: &[BenchPoint], path: &Path) -> std::io::Result<()> {
    crate::fsio::write_atomic(path, csv_string(points).as_bytes()).map_err(std::io::Error::other)
}

const PLOT_SIZE: (u32, u32) = (1000, 680);
const FOOTER_PX: u32 = 26;
/// How far the x range must span before the axis goes logarithmic.
const LOG_SPAN: f64 = 10.0;

/// Plots AO RMSE against GPU time as an SVG at `path`: every point a dot with its label, the Pareto front as a
/// connected line, the paper's configuration a larger red marker named in the legend. The x axis is logarithmic when
/// the times span more than 10×. Points with a non-finite time or error are not drawn; a line under the chart says how
/// many and which (see also [`unplottable`]). Zero or one points give a valid, mostly empty chart.
pub fn plot_svg(points: &[BenchPoint], path: &Path, title: &str) -> Result<(), String> {
    // Drawn into memory, then written atomically: a failed plot never leaves a truncated file.
    let mut svg = String::new();
    draw_svg(points, path, title, &mut svg)?;
    crate::fsio::write_atomic(path, svg.as_bytes()).map_err(|e| e.to_string())
}

fn draw_svg(points: &[BenchPoint], path: &Path, title: &str, svg: &mut String) -> Result<(), String> {
    let skipped = unplottable(points);
    let drawn: Vec<usize> = (0..points.len()).filter(|i| !skipped.contains(i)).collect();

    let root = SVGBackend::with_string(svg, PLOT_SIZE).into_drawing_area();
    root.fill(&WHITE).map_err(|e| e.to_string())?;
    let (chart_area, footer) = root.split_vertically(PLOT_SIZE.1 - FOOTER_PX);

    let mut note = if points.is_empty() {
        "No configurations measured.".to_string()
    } else if skipped.is_empty() {
        format!("{} configurations; the line joins the Pareto front (none faster at lower error).", points.len())
    } else {
        let names: Vec<&str> = skipped.iter().map(|&i| points[i].label.as_str()).collect();
        format!(
            "{} of {} configurations not drawn (non-finite time or error): {}.",
            skipped.len(),
            points.len(),
            names.join(", ")
        )
    };
    let cpu_timed = points.iter().filter(|p| p.timing_source != TIMESTAMPS).count();
    if cpu_timed > 0 {
        let _ = write!(note, " {cpu_timed} timed without GPU timestamps: compare with care.");
    }
    footer
        .draw(&Text::new(note, (12, 6), ("sans-serif", 16).into_font().color(&BLACK.mix(0.75))))
        .map_err(|e| e.to_string())?;

    let xs: Vec<f64> = drawn.iter().map(|&i| points[i].gpu_ms).collect();
    let ys: Vec<f64> = drawn.iter().map(|&i| points[i].ao_rmse).collect();
    let (x_lo, x_hi) = min_max(&xs).unwrap_or((0.0, 1.0));
    let y_range = padded_y(&ys);
    let front: Vec<usize> = pareto_front(points);
    let plot = Plot { points, drawn: &drawn, front: &front, title };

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
            .y_desc("AO RMSE vs ray-traced reference")
            .x_label_formatter(&x_fmt)
            .y_label_formatter(&y_fmt)
            .light_line_style(BLACK.mix(0.04))
            .bold_line_style(BLACK.mix(0.15))
            .label_style(("sans-serif", 16))
            .draw()
            .map_err(err)?;

        let blue = RGBColor(31, 119, 180);
        let label_font = ("sans-serif", 14).into_font().color(&BLACK.mix(0.8));
        let at = |i: usize| (self.points[i].gpu_ms, self.points[i].ao_rmse);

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

/// A few markdown sentences: the paper's configuration's time and error; for the paper's error, half of it and twice
/// it, which configuration is cheapest and how its time compares with the paper's; plainly when nothing beats the
/// paper. Without a paper point (or with a non-finite one) it describes the Pareto front's ends instead.
pub fn summary(points: &[BenchPoint]) -> String {
    if points.is_empty() {
        return "No configurations were measured.\n".to_string();
    }
    let mut out = String::new();
    let skipped = unplottable(points);
    let front = pareto_front(points);
    if !skipped.is_empty() {
        let _ = write!(
            out,
            "{} of {} configurations have no finite time or error and are left out of the comparison. ",
            skipped.len(),
            points.len()
        );
    }

    let paper = points.iter().position(|p| p.is_paper);
    let Some(paper) = paper.filter(|&i| !skipped.contains(&i)) else {
        if paper.is_some() {
            out.push_str("The paper's configuration has no finite time or error, so nothing is compared with it. ");
        } else {
            out.push_str("No configuration is marked as the paper's. ");
        }
        let _ = write!(out, "{} of {} configurations are on the Pareto front. ", front.len(), points.len());
        if let (Some(&fast), Some(&accurate)) = (front.first(), front.last()) {
            let (f, a) = (&points[fast], &points[accurate]);
            let _ = write!(
                out,
                "The fastest is **{}** ({} ms, RMSE {}); the most accurate is **{}** ({} ms, RMSE {}).",
                md_cell(&f.label),
                sig(f.gpu_ms, 3),
                sig(f.ao_rmse, 3),
                md_cell(&a.label),
                sig(a.gpu_ms, 3),
                sig(a.ao_rmse, 3)
            );
        }
        return finish(out);
    };

    let p = &points[paper];
    let _ = write!(
        out,
        "The paper's configuration (**{}**) takes {} ms of GPU time with AO RMSE {} (bias {}) and is {}on the Pareto \
         front ({} of {} configurations are).",
        md_cell(&p.label),
        sig(p.gpu_ms, 3),
        sig(p.ao_rmse, 3),
        signed(p.ao_bias, 2),
        if front.contains(&paper) { "" } else { "not " },
        front.len(),
        points.len()
    );
    out.push('\n');

    let levels = [
        (1.0, "At the paper's error or lower"),
        (0.5, "At half the paper's error"),
        (2.0, "At twice the paper's error"),
    ];
    for (factor, what) in levels {
        let level = p.ao_rmse * factor;
        out.push_str("- ");
        out.push_str(&level_sentence(points, paper, level, what));
        out.push('\n');
    }
    out
}

fn finish(mut out: String) -> String {
    if !out.ends_with('\n') {
        out.push('\n');
    }
    out
}

/// One bullet: which configuration is cheapest at `level` and how it compares with the paper's time.
fn level_sentence(points: &[BenchPoint], paper: usize, level: f64, what: &str) -> String {
    let p = &points[paper];
    let bound = format!("(RMSE ≤ {})", sig(level, 3));
    let Some(best) = best_at_error(points, level) else {
        return format!("{what} {bound}: no measured configuration gets there.");
    };
    let b = &points[best];
    let name = md_cell(&b.label);
    let cost = format!("{} ms, RMSE {}", sig(b.gpu_ms, 3), sig(b.ao_rmse, 3));
    if best == paper {
        return format!("{what} {bound}: nothing is cheaper than the paper's configuration.");
    }
    if b.gpu_ms == p.gpu_ms {
        return format!("{what} {bound}: **{name}** costs the same as the paper's ({cost}).");
    }
    // A zero or negative time makes a ratio meaningless; give the numbers only.
    if p.gpu_ms <= 0.0 || b.gpu_ms <= 0.0 {
        return format!("{what} {bound}: the cheapest is **{name}** ({cost}).");
    }
    if b.gpu_ms < p.gpu_ms {
        let qualifier = if level <= p.ao_rmse { "at equal or lower error" } else { "if that error is acceptable" };
        format!("{what} {bound}: **{name}** is {}× cheaper {qualifier} ({cost}).", ratio(p.gpu_ms / b.gpu_ms))
    } else {
        format!(
            "{what} {bound}: the cheapest is **{name}**, {}× the paper's time ({cost}).",
            ratio(b.gpu_ms / p.gpu_ms)
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn point(label: &str, gpu_ms: f64, ao_rmse: f64) -> BenchPoint {
        BenchPoint {
            label: label.to_string(),
            pipeline: "ssao_toon".to_string(),
            settings: vec![("ssao_samples".to_string(), "4".to_string())],
            is_paper: false,
            gpu_ms,
            passes: vec![("gbuffer".to_string(), gpu_ms * 0.3), ("ssao".to_string(), gpu_ms * 0.7)],
            timing_source: TIMESTAMPS.to_string(),
            ao_rmse,
            ao_rmse_unfitted: ao_rmse * 2.0,
            raw_ao_rmse: None,
            ao_bias: -0.01,
            remap: (1.02, -0.003),
            flip_mean: Some(0.03),
            flip_p99: Some(0.21),
        }
    }

    fn paper(label: &str, gpu_ms: f64, ao_rmse: f64) -> BenchPoint {
        BenchPoint { is_paper: true, ..point(label, gpu_ms, ao_rmse) }
    }

    fn sweep() -> Vec<BenchPoint> {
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
        assert_eq!(best_at_error(&points, 0.10), Some(2));
        assert_eq!(best_at_error(&points, 0.05), Some(4));
        assert_eq!(best_at_error(&points, 1.0), Some(1));
        assert_eq!(best_at_error(&points, 0.01), None);
        assert_eq!(best_at_error(&[], 1.0), None);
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
        assert!(lines[2].contains(",0.05,0.1,,-0.01,1.02,-0.003,,,"), "{}", lines[2]);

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
        assert!(table.contains("3.00†"));
        assert!(table.contains("`cpu (fallback)`"));
        assert!(table.contains("gbuffer 0.60 · ssao 1.4"), "{table}");
    }

    #[test]
    fn summary_names_cheaper_configurations() {
        let text = summary(&sweep());
        assert!(text.contains("(**paper**) takes 2.00 ms"), "{text}");
        assert!(text.contains("**cheaper_same** is 2.0× cheaper at equal or lower error"), "{text}");
        assert!(text.contains("**accurate**, 3.0× the paper's time"), "{text}");

        // Nothing beats the paper: it is the cheapest at its error, and nothing reaches half of it.
        let alone = [paper("paper", 1.0, 0.1), point("worse", 2.0, 0.2)];
        let text = summary(&alone);
        assert!(text.contains("nothing is cheaper than the paper's configuration"), "{text}");
        assert!(text.contains("no measured configuration gets there"), "{text}");

        assert_eq!(summary(&[]), "No configurations were measured.\n");
        assert!(summary(&[point("a", 1.0, 0.1)]).contains("No configuration is marked as the paper's"));
        assert!(summary(&[paper("p", f64::NAN, 0.1)]).contains("no finite time or error"));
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
                if p.gpu_ms.is_finite() && p.ao_rmse.is_finite() {
                    assert!(svg.contains(&p.label), "{name}: missing {}", p.label);
                }
            }
        }
    }
}
