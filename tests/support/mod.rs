//! Shared helpers of the GPU test targets: one device per test binary, rendering a pipeline file at a size with
//! uniform overrides and an optional intermediate texture, FLIP and RMSE comparison against goldens, the lossless
//! float-buffer file format, and temporary edited copies of pipeline files.
//!
//! Use it from a test target with a plain `mod support;`.

#![allow(dead_code)]

use std::path::{Path, PathBuf};
use std::sync::{Mutex, MutexGuard, OnceLock, PoisonError};

use pipewright::gpu::{Gpu, TextureData};
use pipewright::graph::CompileOptions;
pub use pipewright::output::FloatBuffer;
use pipewright::{Pipeline, Renderer};

/// wgpu-hal's counters and the process's resident memory are per device and per process, and a test binary shares
/// one device: tests that read them hold this while they run, so they run one at a time.
static COUNTERS: Mutex<()> = Mutex::new(());

/// Holds the test binary's device and process for one test (see [`COUNTERS`]).
pub fn exclusive() -> MutexGuard<'static, ()> {
    COUNTERS.lock().unwrap_or_else(PoisonError::into_inner)
}

/// The crate root (where `pipelines/`, `shaders/` and `tests/` are).
pub fn root() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
}

/// `pipelines/` under the crate root.
pub fn pipelines_dir() -> PathBuf {
    root().join("pipelines")
}

/// `tests/snapshots/`: goldens (`<name>.png`, `<name>.<texture>.bin`) and per-pipeline configs (`<name>.ron`).
pub fn snapshots_dir() -> PathBuf {
    root().join("tests").join("snapshots")
}

/// `target/snapshots/`: what a failing comparison leaves behind (actual and difference images).
pub fn artifacts_dir() -> PathBuf {
    // CARGO_TARGET_TMPDIR is `<target>/tmp`, so this honours CARGO_TARGET_DIR.
    let tmp = Path::new(env!("CARGO_TARGET_TMPDIR"));
    tmp.parent().unwrap_or(tmp).join("snapshots")
}

/// Scratch space for temporary pipeline copies (`<target>/tmp`).
pub fn scratch_dir() -> PathBuf {
    PathBuf::from(env!("CARGO_TARGET_TMPDIR"))
}

/// Every `pipelines/*.ron`, sorted by file name.
pub fn pipeline_files() -> Vec<PathBuf> {
    let mut files: Vec<PathBuf> = std::fs::read_dir(pipelines_dir())
        .expect("read pipelines/")
        .map(|entry| entry.expect("read pipelines/ entry").path())
        .filter(|p| p.extension().is_some_and(|e| e == "ron"))
        .filter(|p| !p.file_name().is_some_and(|n| n.to_string_lossy().starts_with('.')))
        .collect();
    files.sort();
    files
}

/// The file stem of `path` (`pipelines/ssao_toon.ron` → `ssao_toon`).
pub fn stem(path: &Path) -> String {
    path.file_stem().expect("file stem").to_string_lossy().into_owned()
}

/// The command that rewrites the goldens.
pub const BLESS_COMMAND: &str =
    "PIPEWRIGHT_BLESS=1 WGPU_BACKEND=vulkan WGPU_ADAPTER_NAME=llvmpipe cargo test --test snapshots";

/// Whether this run rewrites goldens (`PIPEWRIGHT_BLESS=1`). Nothing else ever writes under `tests/snapshots/`.
pub fn blessing() -> bool {
    std::env::var("PIPEWRIGHT_BLESS").is_ok_and(|v| v == "1")
}

/// The one device of this test binary. A missing adapter fails the calling test with the library's install hint;
/// it never skips.
pub fn gpu() -> &'static Gpu {
    static GPU: OnceLock<Result<Gpu, String>> = OnceLock::new();
    match GPU.get_or_init(|| Gpu::new().map_err(|e| e.to_string())) {
        Ok(gpu) => gpu,
        Err(message) => panic!("cannot open a GPU device for the tests: {message}"),
    }
}

