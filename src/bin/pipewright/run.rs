//! `pipewright run` (the live window) and what no command at all does (`run_default`).

use std::path::{Path, PathBuf};

use pipewright::Error;

use crate::common::{DEFAULT_PIPELINE, parse_size};
use crate::render::{RenderJob, render};

/// `pipewright run`.
#[derive(clap::Args)]
pub struct RunArgs {
    /// The pipeline file.
    #[arg(default_value = DEFAULT_PIPELINE)]
    pub pipeline: PathBuf,
    /// Size of the output view, WIDTHxHEIGHT (the panel is added beside it).
    #[arg(long, default_value = "960x540", value_parser = parse_size)]
    pub size: (u32, u32),
    /// Close after this many frames.
    #[arg(long)]
    pub frames: Option<u32>,
    /// With --frames: save the window (view + panel) as PNG before closing.
    #[arg(long)]
    pub screenshot: Option<PathBuf>,
    /// Run the steps of this script file between frames (see `src/live/script.rs`).
    #[arg(long)]
    pub script: Option<PathBuf>,
}

impl RunArgs {
    /// Opens the window.
    pub fn run(self) -> Result<(), Error> {
        let RunArgs { pipeline, size, frames, screenshot, script } = self;
        pipewright::scaffold::resolve_default(&pipeline)
            .and_then(|pipeline| run_live(pipeline, size, frames, screenshot, script.as_deref()))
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

pub fn run_default() -> Result<(), Error> {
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
