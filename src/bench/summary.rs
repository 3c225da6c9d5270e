//! The few sentences at the top of `bench.md`: the "no AO" baseline, the paper's configuration, and at the paper's
//! error, half of it and twice it, the cheapest configuration and how its cost compares with the paper's, first by
//! the whole frame's GPU time, then by the AO passes' alone. Every error is the unfitted one (what a user gets), and
//! "N× cheaper" is said only where the spreads over the timing rounds separate.

use std::fmt::Write as _;

use super::pareto::{best_at_error, comparable, pareto_front, unplottable};
use super::point::{BenchPoint, Cost, MIN_ROUNDS_TO_RANK, Split, headline_scenes, worst_scene};
use super::report::table::{has_split, md_cell, ratio, sig, signed, time_cell};

/// A few markdown sentences, all on the unfitted error (what a user gets): the "no AO" baseline; the paper's
/// configuration's time with its spread, error, occluded error and skill; for the paper's error, half of it and twice
/// it, which configuration is cheapest and how its time compares with the paper's. "N× cheaper" is said only where
/// the spreads separate (the slower round of one below the faster round of the other); otherwise the sentence says
/// the times overlap. Without a paper point (or with a non-finite one) it describes the Pareto front's ends instead.
pub fn summary(points: &[BenchPoint]) -> String {
    let measured = points.iter().filter(|p| !p.is_no_ao).count();
    if measured == 0 {
        return "No configurations were measured.\n".to_string();
    }
    let mut out = String::from("Errors are unfitted (the AO as the pipeline writes it, against the reference). ");
    if let Err(mixed) = comparable(points) {
        let _ = write!(out, "No speed comparison: {mixed}.");
        return finish(out);
    }
    if has_split(points) {
        split_sentence(&mut out, points);
    }
    if let Some(none) = points.iter().find(|p| p.is_no_ao) {
        let _ = write!(
            out,
            "Doing nothing (AO ≡ 1) scores RMSE {} ({} over occluded pixels, {} of {} geometry pixels). ",
            sig(none.ao.rmse, 3),
            sig(none.ao.rmse_occluded, 3),
            none.ao.occluded_pixels,
            none.ao.pixels
        );
    }
    let skipped = unplottable(points);
    let front = pareto_front(points);
    if !skipped.is_empty() {
        let _ = write!(
            out,
            "{} of {measured} configurations have no finite time or error and are left out of the comparison. ",
            skipped.len(),
        );
    }

    let paper = points.iter().position(|p| p.is_paper);
    let Some(paper) = paper.filter(|&i| !skipped.contains(&i)) else {
        if paper.is_some() {
            out.push_str("The paper's configuration has no finite time or error, so nothing is compared with it. ");
        } else {
            out.push_str("No configuration is marked as the paper's. ");
        }
        let _ = write!(out, "{} of {measured} configurations are on the Pareto front. ", front.len());
        if let (Some(&fast), Some(&accurate)) = (front.first(), front.last()) {
            let (f, a) = (&points[fast], &points[accurate]);
            let _ = write!(
                out,
                "The fastest is **{}** ({} ms, RMSE {}); the most accurate is **{}** ({} ms, RMSE {}).",
                md_cell(&f.label),
                sig(f.gpu_ms, 3),
                sig(f.ao.rmse, 3),
                md_cell(&a.label),
                sig(a.gpu_ms, 3),
                sig(a.ao.rmse, 3)
            );
        }
        return finish(out);
    };

    let p = &points[paper];
    let _ = write!(
        out,
        "The paper's configuration (**{}**) takes {} ms of GPU time with AO RMSE {} (occluded {}, skill {}, bias {}) \
         and is {}on the Pareto front ({} of {measured} configurations are).",
        md_cell(&p.label),
        time_cell(p, Cost::Frame),
        sig(p.ao.rmse, 3),
        sig(p.ao.rmse_occluded, 3),
        sig(p.ao.skill, 3),
        signed(p.ao.bias, 2),
        if front.contains(&paper) { "" } else { "not " },
        front.len(),
    );
    if let Some((scene, worst)) = worst_scene(p) {
        let _ = write!(
            out,
            " Over the {} {} its worst is **{}** (RMSE {}, skill {}).",
            headline_scenes(p).len(),
            if p.train.is_some() { "validation scenes" } else { "scenes of the set" },
            md_cell(scene),
            sig(worst.rmse, 3),
            sig(worst.skill, 3)
        );
    }
    out.push('\n');

    level_bullets(&mut out, points, paper, Cost::Frame);
    if p.ao_ms.is_finite() && !p.ao_passes.is_empty() {
        let _ = writeln!(
            out,
            "\nCounting only the AO passes (what a pipeline runs that the same pipeline fed its AO from outside does \
             not: the paper's {} take {} ms; the G-buffer, lighting and outlines, which differ between files for \
             reasons of their own, are left out):",
            p.ao_passes.iter().map(|n| format!("`{}`", md_cell(n))).collect::<Vec<_>>().join(", "),
            time_cell(p, Cost::AoPasses),
        );
        level_bullets(&mut out, points, paper, Cost::AoPasses);
    }
    out
}

