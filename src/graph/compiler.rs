//! The compiler's shared state and rules, under every stage: the constants, the options, [`Compiler`] (the file,
//! the options, the errors and warnings so far) with its error helpers, the default samplers, and the shader lookup.
//! Each stage (`resolve`, `limits`, `check`, `cull`, `schedule`, `assemble`) uses this file; none uses another
//! stage's caller, and `compile` runs them in a line.

use std::path::PathBuf;
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};

use super::cache::ShaderCache;
use super::error::{GraphError, Warning};
use crate::diag::{self, Span};
use crate::limits::DeviceLimits;
use crate::shader::{self, Shader, ValueType};
use crate::spec::{AddressMode, Filter, LoadedPipeline, SamplerSpec, SpecPath, UniformSpec};

/// Largest texture side the compiler accepts, in pixels (the WebGPU default limit for 2D textures is 8192; desktop
/// adapters, lavapipe included, allow 16384). The executor also checks the device's own limit.
pub const MAX_TEXTURE_SIDE: u32 = 16384;
/// Most iterations a pass may repeat.
pub const MAX_REPEAT: u32 = 1024;
/// Most GPU texture memory a plan may need, in bytes (4 GiB).
pub const MAX_PLAN_BYTES: u64 = 4 << 30;

/// Names of the samplers every pipeline has, with their settings.
pub fn default_samplers() -> Vec<(String, SamplerSpec)> {
    [
        ("linear_clamp", Filter::Linear, AddressMode::ClampToEdge),
        ("nearest_clamp", Filter::Nearest, AddressMode::ClampToEdge),
        ("linear_repeat", Filter::Linear, AddressMode::Repeat),
        ("nearest_repeat", Filter::Nearest, AddressMode::Repeat),
    ]
    .into_iter()
    .map(|(name, filter, address)| (name.to_owned(), SamplerSpec { filter, address, compare: None }))
    .collect()
}

/// What to compile for.
#[derive(Clone, Debug)]
pub struct CompileOptions {
    /// Output size in pixels.
    pub output_size: (u32, u32),
    /// Show this texture instead of the file's `output` (e.g. `--texture normals`).
    pub output: Option<String>,
    /// Stop after this pass: the texture is taken as it is right after it (e.g. raw AO before the blur).
    pub stop_after: Option<String>,
    /// The mip level of the shown texture that is read back (0 unless asked, `--texture NAME#LEVEL`).
    pub output_level: u32,
    /// Let GPU textures with disjoint lifetimes share memory (transient aliasing). On by default.
    pub reuse: bool,
    /// Textures the caller reads back after the frame besides the output (bench `--ao`, the live viewer's choice).
    /// Their memory is never shared, so what their last writer left is still there to read; reading any other
    /// texture whose memory was reused is an error ([`super::Plan::readable`]), not another texture's data.
    pub retained: Vec<String>,
    /// The device limits to check against (default: WebGPU's; see `graph::limits`).
    pub limits: DeviceLimits,
    /// Lift the frame's work budget ([`crate::graph::FRAME_WORK_BUDGET`], `--allow-long-frames`). Options
    /// start with the process-wide default ([`crate::graph::set_allow_long_frames`]), false unless set.
    pub allow_long_frames: bool,
}

impl CompileOptions {
    /// Compile at `width`×`height` for the file's own output.
    pub fn new(width: u32, height: u32) -> Self {
        Self {
            output_size: (width, height),
            output: None,
            stop_after: None,
            output_level: 0,
            reuse: true,
            retained: Vec::new(),
            limits: Default::default(),
            allow_long_frames: long_frames_allowed(),
        }
    }

    /// Also retain `textures` (names of the file's textures) for reading back after the frame; see
    /// [`CompileOptions::retained`].
    pub fn retaining<S: Into<String>>(mut self, textures: impl IntoIterator<Item = S>) -> Self {
        self.retained.extend(textures.into_iter().map(Into::into));
        self
    }

