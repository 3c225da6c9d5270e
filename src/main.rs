//! The `pipewright` command line: render, check and plan pipeline files.

use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::time::Instant;

use clap::{Parser, Subcommand};
use pipewright::gpu::Gpu;
use pipewright::graph::CompileOptions;
use pipewright::{Error, Pipeline, Renderer, output};

/// The pipeline `cargo run --release` runs with no arguments.
const DEFAULT_PIPELINE: &str = "pipelines/ssao_toon.ron";

/// `println!` that ends the program quietly (exit 0) when stdout was closed (`pipewright plan ... | head`) instead
/// of panicking.
macro_rules! outln {
    ($($arg:tt)*) => { stdout_line(format_args!($($arg)*)) };
}

fn stdout_line(args: std::fmt::Arguments) {
    use std::io::Write;
    let mut out = std::io::stdout().lock();
    if let Err(error) = out.write_fmt(args).and_then(|()| out.write_all(b"\n")) {
        if error.kind() == std::io::ErrorKind::BrokenPipe {
            std::process::exit(0);
        }
        eprintln!("error: cannot write to stdout: {error}");
        std::process::exit(1);
    }
}

#[derive(Parser)]
#[command(name = "pipewright", version, about = "Runs shader pipelines described as data (RON + WGSL) on the GPU")]
struct Cli {
    #[command(subcommand)]
    command: Option<Command>,
    /// Colour diagnostics: auto (only on a terminal, and not when NO_COLOR is set), always or never.
    #[arg(long, global = true, value_enum, default_value_t = ColorArg::Auto)]
    color: ColorArg,
}

/// `--color`.
#[derive(Clone, Copy, clap::ValueEnum)]
enum ColorArg {
    Auto,
    Always,
    Never,
}