/// With a validation split: which scenes the figures below are on, and where the train split's are.
fn split_sentence(out: &mut String, points: &[BenchPoint]) {
    let names = |split: Split| {
        let mut names: Vec<&str> = Vec::new();
        for p in points {
            for s in p.per_scene.iter().filter(|s| s.split == split) {
                if !names.contains(&s.scene.as_str()) {
                    names.push(&s.scene);
                }
            }
        }
        names.iter().map(|n| md_cell(n)).collect::<Vec<_>>()
    };
    let (validation, train) = (names(Split::Validation), names(Split::Train));
    let _ = write!(
        out,
        "Every figure below is the **validation** split's ({} scene{}: {}), which no setting was chosen on; the train \
         split's ({} scene{}: {}) stands beside it in the table. ",
        validation.len(),
        if validation.len() == 1 { "" } else { "s" },
        validation.join(", "),
        train.len(),
        if train.len() == 1 { "" } else { "s" },
        train.join(", "),
    );
}

/// The three bullets (the paper's error, half of it, twice it) ranked by `cost`.
fn level_bullets(out: &mut String, points: &[BenchPoint], paper: usize, cost: Cost) {
    let levels = [
        (1.0, "At the paper's error or lower"),
        (0.5, "At half the paper's error"),
        (2.0, "At twice the paper's error"),
    ];
    for (factor, what) in levels {
        let level = points[paper].ao.rmse * factor;
        out.push_str("- ");
        out.push_str(&level_sentence(points, paper, level, what, cost));
        out.push('\n');
    }
}

fn finish(mut out: String) -> String {
    if !out.ends_with('\n') {
        out.push('\n');
    }
    out
}

