//! `pipewright montage`: several pipelines' outputs on one canvas.

use std::path::{Path, PathBuf};

use pipewright::Error;
use pipewright::gpu::Gpu;

use crate::common::{check_output, parse_size};

/// `pipewright montage`.
#[derive(clap::Args)]
pub struct MontageArgs {
    /// Where to write the composed PNG.
    pub output: PathBuf,
    /// The pipeline files, one panel each.
    #[arg(required = true)]
    pub pipelines: Vec<PathBuf>,
    /// Size of each panel, WIDTHxHEIGHT.
    #[arg(long, default_value = "640x360", value_parser = parse_size)]
    pub size: (u32, u32),
    /// Panels per row.
    #[arg(long, default_value_t = 2)]
    pub columns: u32,
}

impl MontageArgs {
    /// Renders each panel and writes the canvas.
    pub fn run(self) -> Result<(), Error> {
        let MontageArgs { output, pipelines, size, columns } = self;
        montage(&output, &pipelines, size, columns)
    }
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