#[derive(Subcommand)]
enum Command {
    /// Open a window with the pipeline and a live panel; shaders, the pipeline file, its scene and meshes
    /// hot-reload on save.
    Run {
        /// The pipeline file.
        #[arg(default_value = DEFAULT_PIPELINE)]
        pipeline: PathBuf,
        /// Size of the output view, WIDTHxHEIGHT (the panel is added beside it).
        #[arg(long, default_value = "960x540", value_parser = parse_size)]
        size: (u32, u32),
        /// Close after this many frames.
        #[arg(long)]
        frames: Option<u32>,
        /// With --frames: save the window (view + panel) as PNG before closing.
        #[arg(long)]
        screenshot: Option<PathBuf>,
        /// Run the steps of this script file between frames (see `src/live/script.rs`).
        #[arg(long)]
        script: Option<PathBuf>,
    },
    /// Start a project: write a pipeline, its shaders and a scene into the new directory NAME.
    New {
        /// The directory to create (refused if it exists).
        name: PathBuf,
    },
    /// Render a pipeline headless and save its output (or any texture) as PNG.
    Render {
        /// The pipeline file.
        pipeline: PathBuf,
        /// Where to write the PNG.
        #[arg(short, long)]
        output: PathBuf,
        /// Output size, WIDTHxHEIGHT in pixels.
        #[arg(long, default_value = "1280x720", value_parser = parse_size)]
        size: (u32, u32),
        /// Save this texture instead of the output; `NAME@PASS` takes it as it is right after pass PASS, `NAME#LEVEL`
        /// one mip level of it.
        #[arg(long)]
        texture: Option<String>,
        /// Override a uniform: NAME=VALUE (repeatable).
        #[arg(long = "set", value_name = "NAME=VALUE")]
        sets: Vec<String>,
        /// Render this scene file instead of the one the pipeline names.
        #[arg(long)]
        scene: Option<PathBuf>,
        /// Frames to render before reading back (persistent textures accumulate).
        #[arg(long, default_value_t = 1)]
        frames: u32,
        /// Print per-pass GPU times: the median over the frames after the first (use with --frames 6 or more).
        #[arg(long)]
        timings: bool,
        /// The `time` built-in of the first frame, in seconds.
        #[arg(long, default_value_t = 0.0, value_parser = parse_seconds)]
        time: f32,
        /// Frames per second of `time`: each further frame of --frames advances it by 1/FPS (default: time stands
        /// still).
        #[arg(long, value_parser = parse_fps)]
        fps: Option<f32>,
    },
    /// Validate pipeline files and their shaders without a GPU; exit 0 when every file is clean of errors.
    Check {
        /// Pipeline files.
        #[arg(required = true)]
        pipelines: Vec<PathBuf>,
        /// Print a JSON report instead of rendered diagnostics.
        #[arg(long)]
        json: bool,
        /// Size to plan for, WIDTHxHEIGHT.
        #[arg(long, default_value = "1280x720", value_parser = parse_size)]
        size: (u32, u32),
    },
    /// Render several pipelines at one size and compose their outputs into one image, in reading order (left to
    /// right, top to bottom). `montage figure.png phong.ron phong_ao.ron toon_ao.ron ssao_toon.ron` is the paper's
    /// four-panel figure.
    Montage {
        /// Where to write the composed PNG.
        output: PathBuf,
        /// The pipeline files, one panel each.
        #[arg(required = true)]
        pipelines: Vec<PathBuf>,
        /// Size of each panel, WIDTHxHEIGHT.
        #[arg(long, default_value = "640x360", value_parser = parse_size)]
        size: (u32, u32),
        /// Panels per row.
        #[arg(long, default_value_t = 2)]
        columns: u32,
    },
    /// Measure what each pipeline costs: plan memory without reuse, with ping-pong and with aliasing, what the
    /// driver allocated, buffers, CPU encode time and GPU time per pass, and that the steady state creates nothing.
    Profile {
        /// Pipeline files (default: every `pipelines/*.ron`).
        pipelines: Vec<PathBuf>,
        /// Output size, WIDTHxHEIGHT.
        #[arg(long, default_value = "1920x1080", value_parser = parse_size)]
        size: (u32, u32),
        /// Timed frames per pipeline, after one warm-up frame.
        #[arg(long, default_value_t = 10)]
        frames: u32,
        /// Also write the report (markdown) to this file.
        #[arg(long)]
        out: Option<PathBuf>,
    },
    /// Ray-trace ground-truth ambient occlusion of a scene file on the CPU, for exactly the pixels and camera the
    /// GPU's scene passes see at that size. Writes the float file (AO, view depth, coverage, standard error; see
    /// docs/speed-vs-error.md) and a PNG preview beside it.
    Reference {
        /// The scene file.
        scene: PathBuf,
        /// Where to write the float file (must end in `.bin`); the preview goes to the same path with `.png`.
        #[arg(short, long)]
        output: PathBuf,
        /// Image size, WIDTHxHEIGHT.
        #[arg(long, default_value = "320x180", value_parser = parse_size)]
        size: (u32, u32),
        #[command(flatten)]
        ao: ReferenceArgs,
        /// Back-face culling of primary rays, as the scene pass does it: back or none.
        #[arg(long, default_value = "back", value_parser = parse_cull)]
        cull: pipewright::spec::Cull,
        /// Also print the tracing throughput: rays traced, the process CPU time and wall time the tracing took, and
        /// million rays per CPU-second (CPU time is what to compare on a shared machine).
        #[arg(long)]
        stats: bool,
    },
    /// Measure speed against error: per-pass GPU time and the AO error to a ray-traced reference for every point of
    /// the sweeps (crossed), and each final image against the same pipeline fed ground-truth AO. Writes a markdown
    /// report, a CSV and an SVG plot of time against error with the Pareto front into --out.
    Bench {
        /// Pipeline files (variants as whole files). The first is the baseline (marked as the paper's) unless
        /// --baseline says otherwise.
        #[arg(required = true)]
        pipelines: Vec<PathBuf>,
        /// NAME=a,b,c: a uniform, PASS.repeat (0 disables the pass), `scale` (resolution) or `frames` (rendered before the AO is judged,
        /// for temporal pipelines); repeatable, crossed. STEM:NAME=a,b,c applies to the pipeline file with that stem
        /// only.
        #[arg(long = "sweep", value_name = "NAME=a,b,c")]
        sweeps: Vec<String>,
        /// Like --sweep, but not crossed: each value is tried alone on the file as written.
        #[arg(long = "vary", value_name = "NAME=a,b,c")]
        varies: Vec<String>,
        /// Output size at scale 1, WIDTHxHEIGHT.
        #[arg(long, default_value = "320x180", value_parser = parse_size)]
        size: (u32, u32),
        /// Timed frames per point and round (median), after one warm-up frame.
        #[arg(long, default_value_t = 5)]
        frames: u32,
        /// Interleaved timing rounds (A B C ... A B C ...): each point reports the median and the spread of its round
        /// medians, and "N× cheaper" is claimed only where the spreads separate.
        #[arg(long, default_value_t = 5, value_parser = clap::value_parser!(u32).range(1..=1000))]
        rounds: u32,
        /// Judge every point on this scene file instead of the pipeline's own (repeat for a scene set, e.g.
        /// assets/scenes/default.ron assets/scenes/bench/*.ron); errors are pooled over the set and listed per
        /// scene; times are taken on the first.
        #[arg(long = "scene", value_name = "SCENE.ron")]
        scenes: Vec<PathBuf>,
        /// The AO texture judged (its final version), or NAME@PASS.
        #[arg(long, default_value = "ao")]
        ao: String,
        /// Also judge this AO texture, e.g. the raw AO before the blur: `ao@ssao`.
        #[arg(long)]
        raw_ao: Option<String>,
        /// The configuration marked as the paper's (this file as written); default: the first pipeline.
        #[arg(long)]
        baseline: Option<PathBuf>,
        #[command(flatten)]
        reference: ReferenceArgs,
        /// Directory for the report, CSV, plot and reference images.
        #[arg(long, default_value = "target/bench")]
        out: PathBuf,
    },
    /// Draw each pipeline's AO beside the ray-traced reference (top row) with its error map |ao − reference| under it
    /// (bottom row; 0 black, 0.5 and above white; the reference's own standard error under it on the same scale),
    /// and print each one's unfitted error.
    AoFigure {
        /// Where to write the PNG.
        output: PathBuf,
        /// The pipeline files, one column each.
        #[arg(required = true)]
        pipelines: Vec<PathBuf>,
        /// The scene every pipeline draws and the reference traces.
        #[arg(long, default_value = "assets/scenes/default.ron")]
        scene: PathBuf,
        /// Size of each panel, WIDTHxHEIGHT.
        #[arg(long, default_value = "320x180", value_parser = parse_size)]
        size: (u32, u32),
        /// The AO texture read from each pipeline (its final version).
        #[arg(long, default_value = "ao")]
        ao: String,
        /// Frames rendered before the AO is read: a pipeline that accumulates over frames shows its AO after this many.
        #[arg(long, default_value_t = 1, value_parser = clap::value_parser!(u32).range(1..=100000))]
        frames: u32,
        #[command(flatten)]
        reference: ReferenceArgs,
    },
    /// Run every pipeline on the hard scenes (assets/scenes/hard/) and write the table of checks as markdown;
    /// exit 1 when a check fails that is not a documented property of the paper's method.
    HardCases(HardCasesArgs),
    /// Print the compiled plan: passes in order (culled ones with why), textures with format, size and bytes.
    Plan {
        /// The pipeline file.
        pipeline: PathBuf,
        /// Output size, WIDTHxHEIGHT.
        #[arg(long, default_value = "1280x720", value_parser = parse_size)]
        size: (u32, u32),
    },
}

