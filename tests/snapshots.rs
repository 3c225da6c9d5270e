//! Snapshot tests of every pipeline file (issue 4).
//!
//! - One test per pipeline file, named after it (`snapshot::ssao_toon`; the [`snapshot_tests!`] list, which
//!   `every_pipeline_file_has_a_snapshot_test` keeps equal to `pipelines/*.ron`): it renders the file at [`SIZE`]
//!   with its own scene, camera, seeds and uniforms (one frame, time 0) and compares the output with
//!   `tests/snapshots/<name>.png` by FLIP: mean ≤ [`support::FLIP_MEAN_MAX`] and p99 ≤ [`support::FLIP_P99_MAX`].
//!   `cargo test --test snapshots ssao_toon` runs the tests whose name contains `ssao_toon` (here also
//!   `ssao_toon_improved`); add `-- --exact snapshot::ssao_toon` for that one alone.
//! - Intermediate textures: an optional `tests/snapshots/<name>.ron` ([`SnapshotConfig`]) lists textures to pin as
//!   float buffers, `NAME` (its final version) or `NAME@PASS` (right after pass PASS). Each is rendered at [`SIZE`]
//!   and compared by RMSE (≤ [`support::FLOAT_RMSE_MAX`]) with `tests/snapshots/<name>.<texture>.bin`, stored
//!   losslessly as little-endian f32 with a 20-byte header (see [`support::FloatBuffer`]). A 16-bit PNG was not used
//!   because it would round f16/f32 data.
//! - On failure `target/snapshots/<name>-actual.png` and `<name>-difference.png` (FLIP error map, magma colours) are
//!   written (for intermediates `<name>.<texture>-actual.png|.bin` and `-difference.png`) and their paths printed.
//! - Blessing: `PIPEWRIGHT_BLESS=1 cargo test --test snapshots` rewrites the goldens and prints what it wrote.
//!   A missing golden is a failure that names this command, never a silent write.
//!
//! The goldens are lavapipe's: run with `WGPU_BACKEND=vulkan WGPU_ADAPTER_NAME=llvmpipe`. On any other adapter the
//! image comparisons are not made; `the_image_suite_runs_on_lavapipe` fails once with that message and how to run
//! the suite (see [`support::lavapipe_pin`]). A missing adapter fails.

mod support;

use std::collections::BTreeSet;
use std::path::{Path, PathBuf};
use std::process::Command;

use serde::Deserialize;
use support::{FloatBuffer, FloatBufferImages, ImageCheck, Job, Rgb8};

/// Render size of every snapshot: small enough for lavapipe (the whole suite renders ~20 times), 16:9 like the
/// default output, and large enough that one-pixel outlines and the 4×4 noise pattern of the SSAO are resolved.
const SIZE: (u32, u32) = (256, 144);

/// `tests/snapshots/<name>.ron`: what else to pin for pipeline `<name>`.
#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
struct SnapshotConfig {
    /// Textures to pin as float buffers: `NAME` (final version) or `NAME@PASS` (right after pass PASS).
    #[serde(default)]
    intermediates: Vec<String>,
}

fn config_path(name: &str) -> PathBuf {
    support::snapshots_dir().join(format!("{name}.ron"))
}

fn load_config(name: &str) -> Result<SnapshotConfig, String> {
    let path = config_path(name);
    if !path.exists() {
        return Ok(SnapshotConfig::default());
    }
    let text = std::fs::read_to_string(&path).map_err(|e| format!("cannot read {}: {e}", path.display()))?;
    ron::from_str(&text).map_err(|e| format!("{}: {e}", path.display()))
}

fn golden_png(name: &str) -> PathBuf {
    support::snapshots_dir().join(format!("{name}.png"))
}

fn golden_bin(name: &str, texture: &str) -> PathBuf {
    support::snapshots_dir().join(format!("{name}.{texture}.bin"))
}

fn artifact(file: &str) -> PathBuf {
    support::artifacts_dir().join(file)
}

