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

/// The repository's scene set (`tune --scenes`).
const DEFAULT_SCENE_SET: &str = "assets/scenes/sets/ao.ron";

/// Where `bench` and `tune` keep traced references across runs.
const DEFAULT_REFERENCE_CACHE: &str = "target/pipewright/references";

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
    /// Render a pipeline headless and save its output, any texture, level or storage buffer: PNG (8-bit, mapped to
    /// a printed range; 16-bit with --png16), EXR or NPY (every value as stored); buffers as NPY, JSON or CSV.
    Render {
        /// The pipeline file.
        pipeline: PathBuf,
        /// Where to write: `.png`, `.exr` or `.npy` (a buffer: `.npy`, `.json`, `.csv`).
        #[arg(short, long, required_unless_present = "out_dir", conflicts_with = "out_dir")]
        output: Option<PathBuf>,
        /// Output size, WIDTHxHEIGHT in pixels.
        #[arg(long, default_value = "1280x720", value_parser = parse_size)]
        size: (u32, u32),
        /// Save this texture instead of the output; `NAME@PASS` takes it as it is right after pass PASS, `NAME#LEVEL`
        /// one mip level of it. Repeatable with --out-dir (all from one frame).
        #[arg(long)]
        texture: Vec<String>,
        /// Save this storage buffer (`.npy`: N, or N×C for vectors; `.json`; `.csv`). Repeatable with --out-dir.
        #[arg(long)]
        buffer: Vec<String>,
        /// Write every --texture and --buffer into this directory, one file each (NAME, NAME-level2,
        /// NAME-after-PASS; buffers as .npy), from one frame.
        #[arg(long)]
        out_dir: Option<PathBuf>,
        /// The texture file type with --out-dir.
        #[arg(long, value_enum, default_value_t = FileFormatArg::Exr, requires = "out_dir")]
        format: FileFormatArg,
        /// Write `.png` files with 16 bits per channel (the unorm formats only: every step kept, no mapping).
        #[arg(long)]
        png16: bool,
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
        /// Timed frames per pipeline per round, after one warm-up frame.
        #[arg(long, default_value_t = 10)]
        frames: u32,
        /// Interleaved rounds: every file is timed once per round, in file order; the report gives the median of
        /// the round medians and their spread.
        #[arg(long, default_value_t = 3)]
        rounds: u32,
        /// After the rounds, render each file 20 frames and then this many more, and report the growth of resident
        /// memory and of the driver's counters (0: no long run).
        #[arg(long, default_value_t = 0)]
        long: u32,
        /// Also write the report (markdown) to this file.
        #[arg(long)]
        out: Option<PathBuf>,
    },
    /// Ray-trace ground-truth ambient occlusion of a scene file on the CPU, for exactly the pixels and camera the
    /// GPU's scene passes see at that size. Writes AO, view depth, coverage and standard error (see
    /// docs/speed-vs-error.md) as a float file, EXR or NPY, and a PNG preview beside it.
    Reference {
        /// The scene file.
        scene: PathBuf,
        /// Where to write: `.bin` (the PWF32 float file), `.exr` (channels ao, coverage, depth, std_error) or `.npy`
        /// (H×W×4 float32 in the order ao, depth, coverage, std_error); the preview goes to the same path with `.png`.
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
        /// A scene set file (`train` and `validation` lists of scene files): every point is judged on both splits,
        /// apart, and the headline figures (summary, Pareto front, AO RMSE column) are the validation split's; the
        /// train split's stands beside them. Not with --scene.
        #[arg(long = "scenes", value_name = "SET.ron", conflicts_with = "scenes")]
        scene_set: Option<PathBuf>,
        /// Where traced references are kept across runs (keyed by scene content, size, spp, radius and seed).
        #[arg(long, default_value = DEFAULT_REFERENCE_CACHE)]
        reference_cache: PathBuf,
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
        /// Also write each point's error map per scene, unscaled, as OUT/error-maps/LABEL-SCENE-error.exr (channels
        /// ao, reference, error = ao − reference, std_error).
        #[arg(long)]
        error_maps: bool,
    },
    /// Search a pipeline file's declared uniform ranges (those its AO passes read), the repeat counts of its AO
    /// passes that repeat over their own output, and its AO texture's `Relative` size, for the lowest pooled
    /// unfitted MSE on the train split of a scene set with the AO passes' time within --budget-ms (coordinate
    /// search); print the path it took, judge the chosen point beside the file on the validation split, and write
    /// NAME.tuned.ron beside the file (the first free name; never over a file).
    Tune(TuneArgs),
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
        /// Also write each pipeline's error map, unscaled, as DIR/STEM-error.exr (channels ao, reference, error =
        /// ao − reference, std_error).
        #[arg(long, value_name = "DIR")]
        error_maps: Option<PathBuf>,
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

