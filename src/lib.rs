//! pipewright runs shader pipelines described as data: a RON file names textures, uniforms, a scene and a chain of
//! passes; WGSL shaders bind to them by name. The data flows one way:
//!
//! [`spec`] (RON → typed values with spans) → [`shader`] (naga parse, validate, reflect) → [`graph`] (checked
//! [`graph::Plan`], no GPU) → [`gpu`] (the GPU executor) → front ends (CLI, tests).
//!
//! The library entry points are [`load`], [`Pipeline::compile`] and [`Renderer`]. Embedding it headless (the whole
//! of `examples/headless.rs`):
//!
//! ```no_run
//! use pipewright::{CompileOptions, Error, Gpu, Renderer, output};
//!
//! fn main() -> Result<(), Error> {
//!     let gpu = Gpu::new()?;
//!     let pipeline = pipewright::load("pipelines/ssao_toon.ron".as_ref())?;
//!     let plan = pipeline.compile(&CompileOptions::new(320, 180).retaining(["ao"]))?.plan;
//!     let mut renderer = Renderer::new(&gpu, &pipeline, plan)?;
//!     renderer.render(&gpu, 1, false)?;
//!     let ao = renderer.read_texture(&gpu, "ao")?;
//!     output::save_png(&ao, output::auto_mapping(&ao), "target/headless-ao.png".as_ref())?;
//!     Ok(())
//! }
//! ```
//!
//! `examples/sweep.rs` renders one file at several values of a uniform.

#![warn(missing_docs)]

#[cfg(feature = "bench")]
pub mod bench;
pub mod check;
pub mod diag;
pub mod fsio;
pub mod gpu;
pub mod graph;
#[cfg(feature = "hard-cases")]
pub mod hard_cases;
pub mod limits;
#[cfg(feature = "live")]
pub mod live;

pub mod mesh;
pub mod output;
pub mod probe;
pub mod process;
pub mod readout;
#[cfg(feature = "reference")]
pub mod reference;
pub mod request;
pub mod scaffold;
pub mod scene;
pub mod shader;
pub mod spec;
pub mod texture_data;

use std::path::Path;

pub use diag::Report;
pub use gpu::Gpu;
use gpu::{Executor, FrameStats, FrameTimings, GpuError};
pub use graph::CompileOptions;
use graph::{Compiled, Plan, ShaderCache};
use mesh::AttributeNeeds;
pub use texture_data::{BufferData, TextureData};

