//! The markdown tables of `bench.md` (one row per point, then one per scene) and the cell formatting they, the
//! summary and the plot share (significant digits, signed values, ratios, cells kept on one line).

use super::super::pareto::{by_time, pareto_front};
use std::fmt::Write as _;

use super::super::point::{BenchPoint, Cost, Split, TIMESTAMPS, worst_scene};

/// `x` to `digits` significant digits, without exponent; non-finite values as Rust prints them (`NaN`, `inf`) so
/// a failed measurement stays visible.
pub(in crate::bench) fn sig(x: f64, digits: i32) -> String {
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
pub(in crate::bench) fn signed(x: f64, digits: i32) -> String {
    if x > 0.0 { format!("+{}", sig(x, digits)) } else { sig(x, digits) }
}

/// A "how many times" factor: two significant digits, three near 1 where "1.0×" would say nothing.
pub(in crate::bench) fn ratio(x: f64) -> String {
    if x < 1.1 { sig(x, 3) } else { sig(x, 2) }
}

/// An axis tick: two significant digits without trailing zeros ("2", "0.08"), so round ticks read as round.
pub(super) fn tick(x: f64) -> String {
    let text = sig(x, 2);
    if text.contains('.') { text.trim_end_matches('0').trim_end_matches('.').to_string() } else { text }
}

pub(super) fn optional(x: Option<f64>) -> String {
    x.map_or_else(|| "—".to_string(), |v| sig(v, 3))
}

/// Keeps a cell on one line and its pipes from splitting the row.
pub(in crate::bench) fn md_cell(text: &str) -> String {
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
pub(in crate::bench) fn time_cell(p: &BenchPoint, cost: Cost) -> String {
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