/// Checks (or blesses) one pipeline's output image; `Err` is the failure text.
fn snapshot_output(path: &Path, name: &str) -> Result<(), String> {
    let gpu = support::gpu();
    let data = support::render(gpu, path, SIZE, &Job::default())?;
    let actual = Rgb8::from_texture(&data);
    let golden = golden_png(name);
    if support::blessing() {
        actual.save(&golden).map_err(|e| e.to_string())?;
        println!("blessed {} ({}×{}, {})", golden.display(), actual.width, actual.height, gpu.describe());
        return Ok(());
    }
    let actual_path = artifact(&format!("{name}-actual.png"));
    if !golden.exists() {
        actual.save(&actual_path).map_err(|e| e.to_string())?;
        return Err(format!(
            "no golden {} (the render is at {}); bless it with `{}`",
            golden.display(),
            actual_path.display(),
            support::BLESS_COMMAND
        ));
    }
    let reference = Rgb8::load(&golden).map_err(|e| e.to_string())?;
    if (reference.width, reference.height) != (actual.width, actual.height) {
        actual.save(&actual_path).map_err(|e| e.to_string())?;
        return Err(format!(
            "golden {} is {}×{}, the render {}×{} (actual: {})",
            golden.display(),
            reference.width,
            reference.height,
            actual.width,
            actual.height,
            actual_path.display()
        ));
    }
    let result = support::flip(&reference, &actual);
    if result.passes() {
        println!("ok {name}: {}", result.figures());
        return Ok(());
    }
    let difference_path = artifact(&format!("{name}-difference.png"));
    actual.save(&actual_path).map_err(|e| e.to_string())?;
    result.difference_image().save(&difference_path).map_err(|e| e.to_string())?;
    Err(format!(
        "{} differs from {}\n    {}\n    actual:     {}\n    difference: {}",
        path.display(),
        golden.display(),
        result.figures(),
        actual_path.display(),
        difference_path.display()
    ))
}

/// Checks (or blesses) one intermediate texture of a pipeline.
fn snapshot_intermediate(path: &Path, name: &str, texture: &str) -> Result<(), String> {
    let gpu = support::gpu();
    let data = support::render(gpu, path, SIZE, &Job { texture: Some(texture), ..Job::default() })?;
    let actual = FloatBuffer::from_texture(&data);
    let golden = golden_bin(name, texture);
    if support::blessing() {
        actual.save(&golden).map_err(|e| e.to_string())?;
        println!(
            "blessed {} ({}×{}×{} f32, {:?}, {})",
            golden.display(),
            actual.width,
            actual.height,
            actual.channels,
            data.format,
            gpu.describe()
        );
        return Ok(());
    }
    let label = format!("{name}.{texture}");
    let actual_png = artifact(&format!("{label}-actual.png"));
    let actual_bin = artifact(&format!("{label}-actual.bin"));
    let save_actual = || -> Result<(), String> {
        actual.save(&actual_bin).map_err(|e| e.to_string())?;
        FloatBuffer::preview(&data).save(&actual_png).map_err(|e| e.to_string())
    };
    if !golden.exists() {
        save_actual()?;
        return Err(format!(
            "no golden {} for `{texture}` (the render is at {}); bless it with `{}`",
            golden.display(),
            actual_png.display(),
            support::BLESS_COMMAND
        ));
    }
    let reference = FloatBuffer::load(&golden).map_err(|e| e.to_string())?;
    let (rmse, max) = match reference.rmse(&actual) {
        Ok(figures) => figures,
        Err(shape) => {
            save_actual()?;
            return Err(format!("{label}: {shape} (actual: {})", actual_png.display()));
        }
    };
    let figures = format!("RMSE {rmse:.3e} (max {:.0e}), largest |difference| {max:.3e}", support::FLOAT_RMSE_MAX);
    if rmse <= support::FLOAT_RMSE_MAX {
        println!("ok {label}: {figures}");
        return Ok(());
    }
    save_actual()?;
    let difference = artifact(&format!("{label}-difference.png"));
    reference.difference_image(&actual).save(&difference).map_err(|e| e.to_string())?;
    Err(format!(
        "{label} differs from {}\n    {figures}\n    actual:     {} ({})\n    difference: {} (|Δ| scaled to white)",
        golden.display(),
        actual_png.display(),
        actual_bin.display(),
        difference.display()
    ))
}

