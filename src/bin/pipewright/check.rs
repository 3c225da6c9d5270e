//! `pipewright check`: what `render` would reject, without rendering.

use std::path::PathBuf;
use std::process::ExitCode;

use crate::common::{check_limits, parse_size, print_mesh_warnings, report};

/// `pipewright check`.
#[derive(clap::Args)]
pub struct CheckArgs {
    /// Pipeline files.
    #[arg(required = true)]
    pub pipelines: Vec<PathBuf>,
    /// Print a JSON report instead of rendered diagnostics.
    #[arg(long)]
    pub json: bool,
    /// Size to plan for, WIDTHxHEIGHT.
    #[arg(long, default_value = "1280x720", value_parser = parse_size)]
    pub size: (u32, u32),
}

impl CheckArgs {
    /// Checks every file; failure when any has an error.
    pub fn run(self) -> ExitCode {
        let CheckArgs { pipelines, json, size } = self;
        let (paths, json, size) = (&pipelines, json, size);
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
}
