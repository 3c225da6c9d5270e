//! The ray-traced reference sees exactly the pixels and camera the GPU sees, and a bench run measures what it
//! says (the analytic AO cases — open plane 1, crease 0.5, cube corner 0.25 — are unit tests in
//! `src/reference/tests.rs`).

mod support;

use std::path::PathBuf;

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

/// A small bench: the file as written is the baseline, a sweep point differs from it, errors are finite, the
/// remap is reported, and the toon image is compared with the same passes fed ground-truth AO.
#[test]
fn a_bench_measures_every_point_against_one_reference() {
    let gpu = support::gpu();
    let options = BenchOptions {
        pipelines: vec![root().join("pipelines/ssao_toon.ron"), root().join("pipelines/ssao_hemisphere.ron")],
        sweeps: vec![parse_sweep("blur.repeat=2").expect("sweep")],
        size: (96, 54),
        frames: 1,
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
    assert_eq!(labels, ["ssao_toon", "ssao_toon blur.repeat=2", "ssao_hemisphere", "ssao_hemisphere blur.repeat=2"]);
    let names: Vec<&str> = result.references.iter().map(|(name, _)| name.as_str()).collect();
    assert_eq!(names, ["default-96x54"], "one scene, one size: one reference");
    assert!(result.points[0].is_paper && result.points.iter().filter(|p| p.is_paper).count() == 1);
    for p in &result.points {
        assert!(p.ao_rmse.is_finite() && p.ao_rmse > 0.0 && p.ao_rmse < 0.5, "{}: {}", p.label, p.ao_rmse);
        assert!(p.ao_rmse <= p.ao_rmse_unfitted + 1e-9, "{}: the fit can only lower the error", p.label);
        assert!(p.raw_ao_rmse.is_some_and(f64::is_finite));
        assert!(p.flip_mean.is_some_and(|f| f > 0.0 && f < 0.2), "{}: {:?}", p.label, p.flip_mean);
        assert!(p.gpu_ms > 0.0 && p.passes.len() >= 5);
    }
    // Fewer blur iterations leave more noise: the blurred AO must differ from the file's.
    assert_ne!(result.points[0].ao_rmse, result.points[1].ao_rmse);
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