/// One bullet: which configuration is cheapest in `cost` at `level` and how it compares with the paper's.
fn level_sentence(points: &[BenchPoint], paper: usize, level: f64, what: &str, cost: Cost) -> String {
    let p = &points[paper];
    let bound = format!("(RMSE ≤ {})", sig(level, 3));
    let Some(best) = best_at_error(points, level, cost) else {
        return format!("{what} {bound}: no measured configuration gets there.");
    };
    let b = &points[best];
    let name = md_cell(&b.label);
    let cpu = match (b.cpu_ms, p.cpu_ms) {
        (Some(b), Some(p)) => format!(", CPU {} ms a frame against the paper's {}", sig(b, 3), sig(p, 3)),
        _ => String::new(),
    };
    let (b_ms, p_ms) = (b.cost(cost).0, p.cost(cost).0);
    let what_ms = match cost {
        Cost::Frame => format!("{} ms{cpu}", time_cell(b, Cost::Frame)),
        Cost::AoPasses => format!("AO passes {} ms, frame {} ms", time_cell(b, cost), time_cell(b, Cost::Frame)),
    };
    let figures = format!("{what_ms}, RMSE {}", sig(b.ao.rmse, 3));
    if best == paper {
        return format!("{what} {bound}: nothing is cheaper than the paper's configuration.");
    }
    // A zero or negative time makes a ratio meaningless; give the numbers only.
    if p_ms <= 0.0 || b_ms <= 0.0 {
        return format!("{what} {bound}: the cheapest is **{name}** ({figures}).");
    }
    let qualifier = if level <= p.ao.rmse { "at equal or lower error" } else { "if that error is acceptable" };
    if b.clearly_faster_than(p, cost) {
        format!("{what} {bound}: **{name}** is {}× cheaper {qualifier} ({figures}).", ratio(p_ms / b_ms))
    } else if p.clearly_faster_than(b, cost) {
        format!("{what} {bound}: the cheapest is **{name}**, {}× the paper's time ({figures}).", ratio(b_ms / p_ms))
    } else if b.rounds.min(p.rounds) < MIN_ROUNDS_TO_RANK {
        format!(
            "{what} {bound}: **{name}** ({figures}); fewer than {MIN_ROUNDS_TO_RANK} timing rounds, so no speed ranking is \
             claimed."
        )
    } else {
        format!(
            "{what} {bound}: **{name}** ({figures}); its time and the paper's overlap over the rounds, so no speed \
             ranking is claimed."
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::bench::report::tests::{error, paper, point, sweep};
    use crate::bench::report::{SceneError, markdown_table, scene_table};

    #[test]
    fn summary_names_cheaper_configurations() {
        let text = summary(&sweep());
        assert!(text.contains("(**paper**) takes 2.00 (1.90–2.10) ms"), "{text}");
        assert!(text.contains("with AO RMSE 0.100 (occluded 0.300, skill 0.840"), "{text}");
        assert!(text.contains("**cheaper_same** is 2.0× cheaper at equal or lower error"), "{text}");
        assert!(text.contains("**accurate**, 3.0× the paper's time"), "{text}");
        assert!(
            text.contains("(1.00 (0.950–1.05) ms, CPU 4.00 ms a frame against the paper's 8.00, RMSE 0.0900)"),
            "{text}"
        );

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
    fn no_ranking_across_timing_conditions() {
        use crate::bench::report::tests::test_conditions;
        use crate::gpu::conditions::UniformBinding;
        // Clearly cheaper by its spread, but timed with uniform blocks bound as storage: no claim at all.
        let mut apart = point("apart", 1.0, 0.09);
        apart.gpu_ms_spread = (0.9, 1.2);
        apart.conditions = Some(test_conditions(UniformBinding::Storage));
        let paper = paper("paper", 2.0, 0.10);
        assert!(!apart.clearly_faster_than(&paper, Cost::Frame));
        let text = summary(&[paper, apart]);
        assert!(text.contains("No speed comparison: refusing to compare timings"), "{text}");
        assert!(text.contains("bound as storage") && !text.contains("× cheaper"), "{text}");
    }

    #[test]
    fn no_speed_claim_where_the_spreads_overlap() {
        // 1.8 ms against 2.0 ms by median, but rounds from 1.5 to 2.2 ms overlap the paper's 1.9–2.1 ms: the sentence
        // must not rank them.
        let mut close = point("close", 1.8, 0.09);
        close.gpu_ms_spread = (1.5, 2.2);
        // The AO passes too: 0.9 against the paper's 1.0, rounds 0.85–1.0 against 0.9–1.1.
        close.ao_ms_spread = (0.85, 1.0);
        let points = [paper("paper", 2.0, 0.10), close.clone()];
        let text = summary(&points);
        assert!(text.contains("**close**") && text.contains("overlap over the rounds"), "{text}");
        assert!(!text.contains("× cheaper"), "{text}");
        // The AO passes apart while the frames overlap: the claim is made for the AO passes only.
        close.ao_ms = 0.5;
        close.ao_ms_spread = (0.45, 0.6);
        let text = summary(&[paper("paper", 2.0, 0.10), close]);
        let (frame, ao) = text.split_once("Counting only the AO passes").expect("an AO-pass paragraph");
        assert!(!frame.contains("× cheaper"), "{text}");
        assert!(ao.contains("the paper's `ssao` take 1.00 (0.900–1.10) ms"), "{text}");
        assert!(
            ao.contains("**close** is 2.0× cheaper at equal or lower error (AO passes 0.500 (0.450–0.600) ms"),
            "{text}"
        );
        // Separated spreads: the claim is made.
        let mut apart = point("apart", 1.0, 0.09);
        apart.gpu_ms_spread = (0.9, 1.2);
        let text = summary(&[paper("paper", 2.0, 0.10), apart.clone()]);
        assert!(text.contains("**apart** is 2.0× cheaper"), "{text}");
        // ... but not from too few rounds.
        apart.rounds = MIN_ROUNDS_TO_RANK - 1;
        let text = summary(&[paper("paper", 2.0, 0.10), apart]);
        assert!(text.contains("fewer than 3 timing rounds") && !text.contains("× cheaper"), "{text}");
    }

    #[test]
    fn with_a_validation_split_the_sentences_and_the_worst_scene_are_the_validation_splits() {
        let mut p = paper("paper", 2.0, 0.10);
        let scene = |name: &str, split, rmse| SceneError { scene: name.to_owned(), split, error: error(rmse) };
        // The train split's worst scene (bunny, 0.30) is worse than anything in validation: it must not be named.
        p.per_scene = vec![
            scene("default", Split::Train, 0.05),
            scene("bunny", Split::Train, 0.30),
            scene("beetle", Split::Validation, 0.08),
            scene("spot", Split::Validation, 0.12),
        ];
        p.train = Some(error(0.2));
        let text = summary(std::slice::from_ref(&p));
        assert!(text.contains("the **validation** split's (2 scenes: beetle, spot)"), "{text}");
        assert!(text.contains("the train split's (2 scenes: default, bunny)"), "{text}");
        assert!(text.contains("Over the 2 validation scenes its worst is **spot**"), "{text}");
        let table = markdown_table(std::slice::from_ref(&p));
        assert!(table.contains("| validation AO RMSE | train AO RMSE |"), "{table}");
        assert!(table.contains("| 0.100 | 0.200 |"), "validation then train: {table}");
        let scenes = scene_table(&[p]);
        assert!(scenes.contains("| default (train) | bunny (train) | beetle (validation) | spot (validation) |"));
        assert!(scenes.contains("| spot (0.770) |"), "{scenes}");
    }
}
