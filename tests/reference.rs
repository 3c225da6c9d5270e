//! The ray-traced reference sees exactly the pixels and camera the GPU sees, and a bench run measures what it
//! says (the analytic AO cases — open plane 1, crease 0.5, cube corner 0.25 — are unit tests in
//! `src/reference/tests.rs`).

mod support;

use std::path::PathBuf;

use pipewright::bench::report::NO_AO;
use pipewright::bench::run::{BenchOptions, run};
use pipewright::bench::sweep::parse_sweep;
use pipewright::graph::CompileOptions;
use pipewright::reference::{AoParams, reference_camera, reference_scene, trace_ao};
use pipewright::spec::Cull;

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

/// Coverage and linear depth of the traced primary hits against the GPU's `view_depth` of the default scene.
#[test]
fn the_reference_sees_the_gpu_pixels_and_depths() {
    let gpu = support::gpu();
    let size = (192, 108);
    let pipeline = pipewright::load(&root().join("pipelines/ssao_toon.ron")).unwrap_or_else(|e| panic!("{e}"));
    let plan = pipeline.compile(&CompileOptions::new(size.0, size.1)).unwrap_or_else(|e| panic!("{e}")).plan;
    let mut renderer = pipewright::Renderer::new(gpu, &pipeline, plan).unwrap_or_else(|e| panic!("{e}"));
    renderer.render(gpu, 1, false).unwrap_or_else(|e| panic!("{e}"));
    let id = renderer.executor.plan().texture_by_name("view_depth").expect("view_depth");
    let depth = renderer.executor.read(gpu, id).unwrap_or_else(|e| panic!("{e}"));
    let scene = renderer.executor.scene().expect("scene");
    let camera = reference_camera(&scene.camera, size, Cull::Back);
    let params = AoParams { samples_per_pixel: 1, radius: 0.5, seed: 0 };
    let traced = trace_ao(&reference_scene(scene), &camera, &params, false);

    let mut disagree = 0;
    let mut worst = 0.0f32;
    for (i, texel) in depth.texels.iter().enumerate() {
        let gpu_covered = texel[0] > 0.0;
        if gpu_covered != traced.coverage[i] {
            disagree += 1;
        } else if gpu_covered {
            worst = worst.max((texel[0] - traced.view_depth[i]).abs() / texel[0]);
        }
    }
    eprintln!(
        "coverage differs on {disagree} of {} pixels; largest relative depth difference {worst:e}",
        depth.texels.len()
    );
    // Silhouette pixels whose centre lies on an edge can go either way (the rasteriser's top-left rule has no
    // counterpart in the tracer); measured 0 of 20736 here. Tried once: sampling pixel corners instead of centres in
    // x (a half-pixel shift) flips 38 pixels (0.18%, over this 0.1% bound) and moves depths by up to 58%.
    assert!(disagree <= depth.texels.len() / 1000, "{disagree} pixels differ in coverage");
    // R32Float depth from interpolated view positions against f32 ray distances: measured 2.6e-6 relative.
    assert!(worst < 1e-4, "largest relative depth difference {worst}");
}

