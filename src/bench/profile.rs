//! `pipewright profile`: what each pipeline file costs — GPU memory of its plan (without reuse, with ping-pong, with
//! transient aliasing, and what the driver actually allocated), buffers, CPU time to encode a frame, GPU time per
//! pass — and that the steady state creates nothing and writes no unchanged uniform.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use crate::gpu::conditions::same_conditions;
use crate::gpu::{DeviceCounters, FrameTimings, Gpu, MixedConditions, ResourceReport, TimingConditions, TimingSource};
use crate::graph::{Builtin, CompileOptions, FieldSource, Plan, human_bytes};
use crate::process::process_rss;
use crate::{Error, Renderer};

/// How `profile` measures: the size, the timed frames per round, the interleaved rounds and the long run that checks
/// memory stays flat.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct ProfileOptions {
    /// Output size in pixels.
    pub size: (u32, u32),
    /// Timed frames per pipeline per round (after one warm-up frame).
    pub frames: u32,
    /// Rounds: every pipeline is timed once per round, in file order (A B C A B C ...), so load that comes and goes
    /// moves every file alike; the figure is the median of the round medians, with their spread.
    pub rounds: u32,
    /// After the rounds, each pipeline renders [`MEMORY_WARM_UP`] frames, then this many more: resident memory and
    /// the driver's counters must not grow ([`MemoryRun`]). 0 skips it.
    pub long_frames: u32,
}

/// Frames rendered before the long run's memory baseline is taken (as `tests/memory.rs` does).
pub const MEMORY_WARM_UP: u32 = 20;

/// What was measured for one pipeline file.
#[derive(Clone, Debug)]
pub struct ProfileRow {
    /// The pipeline file.
    pub pipeline: PathBuf,
    /// Output size in pixels.
    pub size: (u32, u32),
    /// Plan bytes with one GPU texture per version ([`Plan::per_version_bytes`]).
    pub bytes_without_reuse: u64,
    /// Plan bytes with ping-pong only ([`Plan::unaliased_bytes`]).
    pub bytes_ping_pong: u64,
    /// Plan bytes after transient aliasing ([`Plan::total_bytes`]).
    pub bytes_planned: u64,
    /// Passes culled from the plan.
    pub culled_passes: usize,
    /// What the executor holds (its own records).
    pub resources: ResourceReport,
    /// Device memory the driver layer allocated for the executor's textures, bytes (driver padding included).
    pub device_texture_bytes: i64,
    /// Device memory the driver layer allocated for its buffers, bytes (vertex, index, uniform, timestamp buffers).
    pub device_buffer_bytes: i64,
    /// Per pass, the median over rounds of each round's median frame.
    pub timings: FrameTimings,
    /// The lowest and highest round median of the frame's GPU total, milliseconds.
    pub gpu_ms_spread: (f64, f64),
    /// Timed frames per round (after one warm-up frame).
    pub frames: u32,
    /// Interleaved rounds.
    pub rounds: u32,
    /// GPU objects (textures, buffers, bind groups, pipelines) created or destroyed during the first round's timed
    /// frames; the steady state must show 0.
    pub steady_object_change: i64,
    /// Uniform buffer writes during the first round's timed frames.
    pub steady_uniform_writes: u64,
    /// Uniform blocks that read the `frame` built-in (rewritten every frame by design).
    pub frame_dependent_blocks: u64,
    /// The long run, when asked for.
    pub memory: Option<MemoryRun>,
    /// The adapter, driver, uniform binding and build the times were taken under.
    pub conditions: TimingConditions,
}

/// Resident memory and the driver's counters from frame [`MEMORY_WARM_UP`] to the end of a long run.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct MemoryRun {
    /// Frames rendered after the baseline.
    pub frames: u32,
    /// Resident set after the warm-up frames, bytes.
    pub rss_start: u64,
    /// The largest resident set seen during the long run, bytes.
    pub rss_peak: u64,
    /// Driver-layer counters that differ between the baseline and the end: (what, before, after).
    pub counters_changed: Vec<(&'static str, isize, isize)>,
}

/// The most the resident set may grow over a long run and still count as flat, bytes: ten times the allocator noise
/// `tests/memory.rs` measured (≤ 0.8 MiB), thirty times below the smallest growth the driver leak caused over 500
/// frames (250 MiB; docs/memory-and-timing.md).
pub const FLAT_RSS_GROWTH: u64 = 8 << 20;

impl MemoryRun {
    /// Growth of the resident set from the baseline to the peak, bytes.
    pub fn rss_growth(&self) -> u64 {
        self.rss_peak.saturating_sub(self.rss_start)
    }

