//! Memory stays flat however many frames run (issue 12): for every pipeline file, 20 frames and then 500 more, the
//! way `pipewright render --frames N` runs them, and neither the process's resident memory nor wgpu-hal's own counts
//! of objects and device memory grow past a small stated bound.
//!
//! The bug this guards against was the driver's: lavapipe before Mesa 23.1 recompiles a shader whose `if` or loop
//! conditions read uniforms each time its pipeline is bound, and never frees the old variant (~0.7 MB per frame for
//! every SSAO pipeline). The runner binds uniform blocks as read-only storage there (`gpu::workaround`); on such a
//! driver `PIPEWRIGHT_STORAGE_UNIFORMS=0` turns that off and makes this test fail (e.g. Mesa 22.3's lavapipe selected
//! with `VK_DRIVER_FILES`). CI runs Mesa 25 (`.ci/install-lavapipe`), where uniforms are bound as uniforms and this
//! test holds without the workaround. It also checks that frames never pile up on the device queue
//! (`MAX_FRAMES_IN_FLIGHT`). See docs/memory-and-timing.md.

mod support;

use pipewright::gpu::{DeviceCounters, Gpu};
use pipewright::graph::CompileOptions;

/// Small enough that 10 pipelines × 520 frames run in seconds on lavapipe.
const SIZE: (u32, u32) = (96, 54);
const WARM_UP_FRAMES: u32 = 20;
const LONG_FRAMES: u32 = 500;

/// Largest growth of resident memory allowed from the end of the 20 warm-up frames to the peak during the 500 frames.
///
/// Where it comes from (lavapipe, Mesa 22.3.6, 96×54, this test's own figures on a shared 2-core machine): with the
/// workaround the growth is 0 KiB for nine files and 804 KiB for one (allocator arenas settling); with it turned off
/// (`PIPEWRIGHT_STORAGE_UNIFORMS=0`) every SSAO pipeline grew 250–349 MiB (0.5–0.7 MiB per frame) and `phong` 0. 8 MiB
/// is ten times the largest noise and thirty times below the smallest growth the bug caused.
const RSS_GROWTH_MAX_KIB: u64 = pipewright::bench::profile::FLAT_RSS_GROWTH / 1024;

/// Most command encoders alive right after a submit: one per frame the GPU has not finished (the runner allows
/// `gpu::MAX_FRAMES_IN_FLIGHT` = 2), one for the readback, one idle in wgpu's pool. Measured: 4 for every file; 5
/// with the frames-in-flight limit lifted (lavapipe's own queue then holds a third frame), and wgpu's pool keeps
/// that many for good.
const QUEUED_ENCODERS_MAX: isize = 4;

/// The process's resident set now, KiB (`VmRSS` of /proc/self/status).
fn rss_kib() -> u64 {
    let status = std::fs::read_to_string("/proc/self/status").expect("read /proc/self/status");
    status
        .lines()
        .find_map(|line| line.strip_prefix("VmRSS:"))
        .and_then(|rest| rest.trim().trim_end_matches("kB").trim().parse().ok())
        .expect("VmRSS in /proc/self/status")
}

/// Counters once the GPU finished everything submitted (wgpu frees what finished work held when it sees it done).
fn settled(gpu: &Gpu) -> DeviceCounters {
    gpu.settle();
    gpu.counters()
}

/// Renders `frames` frames untimed (as `render --frames N` does) and returns the largest resident set seen after any
/// of them, KiB, and the command encoders alive right after the last submit (before anything is waited for).
fn run(gpu: &Gpu, renderer: &mut pipewright::Renderer, frames: u32) -> (u64, isize) {
    let mut peak = 0;
    for _ in 0..frames {
        renderer.executor.render(gpu, false).unwrap_or_else(|e| panic!("{e}"));
        peak = peak.max(rss_kib());
    }
    (peak, gpu.counters().command_encoders)
}