/// A small bench: the file as written is the baseline, a sweep point differs from it, errors are finite and
/// unfitted, the "no AO" row is judged on the same pixels, every point is timed in interleaved rounds with a spread,
/// and the toon image is compared with the same passes fed ground-truth AO.
#[test]
fn a_bench_measures_every_point_against_one_reference() {
    let gpu = support::gpu();
    let options = BenchOptions {
        pipelines: vec![root().join("pipelines/ssao_toon.ron"), root().join("pipelines/ssao_hemisphere.ron")],
        sweeps: vec![parse_sweep("blur.repeat=2").expect("sweep")],
        size: (96, 54),
        frames: 1,
        rounds: 3,
        scenes: Vec::new(),
        ao: "ao".into(),
        raw_ao: Some("ao@ssao".into()),
        baseline: root().join("pipelines/ssao_toon.ron"),
        spp: 16,
        radius: 0.5,
        seed: 0,
        progress: false,
    };
    let result = run(gpu, &options).unwrap_or_else(|e| panic!("{e}"));
    let labels: Vec<&str> = result.points.iter().map(|p| p.label.as_str()).collect();
    assert_eq!(
        labels,
        ["ssao_toon", "ssao_toon blur.repeat=2", "ssao_hemisphere", "ssao_hemisphere blur.repeat=2", NO_AO]
    );
    let names: Vec<&str> = result.references.iter().map(|(name, _)| name.as_str()).collect();
    assert_eq!(names, ["default-96x54"], "one scene, one size: one reference");
    assert!(result.points[0].is_paper && result.points.iter().filter(|p| p.is_paper).count() == 1);
    let (measured, no_ao) = result.points.split_at(4);
    let no_ao = &no_ao[0];
    assert!(no_ao.is_no_ao && no_ao.gpu_ms.is_nan());
    // Doing nothing, by hand from the reference: the RMSE of 1 − reference over its geometry pixels.
    let (_, reference) = &result.references[0];
    let open: Vec<f64> =
        reference.ao.iter().zip(&reference.coverage).filter(|(_, c)| **c).map(|(a, _)| 1.0 - f64::from(*a)).collect();
    let by_hand = (open.iter().map(|d| d * d).sum::<f64>() / open.len() as f64).sqrt();
    assert!((no_ao.ao.rmse - by_hand).abs() < 1e-9, "{} vs {by_hand}", no_ao.ao.rmse);
    assert_eq!(no_ao.ao.skill, 0.0, "doing nothing has a skill of exactly 0");
    for p in measured {
        let e = &p.ao;
        assert!(e.rmse.is_finite() && e.rmse > 0.0 && e.rmse < 0.5, "{}: {}", p.label, e.rmse);
        assert!(e.rmse_fitted <= e.rmse + 1e-9, "{}: the fit can only lower the error", p.label);
        assert_eq!((e.pixels, e.occluded_pixels), (no_ao.ao.pixels, no_ao.ao.occluded_pixels), "{}", p.label);
        assert!(e.occluded_pixels > 0 && e.rmse_occluded.is_finite() && e.skill.is_finite(), "{}: {e:?}", p.label);
        assert!(p.raw_ao.is_some_and(|r| r.rmse.is_finite()));
        assert!(p.flip_mean.is_some_and(|f| f > 0.0 && f < 0.2), "{}: {:?}", p.label, p.flip_mean);
        assert!(p.gpu_ms > 0.0 && p.passes.len() >= 5 && p.rounds == 3, "{}: {p:?}", p.label);
        assert!(p.gpu_ms_spread.0 <= p.gpu_ms && p.gpu_ms <= p.gpu_ms_spread.1, "{}: {p:?}", p.label);
        // On a CPU adapter (lavapipe) the CPU time per frame is there and positive; elsewhere it is not reported.
        assert_eq!(p.cpu_ms.is_some(), gpu.is_cpu(), "{}", p.label);
        assert!(p.cpu_ms.is_none_or(|ms| ms > 0.0), "{}: {:?}", p.label, p.cpu_ms);
    }
    // Fewer blur iterations leave more noise: the blurred AO must differ from the file's.
    assert_ne!(result.points[0].ao.rmse, result.points[1].ao.rmse);
}

/// Bad input to `reference` and `bench` is a clear error with exit code 1, never a panic.
#[test]
fn reference_and_bench_report_bad_input_without_a_panic() {
    let dir = tempfile::tempdir().expect("temp dir");
    let broken = dir.path().join("broken.ron");
    std::fs::write(&broken, "(camera: (eye: (0.0, 1.0, 2.0), target: (0.0, 0.0, 0.0)), objects: [ (mesh: Nope) ])")
        .expect("write");
    let out = dir.path().join("out.bin");
    let (broken, out) = (broken.to_string_lossy().into_owned(), out.to_string_lossy().into_owned());
    let cases: [(&[&str], &str); 5] = [
        (&["reference", &broken, "-o", &out], "broken.ron:1:"),
        (&["reference", "assets/scenes/default.ron", "-o", &out, "--size", "100000x10"], "at most 16384"),
        (&["bench", "pipelines/ssao_toon.ron", "--sweep", "ssao_samples"], "expected NAME=a,b,c"),
        (&["bench", "pipelines/ssao_toon.ron", "--sweep", "nope=1,2"], "no pipeline has `nope`"),
        (&["bench", "pipelines/ssao_toon.ron", "--sweep", "ssao_samples=99"], "ssao_samples"),
    ];
    for (args, expected) in cases {
        let result = std::process::Command::new(env!("CARGO_BIN_EXE_pipewright"))
            .current_dir(root())
            .args(args)
            .output()
            .expect("run pipewright");
        let stderr = String::from_utf8_lossy(&result.stderr);
        assert_eq!(result.status.code(), Some(1), "{args:?}: {stderr}");
        assert!(stderr.contains(expected), "{args:?}: expected `{expected}` in\n{stderr}");
        assert!(!stderr.contains("panicked"), "{args:?}: {stderr}");
    }
    assert!(!std::path::Path::new(&out).exists(), "nothing written on error");
}