/// The variable that compares images on any adapter (`PIPEWRIGHT_ANY_ADAPTER=1`), to see how far another driver is
/// from lavapipe's goldens; expect failures, the thresholds are lavapipe's.
pub const ANY_ADAPTER_VAR: &str = "PIPEWRIGHT_ANY_ADAPTER";

/// `None` on lavapipe (the adapter the goldens were made on), otherwise why the image comparisons are not made and
/// how to run them. [`ANY_ADAPTER_VAR`]`=1` compares anyway.
pub fn lavapipe_pin(gpu: &Gpu) -> Option<String> {
    if gpu.info.name.contains("llvmpipe") || std::env::var(ANY_ADAPTER_VAR).is_ok_and(|v| v == "1") {
        return None;
    }
    Some(format!(
        "the image snapshots pin lavapipe (their goldens and FLIP thresholds are lavapipe's, see tests/support), and \
         this run got {}. Run them on lavapipe: `sudo apt-get install mesa-vulkan-drivers`, then \
         `WGPU_BACKEND=vulkan WGPU_ADAPTER_NAME=llvmpipe cargo test --test snapshots` (or set {ANY_ADAPTER_VAR}=1 to \
         compare against this adapter anyway)",
        gpu.describe()
    ))
}

/// What to render: a file, uniform overrides, and which texture to read (`None`: the file's output).
#[derive(Clone, Debug, Default)]
pub struct Job<'a> {
    /// Uniform overrides, as `--set` takes them.
    pub sets: Vec<(&'a str, &'a str)>,
    /// `NAME` (final version of a texture) or `NAME@PASS` (as it is right after pass PASS).
    pub texture: Option<&'a str>,
}

/// Loads, compiles and renders `path` at `size` (one frame, time 0), returning the texture the job names.
pub fn render(gpu: &Gpu, path: &Path, size: (u32, u32), job: &Job<'_>) -> Result<TextureData, String> {
    let mut pipeline: Pipeline = pipewright::load(path).map_err(|e| e.to_string())?;
    for (name, value) in &job.sets {
        pipeline.set_uniform(name, value).map_err(|e| e.to_string())?;
    }
    let mut options = CompileOptions::new(size.0, size.1);
    if let Some(texture) = job.texture {
        options = options.showing(texture);
    }
    let compiled = pipeline.compile(&options).map_err(|e| e.to_string())?;
    let mut renderer = Renderer::new(gpu, &pipeline, compiled.plan).map_err(|e| e.to_string())?;
    renderer.render(gpu, 1, false).map_err(|e| e.to_string())?;
    renderer.read_output(gpu).map_err(|e| e.to_string())
}

pub use pipewright::output::Rgb8;

// ---------------------------------------------------------------------------------------------------------------
// FLIP comparison of output images

/// Mean FLIP error allowed between a golden and a render.
///
/// Where it comes from (all measured at 256×144 on lavapipe, Mesa 22.3.6 / LLVM 15; no real GPU was available):
/// - Noise: lavapipe is deterministic. Two renders of a pipeline in one process are bit-identical
///   (`renders_are_bit_identical`), and golden vs. render on the blessing machine gives mean 0, p99 0.
/// - Wholesale rounding drift, modelled as ±1 LSB on every channel of every pixel of `ssao_toon`: mean 0.018,
///   p99 0.039 (`thresholds_separate_rounding_from_real_changes` in `tests/snapshots.rs`).
/// - Changes that must fail: the blur disabled or swapped after lighting, 222 px: mean 0.008, p99 0.22;
///   `toon_bands` 4 → 3: mean 0.054; a one-pixel outline band (~250 px at error ~0.5) is ≈ 0.003.
/// - Changes below what an image check can see: `outline_normal_threshold` 0.8 → 0.78 (2 px, mean 0.00005),
///   `ssao_radius` 0.5 → 0.55 (14 px after toon quantisation, mean 0.0009); the AO float snapshots catch the latter.
///
/// With zero noise the margin only has to absorb a handful of pixels flipping at a silhouette or band boundary on
/// another lavapipe build, while a one-pixel band across the image must fail: 0.002. That is ten times stricter
/// than the wgpu project's cross-driver 0.02–0.05, on purpose: the goldens are lavapipe's, and a Mesa/LLVM upgrade
/// that shifts every pixel by 1 LSB (mean 0.018) is a reason to look and re-bless, not to pass silently.
pub const FLIP_MEAN_MAX: f32 = 0.002;