/// How the ground truth is traced (`reference` and `bench`).
#[derive(clap::Args, Clone, Copy)]
struct ReferenceArgs {
    /// Reference samples per pixel (cosine-weighted, stratified).
    #[arg(long, default_value_t = 256)]
    spp: u32,
    /// Reference AO radius in world units: occluders further than this do not count (`inf` for unbounded AO).
    #[arg(long, default_value_t = 0.5, value_parser = parse_radius)]
    radius: f32,
    /// Seed of the sample sequence (the image is deterministic for a seed, whatever the thread count).
    #[arg(long, default_value_t = 0)]
    seed: u64,
}

impl ReferenceArgs {
    fn params(self) -> pipewright::reference::AoParams {
        pipewright::reference::AoParams { samples_per_pixel: self.spp, radius: self.radius, seed: self.seed }
    }
}

fn parse_cull(text: &str) -> Result<pipewright::spec::Cull, String> {
    match text {
        "back" => Ok(pipewright::spec::Cull::Back),
        "none" => Ok(pipewright::spec::Cull::None),
        _ => Err(format!("expected `back` or `none`, got `{text}`")),
    }
}

fn parse_radius(text: &str) -> Result<f32, String> {
    match text.trim().parse::<f32>() {
        Ok(radius) if radius > 0.0 => Ok(radius),
        Ok(radius) => Err(format!("the radius must be positive (or `inf`), got {radius}")),
        Err(_) => Err(format!("expected a number, got `{text}`")),
    }
}

fn parse_size(text: &str) -> Result<(u32, u32), String> {
    let (w, h) = text.split_once(['x', 'X', '×']).ok_or_else(|| format!("expected WIDTHxHEIGHT, got `{text}`"))?;
    let w: u32 = w.trim().parse().map_err(|_| format!("bad width in `{text}`"))?;
    let h: u32 = h.trim().parse().map_err(|_| format!("bad height in `{text}`"))?;
    if w == 0 || h == 0 {
        return Err("sizes must be at least 1×1".into());
    }
    Ok((w, h))
}