/// A scene set: the same point judged on two scenes, its error pooled over both and listed per scene, the "no AO"
/// row likewise; the time is taken once (on the first scene).
#[test]
fn a_bench_over_a_scene_set_pools_and_lists_every_scene() {
    let gpu = support::gpu();
    let scenes =
        vec![root().join("assets/scenes/default.ron"), root().join("assets/scenes/hard/thin_and_touching.ron")];
    let options = BenchOptions {
        pipelines: vec![root().join("pipelines/ssao_hemisphere.ron")],
        sweeps: Vec::new(),
        size: (64, 36),
        frames: 1,
        rounds: 2,
        scenes,
        ao: "ao".into(),
        raw_ao: None,
        baseline: root().join("pipelines/ssao_hemisphere.ron"),
        spp: 8,
        radius: 0.5,
        seed: 0,
        progress: false,
    };
    let result = run(gpu, &options).unwrap_or_else(|e| panic!("{e}"));
    let names: Vec<&str> = result.references.iter().map(|(name, _)| name.as_str()).collect();
    assert_eq!(names, ["default-64x36", "thin_and_touching-64x36"]);
    assert_eq!(result.points.len(), 2, "one configuration and one no-AO row");
    for p in &result.points {
        let scenes: Vec<&str> = p.per_scene.iter().map(|(s, _)| s.as_str()).collect();
        assert_eq!(scenes, ["default", "thin_and_touching"], "{}", p.label);
        let (a, b) = (&p.per_scene[0].1, &p.per_scene[1].1);
        assert_eq!(p.ao.pixels, a.pixels + b.pixels, "{}", p.label);
        let (lo, hi) = (a.rmse.min(b.rmse), a.rmse.max(b.rmse));
        assert!(
            lo <= p.ao.rmse && p.ao.rmse <= hi && lo < hi,
            "{}: pooled {} not within {lo}..{hi}",
            p.label,
            p.ao.rmse
        );
    }
    assert!(result.points[1].is_no_ao && result.points[0].rounds == 2);
}

/// Scene files may name the shared meshes as `$PIPEWRIGHT_MODELS/...`; without the variable (or with a folder that
/// lacks the mesh) the error points at the mesh in the scene file, and nothing is written.
#[test]
fn scene_files_with_the_models_prefix_say_what_is_missing() {
    let dir = tempfile::tempdir().expect("temp dir");
    let out = dir.path().join("spot.png");
    for models in [None, Some("/nonexistent/models")] {
        let output = render_scene("assets/scenes/bench/spot.ron", models, &out);
        let stderr = String::from_utf8_lossy(&output.stderr);
        assert_eq!(output.status.code(), Some(1), "{models:?}: {stderr}");
        assert!(stderr.contains("spot.ron:"), "{models:?}: the scene file is named: {stderr}");
        if models.is_none() {
            assert!(stderr.contains("PIPEWRIGHT_MODELS"), "{stderr}");
        }
        assert!(!stderr.contains("panicked"), "{stderr}");
        assert!(!out.exists());
    }
}

/// `render --scene` of the bench's scene set with the shared meshes: each scene draws its own mesh (two scenes that
/// differ only in the mesh give different images).
#[test]
#[ignore = "reads ../shared/models: set PIPEWRIGHT_MODELS and run with --include-ignored"]
fn the_bench_scene_set_renders_with_the_shared_meshes() {
    let models = std::env::var("PIPEWRIGHT_MODELS").expect("PIPEWRIGHT_MODELS must point at ../shared/models");
    let dir = tempfile::tempdir().expect("temp dir");
    let mut images = Vec::new();
    for scene in ["spot", "fandisk", "bunny", "teapot", "suzanne", "cornell_box"] {
        let out = dir.path().join(format!("{scene}.png"));
        let output = render_scene(&format!("assets/scenes/bench/{scene}.ron"), Some(&models), &out);
        assert!(output.status.success(), "{scene}: {}", String::from_utf8_lossy(&output.stderr));
        images.push((scene, image::open(&out).expect("png").to_rgb8()));
    }
    let (spot, teapot) = (&images[0].1, &images[3].1);
    let differing = spot.pixels().zip(teapot.pixels()).filter(|(a, b)| a != b).count();
    assert!(differing > 64 * 36 / 20, "spot and teapot differ in only {differing} pixels");
}

