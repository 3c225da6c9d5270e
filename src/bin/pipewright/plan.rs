//! `pipewright plan`: the compiled plan, printed.

use std::path::{Path, PathBuf};

use pipewright::Error;
use pipewright::graph::CompileOptions;

use crate::common::{check_limits, parse_size};

/// `pipewright plan`.
#[derive(clap::Args)]
pub struct PlanArgs {
    /// The pipeline file.
    pub pipeline: PathBuf,
    /// Output size, WIDTHxHEIGHT.
    #[arg(long, default_value = "1280x720", value_parser = parse_size)]
    pub size: (u32, u32),
}

impl PlanArgs {
    /// Compiles and prints.
    pub fn run(self) -> Result<(), Error> {
        plan(&self.pipeline, self.size)
    }
}

fn plan(path: &Path, size: (u32, u32)) -> Result<(), Error> {
    let pipeline = pipewright::load(path)?;
    let mut options = CompileOptions::new(size.0, size.1);
    options.limits = check_limits();
    let compiled = pipeline.compile(&options)?;
    outln!("{}", compiled.plan);
    Ok(())
}