/// `--time`: finite seconds, not negative.
fn parse_seconds(text: &str) -> Result<f32, String> {
    match text.trim().parse::<f32>() {
        Ok(t) if t.is_finite() && t >= 0.0 => Ok(t),
        _ => Err(format!("expected seconds (a finite number ≥ 0), got `{text}`")),
    }
}

/// `--fps`: a finite rate above 0.
fn parse_fps(text: &str) -> Result<f32, String> {
    match text.trim().parse::<f32>() {
        Ok(fps) if fps.is_finite() && fps > 0.0 => Ok(fps),
        _ => Err(format!("expected frames per second (a finite number > 0), got `{text}`")),
    }
}

fn main() -> ExitCode {
    env_logger::Builder::from_env(env_logger::Env::default().default_filter_or("warn")).init();
    let cli = Cli::parse();
    pipewright::diag::set_color_mode(match cli.color {
        ColorArg::Auto => pipewright::diag::ColorMode::Auto,
        ColorArg::Always => pipewright::diag::ColorMode::Always,
        ColorArg::Never => pipewright::diag::ColorMode::Never,
    });
    let result = match cli.command {
        None => run_default(),
        Some(Command::Run { pipeline, size, frames, screenshot, script }) => {
            pipewright::scaffold::resolve_default(&pipeline)
                .and_then(|pipeline| run_live(pipeline, size, frames, screenshot, script.as_deref()))
        }
        Some(Command::New { name }) => pipewright::scaffold::new_project(&name)
            .map(|pipeline| outln!("wrote {}; run it with `pipewright run {}`", name.display(), pipeline.display())),
        Some(Command::Render { pipeline, output, size, texture, sets, scene, frames, timings, time, fps }) => {
            let clock = (time, fps.map_or(0.0, |fps| 1.0 / fps));
            let job =
                RenderJob { texture: texture.as_deref(), sets: &sets, scene: scene.as_deref(), frames, timings, clock };
            render(&pipeline, &output, size, &job)
        }
        Some(Command::Check { pipelines, json, size }) => return check(&pipelines, json, size),
        Some(Command::Plan { pipeline, size }) => plan(&pipeline, size),
        Some(Command::Reference { scene, output, size, ao, cull, stats }) => {
            reference(&scene, &output, size, (ao.params(), stats), cull)
        }
        Some(Command::Bench {
            pipelines,
            sweeps,
            varies,
            size,
            frames,
            rounds,
            scenes,
            ao,
            raw_ao,
            baseline,
            reference,
            out,
        }) => {
            let uncrossed = |text: &String| {
                pipewright::bench::sweep::parse_sweep(text)
                    .map(|sweep| pipewright::bench::sweep::Sweep { crossed: false, ..sweep })
            };
            let parsed: Result<Vec<_>, _> = sweeps
                .iter()
                .map(|s| pipewright::bench::sweep::parse_sweep(s))
                .chain(varies.iter().map(uncrossed))
                .collect();
            match parsed {
                Ok(parsed) => {
                    let baseline = baseline.unwrap_or_else(|| pipelines[0].clone());
                    let options = pipewright::bench::run::BenchOptions {
                        pipelines,
                        sweeps: parsed,
                        size,
                        frames,
                        rounds,
                        scenes,
                        ao,
                        raw_ao,
                        baseline,
                        spp: reference.spp,
                        radius: reference.radius,
                        seed: reference.seed,
                        progress: true,
                    };
                    bench(&options, &out)
                }
                Err(e) => Err(Error::Usage(e)),
            }
        }
        Some(Command::Profile { pipelines, size, frames, out }) => profile(pipelines, size, frames, out.as_deref()),
        Some(Command::Montage { output, pipelines, size, columns }) => montage(&output, &pipelines, size, columns),
        Some(Command::HardCases(args)) => return hard_cases(&args),
        Some(Command::AoFigure { output, pipelines, scene, size, ao, frames, reference }) => {
            let options = pipewright::bench::figure::FigureOptions {
                pipelines,
                scene,
                size,
                ao,
                frames,
                params: reference.params(),
                progress: true,
            };
            ao_figure(&output, &options)
        }
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(error) => {
            report(&error);
            ExitCode::FAILURE
        }
    }
}

fn report(error: &Error) {
    match error {
        Error::File(report) => report.eprint(),
        other => eprintln!("error: {other}"),
    }
}

