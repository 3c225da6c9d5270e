//! `pipewright render`: one headless render, its outputs saved.

use std::path::{Path, PathBuf};
use std::time::Instant;

use pipewright::gpu::Gpu;
use pipewright::graph::CompileOptions;
use pipewright::{Error, Pipeline, Renderer, output};

use crate::common::{parse_fps, parse_seconds, parse_size, print_mesh_warnings};

/// `pipewright render`.
#[derive(clap::Args)]
pub struct RenderArgs {
    /// The pipeline file.
    pub pipeline: PathBuf,
    /// Where to write: `.png`, `.exr` or `.npy` (a buffer: `.npy`, `.json`, `.csv`).
    #[arg(short, long, required_unless_present_any = ["out_dir", "probe"], conflicts_with = "out_dir")]
    pub output: Option<PathBuf>,
    /// Print the pixel history of output pixel X,Y instead of writing a file: every texture's value after every
    /// pass that writes it, from one frame.
    #[arg(long, value_name = "X,Y", value_parser = pipewright::probe::parse_pixel, conflicts_with_all = ["output", "out_dir"])]
    pub probe: Option<(u32, u32)>,
    /// Output size, WIDTHxHEIGHT in pixels.
    #[arg(long, default_value = "1280x720", value_parser = parse_size)]
    pub size: (u32, u32),
    /// Save this texture instead of the output; `NAME@PASS` takes it as it is right after pass PASS, `NAME#LEVEL`
    /// one mip level of it. Repeatable with --out-dir (all from one frame).
    #[arg(long)]
    pub texture: Vec<String>,
    /// Save this storage buffer (`.npy`: N, or N×C for vectors; `.json`; `.csv`). Repeatable with --out-dir.
    #[arg(long)]
    pub buffer: Vec<String>,
    /// Write every --texture and --buffer into this directory, one file each (NAME, NAME-level2,
    /// NAME-after-PASS; buffers as .npy), from one frame.
    #[arg(long)]
    pub out_dir: Option<PathBuf>,
    /// The texture file type with --out-dir.
    #[arg(long, value_enum, default_value_t = FileFormatArg::Exr, requires = "out_dir")]
    pub format: FileFormatArg,
    /// Write `.png` files with 16 bits per channel (the unorm formats only: every step kept, no mapping).
    #[arg(long)]
    png16: bool,
    /// Override a uniform: NAME=VALUE (repeatable).
    #[arg(long = "set", value_name = "NAME=VALUE")]
    pub sets: Vec<String>,
    /// Render this scene file instead of the one the pipeline names.
    #[arg(long)]
    pub scene: Option<PathBuf>,
    /// Frames to render before reading back (persistent textures accumulate).
    #[arg(long, default_value_t = 1)]
    pub frames: u32,
    /// Print per-pass GPU times: the median over the frames after the first (use with --frames 6 or more).
    #[arg(long)]
    pub timings: bool,
    /// The `time` built-in of the first frame, in seconds.
    #[arg(long, default_value_t = 0.0, value_parser = parse_seconds)]
    pub time: f32,
    /// Frames per second of `time`: each further frame of --frames advances it by 1/FPS (default: time stands
    /// still).
    #[arg(long, value_parser = parse_fps)]
    pub fps: Option<f32>,
}

impl RenderArgs {
    /// Renders and saves.
    pub fn run(self) -> Result<(), Error> {
        let RenderArgs {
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
            probe,
        } = self;
        if let Some(at) = probe {
            return probe_pixel(&pipeline, (&sets, scene.as_deref()), size, at, time);
        }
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
}

/// `render --probe X,Y`: the pixel history table (see [`pipewright::probe`]).
fn probe_pixel(
    path: &Path,
    (sets, scene): (&[String], Option<&Path>),
    size: (u32, u32),
    at: (u32, u32),
    time: f32,
) -> Result<(), Error> {
    let pipeline = load_with_sets(path, sets, scene)?;
    let gpu = Gpu::new()?;
    let history = pipewright::probe::pixel_history(&gpu, &pipeline, size, at, |executor| executor.time = time)?;
    outln!("{}", history.table());
    Ok(())
}

/// `render --format`.
#[derive(Clone, Copy, clap::ValueEnum)]
pub enum FileFormatArg {
    Exr,
    Npy,
    Png,
}

/// What `render` does besides the pipeline, the output file and the size.
#[derive(Clone, Copy)]
pub struct RenderJob<'a> {
    pub sets: &'a [String],
    pub scene: Option<&'a Path>,
    pub frames: u32,
    pub timings: bool,
    /// `time` of the first frame and seconds per further frame.
    pub clock: (f32, f32),
}

pub fn load_with_sets(path: &Path, sets: &[String], scene: Option<&Path>) -> Result<Pipeline, Error> {
    let mut pipeline = pipewright::load(path)?;
    if let Some(scene) = scene {
        pipeline.replace_scene(scene)?;
    }
    for set in sets {
        let (name, value) = pipewright::spec::overrides::parse_assignment(set)?;
        pipeline.set_uniform(&name, &value)?;
    }
    Ok(pipeline)
}

pub fn render(path: &Path, saves: &pipewright::readout::Job, size: (u32, u32), job: &RenderJob) -> Result<(), Error> {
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