/// Goldens and configs in `tests/snapshots/` that no pipeline (or no config entry) uses any more.
fn orphans(names: &BTreeSet<String>, intermediates: &BTreeSet<String>) -> Vec<String> {
    let mut out = Vec::new();
    let Ok(entries) = std::fs::read_dir(support::snapshots_dir()) else { return out };
    for entry in entries.flatten() {
        let file = entry.file_name().to_string_lossy().into_owned();
        if file.starts_with('.') {
            continue;
        }
        let used = if let Some(stem) = file.strip_suffix(".png").or_else(|| file.strip_suffix(".ron")) {
            names.contains(stem)
        } else if let Some(stem) = file.strip_suffix(".bin") {
            intermediates.contains(stem)
        } else {
            false
        };
        if !used {
            out.push(format!(
                "tests/snapshots/{file} belongs to no pipeline file or config entry: delete or rename it"
            ));
        }
    }
    out.sort();
    out
}

/// Checks one pipeline file's output and its configured intermediates; panics with every failure of the file.
fn check_pipeline(name: &str) {
    let gpu = support::gpu();
    if let Some(reason) = support::lavapipe_pin(gpu) {
        println!("{name}: not compared: {reason}");
        return;
    }
    println!("adapter: {}", gpu.describe());
    clear_artifacts(name);
    let path = support::pipelines_dir().join(format!("{name}.ron"));
    assert!(path.exists(), "{} does not exist: remove `{name}` from snapshot_tests!", path.display());
    let mut failures = Vec::new();
    if let Err(message) = snapshot_output(&path, name) {
        failures.push(message);
    }
    match load_config(name) {
        Ok(config) => {
            for texture in &config.intermediates {
                if let Err(message) = snapshot_intermediate(&path, name, texture) {
                    failures.push(format!("[{texture}]: {message}"));
                }
            }
        }
        Err(message) => failures.push(format!("bad snapshot config: {message}")),
    }
    if !failures.is_empty() {
        panic!(
            "{name}: {} snapshot failure(s) on {}:\n\n{}\n\nIf the change is intended, rewrite the goldens with `{}` \
             and look at them before committing.",
            failures.len(),
            gpu.describe(),
            failures.join("\n\n"),
            support::BLESS_COMMAND
        );
    }
}

/// Removes what an earlier run of `name` left in `target/snapshots/` (that folder holds only what is wrong now).
fn clear_artifacts(name: &str) {
    let Ok(entries) = std::fs::read_dir(support::artifacts_dir()) else { return };
    for entry in entries.flatten() {
        let file = entry.file_name().to_string_lossy().into_owned();
        if file.starts_with(&format!("{name}-")) || file.starts_with(&format!("{name}.")) {
            let _ = std::fs::remove_file(entry.path());
        }
    }
}

/// One snapshot test per pipeline file, in a module `snapshot`, and the list of them as [`COVERED`].
macro_rules! snapshot_tests {
    ($($name:ident),* $(,)?) => {
        mod snapshot {
            $(
                #[test]
                fn $name() {
                    super::check_pipeline(stringify!($name));
                }
            )*
        }
        /// The pipeline files that have a snapshot test.
        const COVERED: &[&str] = &[$(stringify!($name)),*];
    };
}

snapshot_tests!(
    bloom,
    blur_bilateral,
    blur_separable,
    compute_blur,
    debug_views,
    gtao_half,
    gtao_half_bilinear,
    gtao_prefiltered,
    gtao_temporal,
    gtao_toon,
    hiz,
    instanced,
    lut_grade,
    outline_relative,
    phong,
    phong_ao,
    shadow_pcf,
    shadow_toon,
    ssao_hemisphere,
    ssao_toon,
    ssao_toon_glsl,
    ssao_toon_improved,
    textured_toon,
    toon_ao,
    vbao_half,
    vbao_toon,
);