    /// Show texture `NAME`, or `NAME@PASS` — the texture as it is right after pass `PASS` (e.g. `ao@ssao`, the
    /// raw AO before the blur), instead of the file's output; `NAME#LEVEL` (also `NAME#LEVEL@PASS`) reads mip level
    /// `LEVEL` of it. A `#` not followed by a number stays part of the name (and is then an unknown texture).
    pub fn showing(mut self, texture: &str) -> Self {
        let (name, after) = match texture.split_once('@') {
            Some((name, pass)) => (name, Some(pass.to_owned())),
            None => (texture, None),
        };
        let name = match name.rsplit_once('#').map(|(n, level)| (n, level.parse::<u32>())) {
            Some((n, Ok(level))) => {
                self.output_level = level;
                n
            }
            _ => name,
        };
        self.output = Some(name.to_owned());
        self.stop_after = after;
        self
    }
}

/// The compiler's state: the file, the options, and what went wrong so far. Each stage is a function of its own
/// file (`resolve`, `limits`, `check`, `cull`, `schedule`, `assemble`); `compile` runs them in order.
pub(super) struct Compiler<'a> {
    pub(super) pipeline: &'a LoadedPipeline,
    pub(super) options: &'a CompileOptions,
    pub(super) errors: Vec<GraphError>,
    pub(super) warnings: Vec<Warning>,
}

impl Compiler<'_> {
    /// The byte range of a value of the pipeline file.
    pub(super) fn span(&self, path: &SpecPath) -> Span {
        self.pipeline.doc.span(path)
    }

    /// Records a [`GraphError::Invalid`].
    pub(super) fn invalid(
        &mut self,
        at: Span,
        message: impl Into<String>,
        label: impl Into<String>,
        help: Option<String>,
    ) {
        self.errors.push(GraphError::Invalid { message: message.into(), at, label: label.into(), help });
    }

    /// Records a [`GraphError::Unknown`]: `name` (a `what`) is none of `candidates`, with the closest one as the
    /// suggestion and `context` pointing at the other side of the file boundary.
    pub(super) fn unknown<'c>(
        &mut self,
        what: &'static str,
        name: &str,
        at: Span,
        candidates: impl IntoIterator<Item = &'c str>,
        context: Option<(Span, String)>,
    ) {
        let suggestion = diag::did_you_mean(name, candidates).map(str::to_owned);
        self.errors.push(GraphError::Unknown { what, name: name.to_owned(), at, suggestion, context });
    }
}

/// The shader at `path` through `cache` (expanded against this compile's sources, parsed once per text).
pub(super) fn cached_shader(
    cache: &mut ShaderCache,
    pipeline: &LoadedPipeline,
    path: PathBuf,
    at: Span,
    stages: shader::PassStages,
) -> Result<Arc<Shader>, shader::ShaderError> {
    cache.load(&pipeline.sources, &path, Some(at), stages)
}

/// The WGSL type a uniform of the file binds to.
pub fn uniform_type(spec: &UniformSpec) -> ValueType {
    match spec {
        UniformSpec::F32 { .. } => ValueType::F32,
        UniformSpec::I32 { .. } => ValueType::I32,
        UniformSpec::U32 { .. } | UniformSpec::Bool { .. } => ValueType::U32,
        UniformSpec::Vec2 { .. } => ValueType::Vec2F,
        UniformSpec::Vec3 { .. } => ValueType::Vec3F,
        UniformSpec::Vec4 { .. } | UniformSpec::Color { .. } => ValueType::Vec4F,
    }
}

/// The default of [`crate::graph::CompileOptions::allow_long_frames`] for options made after it is set (the CLI sets it
/// once for `--allow-long-frames`).
static ALLOW_LONG_FRAMES: AtomicBool = AtomicBool::new(false);

/// Sets the process-wide default of [`crate::graph::CompileOptions::allow_long_frames`].
pub fn set_allow_long_frames(allow: bool) {
    ALLOW_LONG_FRAMES.store(allow, Ordering::Relaxed);
}

/// The process-wide default of [`crate::graph::CompileOptions::allow_long_frames`].
pub fn long_frames_allowed() -> bool {
    ALLOW_LONG_FRAMES.load(Ordering::Relaxed)
}
