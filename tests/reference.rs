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

/// A bench of `pipelines` (the first the baseline) at `size` against a `spp`-sample reference of radius 0.5 on each
/// file's own scene: no sweeps, one round of one frame, AO texture `ao`.
fn bench_options(pipelines: &[&str], size: (u32, u32), spp: u32) -> BenchOptions {
    let pipelines: Vec<PathBuf> = pipelines.iter().map(|p| root().join(p)).collect();
    BenchOptions {
        baseline: pipelines[0].clone(),
        pipelines,
        sweeps: Vec::new(),
        size,
        frames: 1,
        rounds: 1,
        scenes: Vec::new(),
        validation: Vec::new(),
        ao: "ao".into(),
        raw_ao: None,
        spp,
        radius: 0.5,
        seed: 0,
        progress: false,
        reference_cache: None,
        error_maps: false,
    }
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
    let traced = trace_ao(&reference_scene(scene).expect("scene within the tracer's limit"), &camera, &params, false);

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
        sweeps: vec![parse_sweep("blur.repeat=2").expect("sweep")],
        rounds: 3,
        raw_ao: Some("ao@ssao".into()),
        ..bench_options(&["pipelines/ssao_toon.ron", "pipelines/ssao_hemisphere.ron"], (96, 54), 16)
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
    // The AO's own cost: the passes the paper's file runs that it would not run fed its AO from outside, so not the
    // G-buffer (lighting and outlines read it too); their time is part of the frame's.
    let paper = &result.points[0];
    assert_eq!(paper.ao_passes, ["ssao", "blur"]);
    assert!(paper.ao_ms > 0.0 && paper.ao_ms < paper.gpu_ms, "{paper:?}");
    assert!(paper.ao_ms_spread.0 <= paper.ao_ms && paper.ao_ms <= paper.ao_ms_spread.1, "{paper:?}");
}

