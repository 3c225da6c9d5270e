//! `pipewright ao-figure`: each pipeline's AO beside the reference, with its error map.

use std::path::{Path, PathBuf};

use pipewright::Error;
use pipewright::gpu::Gpu;

use crate::common::{ReferenceArgs, check_output, parse_size};

/// `pipewright ao-figure`.
#[derive(clap::Args)]
pub struct AoFigureArgs {
    /// Where to write the PNG.
    pub output: PathBuf,
    /// The pipeline files, one column each.
    #[arg(required = true)]
    pub pipelines: Vec<PathBuf>,
    /// The scene every pipeline draws and the reference traces.
    #[arg(long, default_value = "assets/scenes/default.ron")]
    pub scene: PathBuf,
    /// Size of each panel, WIDTHxHEIGHT.
    #[arg(long, default_value = "320x180", value_parser = parse_size)]
    pub size: (u32, u32),
    /// The AO texture read from each pipeline (its final version).
    #[arg(long, default_value = "ao")]
    pub ao: String,
    /// Also write each pipeline's error map, unscaled, as DIR/STEM-error.exr (channels ao, reference, error =
    /// ao − reference, std_error).
    #[arg(long, value_name = "DIR")]
    pub error_maps: Option<PathBuf>,
    /// Frames rendered before the AO is read: a pipeline that accumulates over frames shows its AO after this many.
    #[arg(long, default_value_t = 1, value_parser = clap::value_parser!(u32).range(1..=100000))]
    pub frames: u32,
    #[command(flatten)]
    pub reference: ReferenceArgs,
}

impl AoFigureArgs {
    /// Renders, traces and writes the figure.
    pub fn run(self) -> Result<(), Error> {
        let AoFigureArgs { output, pipelines, scene, size, ao, error_maps, frames, reference } = self;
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