/// Any failure of the library: a user-file problem (rendered with file, line and column) or a GPU one.
#[derive(Debug, thiserror::Error)]
pub enum Error {
    /// A problem in a pipeline, scene, shader or mesh file.
    #[error("{0}")]
    File(#[from] Report),
    /// The GPU could not do what the plan asked.
    #[error("{0}")]
    Gpu(#[from] GpuError),
    /// A bad command-line value (`--set`, `--size`, `--ao`, `--sweep`...).
    #[error("{0}")]
    Usage(String),
    /// A `--set` value (or a sweep's setting of a uniform) the uniform refuses.
    #[error(transparent)]
    Uniform(#[from] spec::overrides::UniformError),
    /// A `--sweep`/`--vary` that does not parse, or a point's settings that do not apply.
    #[cfg(feature = "bench")]
    #[error(transparent)]
    Sweep(#[from] bench::sweep::SweepError),
    /// Two images of different sizes were compared (AO against its reference, FLIP).
    #[cfg(feature = "bench")]
    #[error(transparent)]
    Metric(#[from] bench::metrics::MetricError),
    /// What a bench, figure or tune refuses (no texture of the name asked, no scene, nothing to tune...).
    #[cfg(feature = "bench")]
    #[error(transparent)]
    Bench(#[from] bench::BenchError),
    /// `pipewright new` / the built-in pipeline: no directory to write into.
    #[error(transparent)]
    Scaffold(#[from] scaffold::ScaffoldError),
    /// Timings taken under different conditions (adapter, driver, uniform binding, build) were to be compared.
    #[error(transparent)]
    MixedTimings(#[from] gpu::MixedConditions),
    /// The OS refused to read, write or list a path.
    #[error("cannot {action} {}: {source}", path.display())]
    Io {
        /// What was being done, as the user reads it (`read`, `write`, `list`).
        action: &'static str,
        /// The path.
        path: std::path::PathBuf,
        /// The OS error.
        source: std::io::Error,
    },
    /// A user file could not be read within its bounds ([`fsio::read_text`]).
    #[error(transparent)]
    Read(#[from] fsio::TextError),
    /// An output is not allowed where it was asked for, or could not be written ([`fsio::check_output`]).
    #[error(transparent)]
    Write(#[from] fsio::WriteError),
    /// `bench.csv` could not be made or written.
    #[cfg(feature = "bench")]
    #[error(transparent)]
    BenchCsv(#[from] bench::report::CsvError),
    /// The hard-case suite could not run (not a failed check).
    #[cfg(feature = "hard-cases")]
    #[error(transparent)]
    HardCase(#[from] hard_cases::HardCaseError),
    /// A montage could not be laid out, drawn or written.
    #[error(transparent)]
    Montage(#[from] output::montage::MontageError),
    /// An image or float file could not be read, encoded or written.
    #[error(transparent)]
    Output(#[from] output::OutputError),
    /// The reference tracer refused a scene (more triangles than its memory bound allows).
    #[cfg(feature = "reference")]
    #[error(transparent)]
    Reference(#[from] reference::ReferenceError),
    /// A texture or buffer asked for by name is not in the compiled plan.
    #[error("no {what} `{name}` in the plan")]
    NotInPlan {
        /// `texture` or `buffer`.
        what: &'static str,
        /// The name asked for.
        name: String,
    },
    /// The window system refused (live mode): no display, no window, the event loop, the file watcher.
    #[error("{what}: {reason}")]
    Window {
        /// What failed, as the user reads it.
        what: &'static str,
        /// The window system's reason.
        reason: String,
    },
    /// A live-mode script (`--script`): a line that does not parse, or a step that failed.
    #[error("{}{reason}", script_place(file.as_deref(), *line))]
    Script {
        /// The script file, when the error is about its text.
        file: Option<std::path::PathBuf>,
        /// The 1-based line, when the error is about one.
        line: Option<usize>,
        /// What went wrong.
        reason: String,
    },
}

/// The start of a script error: `FILE: script line N: `, `script line N: ` or `script: `.
fn script_place(file: Option<&Path>, line: Option<usize>) -> String {
    let file = file.map(|f| format!("{}: ", f.display())).unwrap_or_default();
    match line {
        Some(line) => format!("{file}script line {line}: "),
        None if file.is_empty() => "script: ".to_owned(),
        None => file,
    }
}

/// A pipeline file loaded with its scene; compile it for a size.
#[derive(Clone, Debug)]
pub struct Pipeline {
    /// The files as loaded.
    pub loaded: spec::LoadedPipeline,
}

/// Loads a pipeline file (and its scene file). Shaders are read when compiling.
pub fn load(path: &Path) -> Result<Pipeline, Error> {
    Ok(Pipeline { loaded: spec::load_pipeline(path)? })
}

impl Pipeline {
    /// Replaces the pipeline's scene with the scene file at `path` (`--scene`), as if the pipeline named it. A
    /// pipeline that draws no scene ignores it.
    pub fn replace_scene(&mut self, path: &Path) -> Result<(), Error> {
        self.loaded.scene = Some(spec::load_scene_file(&self.loaded.sources, path, None)?);
        Ok(())
    }

    /// Overrides a uniform value (`--set name=value`).
    pub fn set_uniform(&mut self, name: &str, value: &str) -> Result<(), Error> {
        Ok(spec::overrides::set_uniform(&mut self.loaded.doc.value, name, value)?)
    }

    /// Checks the file against its shaders and plans it.
    pub fn compile(&self, options: &CompileOptions) -> Result<Compiled, Error> {
        Ok(graph::compile(&self.loaded, options)?)
    }

    /// [`Pipeline::compile`] reusing parsed shaders.
    pub fn compile_with_cache(&self, options: &CompileOptions, cache: &mut ShaderCache) -> Result<Compiled, Error> {
        Ok(graph::compile_with_cache(&self.loaded, options, cache)?)
    }

    /// Loads the scene with only the attributes `plan`'s scene passes read; `None` when no pass draws it.
    pub fn load_scene(&self, plan: &Plan) -> Result<Option<scene::Scene>, Error> {
        self.load_scene_within(plan, None)
    }

    /// [`Pipeline::load_scene`], checking each mesh's GPU buffers against `limits` when given.
    pub fn load_scene_within(
        &self,
        plan: &Plan,
        limits: Option<&limits::DeviceLimits>,
    ) -> Result<Option<scene::Scene>, Error> {
        if !plan.draws_scene {
            return Ok(None);
        }
        let Some(source) = &self.loaded.scene else { return Ok(None) };
        let needs = AttributeNeeds {
            normals: plan.attributes.contains(&graph::Attribute::Normal),
            uvs: plan.attributes.contains(&graph::Attribute::Uv),
        };
        Ok(Some(scene::build_scene_within(source, needs, &self.loaded.sources, limits)?))
    }
}

/// The limits of `gpu`'s device, to compile and load against ([`graph::CompileOptions::limits`]).
pub fn device_limits(gpu: &Gpu) -> limits::DeviceLimits {
    gpu.device_limits()
}

/// A compiled pipeline running on a device.
pub struct Renderer {
    /// The executor.
    pub executor: Executor,
    /// Non-fatal notes from loading the scene's meshes (dropped faces, unusable material colours...).
    pub scene_warnings: Vec<mesh::MeshWarning>,
    /// Seconds the `time` built-in advances after each frame [`Renderer::render`] runs (0: time stands still; a
    /// headless `render --fps N` sets 1/N, so an animation renders deterministically).
    pub frame_seconds: f32,
}

impl Renderer {
    /// Builds the GPU side of `plan`, loading the scene it needs (meshes checked against the device's limits).
    pub fn new(gpu: &Gpu, pipeline: &Pipeline, plan: Plan) -> Result<Self, Error> {
        let scene = pipeline.load_scene_within(&plan, Some(&device_limits(gpu)))?;
        let scene_warnings = scene.as_ref().map(|s| s.warnings.clone()).unwrap_or_default();
        Ok(Self { executor: Executor::new(gpu, plan, scene)?, scene_warnings, frame_seconds: 0.0 })
    }

    /// Renders `frames` frames (at least one). When `timed`, returns the per-pass median over the frames after the
    /// first (the first pays for shader compilation and first-touch allocation; with one frame, that frame).
    pub fn render(&mut self, gpu: &Gpu, frames: u32, timed: bool) -> Result<Option<FrameTimings>, Error> {
        let mut timings = Vec::new();
        for frame in 0..frames.max(1) {
            if frame > 0 {
                self.executor.time += self.frame_seconds;
            }
            self.executor.time_delta = self.frame_seconds;
            if let Some(t) = self.executor.render(gpu, timed)? {
                timings.push(t);
            }
        }
        let steady = if timings.len() > 1 { &timings[1..] } else { &timings[..] };
        Ok(FrameTimings::median(steady))
    }

    /// Reads the output back.
    pub fn read_output(&self, gpu: &Gpu) -> Result<TextureData, Error> {
        Ok(self.executor.read_output(gpu)?)
    }

    /// Reads back the final version of the file's texture `name` (render a frame first). A texture whose memory a
    /// later one reused is an error: retain it when compiling ([`CompileOptions::retaining`]).
    pub fn read_texture(&self, gpu: &Gpu, name: &str) -> Result<TextureData, Error> {
        let id = self.executor.plan().texture_by_name(name);
        let id = id.ok_or_else(|| Error::NotInPlan { what: "texture", name: name.to_owned() })?;
        Ok(self.executor.read(gpu, id)?)
    }

    /// Reads back the file's storage buffer `name` as the last frame left it, with its element type.
    pub fn read_buffer(&self, gpu: &Gpu, name: &str) -> Result<BufferData, Error> {
        let position = self.executor.plan().buffers.iter().position(|b| b.name == name);
        let id = position.ok_or_else(|| Error::NotInPlan { what: "buffer", name: name.to_owned() })?;
        Ok(self.executor.read_buffer_data(gpu, graph::BufferId(id))?)
    }

    /// The scene the plan draws, if it draws one.
    pub fn scene(&self) -> Option<&scene::Scene> {
        self.executor.scene()
    }

    /// Frames rendered and uniform writes since the renderer was built.
    pub fn stats(&self) -> FrameStats {
        self.executor.stats()
    }
}

/// Loads, compiles and renders `path` at `size` headless, returning the output texture (one-shot convenience for
/// tests and scripts).
pub fn render_file(gpu: &Gpu, path: &Path, size: (u32, u32), sets: &[(&str, &str)]) -> Result<TextureData, Error> {
    let mut pipeline = load(path)?;
    for (name, value) in sets {
        pipeline.set_uniform(name, value)?;
    }
    let compiled = pipeline.compile(&CompileOptions::new(size.0, size.1))?;
    let mut renderer = Renderer::new(gpu, &pipeline, compiled.plan)?;
    renderer.render(gpu, 1, false)?;
    renderer.read_output(gpu)
}
