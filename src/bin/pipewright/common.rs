//! What several commands share: default paths, argument parsers, the reference's arguments, output checks and
//! writes, and how an error is printed.

use std::path::{Path, PathBuf};

use pipewright::gpu::Gpu;
use pipewright::{Error, output};

/// The pipeline `cargo run --release` runs with no arguments.
pub const DEFAULT_PIPELINE: &str = "pipelines/ssao_toon.ron";

/// The repository's scene set (`tune --scenes`).
pub const DEFAULT_SCENE_SET: &str = "assets/scenes/sets/ao.ron";

/// Where `bench` and `tune` keep traced references across runs.
pub const DEFAULT_REFERENCE_CACHE: &str = "target/pipewright/references";

/// How the ground truth is traced (`reference` and `bench`).
#[derive(clap::Args, Clone, Copy)]
pub struct ReferenceArgs {
    /// Reference samples per pixel (cosine-weighted, stratified).
    #[arg(long, default_value_t = 256)]
    pub spp: u32,
    /// Reference AO radius in world units: occluders further than this do not count (`inf` for unbounded AO).
    #[arg(long, default_value_t = 0.5, value_parser = parse_radius)]
    pub radius: f32,
    /// Seed of the sample sequence (the image is deterministic for a seed, whatever the thread count).
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
}

impl ReferenceArgs {
    /// The tracer's settings.
    pub fn params(self) -> pipewright::reference::AoParams {
        pipewright::reference::AoParams { samples_per_pixel: self.spp, radius: self.radius, seed: self.seed }
    }
}

/// A command-line value clap's parsers refuse (clap prints it after the argument's name).
#[derive(Debug, thiserror::Error)]
pub enum ArgError {
    /// `--cull`.
    #[error("expected `back` or `none`, got `{text}`")]
    Cull {
        /// The value given.
        text: String,
    },
    /// `--radius` not above 0.
    #[error("the radius must be positive (or `inf`), got {radius}")]
    Radius {
        /// The value read.
        radius: f32,
    },
    /// Not a number where one was expected.
    #[error("expected a number, got `{text}`")]
    Number {
        /// The value given.
        text: String,
    },
    /// `--size` without an `x`.
    #[error("expected WIDTHxHEIGHT, got `{text}`")]
    Size {
        /// The value given.
        text: String,
    },
    /// `--size` with a side that is not a whole number.
    #[error("bad {side} in `{text}`")]
    Side {
        /// `width` or `height`.
        side: &'static str,
        /// The value given.
        text: String,
    },
    /// `--size` with a zero side.
    #[error("sizes must be at least 1×1")]
    Empty,
    /// A number outside what the option allows.
    #[error("expected {what}, got `{text}`")]
    Range {
        /// What the option takes, as the user reads it.
        what: &'static str,
        /// The value given.
        text: String,
    },
}

/// `--cull`: `back` or `none`.
pub fn parse_cull(text: &str) -> Result<pipewright::spec::Cull, ArgError> {
    match text {
        "back" => Ok(pipewright::spec::Cull::Back),
        "none" => Ok(pipewright::spec::Cull::None),
        _ => Err(ArgError::Cull { text: text.to_owned() }),
    }
}

/// `--radius`: above 0 (`inf` allowed).
pub fn parse_radius(text: &str) -> Result<f32, ArgError> {
    match text.trim().parse::<f32>() {
        Ok(radius) if radius > 0.0 => Ok(radius),
        Ok(radius) => Err(ArgError::Radius { radius }),
        Err(_) => Err(ArgError::Number { text: text.to_owned() }),
    }
}

/// `--size`: WIDTHxHEIGHT, each at least 1.
pub fn parse_size(text: &str) -> Result<(u32, u32), ArgError> {
    let (w, h) = text.split_once(['x', 'X', '×']).ok_or_else(|| ArgError::Size { text: text.to_owned() })?;
    let side =
        |value: &str, side| value.trim().parse::<u32>().map_err(|_| ArgError::Side { side, text: text.to_owned() });
    let (w, h) = (side(w, "width")?, side(h, "height")?);
    if w == 0 || h == 0 {
        return Err(ArgError::Empty);
    }
    Ok((w, h))
}

/// A number that `accept`s, else [`ArgError::Range`] saying `what` is expected.
fn parse_bounded<T: std::str::FromStr>(
    text: &str,
    what: &'static str,
    accept: impl Fn(&T) -> bool,
) -> Result<T, ArgError> {
    match text.trim().parse::<T>() {
        Ok(value) if accept(&value) => Ok(value),
        _ => Err(ArgError::Range { what, text: text.to_owned() }),
    }
}

/// `--time`: finite seconds, not negative.
pub fn parse_seconds(text: &str) -> Result<f32, ArgError> {
    parse_bounded(text, "seconds (a finite number ≥ 0)", |t: &f32| t.is_finite() && *t >= 0.0)
}

/// `--fps`: a finite rate above 0.
pub fn parse_fps(text: &str) -> Result<f32, ArgError> {
    parse_bounded(text, "frames per second (a finite number > 0)", |fps: &f32| fps.is_finite() && *fps > 0.0)
}

/// `--budget-ms`: a finite number of milliseconds above 0.
pub fn parse_budget(text: &str) -> Result<f64, ArgError> {
    parse_bounded(text, "milliseconds (a finite number > 0)", |ms: &f64| ms.is_finite() && *ms > 0.0)
}

/// Prints `error`: a user-file problem as its rendered diagnostics, anything else as `error: …`.
pub fn report(error: &Error) {
    match error {
        Error::File(report) => report.eprint(),
        other => eprintln!("error: {other}"),
    }
}

/// Prints mesh warnings (dropped faces, unusable material colours...) to stderr, `warning: file:line: message`.
pub fn print_mesh_warnings(warnings: &[pipewright::mesh::MeshWarning]) {
    for warning in warnings {
        eprintln!("warning: {warning}");
    }
}

/// [`pipewright::fsio::check_output`] as a CLI error.
pub fn check_output(path: &Path, kind: pipewright::fsio::OutputKind, inputs: &[PathBuf]) -> Result<(), Error> {
    Ok(pipewright::fsio::check_output(path, kind, inputs)?)
}

/// Every `pipelines/*.ron`, sorted (`profile` with no file named).
pub fn all_pipelines() -> Result<Vec<PathBuf>, Error> {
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

/// Writes a whole file atomically (a temporary file beside it, renamed into place).
pub fn write_file(path: &Path, bytes: &[u8]) -> Result<(), Error> {
    Ok(pipewright::fsio::write_atomic(path, bytes)?)
}

/// Writes a reference's file (`.bin`, `.exr`, `.npy`) and its PNG preview (AO as grey; sky is 1, white).
pub fn save_reference(image: &pipewright::reference::ReferenceImage, path: &Path) -> Result<PathBuf, Error> {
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

/// The limits `check` and `plan` compile against: the device's when an adapter opens, else the WebGPU defaults
/// (messages say which).
pub fn check_limits() -> pipewright::limits::DeviceLimits {
    match Gpu::new() {
        Ok(gpu) => pipewright::device_limits(&gpu),
        Err(_) => pipewright::limits::DeviceLimits::webgpu_default(),
    }
}
