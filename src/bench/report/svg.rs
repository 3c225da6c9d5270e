//! The bench's SVG plot: AO error against GPU time, the Pareto front joined, the paper's configuration marked.

use std::fmt::Write as _;
use std::ops::Range;
use std::path::Path;

use plotters::coord::Shift;
use plotters::coord::ranged1d::{AsRangedCoord, ValueFormatter};
use plotters::prelude::*;

use super::super::pareto::{pareto_front, unplottable};
use super::super::point::{BenchPoint, NO_AO, TIMESTAMPS};
use super::table::tick;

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
    draw_svg(points, path, title, &mut svg).map_err(|e| crate::output::OutputError::Image {
        action: "draw",
        path: path.to_path_buf(),
        reason: e.reason,
    })?;
    Ok(crate::fsio::write_atomic(path, svg.as_bytes())?)
}

/// Why plotters could not draw the chart (its message).
#[derive(Debug, thiserror::Error)]
#[error("{reason}")]
struct DrawError {
    /// The plotters error, in words.
    reason: String,
}

fn drawing(e: impl std::fmt::Display) -> DrawError {
    DrawError { reason: e.to_string() }
}

fn draw_svg(points: &[BenchPoint], path: &Path, title: &str, svg: &mut String) -> Result<(), DrawError> {
    let skipped = unplottable(points);
    let drawn: Vec<usize> = (0..points.len()).filter(|&i| !skipped.contains(&i) && !points[i].is_no_ao).collect();
    let measured = points.iter().filter(|p| !p.is_no_ao).count();
    let no_ao = points.iter().find(|p| p.is_no_ao).map(|p| p.ao.rmse).filter(|e| e.is_finite());

    let root = SVGBackend::with_string(svg, PLOT_SIZE).into_drawing_area();
    root.fill(&WHITE).map_err(drawing)?;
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
    footer.draw(&Text::new(note, (12, 6), ("sans-serif", 16).into_font().color(&BLACK.mix(0.75)))).map_err(drawing)?;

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
    root.present().map_err(|e| DrawError { reason: format!("writing {}: {e}", path.display()) })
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
    ) -> Result<(), DrawError>
    where
        X: AsRangedCoord<Value = f64>,
        X::CoordDescType: ValueFormatter<f64>,
    {
        let err = |e: DrawingAreaErrorKind<_>| drawing(e);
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