/// The FLIP percentile checked as well as the mean (p99: 1 % of the pixels may be worse than [`FLIP_P99_MAX`]).
pub const FLIP_PERCENTILE: f32 = 0.99;

/// Largest FLIP error allowed at [`FLIP_PERCENTILE`].
///
/// Catches changes spread over more than 1 % of the image (369 px at 256×144) that the mean may not: noise is 0 and
/// ±1 LSB everywhere is 0.039 (see [`FLIP_MEAN_MAX`]), so 0.05 tolerates LSB-level rounding while any visible
/// change on more than 1 % of the pixels (the disabled blur: 0.22; three toon bands: 0.48) fails. The wgpu project
/// allows p99 ≈ 0.36 across drivers; ours is tighter because only lavapipe made the goldens.
pub const FLIP_P99_MAX: f32 = 0.05;

/// The figures of one FLIP comparison.
pub struct FlipResult {
    /// Mean error, 0..1.
    pub mean: f32,
    /// Error at [`FLIP_PERCENTILE`].
    pub p99: f32,
    /// Largest error.
    pub max: f32,
    /// Pixels whose RGB bytes differ at all.
    pub differing: usize,
    /// Pixels in the image.
    pub total: usize,
    /// The per-pixel error map.
    pub error_map: nv_flip::FlipImageFloat,
}

impl FlipResult {
    /// Whether both figures are within the thresholds.
    pub fn passes(&self) -> bool {
        self.mean <= FLIP_MEAN_MAX && self.p99 <= FLIP_P99_MAX
    }

    /// The figures against the thresholds, one line.
    pub fn figures(&self) -> String {
        format!(
            "FLIP mean {:.5} (max {FLIP_MEAN_MAX}), p{:.0} {:.5} (max {FLIP_P99_MAX}), max {:.4}; {} of {} px differ",
            self.mean,
            FLIP_PERCENTILE * 100.0,
            self.p99,
            self.max,
            self.differing,
            self.total
        )
    }

    /// The error map through FLIP's magma colour map (black: no error, yellow-white: 1).
    pub fn difference_image(&self) -> Rgb8 {
        let lut = nv_flip::magma_lut();
        let mapped = self.error_map.apply_color_lut(&lut);
        Rgb8 { width: mapped.width(), height: mapped.height(), pixels: mapped.to_vec() }
    }
}

/// FLIP of `actual` against `reference` (same size; check first), through the library's `flip_rgb8`.
pub fn flip(reference: &Rgb8, actual: &Rgb8) -> FlipResult {
    assert_eq!((reference.width, reference.height), (actual.width, actual.height), "FLIP needs equal sizes");
    assert_eq!(FLIP_PERCENTILE, 0.99, "flip_rgb8 reports the 99th percentile");
    let (stats, error_map) =
        pipewright::bench::metrics::flip_rgb8(&reference.pixels, &actual.pixels, reference.width, reference.height)
            .expect("equal sizes");
    let differing = reference.pixels.chunks_exact(3).zip(actual.pixels.chunks_exact(3)).filter(|(a, b)| a != b).count();
    FlipResult {
        mean: stats.mean,
        p99: stats.p99,
        max: stats.max,
        differing,
        total: (reference.width * reference.height) as usize,
        error_map,
    }
}