    /// No driver counter changed and the resident set grew at most [`FLAT_RSS_GROWTH`].
    pub fn is_flat(&self) -> bool {
        self.counters_changed.is_empty() && self.rss_growth() <= FLAT_RSS_GROWTH
    }
}

/// Settles the device (destroys what earlier executors dropped) and reads its counters.
fn settled_counters(gpu: &Gpu) -> DeviceCounters {
    gpu.settle();
    gpu.counters()
}

fn object_count(c: &DeviceCounters) -> i64 {
    (c.textures + c.buffers + c.bind_groups + c.render_pipelines + c.compute_pipelines) as i64
}

/// Uniform blocks whose bytes change every frame because they read the `frame` built-in.
pub fn frame_dependent_blocks(plan: &Plan) -> u64 {
    plan.passes
        .iter()
        .flat_map(|p| &p.uniforms)
        .filter(|b| b.fields.iter().any(|f| f.source == FieldSource::Builtin(Builtin::Frame)))
        .count() as u64
}

/// Profiles every file of `paths`: plan memory and the steady state in the first round, GPU time over
/// `options.rounds` interleaved rounds, then the long memory run per file.
pub fn profile(gpu: &Gpu, paths: &[PathBuf], options: &ProfileOptions) -> Result<Vec<ProfileRow>, Error> {
    let rounds = options.rounds.max(1);
    let mut rows: Vec<ProfileRow> = Vec::new();
    let mut per_round: Vec<Vec<FrameTimings>> = vec![Vec::new(); paths.len()];
    for round in 0..rounds {
        for (index, path) in paths.iter().enumerate() {
            log::info!("profiling {} (round {}/{rounds})", path.display(), round + 1);
            if round == 0 {
                let (row, first) = profile_pipeline(gpu, path, options)?;
                rows.push(row);
                per_round[index].push(first);
            } else {
                per_round[index].push(time_round(gpu, path, options)?);
            }
        }
    }
    for (row, timings) in rows.iter_mut().zip(&per_round) {
        let totals: Vec<f64> = timings.iter().map(FrameTimings::total_ms).collect();
        row.gpu_ms_spread = (
            totals.iter().copied().fold(f64::INFINITY, f64::min),
            totals.iter().copied().fold(f64::NEG_INFINITY, f64::max),
        );
        if let Some(median) = FrameTimings::median(timings) {
            row.timings = median;
        }
        row.rounds = rounds;
    }
    if options.long_frames > 0 {
        for (row, path) in rows.iter_mut().zip(paths) {
            log::info!("long run of {} ({} frames)", path.display(), options.long_frames);
            row.memory = Some(memory_run(gpu, path, options)?);
        }
    }
    Ok(rows)
}

/// A renderer for `path` at the options' size, and its plan's memory figures.
fn build(gpu: &Gpu, path: &Path, options: &ProfileOptions) -> Result<(Renderer, Plan), Error> {
    let pipeline = crate::load(path)?;
    let plan = pipeline.compile(&CompileOptions::new(options.size.0, options.size.1))?.plan;
    let renderer = Renderer::new(gpu, &pipeline, plan.clone())?;
    Ok((renderer, plan))
}

/// One warm-up frame, then the options' timed frames; their per-pass median.
fn timed_frames(gpu: &Gpu, renderer: &mut Renderer, frames: u32) -> Result<FrameTimings, Error> {
    renderer.render(gpu, 1, false)?;
    let mut timed = Vec::new();
    for _ in 0..frames.max(1) {
        if let Some(t) = renderer.executor.render(gpu, true)? {
            timed.push(t);
        }
    }
    Ok(FrameTimings::median(&timed).unwrap_or(FrameTimings {
        frame: 0,
        passes: Vec::new(),
        source: TimingSource::CpuFallback,
        cpu_encode_ms: 0.0,
    }))
}

/// A later round: the same file built again (its pipelines come from the device's cache) and timed.
fn time_round(gpu: &Gpu, path: &Path, options: &ProfileOptions) -> Result<FrameTimings, Error> {
    let (mut renderer, _) = build(gpu, path, options)?;
    timed_frames(gpu, &mut renderer, options.frames)
}