fn render_scene(scene: &str, models: Option<&str>, out: &std::path::Path) -> std::process::Output {
    let mut command = std::process::Command::new(env!("CARGO_BIN_EXE_pipewright"));
    command.current_dir(root()).args(["render", "pipelines/phong.ron", "--size", "64x36", "--scene", scene, "-o"]);
    command.arg(out);
    match models {
        Some(models) => command.env("PIPEWRIGHT_MODELS", models),
        None => command.env_remove("PIPEWRIGHT_MODELS"),
    };
    command.output().expect("run pipewright")
}

/// `ao-figure`: the top row is each pipeline's AO as lighting reads it and then the reference; the bottom row is
/// |ao − reference| on the stated scale (0 black, 0.5 white) and the reference's standard error; the RMSE it states
/// is the plain, unfitted one. Checked against the AO rendered on its own, a reference traced on its own, and the
/// error computed here.
#[test]
fn the_ao_figure_shows_each_error_on_the_stated_scale() {
    use pipewright::bench::figure::{FigureOptions, ao_figure};
    use pipewright::output::montage::GUTTER;
    let gpu = support::gpu();
    let (w, h) = (64u32, 36u32);
    let files = ["pipelines/ssao_toon.ron", "pipelines/gtao_toon.ron"];
    let params = AoParams { samples_per_pixel: 16, radius: 0.5, seed: 0 };
    let options = FigureOptions {
        pipelines: files.iter().map(|f| root().join(f)).collect(),
        scene: root().join("assets/scenes/default.ron"),
        size: (w, h),
        ao: "ao".into(),
        params,
        progress: false,
    };
    let figure = ao_figure(gpu, &options).unwrap_or_else(|e| panic!("{e}"));
    let montage = figure.montage().unwrap_or_else(|e| panic!("{e}"));
    assert_eq!((montage.layout().width, montage.layout().height), (3 * w + 2 * GUTTER, 2 * h + GUTTER));

    // The reference, traced here from the pipeline's own scene (the default scene) and camera.
    let pipeline = pipewright::load(&root().join(files[0])).unwrap_or_else(|e| panic!("{e}"));
    let plan = pipeline.compile(&CompileOptions::new(w, h)).unwrap_or_else(|e| panic!("{e}")).plan;
    let renderer = pipewright::Renderer::new(gpu, &pipeline, plan).unwrap_or_else(|e| panic!("{e}"));
    let scene = renderer.executor.scene().expect("scene");
    let reference =
        trace_ao(&reference_scene(scene), &reference_camera(&scene.camera, (w, h), Cull::Back), &params, false);
    assert!(reference == figure.reference, "the figure's reference differs from one traced on its own");

    let byte = |v: f32| (v.clamp(0.0, 1.0) * 255.0).round() as u8;
    for (column, file) in files.iter().enumerate() {
        let job = support::Job { texture: Some("ao"), ..Default::default() };
        let ao = support::render(gpu, &root().join(file), (w, h), &job).unwrap_or_else(|e| panic!("{e}"));
        let (x0, y_error) = (column as u32 * (w + GUTTER), h + GUTTER);
        let (mut squares, mut count, mut checked) = (0.0f64, 0usize, 0usize);
        for y in 0..h {
            for x in 0..w {
                let i = (y * w + x) as usize;
                let (value, truth) = (ao.texels[i][0], reference.ao[i]);
                let top = montage.pixel(x0 + x, y).expect("inside");
                assert_eq!(top[0], byte(value), "{file}: AO panel at ({x}, {y})");
                // The stated scale: |ao − reference| of 0.5 or more is white; sky (not judged) is black.
                let error = if reference.coverage[i] { (value - truth).abs() / 0.5 } else { 0.0 };
                let bottom = montage.pixel(x0 + x, y_error + y).expect("inside");
                assert_eq!(bottom, [byte(error), byte(error), byte(error), 255], "{file}: error map at ({x}, {y})");
                if reference.coverage[i] {
                    squares += f64::from(value - truth).powi(2);
                    count += 1;
                    checked += usize::from(error > 0.1);
                }
            }
        }
        assert!(checked > 20, "{file}: only {checked} pixels with a visible error; the check would be vacuous");
        let rmse = (squares / count as f64).sqrt();
        let stated = figure.columns[column].error.rmse;
        assert!((stated - rmse).abs() < 1e-9, "{file}: stated RMSE {stated}, computed here {rmse}");
    }
    let reference_panel = montage.pixel(2 * (w + GUTTER) + w / 2, h / 2).expect("inside");
    assert_eq!(reference_panel[0], byte(reference.ao[(h / 2 * w + w / 2) as usize]), "the reference panel");
}