/// Outcome of checking one image against its golden.
pub enum ImageCheck {
    /// Within the thresholds.
    Pass(FlipResult),
    /// Outside them, or a different size; the message says which, with the figures.
    Fail(String),
}

/// Compares `actual` with the golden PNG at `golden` (which must exist).
pub fn check_image(golden: &Path, actual: &Rgb8) -> Result<ImageCheck, String> {
    let reference = Rgb8::load(golden).map_err(|e| e.to_string())?;
    if (reference.width, reference.height) != (actual.width, actual.height) {
        return Ok(ImageCheck::Fail(format!(
            "size changed: golden {} is {}×{}, the render is {}×{}",
            golden.display(),
            reference.width,
            reference.height,
            actual.width,
            actual.height
        )));
    }
    let result = flip(&reference, actual);
    if result.passes() { Ok(ImageCheck::Pass(result)) } else { Ok(ImageCheck::Fail(result.figures())) }
}

// ---------------------------------------------------------------------------------------------------------------
// Float buffers (intermediate textures)

/// Root-mean-square error allowed between a golden float buffer and a render, over the texture's own channels.
///
/// Lavapipe vs. lavapipe: exactly 0 (deterministic, and the buffers are stored losslessly). The margin is for other
/// lavapipe builds: one f16 ULP near 1.0 is 4.9e-4, so even every texel one ULP off stays under 1e-3, while small
/// real changes of an AO stage measure far above it (`thresholds_separate_rounding_from_real_changes`): `ssao_radius` 0.5 → 0.55 gives
/// RMSE 2.2e-2 on the raw AO and 4.2e-3 on the blurred AO, `ssao_bias` 0.01 → 0.02 gives 1.3e-2 and 3.6e-3.
pub const FLOAT_RMSE_MAX: f64 = 1e-3;

/// Test-side views of a [`FloatBuffer`] (the format lives in the library: `pipewright::output::FloatBuffer`).
pub trait FloatBufferImages {
    /// A viewable grey/RGB picture of read-back data (range mapped by min..max when outside [0, 1]).
    fn preview(data: &TextureData) -> Rgb8 {
        Rgb8::from_texture(data)
    }

    /// |golden − actual| per texel (largest channel), scaled so the largest difference is white.
    fn difference_image(&self, other: &Self) -> Rgb8;
}

impl FloatBufferImages for FloatBuffer {
    /// |golden − actual| per texel (largest channel), scaled so the largest difference is white.
    fn difference_image(&self, other: &Self) -> Rgb8 {
        let c = self.channels as usize;
        let diffs: Vec<f32> = self
            .values
            .chunks_exact(c)
            .zip(other.values.chunks_exact(c))
            .map(|(a, b)| a.iter().zip(b).map(|(x, y)| (x - y).abs()).fold(0.0, f32::max))
            .collect();
        let peak = diffs.iter().copied().filter(|d| d.is_finite()).fold(0.0, f32::max).max(1e-12);
        let pixels = diffs
            .iter()
            .flat_map(|d| {
                if d.is_finite() {
                    let v = (d / peak * 255.0).round() as u8;
                    [v, v, v]
                } else {
                    [255, 0, 255]
                }
            })
            .collect();
        Rgb8 { width: self.width, height: self.height, pixels }
    }
}

// ---------------------------------------------------------------------------------------------------------------
// Temporary edited copies of pipeline files

/// A pipeline file written under `<target>/tmp`, deleted on drop. Relative paths starting `../` are rewritten to
/// absolute ones against the original's directory, so `../shaders/...` and `../assets/...` still resolve.
pub struct TempPipeline {
    /// The copy.
    pub path: PathBuf,
}