fn run_live(
    pipeline: PathBuf,
    size: (u32, u32),
    frames: Option<u32>,
    screenshot: Option<PathBuf>,
    script: Option<&Path>,
) -> Result<(), Error> {
    let script = match script {
        Some(path) => pipewright::live::script::read(path)?,
        None => Vec::new(),
    };
    pipewright::live::run(pipewright::live::LiveOptions { pipeline, size, frames, screenshot, script })
}

fn run_default() -> Result<(), Error> {
    let pipeline = pipewright::scaffold::resolve_default(Path::new(DEFAULT_PIPELINE))?;
    // A window when there is a display to open it on; otherwise the headless render.
    if std::env::var_os("DISPLAY").is_some() || std::env::var_os("WAYLAND_DISPLAY").is_some() {
        outln!("no command given: running {} live (see `pipewright --help`)", pipeline.display());
        return run_live(pipeline, (960, 540), None, None, None);
    }
    // Beside the checkout's target/ when run in it; beside the built-in copy otherwise.
    let out = match pipeline.as_path() == Path::new(DEFAULT_PIPELINE) {
        true => PathBuf::from("target/pipewright/ssao_toon.png"),
        false => pipeline.with_extension("png"),
    };
    outln!("no command given and no display: rendering {} headless (see `pipewright --help`)", pipeline.display());
    let job = RenderJob { texture: None, sets: &[], scene: None, frames: 1, timings: true, clock: (0.0, 0.0) };
    render(&pipeline, &out, (1280, 720), &job)
}

/// What `render` does besides the pipeline, the output file and the size.
#[derive(Clone, Copy)]
struct RenderJob<'a> {
    texture: Option<&'a str>,
    sets: &'a [String],
    scene: Option<&'a Path>,
    frames: u32,
    timings: bool,
    /// `time` of the first frame and seconds per further frame.
    clock: (f32, f32),
}

fn load_with_sets(path: &Path, sets: &[String], scene: Option<&Path>) -> Result<Pipeline, Error> {
    let mut pipeline = pipewright::load(path)?;
    if let Some(scene) = scene {
        pipeline.replace_scene(scene)?;
    }
    for set in sets {
        let (name, value) = pipewright::spec::overrides::parse_assignment(set).map_err(Error::Usage)?;
        pipeline.set_uniform(&name, &value)?;
    }
    Ok(pipeline)
}

fn render(path: &Path, out: &Path, size: (u32, u32), job: &RenderJob) -> Result<(), Error> {
    let RenderJob { texture, sets, scene, frames, timings, clock } = *job;
    let started = Instant::now();
    check_output(out, pipewright::fsio::write::PNG, &[])?;
    let pipeline = load_with_sets(path, sets, scene)?;
    check_output(out, pipewright::fsio::write::PNG, &pipeline.loaded.sources.paths())?;
    let gpu = Gpu::new()?;
    eprintln!("adapter: {}", gpu.describe());
    let mut options = CompileOptions::new(size.0, size.1);
    options.limits = pipewright::device_limits(&gpu);
    if let Some(texture) = texture {
        options = options.showing(texture);
    }
    let compiled = pipeline.compile(&options)?;
    let mut renderer = Renderer::new(&gpu, &pipeline, compiled.plan)?;
    print_mesh_warnings(&renderer.scene_warnings);
    (renderer.executor.time, renderer.frame_seconds) = clock;
    let frame_timings = renderer.render(&gpu, frames, timings)?;
    let data = renderer.read_output(&gpu)?;
    let mapping = output::auto_mapping(&data);
    output::save_png(&data, mapping, out)?;
    let plan = renderer.executor.plan();
    let shown = &plan.textures[plan.output.0.0];
    outln!(
        "wrote {} ({}, {:?} {}×{}, {}) in {:.0} ms",
        out.display(),
        shown.name,
        shown.format,
        data.width,
        data.height,
        mapping,
        started.elapsed().as_secs_f64() * 1e3
    );
    if let Some(t) = frame_timings {
        let over =
            if frames > 1 { format!("median of {} frames after the first", frames - 1) } else { "one frame".into() };
        outln!("per-pass time ({:?}, {over}):", t.source);
        for pass in &t.passes {
            outln!("  {:<16} {:>9.3} ms", pass.name, pass.ms);
        }
        outln!("  {:<16} {:>9.3} ms", "total", t.total_ms());
    }
    Ok(())
}

/// Prints mesh warnings (dropped faces, unusable material colours...) to stderr, `warning: file:line: message`.
fn print_mesh_warnings(warnings: &[pipewright::mesh::MeshWarning]) {
    for warning in warnings {
        eprintln!("warning: {warning}");
    }
}