/// The first round of one file: memory of its plan, what the driver allocated, the steady state, its timings.
fn profile_pipeline(gpu: &Gpu, path: &Path, options: &ProfileOptions) -> Result<(ProfileRow, FrameTimings), Error> {
    let before = settled_counters(gpu);
    let (mut renderer, plan) = build(gpu, path, options)?;
    let built = settled_counters(gpu);
    renderer.render(gpu, 1, false)?;
    let warm = settled_counters(gpu);
    let warm_stats = renderer.executor.stats();
    let timings = timed_frames(gpu, &mut renderer, options.frames)?;
    let steady = settled_counters(gpu);
    let steady_stats = renderer.executor.stats();
    let row = ProfileRow {
        pipeline: path.to_path_buf(),
        size: options.size,
        bytes_without_reuse: plan.per_version_bytes(),
        bytes_ping_pong: plan.unaliased_bytes(),
        bytes_planned: plan.total_bytes(),
        culled_passes: plan.culled.len(),
        resources: renderer.executor.resources(),
        device_texture_bytes: (built.texture_memory - before.texture_memory) as i64,
        device_buffer_bytes: (built.buffer_memory - before.buffer_memory) as i64,
        timings: timings.clone(),
        gpu_ms_spread: (timings.total_ms(), timings.total_ms()),
        frames: options.frames.max(1),
        rounds: 1,
        // The warm-up frame inside `timed_frames` is untimed and creates nothing either: the steady state covers it.
        steady_object_change: object_count(&steady) - object_count(&warm),
        steady_uniform_writes: steady_stats.uniform_writes - warm_stats.uniform_writes,
        frame_dependent_blocks: frame_dependent_blocks(&plan),
        memory: None,
        conditions: gpu.timing_conditions(),
    };
    Ok((row, timings))
}

/// [`MEMORY_WARM_UP`] frames, then `options.long_frames` more, untimed (as `render --frames N` runs them).
fn memory_run(gpu: &Gpu, path: &Path, options: &ProfileOptions) -> Result<MemoryRun, Error> {
    let (mut renderer, _) = build(gpu, path, options)?;
    for _ in 0..MEMORY_WARM_UP {
        renderer.executor.render(gpu, false)?;
    }
    renderer.read_output(gpu)?;
    let start = settled_counters(gpu);
    let rss_start = process_rss().unwrap_or(0);
    let mut rss_peak = rss_start;
    for _ in 0..options.long_frames {
        renderer.executor.render(gpu, false)?;
        rss_peak = rss_peak.max(process_rss().unwrap_or(0));
    }
    renderer.read_output(gpu)?;
    let end = settled_counters(gpu);
    let counters_changed = start
        .named()
        .into_iter()
        .zip(end.named())
        .filter(|((_, a), (_, b))| a != b)
        .map(|((what, a), (_, b))| (what, a, b))
        .collect();
    Ok(MemoryRun { frames: options.long_frames, rss_start, rss_peak, counters_changed })
}

fn mib(bytes: i64) -> String {
    format!("{:.2}", bytes as f64 / f64::from(1u32 << 20))
}