/// `--sweep frames=1,8` judges a temporal pipeline's AO after that many frames: the 8-frame point's error is exactly
/// that of the AO read after rendering the file 8 times by hand, and not the 1-frame point's.
#[test]
fn a_frames_sweep_judges_the_ao_after_that_many_frames() {
    let gpu = support::gpu();
    let path = root().join("pipelines/gtao_temporal.ron");
    let options = BenchOptions {
        sweeps: vec![parse_sweep("frames=1,8").expect("sweep")],
        ..bench_options(&["pipelines/gtao_temporal.ron"], (64, 36), 16)
    };
    let result = run(gpu, &options).unwrap_or_else(|e| panic!("{e}"));
    let labels: Vec<&str> = result.points.iter().map(|p| p.label.as_str()).collect();
    assert_eq!(labels, ["gtao_temporal", "gtao_temporal frames=8", NO_AO]);
    let pipeline = pipewright::load(&path).unwrap_or_else(|e| panic!("{e}"));
    let plan = pipeline.compile(&CompileOptions::new(64, 36).retaining(["ao"])).unwrap_or_else(|e| panic!("{e}")).plan;
    let mut renderer = pipewright::Renderer::new(gpu, &pipeline, plan).unwrap_or_else(|e| panic!("{e}"));
    renderer.render(gpu, 8, false).unwrap_or_else(|e| panic!("{e}"));
    let id = renderer.executor.plan().texture_by_name("ao").expect("retained");
    let ao: Vec<f32> =
        renderer.executor.read(gpu, id).unwrap_or_else(|e| panic!("{e}")).texels.iter().map(|t| t[0]).collect();
    let by_hand = pipewright::bench::metrics::ao_error(&ao, &result.references[0].1).unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(result.points[1].ao.rmse, by_hand.rmse, "the 8-frame point is the AO after 8 frames");
    assert_ne!(result.points[0].ao.rmse, by_hand.rmse, "the 1-frame point is not");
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

/// An AO smaller than the output (`gtao_half_bilinear.ron`: a half-size `ao` that lighting reads bilinearly) is
/// judged as lighting reads it: the bench's error equals that of the half-size AO upsampled here by hand, tap by tap
/// as `load_bilinear` in `shaders/common.wgsl` does it, and not that of a nearest-texel upsample.
#[test]
fn a_half_size_ao_is_judged_as_lighting_reads_it() {
    let gpu = support::gpu();
    let (w, h) = (64u32, 36u32);
    let result =
        run(gpu, &bench_options(&["pipelines/gtao_half_bilinear.ron"], (w, h), 16)).unwrap_or_else(|e| panic!("{e}"));
    assert!(
        result.notes.iter().any(|n| n.contains("`ao` is 32×18; judged at 64×36 as lighting reads it")),
        "{:?}",
        result.notes
    );
    let pipeline = pipewright::load(&root().join("pipelines/gtao_half_bilinear.ron")).unwrap_or_else(|e| panic!("{e}"));
    let plan = pipeline.compile(&CompileOptions::new(w, h).retaining(["ao"])).unwrap_or_else(|e| panic!("{e}")).plan;
    let mut renderer = pipewright::Renderer::new(gpu, &pipeline, plan).unwrap_or_else(|e| panic!("{e}"));
    renderer.render(gpu, 1, false).unwrap_or_else(|e| panic!("{e}"));
    let id = renderer.executor.plan().texture_by_name("ao").expect("retained");
    let half = renderer.executor.read(gpu, id).unwrap_or_else(|e| panic!("{e}"));
    assert_eq!((half.width, half.height), (32, 18));
    let at = |x: i64, y: i64| half.texels[(y.clamp(0, 17) * 32 + x.clamp(0, 31)) as usize][0];
    let (mut bilinear, mut nearest) = (Vec::new(), Vec::new());
    for y in 0..h {
        for x in 0..w {
            // Pixel centre (x + ½) / 64 of the width is texel coordinate (x + ½) / 2 − ½ of 32: texels floor of that
            // and the next, weighted by its fraction (a quarter or three quarters at this exact 2:1 ratio).
            let (sx, sy) = ((x as f32 + 0.5) / 2.0 - 0.5, (y as f32 + 0.5) / 2.0 - 0.5);
            let (x0, y0) = (sx.floor() as i64, sy.floor() as i64);
            let (fx, fy) = (sx - sx.floor(), sy - sy.floor());
            let top = at(x0, y0) * (1.0 - fx) + at(x0 + 1, y0) * fx;
            let bottom = at(x0, y0 + 1) * (1.0 - fx) + at(x0 + 1, y0 + 1) * fx;
            bilinear.push(top * (1.0 - fy) + bottom * fy);
            nearest.push(at(i64::from(x / 2), i64::from(y / 2)));
        }
    }
    let reference = &result.references[0].1;
    let by_hand = pipewright::bench::metrics::ao_error(&bilinear, reference).unwrap_or_else(|e| panic!("{e}"));
    let blocky = pipewright::bench::metrics::ao_error(&nearest, reference).unwrap_or_else(|e| panic!("{e}"));
    let judged = result.points[0].ao.rmse;
    assert!((judged - by_hand.rmse).abs() < 1e-6, "bench {judged} against the bilinear AO by hand {}", by_hand.rmse);
    assert!((judged - blocky.rmse).abs() > 1e-4, "bench {judged} is the nearest-texel AO's {}", blocky.rmse);
}

/// A scene set: the same point judged on two scenes, its error pooled over both and listed per scene, the "no AO"
/// row likewise; the time is taken once (on the first scene).
#[test]
fn a_bench_over_a_scene_set_pools_and_lists_every_scene() {
    let gpu = support::gpu();
    let scenes =
        vec![root().join("assets/scenes/default.ron"), root().join("assets/scenes/hard/thin_and_touching.ron")];
    let options = BenchOptions { rounds: 2, scenes, ..bench_options(&["pipelines/ssao_hemisphere.ron"], (64, 36), 8) };
    let result = run(gpu, &options).unwrap_or_else(|e| panic!("{e}"));
    let names: Vec<&str> = result.references.iter().map(|(name, _)| name.as_str()).collect();
    assert_eq!(names, ["default-64x36", "thin_and_touching-64x36"]);
    assert_eq!(result.points.len(), 2, "one configuration and one no-AO row");
    for p in &result.points {
        let scenes: Vec<&str> = p.per_scene.iter().map(|s| s.scene.as_str()).collect();
        assert_eq!(scenes, ["default", "thin_and_touching"], "{}", p.label);
        let (a, b) = (&p.per_scene[0].error, &p.per_scene[1].error);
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
        frames: 1,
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
    let reference = trace_ao(
        &reference_scene(scene).expect("scene within the tracer's limit"),
        &reference_camera(&scene.camera, (w, h), Cull::Back),
        &params,
        false,
    );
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

/// `gtao_half.ron` computes AO at half resolution and upsamples it to the full-resolution G-buffer: a full pixel that
/// is itself the pixel a half-resolution texel was computed at (odd x and y: texel i reads pixel 2i + 1) takes that
/// texel exactly, every full pixel holds a finite AO in [0, 1], and against the full-size reference the upsampled AO
/// is closer than the same half-resolution AO repeated 2 × 2 (nearest neighbour), computed here; on silhouette pixels
/// it is also closer than a plain bilinear upsample of it (computed here too), which averages across the edge.
#[test]
fn the_half_resolution_ao_is_upsampled_along_the_full_resolution_depth() {
    let gpu = support::gpu();
    let (w, h) = (192u32, 108u32);
    let path = root().join("pipelines/gtao_half.ron");
    let read = |texture| {
        let job = support::Job { texture: Some(texture), ..Default::default() };
        support::render(gpu, &path, (w, h), &job).unwrap_or_else(|e| panic!("{e}"))
    };
    let (full, half) = (read("ao"), read("ao_half"));
    assert_eq!((full.width, full.height, half.width, half.height), (w, h, w / 2, h / 2));

    let pipeline = pipewright::load(&path).unwrap_or_else(|e| panic!("{e}"));
    let plan = pipeline.compile(&CompileOptions::new(w, h)).unwrap_or_else(|e| panic!("{e}")).plan;
    let renderer = pipewright::Renderer::new(gpu, &pipeline, plan).unwrap_or_else(|e| panic!("{e}"));
    let scene = renderer.executor.scene().expect("scene");
    let params = AoParams { samples_per_pixel: 64, radius: 0.5, seed: 0 };
    let reference = trace_ao(
        &reference_scene(scene).expect("scene within the tracer's limit"),
        &reference_camera(&scene.camera, (w, h), Cull::Back),
        &params,
        false,
    );

    // Silhouette pixels: a 4-neighbour on the sky or more than 5 % nearer or farther (the reference's own depth).
    let depth = |x: u32, y: u32| reference.view_depth[(y * w + x) as usize];
    let silhouette = |x: u32, y: u32| {
        let z = depth(x, y);
        [(x.wrapping_sub(1), y), (x + 1, y), (x, y.wrapping_sub(1)), (x, y + 1)]
            .into_iter()
            .filter(|&(qx, qy)| qx < w && qy < h)
            .any(|(qx, qy)| (depth(qx, qy) - z).abs() > 0.05 * z)
    };
    // Plain bilinear: half texel i was computed at pixel 2i + 1, so pixel x lies between texels floor(x / 2 − 1/2)
    // and the next, weighted by 1 − |x − (2i + 1)| / 2 per axis; texels on the sky are left out.
    let bilinear = |x: u32, y: u32| {
        let (mut sum, mut weight) = (0.0f32, 0.0f32);
        let base = |v: u32| (v as f32 / 2.0 - 0.5).floor() as i64;
        for qy in [base(y), base(y) + 1] {
            for qx in [base(x), base(x) + 1] {
                let (qx, qy) = (qx.clamp(0, i64::from(w / 2 - 1)) as u32, qy.clamp(0, i64::from(h / 2 - 1)) as u32);
                let (tx, ty) = (2 * qx + 1, 2 * qy + 1);
                if !reference.coverage[(ty * w + tx) as usize] {
                    continue;
                }
                let tent = |p: u32, t: u32| (1.0 - (p as f32 - t as f32).abs() / 2.0).max(0.0);
                let wq = tent(x, tx) * tent(y, ty);
                sum += wq * half.texels[(qy * (w / 2) + qx) as usize][0];
                weight += wq;
            }
        }
        (weight > 0.0).then(|| sum / weight)
    };
    let (mut edge_bilinear, mut bilinear_edges, mut compared) = (0.0f64, 0.0f64, 0usize);
    let (mut edge_upsampled, mut edge_nearest, mut edges) = (0.0f64, 0.0f64, 0usize);
    let (mut upsampled, mut nearest, mut count, mut exact) = (0.0f64, 0.0f64, 0usize, 0usize);
    for y in 0..h {
        for x in 0..w {
            let i = (y * w + x) as usize;
            let value = full.texels[i][0];
            assert!((0.0..=1.0).contains(&value), "AO {value} at ({x}, {y})");
            if !reference.coverage[i] {
                continue;
            }
            let own = half.texels[((y / 2) * (w / 2) + x / 2) as usize][0];
            if x % 2 == 1 && y % 2 == 1 {
                assert_eq!(value, own, "pixel ({x}, {y}) is where its half-resolution texel was computed");
                exact += 1;
            }
            let (a, b) = (f64::from(value - reference.ao[i]).powi(2), f64::from(own - reference.ao[i]).powi(2));
            (upsampled, nearest, count) = (upsampled + a, nearest + b, count + 1);
            if silhouette(x, y) {
                (edge_upsampled, edge_nearest, edges) = (edge_upsampled + a, edge_nearest + b, edges + 1);
                if let Some(smooth) = bilinear(x, y) {
                    // The same pixels for both: where bilinear has no texel, the upsample's error is left out too.
                    edge_bilinear += f64::from(smooth - reference.ao[i]).powi(2);
                    bilinear_edges += a;
                    compared += 1;
                }
            }
        }
    }
    assert!(exact > 500, "only {exact} geometry pixels checked exactly");
    let root = |sum: f64, n: usize| (sum / n as f64).sqrt();
    let (upsampled, nearest) = (root(upsampled, count), root(nearest, count));
    let (edge_upsampled, edge_nearest) = (root(edge_upsampled, edges), root(edge_nearest, edges));
    eprintln!(
        "RMSE against the reference: joint bilateral upsample {upsampled:.4}, nearest neighbour {nearest:.4}; on {edges} \
         silhouette pixels {edge_upsampled:.4} and {edge_nearest:.4}; bilinear on silhouettes {:.4} (upsample on the same \
         pixels {:.4})",
        root(edge_bilinear, compared),
        root(bilinear_edges, compared)
    );
    // Measured 0.889 of bilinear's error; with the depth term removed from the shader (plain bilinear up to R16Float
    // rounding) 0.999. The 5 % margin is far above that rounding and far below the depth term's gain.
    let ratio = (bilinear_edges / edge_bilinear).sqrt();
    assert!(ratio < 0.95, "on silhouettes the upsample's RMSE is {ratio:.3} of plain bilinear's, not below 0.95");
    assert!(upsampled < nearest, "upsampled {upsampled} is no closer than nearest neighbour {nearest}");
    assert!(edges > 200, "only {edges} silhouette pixels");
    assert!(edge_upsampled < edge_nearest, "on silhouettes {edge_upsampled} against nearest neighbour {edge_nearest}");
}

/// `gtao_temporal.ron`: frame 0 is the current AO alone, frame 1 the mean of frames 0 and 1 (the running mean, as
/// `temporal_accumulate.wgsl` says), the slices turn between frames (and do not with `gtao_frame_rotation` 0), and
/// after 16 frames the AO is closer to the reference than after one.
#[test]
fn the_temporal_ao_is_the_running_mean_of_rotated_frames() {
    let gpu = support::gpu();
    let (w, h) = (96u32, 54u32);
    let path = root().join("pipelines/gtao_temporal.ron");
    let frames = |rotation: &str, count: u32| {
        let mut pipeline = pipewright::load(&path).unwrap_or_else(|e| panic!("{e}"));
        pipeline.set_uniform("gtao_frame_rotation", rotation).unwrap_or_else(|e| panic!("{e}"));
        let options = CompileOptions::new(w, h).retaining(["ao_frame", "ao"]);
        let plan = pipeline.compile(&options).unwrap_or_else(|e| panic!("{e}")).plan;
        let mut renderer = pipewright::Renderer::new(gpu, &pipeline, plan).unwrap_or_else(|e| panic!("{e}"));
        let mut out = Vec::new();
        for _ in 0..count {
            renderer.render(gpu, 1, false).unwrap_or_else(|e| panic!("{e}"));
            let read = |name: &str| {
                let id = renderer.executor.plan().texture_by_name(name).expect("retained");
                let data = renderer.executor.read(gpu, id).unwrap_or_else(|e| panic!("{e}"));
                data.texels.iter().map(|t| t[0]).collect::<Vec<f32>>()
            };
            out.push((read("ao_frame"), read("ao")));
        }
        let scene = renderer.executor.scene().expect("scene");
        let params = AoParams { samples_per_pixel: 64, radius: 0.5, seed: 0 };
        let reference = trace_ao(
            &reference_scene(scene).expect("scene within the tracer's limit"),
            &reference_camera(&scene.camera, (w, h), Cull::Back),
            &params,
            false,
        );
        (out, reference)
    };
    let (still, _) = frames("0", 2);
    assert_eq!(still[0].0, still[1].0, "with gtao_frame_rotation 0 every frame's AO is the same");
    let (turning, reference) = frames("1", 16);
    let ((frame0, ao0), (frame1, ao1)) = (&turning[0], &turning[1]);
    assert_eq!(frame0, ao0, "frame 0 is the current AO alone");
    let changed = frame0.iter().zip(frame1).filter(|(a, b)| (*a - *b).abs() > 1e-3).count();
    assert!(changed > 200, "only {changed} pixels change between frames 0 and 1: the slices do not turn");
    for (i, ((a, b), mean)) in frame0.iter().zip(frame1).zip(ao1).enumerate() {
        // R16Float: half a unit in the last place near 1 is 2.4e-4; the mean is rounded once.
        assert!((mean - (a + b) / 2.0).abs() < 1e-3, "pixel {i}: {mean} is not the mean of {a} and {b}");
    }
    let rmse = |ao: &[f32]| {
        let pairs: Vec<(f32, f32)> = ao
            .iter()
            .zip(&reference.ao)
            .zip(&reference.coverage)
            .filter(|(_, c)| **c)
            .map(|(p, _)| (*p.0, *p.1))
            .collect();
        (pairs.iter().map(|(a, r)| f64::from(a - r).powi(2)).sum::<f64>() / pairs.len() as f64).sqrt()
    };
    let (first, last) = (rmse(&turning[0].1), rmse(&turning[15].1));
    eprintln!("RMSE against the reference after 1 frame {first:.4}, after 16 frames {last:.4}");
    assert!(last < first, "16 frames ({last}) are no closer to the reference than one ({first})");
}

/// The G-buffer texels a texel of a level `small` texels wide covers in the level above it, `big` wide: the
/// footprint rule of docs/pipeline-format.md (2 texels, 3 along an odd side; every texel of the larger level covered).
fn footprint(x: u32, big: u32, small: u32) -> std::ops::Range<u32> {
    let start = (u64::from(x) * u64::from(big) / u64::from(small)) as u32;
    let end = ((u64::from(x) + 1) * u64::from(big)).div_ceil(u64::from(small)).min(u64::from(big)) as u32;
    start..end.max(start + 1)
}

/// `gtao_prefiltered.ron` with the uniforms `sets`, drawing `scene` (or its own), rendered once at `size`: every level of
/// `gtao_depth_mips`, the G-buffer's `view_depth` and the raw AO (right after the `gtao` pass).
fn gtao_prefiltered(
    sets: &[(&str, &str)],
    scene: Option<&std::path::Path>,
    size: (u32, u32),
) -> (
    Vec<pipewright::texture_data::TextureData>,
    pipewright::texture_data::TextureData,
    pipewright::texture_data::TextureData,
) {
    let gpu = support::gpu();
    let path = root().join("pipelines/gtao_prefiltered.ron");
    let mut pipeline = pipewright::load(&path).unwrap_or_else(|e| panic!("{e}"));
    for (name, value) in sets {
        pipeline.set_uniform(name, value).unwrap_or_else(|e| panic!("{e}"));
    }
    if let Some(scene) = scene {
        pipeline.replace_scene(scene).unwrap_or_else(|e| panic!("{e}"));
    }
    let options = CompileOptions::new(size.0, size.1).showing("ao@gtao").retaining(["gtao_depth_mips", "view_depth"]);
    let plan = pipeline.compile(&options).unwrap_or_else(|e| panic!("{e}")).plan;
    let mut renderer = pipewright::Renderer::new(gpu, &pipeline, plan).unwrap_or_else(|e| panic!("{e}"));
    renderer.render(gpu, 1, false).unwrap_or_else(|e| panic!("{e}"));
    let plan = renderer.executor.plan();
    let (chain, depth) = (plan.texture_by_name("gtao_depth_mips").expect("chain"), plan.texture_by_name("view_depth"));
    let levels = (0..plan.textures[chain.0].mip_levels)
        .map(|level| renderer.executor.read_level(gpu, chain, level).unwrap_or_else(|e| panic!("{e}")))
        .collect();
    let depth = renderer.executor.read(gpu, depth.expect("view_depth")).unwrap_or_else(|e| panic!("{e}"));
    (levels, depth, renderer.read_output(gpu).unwrap_or_else(|e| panic!("{e}")))
}

/// GTAO's depth prefilter (`gtao_prefilter.wgsl`, `gtao_prefilter_down.wgsl`): every texel of every level of
/// `gtao_depth_mips` holds the nearest positive view depth over the G-buffer texels it covers (its footprint composed
/// level by level, computed here from the format's rule) and a G-buffer texel inside that footprint whose depth it is,
/// or (0, 0, 0, 0) where the whole footprint is background. At an odd size, so that 3-texel footprints occur.
#[test]
fn the_gtao_depth_chain_holds_the_nearest_depth_of_each_footprint_and_where_it_is() {
    let (w, h) = (154u32, 87u32);
    let (levels, depth, _) = gtao_prefiltered(&[], None, (w, h));
    assert_eq!((depth.width, depth.height), (w, h));
    assert!(levels.len() >= 6, "{} levels", levels.len());
    let z = |x: u32, y: u32| depth.texels[(y * w + x) as usize][0];
    // The footprint of each texel of the current level in G-buffer texels, as ranges (x, y): each level's texel
    // covers a run of texels of the level above, whose footprints are adjacent runs, so the union is one range.
    let mut above: Vec<(std::ops::Range<u32>, std::ops::Range<u32>)> =
        (0..w * h).map(|i| (i % w..i % w + 1, i / w..i / w + 1)).collect();
    let (mut above_w, mut above_h) = (w, h);
    let (mut checked, mut background, mut off_centre) = (0usize, 0usize, 0usize);
    for (level, data) in levels.iter().enumerate() {
        let (lw, lh) = (data.width, data.height);
        if level > 0 {
            assert_eq!((lw, lh), pipewright::graph::level_size((levels[0].width, levels[0].height), level as u32));
        }
        let mut here = Vec::with_capacity((lw * lh) as usize);
        for y in 0..lh {
            for x in 0..lw {
                let (cols, rows) = (footprint(x, above_w, lw), footprint(y, above_h, lh));
                let first = &above[(rows.start * above_w + cols.start) as usize];
                let last = &above[((rows.end - 1) * above_w + cols.end - 1) as usize];
                let (fx, fy) = (first.0.start..last.0.end, first.1.start..last.1.end);
                let nearest = fy
                    .clone()
                    .flat_map(|gy| fx.clone().map(move |gx| (gx, gy)))
                    .map(|(gx, gy)| z(gx, gy))
                    .filter(|&d| d > 0.0)
                    .fold(f32::INFINITY, f32::min);
                let t = data.texels[(y * lw + x) as usize];
                if nearest.is_infinite() {
                    assert_eq!(t, [0.0; 4], "level {level} ({x}, {y}): all background");
                    background += 1;
                } else {
                    assert_eq!(
                        (t[0], t[3]),
                        (nearest, 1.0),
                        "level {level} ({x}, {y}): nearest depth over {fx:?} × {fy:?}"
                    );
                    let (sx, sy) = (t[1] as u32, t[2] as u32);
                    assert!(t[1] == sx as f32 && t[2] == sy as f32, "level {level} ({x}, {y}): texel {t:?}");
                    assert!(fx.contains(&sx) && fy.contains(&sy), "level {level} ({x}, {y}): {sx}, {sy} outside");
                    assert_eq!(z(sx, sy), nearest, "level {level} ({x}, {y}): the depth at ({sx}, {sy})");
                    off_centre += usize::from(sx != (fx.start + fx.end) / 2 || sy != (fy.start + fy.end) / 2);
                    checked += 1;
                }
                here.push((fx, fy));
            }
        }
        (above, above_w, above_h) = (here, lw, lh);
    }
    eprintln!("{checked} texels with geometry checked, {background} all background, {off_centre} off their centre");
    assert!(checked > 2000 && background > 1000, "{checked} / {background}: the check would be vacuous");
    assert!(off_centre > checked / 2, "only {off_centre} of {checked} nearest texels lie off the footprint centre");
}

/// With the prefilter on at its coarsest (every sample farther than 1 px reads the chain, any slant), GTAO still
/// reads exactly 1 on an open plane seen tilted (45° down with a 60° field of view, so the view depth varies over
/// the whole image) and at a grazing angle (`grazing_80`), and on the default scene it changes the AO (the chain is
/// read at all).
#[test]
fn the_prefiltered_gtao_reads_exactly_one_on_an_open_tilted_plane() {
    let dir = tempfile::tempdir().expect("temp dir");
    let tilted = dir.path().join("tilted_plane.ron");
    std::fs::write(
        &tilted,
        "(camera: (eye: (0.0, 2.0, 0.0), target: (0.0, 0.0, -2.0), fov_y_degrees: 60.0, near: 0.01, far: 1000.0),
          light: (towards_light: (0.3, 1.0, 0.5)),
          objects: [(mesh: Plane(size: (10000.0, 10000.0)))])",
    )
    .expect("write scene");
    let on = [("gtao_mip_levels", "8"), ("gtao_mip_offset", "0"), ("gtao_mip_max_slant", "4")];
    let size = (160, 90);
    for scene in [tilted, root().join("assets/scenes/hard/grazing_80.ron")] {
        let (_, depth, ao) = gtao_prefiltered(&on, Some(&scene), size);
        let covered = depth.texels.iter().filter(|t| t[0] > 0.0).count();
        assert!(covered > 160 * 90 / 2, "{}: only {covered} plane pixels", scene.display());
        let dark: Vec<(usize, f32)> =
            ao.texels.iter().map(|t| t[0]).enumerate().filter(|&(_, a)| a != 1.0).take(5).collect();
        assert!(dark.is_empty(), "{}: AO below 1 on the open plane at (index, AO) {dark:?}", scene.display());
    }
    let (_, _, prefiltered) = gtao_prefiltered(&on, None, size);
    let (_, _, plain) = gtao_prefiltered(&[("gtao_mip_levels", "1")], None, size);
    let changed = prefiltered.texels.iter().zip(&plain.texels).filter(|(a, b)| (a[0] - b[0]).abs() > 1e-3).count();
    assert!(changed > 100, "the prefilter changes the default scene's AO on only {changed} pixels");
}

/// `bench --error-maps` (issue 23): each point keeps the AO it was judged with, and its error map is that AO against
/// the reference: the RMSE recomputed from the kept AO is the point's, and the saved EXR's `error` channel is
/// `ao − reference` on geometry pixels, 0 on sky.
#[test]
fn a_bench_keeps_the_judged_ao_for_its_error_maps() {
    use exr::prelude::FlatSamples;
    let gpu = support::gpu();
    let options = BenchOptions { error_maps: true, ..bench_options(&["pipelines/ssao_toon.ron"], (64, 36), 8) };
    let result = run(gpu, &options).unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(result.error_maps.len(), 1, "one point (the no-AO row has no map), one scene");
    let judged = &result.error_maps[0];
    let (_, reference) = result.references.iter().find(|(name, _)| *name == judged.reference).expect("its reference");
    let error = pipewright::bench::metrics::ao_error(&judged.ao, reference).expect("judged");
    assert_eq!(error.rmse, result.points[0].ao.rmse, "the kept AO is the one the point was judged with");
    let dir = tempfile::tempdir().expect("temp dir");
    let path = pipewright::bench::error_map::save_error_map(dir.path(), &judged.label, &judged.ao, reference)
        .unwrap_or_else(|e| panic!("{e}"));
    let image = support::read_exr(&path);
    let channel = |name: &str| match &image.iter().find(|(n, _)| n == name).expect(name).1 {
        FlatSamples::F32(v) => v.clone(),
        _ => panic!("{name} is not f32"),
    };
    let errors = channel("error");
    let mut covered = 0;
    for (i, (ao, error)) in judged.ao.iter().zip(&errors).enumerate() {
        let expected = if reference.coverage[i] { ao - reference.ao[i] } else { 0.0 };
        assert_eq!(error.to_bits(), expected.to_bits(), "pixel {i}");
        covered += usize::from(reference.coverage[i]);
    }
    assert_eq!(errors.len(), judged.ao.len());
    assert!(covered > 0 && errors.iter().any(|e| *e != 0.0), "some geometry and some error");
    assert_eq!(channel("reference"), reference.ao);
}