#[test]
fn every_pipeline_file_has_a_snapshot_test() {
    let files: Vec<String> = support::pipeline_files().iter().map(|p| support::stem(p)).collect();
    assert!(!files.is_empty(), "no pipelines/*.ron found");
    assert_eq!(files, COVERED, "add each pipelines/*.ron to snapshot_tests! in tests/snapshots.rs (and only those)");
}

#[test]
fn every_golden_belongs_to_a_pipeline() {
    let mut names = BTreeSet::new();
    let mut intermediates = BTreeSet::new();
    for name in COVERED {
        names.insert((*name).to_owned());
        let config = load_config(name).unwrap_or_else(|e| panic!("{name}: bad snapshot config: {e}"));
        intermediates.extend(config.intermediates.iter().map(|t| format!("{name}.{t}")));
    }
    let orphans = orphans(&names, &intermediates);
    assert!(orphans.is_empty(), "{}", orphans.join("\n"));
}

/// The one message a run on another adapter gets: the goldens pin lavapipe.
#[test]
fn the_image_suite_runs_on_lavapipe() {
    let gpu = support::gpu();
    if let Some(reason) = support::lavapipe_pin(gpu) {
        panic!("{reason}");
    }
}

#[test]
fn renders_are_bit_identical() {
    // Lavapipe is deterministic: this is what lets the thresholds be tight (the noise between two renders is 0).
    let gpu = support::gpu();
    println!("adapter: {}", gpu.describe());
    let path = support::pipelines_dir().join("ssao_toon.ron");
    for job in [Job::default(), Job { texture: Some("ao@ssao"), ..Job::default() }] {
        let first = support::render(gpu, &path, SIZE, &job).unwrap_or_else(|e| panic!("{e}"));
        let second = support::render(gpu, &path, SIZE, &job).unwrap_or_else(|e| panic!("{e}"));
        assert_eq!((first.width, first.height), (second.width, second.height));
        let differing = first
            .texels
            .iter()
            .zip(&second.texels)
            .filter(|(a, b)| a.iter().zip(b.iter()).any(|(x, y)| x.to_bits() != y.to_bits()))
            .count();
        assert_eq!(differing, 0, "{:?}: {differing} texels differ between two renders in one process", job.texture);
        let flip = support::flip(&Rgb8::from_texture(&first), &Rgb8::from_texture(&second));
        println!("{:?}: two renders bit-identical; {}", job.texture.unwrap_or("output"), flip.figures());
    }
}

/// Renders `path` with `sets` and asserts the comparison against `golden_name`'s golden fails.
fn assert_detected(what: &str, path: &Path, sets: &[(&str, &str)], golden_name: &str) {
    let gpu = support::gpu();
    if let Some(reason) = support::lavapipe_pin(gpu) {
        println!("{what}: not compared: {reason}");
        return;
    }
    println!("adapter: {}", gpu.describe());
    let golden = golden_png(golden_name);
    let data = support::render(gpu, path, SIZE, &Job { sets: sets.to_vec(), ..Job::default() })
        .unwrap_or_else(|e| panic!("{what}: {e}"));
    let actual = Rgb8::from_texture(&data);
    let check = if support::blessing() {
        // The golden is being rewritten by another test right now; compare with what it is being set to.
        let original = support::pipelines_dir().join(format!("{golden_name}.ron"));
        let reference = support::render(gpu, &original, SIZE, &Job::default()).unwrap_or_else(|e| panic!("{e}"));
        let result = support::flip(&Rgb8::from_texture(&reference), &actual);
        if result.passes() { ImageCheck::Pass(result) } else { ImageCheck::Fail(result.figures()) }
    } else {
        assert!(golden.exists(), "no golden {}; bless it first with `{}`", golden.display(), support::BLESS_COMMAND);
        support::check_image(&golden, &actual).unwrap_or_else(|e| panic!("{e}"))
    };
    match check {
        ImageCheck::Fail(figures) => println!("{what}: detected as it should be: {figures}"),
        ImageCheck::Pass(result) => {
            panic!("{what}: the harness did NOT detect the change against {}: {}", golden.display(), result.figures())
        }
    }
}

