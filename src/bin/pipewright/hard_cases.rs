//! `pipewright hard-cases`: every pipeline on the hard scenes, the table of checks.

use std::path::{Path, PathBuf};
use std::process::ExitCode;

use pipewright::Error;
use pipewright::gpu::Gpu;

use crate::common::{parse_size, report};

/// `pipewright hard-cases`.
#[derive(clap::Args)]
pub struct HardCasesArgs {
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

impl HardCasesArgs {
    /// Runs the suite; failure when a check fails that is not a known property.
    pub fn run(self) -> ExitCode {
        hard_cases(&self)
    }
}

fn hard_cases(args: &HardCasesArgs) -> ExitCode {
    use pipewright::hard_cases::{self, HARD_SCENES, SuiteOptions};
    let run = || -> Result<hard_cases::SuiteReport, Error> {
        if let Some(out) = &args.out {
            pipewright::fsio::check_output(out, pipewright::fsio::write::MARKDOWN, &[])?;
        }
        let gpu = Gpu::new()?;
        let models = std::env::var_os("PIPEWRIGHT_MODELS").map(PathBuf::from);
        let mut options = SuiteOptions::all(Path::new("."), models)?;
        options.size = args.size;
        if !args.pipelines.is_empty() {
            options.pipelines = args.pipelines.clone();
        }
        if !args.scenes.is_empty() {
            options.scenes = Vec::new();
            for name in &args.scenes {
                let scene = HARD_SCENES
                    .iter()
                    .find(|s| s.name == name)
                    .ok_or_else(|| Error::Usage(format!("no hard scene `{name}`")))?;
                options.scenes.push(scene);
            }
        }
        let report = hard_cases::run_suite(&gpu, Path::new("."), &options)?;
        match &args.out {
            Some(path) => {
                pipewright::fsio::write_atomic(path, report.to_string().as_bytes())?;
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
        Err(error) => {
            report(&error);
            ExitCode::FAILURE
        }
    }
}