/// [`pipewright::fsio::check_output`] as a CLI error.
fn check_output(path: &Path, kind: pipewright::fsio::OutputKind, inputs: &[PathBuf]) -> Result<(), Error> {
    Ok(pipewright::fsio::check_output(path, kind, inputs)?)
}

fn montage(out: &Path, paths: &[PathBuf], size: (u32, u32), columns: u32) -> Result<(), Error> {
    use pipewright::output::montage::{Layout, Montage};
    check_output(out, pipewright::fsio::write::PNG, paths)?;
    let layout = Layout::new(paths.len(), size, columns)?;
    let mut montage = Montage::new(layout);
    let gpu = Gpu::new()?;
    eprintln!("adapter: {}", gpu.describe());
    for (index, path) in paths.iter().enumerate() {
        montage.place(index, &pipewright::render_file(&gpu, path, size, &[])?)?;
        let (row, column) = layout.cell(index);
        outln!("panel {}: {} (row {}, column {})", index + 1, path.display(), row + 1, column + 1);
    }
    montage.save(out)?;
    outln!("wrote {} ({}×{})", out.display(), layout.width, layout.height);
    Ok(())
}

fn all_pipelines() -> Result<Vec<PathBuf>, Error> {
    let dir = Path::new("pipelines");
    let entries =
        std::fs::read_dir(dir).map_err(|source| Error::Io { action: "list", path: dir.to_path_buf(), source })?;
    let mut paths: Vec<PathBuf> = entries
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.extension().is_some_and(|x| x == "ron"))
        .collect();
    paths.sort();
    Ok(paths)
}

fn profile(pipelines: Vec<PathBuf>, size: (u32, u32), frames: u32, out: Option<&Path>) -> Result<(), Error> {
    // The pipelines named on the command line go into the printed command; the default (every file) needs none.
    let named: Vec<String> = pipelines.iter().map(|p| p.display().to_string()).collect();
    let pipelines = if pipelines.is_empty() { all_pipelines()? } else { pipelines };
    if let Some(out) = out {
        check_output(out, pipewright::fsio::write::MARKDOWN, &pipelines)?;
    }
    let gpu = Gpu::new()?;
    eprintln!("adapter: {}", gpu.describe());
    let mut rows = Vec::new();
    for path in &pipelines {
        eprintln!("profiling {}", path.display());
        rows.push(pipewright::bench::profile::profile_pipeline(&gpu, path, size, frames)?);
    }
    let mut command = format!("cargo run --release -- profile --size {}x{} --frames {frames}", size.0, size.1);
    if let Some(out) = out {
        command.push_str(&format!(" --out {}", out.display()));
    }
    for name in &named {
        command.push_str(&format!(" {name}"));
    }
    let text = pipewright::bench::profile::markdown(&rows, &gpu.describe(), &command);
    outln!("{text}");
    if let Some(out) = out {
        write_file(out, text.as_bytes())?;
        eprintln!("wrote {}", out.display());
    }
    Ok(())
}

/// Writes a whole file atomically (a temporary file beside it, renamed into place).
fn write_file(path: &Path, bytes: &[u8]) -> Result<(), Error> {
    Ok(pipewright::fsio::write_atomic(path, bytes)?)
}

/// Writes a reference's float file and its PNG preview (AO as grey; sky is 1, white).
fn save_reference(image: &pipewright::reference::ReferenceImage, path: &Path) -> Result<PathBuf, Error> {
    image.to_float_buffer().save(path)?;
    let preview = path.with_extension("png");
    let data = pipewright::gpu::TextureData {
        width: image.width,
        height: image.height,
        format: pipewright::spec::Format::R32Float,
        texels: image.ao_texels(),
    };
    output::save_png(&data, output::Mapping::Unit, &preview)?;
    Ok(preview)
}

