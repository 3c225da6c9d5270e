//! `pipewright profile`: what each pipeline costs.

use std::path::{Path, PathBuf};

use pipewright::Error;
use pipewright::gpu::Gpu;

use crate::common::{all_pipelines, check_output, parse_size, write_file};

/// `pipewright profile`.
#[derive(clap::Args)]
pub struct ProfileArgs {
    /// Pipeline files (default: every `pipelines/*.ron`).
    pub pipelines: Vec<PathBuf>,
    /// Output size, WIDTHxHEIGHT.
    #[arg(long, default_value = "1920x1080", value_parser = parse_size)]
    pub size: (u32, u32),
    /// Timed frames per pipeline per round, after one warm-up frame.
    #[arg(long, default_value_t = 10)]
    pub frames: u32,
    /// Interleaved rounds: every file is timed once per round, in file order; the report gives the median of
    /// the round medians and their spread.
    #[arg(long, default_value_t = 3)]
    pub rounds: u32,
    /// After the rounds, render each file 20 frames and then this many more, and report the growth of resident
    /// memory and of the driver's counters (0: no long run).
    #[arg(long, default_value_t = 0)]
    pub long: u32,
    /// Also write the report (markdown) to this file.
    #[arg(long)]
    pub out: Option<PathBuf>,
}

impl ProfileArgs {
    /// Measures and prints (and writes) the report.
    pub fn run(self) -> Result<(), Error> {
        let ProfileArgs { pipelines, size, frames, rounds, long, out } = self;
        let options = pipewright::bench::profile::ProfileOptions { size, frames, rounds, long_frames: long };
        profile(pipelines, &options, out.as_deref())
    }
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