impl TempPipeline {
    /// Writes `text` (the edited content of `original`) as a temporary copy.
    pub fn new(original: &Path, label: &str, text: &str) -> Self {
        let dir = original.parent().expect("pipeline directory");
        let dir = std::fs::canonicalize(dir).expect("canonical pipeline directory");
        let absolute = format!("\"{}/../", dir.display().to_string().replace('\\', "/"));
        let text = text.replace("\"../", &absolute);
        let path = scratch_dir().join(format!("{}-{label}-{}.ron", stem(original), std::process::id()));
        std::fs::create_dir_all(scratch_dir()).expect("create scratch dir");
        std::fs::write(&path, text).expect("write temporary pipeline");
        Self { path }
    }
}

impl Drop for TempPipeline {
    fn drop(&mut self) {
        let _ = std::fs::remove_file(&self.path);
    }
}

/// The byte range of pass `name` in `path`'s text (from the loader's span tree).
pub fn pass_range(path: &Path, name: &str) -> std::ops::Range<usize> {
    let pipeline = pipewright::load(path).unwrap_or_else(|e| panic!("{e}"));
    let doc = &pipeline.loaded.doc;
    let index = doc
        .value
        .passes
        .iter()
        .position(|p| p.common.name == name)
        .unwrap_or_else(|| panic!("{} has no pass `{name}`", path.display()));
    let path = pipewright::spec::SpecPath::root().field("passes").index(index);
    doc.span(&path).range
}

/// Loads and compiles the pipeline file at `path` for an output of `size`; returns the rendered error of the load or
/// the compile (printed), and panics if it compiled.
pub fn compile_error(path: &Path, size: (u32, u32)) -> String {
    let pipeline = match pipewright::load(path) {
        Ok(pipeline) => pipeline,
        Err(error) => return error.to_string(),
    };
    match pipeline.compile(&pipewright::graph::CompileOptions::new(size.0, size.1)) {
        Ok(_) => panic!("expected an error, the pipeline compiled"),
        Err(error) => {
            let text = error.to_string();
            println!("{text}");
            text
        }
    }
}

/// A scratch project: files written into a temporary directory (removed when dropped), with `pipeline.ron` as its
/// pipeline file. A test target wraps it in a `Fixture` of its own (the shaders it writes, what it renders) and
/// derefs to it for `write` and `path`.
pub struct Project {
    dir: tempfile::TempDir,
}

impl Project {
    /// `files` (name, text) written into a new temporary directory.
    pub fn new(files: &[(&str, &str)]) -> Self {
        let project = Self { dir: tempfile::tempdir().expect("temp dir") };
        for (name, text) in files {
            project.write(name, text);
        }
        project
    }

    /// Writes `name` (creating its folders) and returns its path.
    pub fn write(&self, name: &str, text: &str) -> PathBuf {
        let path = self.dir.path().join(name);
        if let Some(parent) = path.parent() {
            std::fs::create_dir_all(parent).expect("create the fixture's folders");
        }
        std::fs::write(&path, text).expect("write fixture");
        path
    }

    /// The folder.
    pub fn dir(&self) -> &Path {
        self.dir.path()
    }

    /// `pipeline.ron` in it.
    pub fn path(&self) -> PathBuf {
        self.dir.path().join("pipeline.ron")
    }
}

/// The channels of an EXR file by name, as the `exr` crate reads them.
pub fn read_exr(path: &Path) -> Vec<(String, exr::prelude::FlatSamples)> {
    use exr::prelude::*;
    let image = read()
        .no_deep_data()
        .largest_resolution_level()
        .all_channels()
        .first_valid_layer()
        .all_attributes()
        .from_file(path)
        .unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    let size = image.layer_data.size;
    image
        .layer_data
        .channel_data
        .list
        .into_iter()
        .map(|c| {
            assert_eq!(c.sample_data.len(), size.0 * size.1, "{}: a full channel", path.display());
            (c.name.to_string(), c.sample_data)
        })
        .collect()
}