/// Every pipeline file: resident memory and every wgpu-hal counter are flat from frame 20 to frame 520, and the
/// frames queued on the device stay bounded (command encoders alive at the last submit, [`QUEUED_ENCODERS_MAX`]).
#[test]
fn memory_is_flat_over_500_frames_for_every_pipeline() {
    let _serial = support::exclusive();
    let gpu = support::gpu();
    let mut failures = Vec::new();
    let mut figures = Vec::new();
    let files = support::pipeline_files();
    assert!(files.len() >= 10, "expected the shipped pipeline files, found {}", files.len());
    for path in files {
        let name = support::stem(&path);
        let pipeline = pipewright::load(&path).unwrap_or_else(|e| panic!("{e}"));
        let plan = pipeline.compile(&CompileOptions::new(SIZE.0, SIZE.1)).unwrap_or_else(|e| panic!("{e}")).plan;
        let mut renderer = pipewright::Renderer::new(gpu, &pipeline, plan).unwrap_or_else(|e| panic!("{e}"));
        let (_, _) = run(gpu, &mut renderer, WARM_UP_FRAMES);
        renderer.read_output(gpu).unwrap_or_else(|e| panic!("{e}"));
        let warm = settled(gpu);
        let warm_rss = rss_kib();
        let (peak_rss, encoders_at_submit) = run(gpu, &mut renderer, LONG_FRAMES);
        renderer.read_output(gpu).unwrap_or_else(|e| panic!("{e}"));
        let long = settled(gpu);
        let growth = peak_rss.saturating_sub(warm_rss);
        figures.push(format!(
            "{name}: RSS {warm_rss} KiB after {WARM_UP_FRAMES} frames, peak {peak_rss} KiB during {LONG_FRAMES} more \
             (+{growth} KiB); command encoders {} → {} (at the last submit {encoders_at_submit})",
            warm.command_encoders, long.command_encoders
        ));
        if growth > RSS_GROWTH_MAX_KIB {
            failures.push(format!("{name}: resident memory grew {growth} KiB (bound {RSS_GROWTH_MAX_KIB} KiB)"));
        }
        for ((what, before), (_, after)) in warm.named().into_iter().zip(long.named()) {
            if before != after {
                failures.push(format!(
                    "{name}: wgpu-hal {what} {before} after {WARM_UP_FRAMES} frames, {after} after {}",
                    WARM_UP_FRAMES + LONG_FRAMES
                ));
            }
        }
        let encoder_bound = QUEUED_ENCODERS_MAX;
        if encoders_at_submit > encoder_bound || long.command_encoders > encoder_bound {
            failures.push(format!(
                "{name}: {encoders_at_submit} command encoders alive at the last submit (bound {encoder_bound}): \
                 frames pile up on the device queue"
            ));
        }
    }
    eprintln!("{}", figures.join("\n"));
    assert!(failures.is_empty(), "memory grew:\n{}\n\nall figures:\n{}", failures.join("\n"), figures.join("\n"));
}

/// `pipewright profile --rounds R --long N` (what docs/gpu-check.sh and docs/memory-and-timing.md run): every file
/// timed once per round with the round medians' spread around the median, and the long run's memory reported flat for
/// a file this test already shows flat above.
#[test]
fn profile_times_in_rounds_and_reports_the_long_run() {
    use pipewright::bench::profile::{ProfileOptions, markdown, profile};
    let _serial = support::exclusive();
    let gpu = support::gpu();
    let paths = [support::root().join("pipelines/ssao_toon.ron"), support::root().join("pipelines/phong.ron")];
    let options = ProfileOptions { size: SIZE, frames: 2, rounds: 3, long_frames: 40 };
    let rows = profile(gpu, &paths, &options).unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(rows.len(), 2);
    for row in &rows {
        assert_eq!(row.rounds, 3);
        let total = row.timings.total_ms();
        let (lo, hi) = row.gpu_ms_spread;
        assert!(total > 0.0 && lo <= total && total <= hi, "{}: {total} outside {lo}–{hi}", row.pipeline.display());
        let run = row.memory.as_ref().expect("a long run was asked for");
        assert_eq!(run.frames, 40);
        assert!(run.counters_changed.is_empty(), "{}: {:?}", row.pipeline.display(), run.counters_changed);
        assert!(run.is_flat(), "{}: +{} B", row.pipeline.display(), run.rss_growth());
        assert_eq!(row.conditions, gpu.timing_conditions());
    }
    let text = markdown(&rows, "profile").unwrap_or_else(|e| panic!("{e}"));
    assert!(text.contains("Timed on: ") && text.contains("uniform blocks bound as"), "{text}");
    assert!(text.contains("### Memory over a long run") && text.contains("| ssao_toon |"), "{text}");
    assert!(text.contains("| none | yes |") && !text.contains("**no**"), "{text}");
    // A run that grew past the bound reads as not flat (what docs/gpu-check.sh fails on).
    let mut grown = rows.clone();
    let run = grown[0].memory.as_mut().expect("a long run");
    run.rss_peak = run.rss_start + pipewright::bench::profile::FLAT_RSS_GROWTH + 1;
    assert!(!run.is_flat());
    assert!(markdown(&grown, "profile").expect("same conditions").contains("| **no** |"));
    // Rows timed under other conditions are refused, not tabled together.
    let mut mixed = rows.clone();
    mixed[1].conditions.driver.push_str(" (another build)");
    let refused = markdown(&mixed, "profile").expect_err("mixed conditions must be refused");
    assert!(refused.to_string().contains("refusing to compare timings"), "{refused}");
}