fn reference(
    scene_path: &Path,
    out: &Path,
    size: (u32, u32),
    (params, stats): (pipewright::reference::AoParams, bool),
    cull: pipewright::spec::Cull,
) -> Result<(), Error> {
    let started = Instant::now();
    let max = pipewright::graph::compile::MAX_TEXTURE_SIDE;
    if size.0 > max || size.1 > max {
        return Err(Error::Usage(format!("--size {}x{}: each side must be at most {max}", size.0, size.1)));
    }
    let preview_path = out.with_extension("png");
    check_output(out, pipewright::fsio::write::FLOAT_FILE, &[scene_path.to_path_buf()])?;
    check_output(&preview_path, pipewright::fsio::write::PNG, &[scene_path.to_path_buf()])?;
    let sources = pipewright::diag::Sources::new();
    let source = pipewright::spec::load_scene_file(&sources, scene_path, None)?;
    let needs = pipewright::mesh::AttributeNeeds { normals: false, uvs: false };
    let scene = pipewright::scene::build_scene(&source, needs, &sources)?;
    print_mesh_warnings(&scene.warnings);
    let mut inputs = sources.paths();
    inputs.extend(scene.mesh_files.iter().cloned());
    check_output(out, pipewright::fsio::write::FLOAT_FILE, &inputs)?;
    check_output(&preview_path, pipewright::fsio::write::PNG, &inputs)?;
    let traced = pipewright::reference::reference_scene(&scene)?;
    let camera = pipewright::reference::reference_camera(&scene.camera, size, cull);
    eprintln!(
        "tracing {} triangles at {}×{}, {} spp, radius {}, seed {}",
        traced.triangle_count(),
        size.0,
        size.1,
        params.samples_per_pixel,
        params.radius,
        params.seed
    );
    let (cpu, wall) = (pipewright::bench::cpu_time::process_cpu_time(), Instant::now());
    let image = pipewright::reference::trace_ao(&traced, &camera, &params, true);
    if stats {
        print_trace_stats(&image, &params, cpu, wall);
    }
    let preview = save_reference(&image, out)?;
    let covered = image.coverage.iter().filter(|c| **c).count().max(1);
    let mean_error: f64 = image.std_error.iter().map(|e| f64::from(*e)).sum::<f64>() / covered as f64;
    outln!(
        "wrote {} and {} in {:.1} s ({covered} geometry pixels, mean standard error {mean_error:.4})",
        out.display(),
        preview.display(),
        started.elapsed().as_secs_f64()
    );
    Ok(())
}

/// `reference --stats`: rays, CPU and wall time of the tracing alone (not the scene or BVH build), Mrays per
/// CPU-second.
fn print_trace_stats(
    image: &pipewright::reference::ReferenceImage,
    params: &pipewright::reference::AoParams,
    cpu_start: Option<std::time::Duration>,
    wall_start: Instant,
) {
    let wall = wall_start.elapsed().as_secs_f64();
    let rays = image.rays_traced(params);
    let cpu = cpu_start.zip(pipewright::bench::cpu_time::process_cpu_time()).map(|(a, b)| (b - a).as_secs_f64());
    let rate = cpu.filter(|c| *c > 0.0).map_or("n/a".to_string(), |c| format!("{:.2}", rays as f64 / c / 1e6));
    let cpu = cpu.map_or("n/a".to_string(), |c| format!("{c:.3}"));
    outln!(
        "stats: {rays} rays, {cpu} CPU-s, {wall:.3} s wall, {} threads: {rate} Mrays per CPU-second",
        rayon::current_num_threads()
    );
}

fn bench(options: &pipewright::bench::run::BenchOptions, out: &Path) -> Result<(), Error> {
    use pipewright::bench::report;
    let gpu = Gpu::new()?;
    let adapter = gpu.describe();
    eprintln!("adapter: {adapter}");
    let result = pipewright::bench::run::run(&gpu, options)?;
    for (name, image) in &result.references {
        save_reference(image, &out.join(format!("reference-{name}.bin")))?;
    }
    let csv = out.join("bench.csv");
    let plot = out.join("bench.svg");
    report::write_csv(&result.points, &csv)?;
    report::plot_svg(&result.points, &plot, "AO error against GPU time")?;
    let args: Vec<String> = std::env::args().skip(1).collect();
    let text = report::bench_markdown(&result, options, &adapter, &args.join(" "));
    let table = out.join("bench.md");
    write_file(&table, text.as_bytes())?;
    outln!("{text}");
    outln!("wrote {}, {} and {}", table.display(), csv.display(), plot.display());
    Ok(())
}

fn ao_figure(out: &Path, options: &pipewright::bench::figure::FigureOptions) -> Result<(), Error> {
    let mut inputs = options.pipelines.clone();
    inputs.push(options.scene.clone());
    check_output(out, pipewright::fsio::write::PNG, &inputs)?;
    let gpu = Gpu::new()?;
    eprintln!("adapter: {}", gpu.describe());
    let figure = pipewright::bench::figure::ao_figure(&gpu, options)?;
    let montage = figure.montage()?;
    montage.save(out)?;
    for line in figure.summary() {
        outln!("{line}");
    }
    let layout = montage.layout();
    outln!("wrote {} ({}×{})", out.display(), layout.width, layout.height);
    Ok(())
}