/// `render --format`.
#[derive(Clone, Copy, clap::ValueEnum)]
enum FileFormatArg {
    Exr,
    Npy,
    Png,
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
    pipewright::process::install_panic_hook();
    pipewright::fsio::write::ignore_file_size_signal();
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
        Some(Command::Render {
            pipeline,
            output,
            size,
            texture,
            buffer,
            out_dir,
            format,
            png16,
            sets,
            scene,
            frames,
            timings,
            time,
            fps,
        }) => {
            let clock = (time, fps.map_or(0.0, |fps| 1.0 / fps));
            let format = match format {
                FileFormatArg::Exr => output::TextureFile::Exr,
                FileFormatArg::Npy => output::TextureFile::Npy,
                FileFormatArg::Png => output::TextureFile::Png,
            };
            let target = match (output, out_dir) {
                (_, Some(dir)) => pipewright::readout::Target::Dir { dir, format },
                (Some(file), None) => pipewright::readout::Target::File(file),
                (None, None) => unreachable!("clap requires -o or --out-dir"),
            };
            let saves = pipewright::readout::Job { textures: texture, buffers: buffer, target, png16 };
            let job = RenderJob { sets: &sets, scene: scene.as_deref(), frames, timings, clock };
            render(&pipeline, &saves, size, &job)
        }
        Some(Command::Check { pipelines, json, size }) => return check(&pipelines, json, size),
        Some(Command::Plan { pipeline, size }) => plan(&pipeline, size),
        Some(Command::Reference { scene, output, size, ao, cull, stats }) => {
            reference(&scene, &output, size, (ao.params(), stats), cull)
        }
        Some(Command::Tune(args)) => tune(&args),
        Some(Command::Bench {
            pipelines,
            sweeps,
            varies,
            size,
            frames,
            rounds,
            scenes,
            scene_set,
            reference_cache,
            ao,
            raw_ao,
            baseline,
            reference,
            out,
            error_maps,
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
            let set = scene_set.map(|path| pipewright::spec::scene_set::load_scene_set(&path)).transpose();
            match (parsed, set) {
                (Err(e), _) => Err(Error::Usage(e)),
                (_, Err(report)) => Err(Error::File(report)),
                (Ok(parsed), Ok(set)) => {
                    let baseline = baseline.unwrap_or_else(|| pipelines[0].clone());
                    let (scenes, validation) = match set {
                        Some(set) => (set.train, set.validation),
                        None => (scenes, Vec::new()),
                    };
                    let options = pipewright::bench::run::BenchOptions {
                        pipelines,
                        sweeps: parsed,
                        size,
                        frames,
                        rounds,
                        scenes,
                        validation,
                        ao,
                        raw_ao,
                        baseline,
                        spp: reference.spp,
                        radius: reference.radius,
                        seed: reference.seed,
                        progress: true,
                        reference_cache: Some(reference_cache),
                        error_maps,
                    };
                    bench(&options, &out)
                }
            }
        }
        Some(Command::Profile { pipelines, size, frames, rounds, long, out }) => {
            let options = pipewright::bench::profile::ProfileOptions { size, frames, rounds, long_frames: long };
            profile(pipelines, &options, out.as_deref())
        }
        Some(Command::Montage { output, pipelines, size, columns }) => montage(&output, &pipelines, size, columns),
        Some(Command::HardCases(args)) => return hard_cases(&args),
        Some(Command::AoFigure { output, pipelines, scene, size, ao, error_maps, frames, reference }) => {
            let options = pipewright::bench::figure::FigureOptions {
                pipelines,
                scene,
                size,
                ao,
                frames,
                params: reference.params(),
                progress: true,
            };
            ao_figure(&output, &options, error_maps.as_deref())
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
    let job = RenderJob { sets: &[], scene: None, frames: 1, timings: true, clock: (0.0, 0.0) };
    let saves = pipewright::readout::Job {
        textures: Vec::new(),
        buffers: Vec::new(),
        target: pipewright::readout::Target::File(out),
        png16: false,
    };
    render(&pipeline, &saves, (1280, 720), &job)
}

/// What `render` does besides the pipeline, the output file and the size.
#[derive(Clone, Copy)]
struct RenderJob<'a> {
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

fn render(path: &Path, saves: &pipewright::readout::Job, size: (u32, u32), job: &RenderJob) -> Result<(), Error> {
    let RenderJob { sets, scene, frames, timings, clock } = *job;
    let started = Instant::now();
    pipewright::readout::check_target(saves)?;
    let pipeline = load_with_sets(path, sets, scene)?;
    let line = pipewright::request::CommandLine::new(&std::env::args().collect::<Vec<_>>());
    let outputs = pipewright::readout::Outputs::plan(&pipeline, saves, &line)?;
    let gpu = Gpu::new()?;
    eprintln!("adapter: {}", gpu.describe());
    let mut options = CompileOptions::new(size.0, size.1);
    options.limits = pipewright::device_limits(&gpu);
    let compiled = pipeline.compile(&outputs.options(options))?;
    outputs.check(&compiled.plan, &line)?;
    let mut renderer = Renderer::new(&gpu, &pipeline, compiled.plan)?;
    print_mesh_warnings(&renderer.scene_warnings);
    let captures = outputs.add_captures(&gpu, &mut renderer)?;
    (renderer.executor.time, renderer.frame_seconds) = clock;
    let frame_timings = renderer.render(&gpu, frames, timings)?;
    for line in outputs.save(&gpu, &renderer, &captures)? {
        outln!("{line}");
    }
    outln!("rendered in {:.0} ms", started.elapsed().as_secs_f64() * 1e3);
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

fn profile(
    pipelines: Vec<PathBuf>,
    options: &pipewright::bench::profile::ProfileOptions,
    out: Option<&Path>,
) -> Result<(), Error> {
    // The pipelines named on the command line go into the printed command; the default (every file) needs none.
    let named: Vec<String> = pipelines.iter().map(|p| p.display().to_string()).collect();
    let pipelines = if pipelines.is_empty() { all_pipelines()? } else { pipelines };
    if let Some(out) = out {
        check_output(out, pipewright::fsio::write::MARKDOWN, &pipelines)?;
    }
    let gpu = Gpu::new()?;
    eprintln!("adapter: {}", gpu.describe());
    let rows = pipewright::bench::profile::profile(&gpu, &pipelines, options)?;
    let (w, h) = options.size;
    let mut command = format!(
        "cargo run --release -- profile --size {w}x{h} --frames {} --rounds {}",
        options.frames, options.rounds
    );
    if options.long_frames > 0 {
        command.push_str(&format!(" --long {}", options.long_frames));
    }
    if let Some(out) = out {
        command.push_str(&format!(" --out {}", out.display()));
    }
    for name in &named {
        command.push_str(&format!(" {name}"));
    }
    let text = pipewright::bench::profile::markdown(&rows, &command)?;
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

/// Writes a reference's file (`.bin`, `.exr`, `.npy`) and its PNG preview (AO as grey; sky is 1, white).
fn save_reference(image: &pipewright::reference::ReferenceImage, path: &Path) -> Result<PathBuf, Error> {
    image.save(path)?;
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
    check_output(out, pipewright::fsio::write::REFERENCE_FILE, &[scene_path.to_path_buf()])?;
    check_output(&preview_path, pipewright::fsio::write::PNG, &[scene_path.to_path_buf()])?;
    let sources = pipewright::diag::Sources::new();
    let source = pipewright::spec::load_scene_file(&sources, scene_path, None)?;
    let needs = pipewright::mesh::AttributeNeeds { normals: false, uvs: false };
    let scene = pipewright::scene::build_scene(&source, needs, &sources)?;
    print_mesh_warnings(&scene.warnings);
    let mut inputs = sources.paths();
    inputs.extend(scene.mesh_files.iter().cloned());
    check_output(out, pipewright::fsio::write::REFERENCE_FILE, &inputs)?;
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
    let (cpu, wall) = (pipewright::process::process_cpu_time(), Instant::now());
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
    let cpu = cpu_start.zip(pipewright::process::process_cpu_time()).map(|(a, b)| (b - a).as_secs_f64());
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
    for judged in &result.error_maps {
        if let Some((_, reference)) = result.references.iter().find(|(name, _)| *name == judged.reference) {
            let label = format!("{}-{}", judged.label, judged.reference);
            pipewright::bench::error_map::save_error_map(&out.join("error-maps"), &label, &judged.ao, reference)?;
        }
    }
    if !result.error_maps.is_empty() {
        outln!("wrote {} error maps into {}", result.error_maps.len(), out.join("error-maps").display());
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

fn ao_figure(
    out: &Path,
    options: &pipewright::bench::figure::FigureOptions,
    error_maps: Option<&Path>,
) -> Result<(), Error> {
    let mut inputs = options.pipelines.clone();
    inputs.push(options.scene.clone());
    check_output(out, pipewright::fsio::write::PNG, &inputs)?;
    let gpu = Gpu::new()?;
    eprintln!("adapter: {}", gpu.describe());
    let figure = pipewright::bench::figure::ao_figure(&gpu, options)?;
    let montage = figure.montage()?;
    montage.save(out)?;
    if let Some(dir) = error_maps {
        for path in figure.save_error_maps(dir)? {
            outln!("wrote {}", path.display());
        }
    }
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

/// `pipewright tune`.
#[derive(clap::Args)]
struct TuneArgs {
    /// The pipeline file.
    pipeline: PathBuf,
    /// The scene set file: the search fits on its `train` split; the chosen point is judged on `validation`.
    #[arg(long, value_name = "SET.ron", default_value = DEFAULT_SCENE_SET)]
    scenes: PathBuf,
    /// Output size, WIDTHxHEIGHT.
    #[arg(long, default_value = "320x180", value_parser = parse_size)]
    size: (u32, u32),
    /// The most the AO passes may take, milliseconds (median over the timing rounds); default: no bound.
    #[arg(long, value_parser = parse_budget)]
    budget_ms: Option<f64>,
    /// The most points evaluated, the file as written included.
    #[arg(long, default_value_t = 40, value_parser = clap::value_parser!(u32).range(1..=10000))]
    evaluations: u32,
    /// Timed frames per round and evaluation, after one warm-up frame.
    #[arg(long, default_value_t = 3)]
    frames: u32,
    /// Timing rounds per evaluation (the AO passes' time is the median over them).
    #[arg(long, default_value_t = 3, value_parser = clap::value_parser!(u32).range(1..=1000))]
    rounds: u32,
    /// The AO texture judged (its final version), or NAME@PASS.
    #[arg(long, default_value = "ao")]
    ao: String,
    #[command(flatten)]
    reference: ReferenceArgs,
    /// Where traced references are kept across runs (keyed by scene content, size, spp, radius and seed).
    #[arg(long, default_value = DEFAULT_REFERENCE_CACHE)]
    reference_cache: PathBuf,
}

/// `--budget-ms`: a finite number of milliseconds above 0.
fn parse_budget(text: &str) -> Result<f64, String> {
    match text.trim().parse::<f64>() {
        Ok(ms) if ms.is_finite() && ms > 0.0 => Ok(ms),
        _ => Err(format!("expected milliseconds (a finite number > 0), got `{text}`")),
    }
}

/// What `tune` prints while it searches: the dimensions, then each evaluation above a progress bar (on stderr).
struct TuneProgress {
    bar: Option<indicatif::ProgressBar>,
}

impl pipewright::bench::tune::Observer for TuneProgress {
    fn searching(&mut self, dims: &[pipewright::bench::tune::space::Dim], evaluations: usize) {
        outln!("searching {} dimension{} for at most {evaluations} evaluations:", dims.len(), plural(dims.len()));
        for dim in dims {
            outln!("  {}", dim.describe());
        }
        let bar = indicatif::ProgressBar::new(evaluations as u64);
        if let Ok(style) = indicatif::ProgressStyle::with_template("tune {bar:40} {pos}/{len} evaluations, eta {eta}") {
            bar.set_style(style);
        }
        self.bar = Some(bar);
    }

    fn evaluated(&mut self, evaluation: &pipewright::bench::tune::Evaluation) {
        match &self.bar {
            Some(bar) => {
                bar.suspend(|| outln!("{}", evaluation.line()));
                bar.inc(1);
            }
            None => outln!("{}", evaluation.line()),
        }
    }

    fn judging(&mut self) {
        if let Some(bar) = self.bar.take() {
            bar.finish_and_clear();
        }
        eprintln!("judging the file and the chosen point on the validation split");
    }
}

fn plural(n: usize) -> &'static str {
    if n == 1 { "" } else { "s" }
}

fn tune(args: &TuneArgs) -> Result<(), Error> {
    let set = pipewright::spec::scene_set::load_scene_set(&args.scenes)?;
    let options = pipewright::bench::tune::TuneOptions {
        pipeline: args.pipeline.clone(),
        train: set.train,
        validation: set.validation,
        size: args.size,
        budget_ms: args.budget_ms,
        evaluations: args.evaluations as usize,
        frames: args.frames,
        rounds: args.rounds,
        ao: args.ao.clone(),
        spp: args.reference.spp,
        radius: args.reference.radius,
        seed: args.reference.seed,
        reference_cache: Some(args.reference_cache.clone()),
        progress: true,
    };
    let gpu = Gpu::new()?;
    eprintln!("adapter: {}", gpu.describe());
    let mut progress = TuneProgress { bar: None };
    let tuned = pipewright::bench::tune::tune(&gpu, &options, &mut progress)?;
    if let Some(bar) = progress.bar.take() {
        bar.finish_and_clear();
    }
    for note in &tuned.notes {
        outln!("note: {note}");
    }
    for line in tuned.summary() {
        outln!("{line}");
    }
    Ok(())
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