#[test]
fn harness_detects_a_changed_uniform() {
    let path = support::pipelines_dir().join("ssao_toon.ron");
    assert_detected("ssao_toon with toon_bands = 3", &path, &[("toon_bands", "3")], "ssao_toon");
}

#[test]
fn harness_detects_swapped_passes() {
    // `blur` and `lighting` are legal in either order: with lighting first it reads the raw AO, and the blur, which
    // then feeds nothing, is culled. The picture changes (unblurred AO), so the snapshot must fail.
    let original = support::pipelines_dir().join("ssao_toon.ron");
    let text = std::fs::read_to_string(&original).expect("read ssao_toon.ron");
    let blur = support::pass_range(&original, "blur");
    let lighting = support::pass_range(&original, "lighting");
    let (first, second) = if blur.start < lighting.start { (blur, lighting) } else { (lighting, blur) };
    let swapped = format!(
        "{}{}{}{}{}",
        &text[..first.start],
        &text[second.clone()],
        &text[first.end..second.start],
        &text[first.clone()],
        &text[second.end..]
    );
    let copy = support::TempPipeline::new(&original, "swapped", &swapped);
    let names: Vec<String> = pipewright::load(&copy.path)
        .unwrap_or_else(|e| panic!("{e}"))
        .loaded
        .doc
        .value
        .passes
        .iter()
        .map(|p| p.common.name.clone())
        .collect();
    println!("pass order of the copy: {names:?}");
    let (b, l) = (names.iter().position(|n| n == "blur"), names.iter().position(|n| n == "lighting"));
    assert!(l < b, "the copy should run lighting before blur: {names:?}");
    assert_detected("ssao_toon with blur and lighting swapped", &copy.path, &[], "ssao_toon");
}

#[test]
fn harness_detects_a_disabled_pass() {
    let original = support::pipelines_dir().join("ssao_toon.ron");
    let text = std::fs::read_to_string(&original).expect("read ssao_toon.ron");
    let blur = support::pass_range(&original, "blur");
    let open = blur.start + text[blur.clone()].find('(').expect("`Fullscreen(`") + 1;
    let edited = format!("{}enabled: false, {}", &text[..open], &text[open..]);
    let copy = support::TempPipeline::new(&original, "noblur", &edited);
    assert_detected("ssao_toon with the blur disabled", &copy.path, &[], "ssao_toon");
}

#[test]
fn check_accepts_every_pipeline_file() {
    let files = support::pipeline_files();
    let output = Command::new(env!("CARGO_BIN_EXE_pipewright"))
        .current_dir(support::root())
        .arg("check")
        .args(files.iter().map(|f| f.strip_prefix(support::root()).unwrap_or(f)))
        .output()
        .expect("run pipewright check");
    let stdout = String::from_utf8_lossy(&output.stdout);
    let stderr = String::from_utf8_lossy(&output.stderr);
    println!("{stdout}{stderr}");
    assert!(
        output.status.success(),
        "`pipewright check pipelines/*.ron` failed ({}):\n{stdout}\n{stderr}",
        output.status
    );
    assert_eq!(stdout.matches("ok: ").count(), files.len(), "one `ok:` line per file expected:\n{stdout}");
}

