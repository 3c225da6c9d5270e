//! `pipewright profile`: what each pipeline file costs — GPU memory of its plan (without reuse, with ping-pong, with
//! transient aliasing, and what the driver actually allocated), buffers, CPU time to encode a frame, GPU time per
//! pass — and that the steady state creates nothing and writes no unchanged uniform.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use crate::gpu::{DeviceCounters, FrameTimings, Gpu, ResourceReport, TimingSource};
use crate::graph::{Builtin, CompileOptions, FieldSource, Plan, human_bytes};
use crate::{Error, Renderer};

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
    /// Median over the timed frames.
    pub timings: FrameTimings,
    /// Timed frames (after one warm-up frame).
    pub frames: u32,
    /// GPU objects (textures, buffers, bind groups, pipelines) created or destroyed during the timed frames; the
    /// steady state must show 0.
    pub steady_object_change: i64,
    /// Uniform buffer writes during the timed frames.
    pub steady_uniform_writes: u64,
    /// Uniform blocks that read the `frame` built-in (rewritten every frame by design).
    pub frame_dependent_blocks: u64,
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

/// Profiles one pipeline file at `size`: one warm-up frame, then `frames` timed frames (at least 1).
pub fn profile_pipeline(gpu: &Gpu, path: &Path, size: (u32, u32), frames: u32) -> Result<ProfileRow, Error> {
    let frames = frames.max(1);
    let pipeline = crate::load(path)?;
    let plan = pipeline.compile(&CompileOptions::new(size.0, size.1))?.plan;
    let (bytes_without_reuse, bytes_ping_pong, bytes_planned) =
        (plan.per_version_bytes(), plan.unaliased_bytes(), plan.total_bytes());
    let culled_passes = plan.culled.len();
    let frame_dependent = frame_dependent_blocks(&plan);
    let before = settled_counters(gpu);
    let mut renderer = Renderer::new(gpu, &pipeline, plan)?;
    let built = settled_counters(gpu);
    renderer.render(gpu, 1, false)?;
    let warm = settled_counters(gpu);
    let warm_stats = renderer.executor.stats();
    let mut timed = Vec::new();
    for _ in 0..frames {
        if let Some(t) = renderer.executor.render(gpu, true)? {
            timed.push(t);
        }
    }
    let steady = settled_counters(gpu);
    let steady_stats = renderer.executor.stats();
    let timings = FrameTimings::median(&timed).unwrap_or(FrameTimings {
        frame: 0,
        passes: Vec::new(),
        source: TimingSource::CpuFallback,
        cpu_encode_ms: 0.0,
    });
    Ok(ProfileRow {
        pipeline: path.to_path_buf(),
        size,
        bytes_without_reuse,
        bytes_ping_pong,
        bytes_planned,
        culled_passes,
        resources: renderer.executor.resources(),
        device_texture_bytes: (built.texture_memory - before.texture_memory) as i64,
        device_buffer_bytes: (built.buffer_memory - before.buffer_memory) as i64,
        timings,
        frames,
        steady_object_change: object_count(&steady) - object_count(&warm),
        steady_uniform_writes: steady_stats.uniform_writes - warm_stats.uniform_writes,
        frame_dependent_blocks: frame_dependent,
    })
}

fn mib(bytes: i64) -> String {
    format!("{:.2}", bytes as f64 / f64::from(1u32 << 20))
}

/// The report as markdown: one table of memory, one of time, and how it was made.
pub fn markdown(rows: &[ProfileRow], adapter: &str, command: &str) -> String {
    let mut out = String::new();
    let _ = writeln!(
        out,
        "# Memory and time per pipeline file\n\nWhat each file in `pipelines/` costs: the GPU memory of its plan, \
         what the driver really allocated, its buffers, the CPU time to encode a frame and the GPU time per pass. \
         The tables are generated by `pipewright profile` (`src/bench/profile.rs`); do not edit them by hand, and \
         keep the hand-measured sections after them when regenerating. The steady-state and lean-plan claims are \
         also tests (`tests/lean.rs`, `tests/memory.rs`).\n"
    );
    let _ = writeln!(out, "Adapter: {adapter}. Regenerate with:\n\n```sh\n{command}\n```\n");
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
        "\n### Time (ms, median of the timed frames after one warm-up)\n\n\"CPU encode\" is the wall time to write \
         uniforms, record every pass and submit (the GPU's work is not in it). \"Steady state\" counts GPU objects \
         created or destroyed, and uniform-buffer writes, over the timed frames: both must be 0 (a block that reads \
         the `frame` built-in is rewritten every frame by design and is listed).\n"
    );
    let _ = writeln!(out, "| pipeline | GPU total | per pass | CPU encode | steady state |");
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
            "| {} | {:.2}{source} | {} | {:.3} | {} objects, {} uniform writes in {} frames{frame_note} |",
            display_name(&row.pipeline),
            t.total_ms(),
            passes.join(", "),
            t.cpu_encode_ms,
            row.steady_object_change,
            row.steady_uniform_writes,
            row.frames
        );
    }
    out
}

fn display_name(path: &Path) -> String {
    path.file_stem().map_or_else(|| path.display().to_string(), |s| s.to_string_lossy().into_owned())
}