/// The report as markdown: one table of memory, one of time, and how it was made. Refuses rows timed under
/// different [`TimingConditions`] (one table would compare them).
pub fn markdown(rows: &[ProfileRow], command: &str) -> Result<String, MixedConditions> {
    same_conditions(rows.iter().map(|r| (r.pipeline.to_str().unwrap_or("?"), Some(&r.conditions))))?;
    let conditions = rows.first().map_or_else(|| "nothing timed".to_owned(), |r| r.conditions.line());
    let mut out = String::new();
    let _ = writeln!(
        out,
        "# Memory and time per pipeline file\n\nWhat each file in `pipelines/` costs: the GPU memory of its plan, \
         what the driver really allocated, its buffers, the CPU time to encode a frame and the GPU time per pass. \
         The tables are generated by `pipewright profile` (`src/bench/profile.rs`); do not edit them by hand, and \
         keep the hand-measured sections after them when regenerating. The steady-state and lean-plan claims are \
         also tests (`tests/lean.rs`, `tests/memory.rs`).\n"
    );
    let _ = writeln!(out, "Timed on: {conditions}. Regenerate with:\n\n```sh\n{command}\n```\n");
    let _ = writeln!(
        out,
        "### Memory (MiB)\n\n\"Without reuse\" is one GPU texture per version (every texture each pass iteration \
         writes, so the paper's `repeat: 10` blur counts ten); \"ping-pong\" gives each texture one GPU texture, two \
         when a pass reads and writes it; \"aliased\" also lets same-format, same-size textures with disjoint \
         lifetimes share one. \"Driver\" is what the driver layer allocated for the textures (padding included).\n"
    );
    let _ = writeln!(
        out,
        "| pipeline | size | without reuse | ping-pong | aliased | driver (textures) | vertex | index | uniform | \
         culled passes |"
    );
    let _ = writeln!(out, "|---|---|---:|---:|---:|---:|---:|---:|---:|---:|");
    for row in rows {
        let r = &row.resources;
        let _ = writeln!(
            out,
            "| {} | {}×{} | {} | {} | {} | {} | {} | {} | {} | {} |",
            display_name(&row.pipeline),
            row.size.0,
            row.size.1,
            mib(row.bytes_without_reuse as i64),
            mib(row.bytes_ping_pong as i64),
            mib(row.bytes_planned as i64),
            mib(row.device_texture_bytes),
            human_bytes(r.vertex_bytes),
            human_bytes(r.index_bytes),
            human_bytes(r.uniform_bytes),
            row.culled_passes
        );
    }
    let _ = writeln!(
        out,
        "\n### Time (ms)\n\nEvery file is timed once per round, in file order, {} round(s) of {} timed frames after one \
         warm-up frame each; \"GPU total\" is the median of the round medians with the lowest and highest round in \
         brackets, per pass the median of the round medians. \"CPU encode\" is the wall time to write uniforms, \
         record every pass and submit (the GPU's work is not in it). \"Steady state\" counts GPU objects created or \
         destroyed, and uniform-buffer writes, over the first round's timed frames: both must be 0 (a block that \
         reads the `frame` built-in is rewritten every frame by design and is listed).\n",
        rows.first().map_or(0, |r| r.rounds),
        rows.first().map_or(0, |r| r.frames),
    );
    let _ = writeln!(out, "| pipeline | GPU total (spread) | per pass | CPU encode | steady state |");
    let _ = writeln!(out, "|---|---:|---|---:|---|");
    for row in rows {
        let t = &row.timings;
        let passes: Vec<String> = t.passes.iter().map(|p| format!("{} {:.2}", p.name, p.ms)).collect();
        let source = match t.source {
            TimingSource::GpuTimestamps => "",
            TimingSource::CpuFallback => " (CPU fallback)",
        };
        let frame_note = if row.frame_dependent_blocks > 0 {
            format!(", {} block(s) read `frame`", row.frame_dependent_blocks)
        } else {
            String::new()
        };
        let _ = writeln!(
            out,
            "| {} | {:.2} ({:.2}–{:.2}){source} | {} | {:.3} | {} objects, {} uniform writes in {} frames{frame_note} |",
            display_name(&row.pipeline),
            t.total_ms(),
            row.gpu_ms_spread.0,
            row.gpu_ms_spread.1,
            passes.join(", "),
            t.cpu_encode_ms,
            row.steady_object_change,
            row.steady_uniform_writes,
            row.frames
        );
    }
    memory_table(&mut out, rows);
    Ok(out)
}

/// The long run's table, when one was run: resident memory after the warm-up and its growth to the peak, and the
/// driver counters that changed (none, when memory is flat).
fn memory_table(out: &mut String, rows: &[ProfileRow]) {
    let runs: Vec<(&ProfileRow, &MemoryRun)> = rows.iter().filter_map(|r| Some((r, r.memory.as_ref()?))).collect();
    let Some((_, first)) = runs.first() else { return };
    let _ = writeln!(
        out,
        "\n### Memory over a long run\n\nEach file alone: {MEMORY_WARM_UP} frames, then {} more, untimed (as \
         `render --frames N` runs them). Resident memory is the process's (every file before it was built in the same \
         process, so compare growth, not levels); the driver counters are the driver layer's objects and bytes, which must \
         not change. \"Flat\": no counter changed and resident memory grew at most {} MiB.\n",
        first.frames,
        FLAT_RSS_GROWTH >> 20
    );
    let _ = writeln!(
        out,
        "| pipeline | RSS after {MEMORY_WARM_UP} frames (MiB) | growth to peak (KiB) | counters changed | flat |"
    );
    let _ = writeln!(out, "|---|---:|---:|---|---|");
    for (row, run) in runs {
        let changed: Vec<String> = run.counters_changed.iter().map(|(w, a, b)| format!("{w} {a} → {b}")).collect();
        let _ = writeln!(
            out,
            "| {} | {:.1} | {} | {} | {} |",
            display_name(&row.pipeline),
            run.rss_start as f64 / f64::from(1u32 << 20),
            run.rss_growth() / 1024,
            if changed.is_empty() { "none".to_owned() } else { changed.join(", ") },
            if run.is_flat() { "yes" } else { "**no**" }
        );
    }
}

fn display_name(path: &Path) -> String {
    path.file_stem().map_or_else(|| path.display().to_string(), |s| s.to_string_lossy().into_owned())
}