fn plan(path: &Path, size: (u32, u32)) -> Result<(), Error> {
    let pipeline = pipewright::load(path)?;
    let mut options = CompileOptions::new(size.0, size.1);
    options.limits = check_limits();
    let compiled = pipeline.compile(&options)?;
    outln!("{}", compiled.plan);
    Ok(())
}

/// The limits `check` and `plan` compile against: the device's when an adapter opens, else the WebGPU defaults
/// (messages say which).
fn check_limits() -> pipewright::limits::DeviceLimits {
    match Gpu::new() {
        Ok(gpu) => pipewright::device_limits(&gpu),
        Err(_) => pipewright::limits::DeviceLimits::webgpu_default(),
    }
}

fn check(paths: &[PathBuf], json: bool, size: (u32, u32)) -> ExitCode {
    let mut failed = false;
    let mut reports = Vec::new();
    let limits = check_limits();
    for path in paths {
        match pipewright::check::check_file(path, size, &limits) {
            Ok(checked) if json => reports.push(checked.json(path)),
            Ok(checked) => {
                let warnings = checked.warnings();
                if !warnings.is_empty() {
                    let sources = checked.pipeline.loaded.sources.clone();
                    pipewright::Report { diagnostics: warnings, sources }.eprint();
                }
                print_mesh_warnings(&checked.mesh_warnings);
                outln!("ok: {}", path.display());
            }
            Err(error) => {
                failed = true;
                if json {
                    reports.push(pipewright::check::error_json(path, &error));
                } else {
                    report(&error);
                    outln!("FAILED: {}", path.display());
                }
            }
        }
    }
    if json {
        outln!("{}", serde_json::to_string_pretty(&reports).unwrap_or_default());
    }
    if failed { ExitCode::FAILURE } else { ExitCode::SUCCESS }
}

/// `pipewright hard-cases`.
#[derive(clap::Args)]
struct HardCasesArgs {
    /// Write the markdown report here (default: print it).
    #[arg(long)]
    out: Option<PathBuf>,
    /// Base size, WIDTHxHEIGHT (the 2× check renders twice that).
    #[arg(long, default_value = "160x90", value_parser = parse_size)]
    size: (u32, u32),
    /// Only these pipeline files (default: every pipelines/*.ron).
    #[arg(long = "pipeline")]
    pipelines: Vec<PathBuf>,
    /// Only these hard scenes, by name (default: all; those reading models only with PIPEWRIGHT_MODELS set).
    #[arg(long = "scene")]
    scenes: Vec<String>,
}

fn hard_cases(args: &HardCasesArgs) -> ExitCode {
    use pipewright::hard_cases::{self, HARD_SCENES, SuiteOptions};
    let run = || -> Result<hard_cases::SuiteReport, String> {
        if let Some(out) = &args.out {
            pipewright::fsio::check_output(out, pipewright::fsio::write::MARKDOWN, &[]).map_err(|e| e.to_string())?;
        }
        let gpu = Gpu::new().map_err(|e| e.to_string())?;
        let models = std::env::var_os("PIPEWRIGHT_MODELS").map(PathBuf::from);
        let mut options = SuiteOptions::all(Path::new("."), models).map_err(|e| e.to_string())?;
        options.size = args.size;
        if !args.pipelines.is_empty() {
            options.pipelines = args.pipelines.clone();
        }
        if !args.scenes.is_empty() {
            options.scenes = Vec::new();
            for name in &args.scenes {
                let scene =
                    HARD_SCENES.iter().find(|s| s.name == name).ok_or_else(|| format!("no hard scene `{name}`"))?;
                options.scenes.push(scene);
            }
        }
        let report = hard_cases::run_suite(&gpu, Path::new("."), &options).map_err(|e| e.to_string())?;
        match &args.out {
            Some(path) => {
                pipewright::fsio::write_atomic(path, report.to_string().as_bytes()).map_err(|e| e.to_string())?;
                outln!("wrote {} ({} cases, {:.0} s)", path.display(), report.cases.len(), report.seconds);
            }
            None => outln!("{}", report.to_string().trim_end()),
        }
        Ok(report)
    };
    match run() {
        Ok(report) if report.failures().is_empty() => ExitCode::SUCCESS,
        Ok(report) => {
            for (pipeline, scene, check, value) in report.failures() {
                eprintln!("FAIL {pipeline} on {scene}: {check} = {value} (bound {})", check.bound());
            }
            ExitCode::FAILURE
        }
        Err(message) => {
            eprintln!("error: {message}");
            ExitCode::FAILURE
        }
    }
}
