//! The `pipewright` command line: render, check and plan pipeline files. One file per command (`render.rs`,
//! `check.rs`, …), each an argument struct with its own `run`; this file parses and dispatches.

use std::process::ExitCode;

use clap::{Parser, Subcommand};

/// `println!` that ends the program quietly (exit 0) when stdout was closed (`pipewright plan ... | head`) instead
/// of panicking.
macro_rules! outln {
    ($($arg:tt)*) => { $crate::stdout_line(format_args!($($arg)*)) };
}

mod ao_figure;
mod bench;
mod check;
mod common;
mod hard_cases;
mod montage;
mod new;
mod plan;
mod profile;
mod reference;
mod render;
mod run;
mod tune;

/// Writes one line to stdout; a closed stdout ends the program (exit 0), any other failure exits 1.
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
    /// Lift the budget on the work of a frame (shader invocations, see docs/pipeline-format.md) for render, check,
    /// run, bench and the other commands that compile a pipeline.
    #[arg(long, global = true)]
    allow_long_frames: bool,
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
    Run(run::RunArgs),
    /// Start a project: write a pipeline, its shaders and a scene into the new directory NAME.
    New(new::NewArgs),
    /// Render a pipeline headless and save its output, any texture, level or storage buffer: PNG (8-bit, mapped to
    /// a printed range; 16-bit with --png16), EXR or NPY (every value as stored); buffers as NPY, JSON or CSV.
    Render(render::RenderArgs),
    /// Validate pipeline files and their shaders without a GPU; exit 0 when every file is clean of errors.
    Check(check::CheckArgs),
    /// Render several pipelines at one size and compose their outputs into one image, in reading order (left to
    /// right, top to bottom). `montage figure.png phong.ron phong_ao.ron toon_ao.ron ssao_toon.ron` is the paper's
    /// four-panel figure.
    Montage(montage::MontageArgs),
    /// Measure what each pipeline costs: plan memory without reuse, with ping-pong and with aliasing, what the
    /// driver allocated, buffers, CPU encode time and GPU time per pass, and that the steady state creates nothing.
    Profile(profile::ProfileArgs),
    /// Ray-trace ground-truth ambient occlusion of a scene file on the CPU, for exactly the pixels and camera the
    /// GPU's scene passes see at that size. Writes AO, view depth, coverage and standard error (see
    /// docs/speed-vs-error.md) as a float file, EXR or NPY, and a PNG preview beside it.
    Reference(reference::ReferenceCommand),
    /// Measure speed against error: per-pass GPU time and the AO error to a ray-traced reference for every point of
    /// the sweeps (crossed), and each final image against the same pipeline fed ground-truth AO. Writes a markdown
    /// report, a CSV and an SVG plot of time against error with the Pareto front into --out.
    Bench(bench::BenchArgs),
    /// Search a pipeline file's declared uniform ranges (those its AO passes read), the repeat counts of its AO
    /// passes that repeat over their own output, and its AO texture's `Relative` size, for the lowest pooled
    /// unfitted MSE on the train split of a scene set with the AO passes' time within --budget-ms (coordinate
    /// search); print the path it took, judge the chosen point beside the file on the validation split, and write
    /// NAME.tuned.ron beside the file (the first free name; never over a file).
    Tune(tune::TuneArgs),
    /// Draw each pipeline's AO beside the ray-traced reference (top row) with its error map |ao − reference| under it
    /// (bottom row; 0 black, 0.5 and above white; the reference's own standard error under it on the same scale),
    /// and print each one's unfitted error.
    AoFigure(ao_figure::AoFigureArgs),
    /// Run every pipeline on the hard scenes (assets/scenes/hard/) and write the table of checks as markdown;
    /// exit 1 when a check fails that is not a documented property of the paper's method.
    HardCases(hard_cases::HardCasesArgs),
    /// Print the compiled plan: passes in order (culled ones with why), textures with format, size and bytes.
    Plan(plan::PlanArgs),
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
    pipewright::graph::set_allow_long_frames(cli.allow_long_frames);
    let result = match cli.command {
        None => run::run_default(),
        Some(Command::Run(args)) => args.run(),
        Some(Command::New(args)) => args.run(),
        Some(Command::Render(args)) => args.run(),
        Some(Command::Check(args)) => return args.run(),
        Some(Command::Plan(args)) => args.run(),
        Some(Command::Reference(args)) => args.run(),
        Some(Command::Tune(args)) => args.run(),
        Some(Command::Bench(args)) => args.run(),
        Some(Command::Profile(args)) => args.run(),
        Some(Command::Montage(args)) => args.run(),
        Some(Command::HardCases(args)) => return args.run(),
        Some(Command::AoFigure(args)) => args.run(),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(error) => {
            common::report(&error);
            ExitCode::FAILURE
        }
    }
}