/// Where the FLIP and RMSE thresholds came from, asserted: a ±1 LSB perturbation of every channel (a stand-in for
/// another lavapipe build's rounding) passes the p99 bound; each small real change differs from the base render, and
/// fails the image thresholds exactly when the doc of [`support::FLIP_MEAN_MAX`] says an image check can see it; on
/// the AO float buffers every real change fails [`support::FLOAT_RMSE_MAX`]. See the figures with
/// `cargo test --test snapshots -- --nocapture thresholds_separate_rounding_from_real_changes`.
#[test]
fn thresholds_separate_rounding_from_real_changes() {
    let gpu = support::gpu();
    println!("adapter: {}", gpu.describe());
    let path = support::pipelines_dir().join("ssao_toon.ron");
    let base = support::render(gpu, &path, SIZE, &Job::default()).unwrap();
    let reference = Rgb8::from_texture(&base);
    // ±1 LSB, pseudo-random sign per channel (xorshift, fixed seed).
    let mut state = 0x2545_f491_u32;
    let mut noisy = reference.clone();
    for byte in &mut noisy.pixels {
        state ^= state << 13;
        state ^= state >> 17;
        state ^= state << 5;
        *byte = if state & 1 == 0 { byte.saturating_add(1) } else { byte.saturating_sub(1) };
    }
    let rounding = support::flip(&reference, &noisy);
    println!("±1 LSB everywhere: {}", rounding.figures());
    assert!(rounding.p99 <= support::FLIP_P99_MAX, "LSB rounding must stay under the p99 bound");
    // `true`: the image check must catch it; `false`: documented as below what an image check can see (it must
    // still change some pixels, and the AO float snapshots catch `ssao_radius`, asserted below).
    for (sets, visible) in [
        (vec![("toon_bands", "3")], true),    // one band fewer: mean ≈ 0.054 ≫ 0.002
        (vec![("outline_width", "2")], true), // every outline moves out a pixel: ≫ one 1-px band
        // 0.1 → 0.09 lets the fixed threshold fire on more of the distant floor (see ssao_toon.ron's header):
        // a wider black band there, ~1000 px on lavapipe.
        (vec![("outline_depth_threshold", "0.09")], true),
        (vec![("outline_normal_threshold", "0.78")], false), // 2 px, mean ≈ 0.00005
        (vec![("ssao_radius", "0.55")], false),              // 14 px after toon quantisation, mean ≈ 0.0009
    ] {
        let data = support::render(gpu, &path, SIZE, &Job { sets: sets.clone(), ..Job::default() }).unwrap();
        let change = support::flip(&reference, &Rgb8::from_texture(&data));
        println!("{sets:?}: {}", change.figures());
        assert!(change.differing > 0, "{sets:?} changes no pixel: the change did not reach the image");
        assert_eq!(
            !change.passes(),
            visible,
            "{sets:?}: expected {} by the image thresholds: {}",
            if visible { "caught" } else { "not caught" },
            change.figures()
        );
    }
    // AO float buffers: RMSE of real AO changes, against FLOAT_RMSE_MAX = 1e-3 (one f16 ULP near 1 is 4.9e-4).
    // Recorded on lavapipe: radius 0.55 → 2.2e-2 raw / 4.2e-3 blurred; bias 0.02 → 1.3e-2 raw / 3.6e-3 blurred.
    for texture in ["ao@ssao", "ao"] {
        let job = Job { texture: Some(texture), ..Job::default() };
        let a = FloatBuffer::from_texture(&support::render(gpu, &path, SIZE, &job).unwrap());
        for sets in [vec![("ssao_radius", "0.55")], vec![("ssao_bias", "0.02")]] {
            let job = Job { texture: Some(texture), sets: sets.clone() };
            let b = FloatBuffer::from_texture(&support::render(gpu, &path, SIZE, &job).unwrap());
            let (rmse, max) = a.rmse(&b).unwrap();
            println!("{texture} {sets:?}: RMSE {rmse:.3e}, largest |difference| {max:.3e}");
            assert!(
                rmse > support::FLOAT_RMSE_MAX,
                "{texture} {sets:?}: RMSE {rmse:.3e} would pass the float snapshot (max {:.0e})",
                support::FLOAT_RMSE_MAX
            );
        }
    }
}
