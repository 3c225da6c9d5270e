//! `pipewright tune` and `bench --scenes SET`: the tune never writes over a file, its chosen point's train error is
//! what a fresh bench of the file it wrote measures, and a bench over a set with a validation split reports both
//! splits with the headline from validation. The search itself (budget, convergence) is unit-tested with fake costs
//! in `src/bench/tune/search.rs`.

mod support;

use std::path::{Path, PathBuf};

use pipewright::bench::report::{Split, markdown_table, scene_table};
use pipewright::bench::run::{BenchOptions, run};
use pipewright::bench::tune::{Evaluation, Observer, TuneOptions, space::Dim, tune};

fn root() -> &'static Path {
    support::root()
}

fn scene(name: &str) -> PathBuf {
    root().join("assets/scenes").join(name)
}

/// A pipeline outside the repository: `pipelines/ssao_hemisphere.ron` with its shader and scene paths made
/// absolute, in `dir`.
fn outside_pipeline(dir: &Path) -> PathBuf {
    let text = std::fs::read_to_string(root().join("pipelines/ssao_hemisphere.ron")).expect("read pipeline");
    let text = text
        .replace("\"../shaders/", &format!("\"{}/shaders/", root().display()))
        .replace("\"../assets/", &format!("\"{}/assets/", root().display()));
    let path = dir.join("hemi.ron");
    std::fs::write(&path, text).expect("write pipeline");
    path
}

/// Records what the tune reports.
#[derive(Default)]
struct Recorder {
    searched: Vec<String>,
    lines: Vec<String>,
    judged: bool,
}

impl Observer for Recorder {
    fn searching(&mut self, dims: &[Dim], _: usize) {
        self.searched = dims.iter().map(Dim::name).collect();
    }
    fn evaluated(&mut self, evaluation: &Evaluation) {
        self.lines.push(evaluation.line());
    }
    fn judging(&mut self) {
        self.judged = true;
    }
}

fn bench(pipeline: &Path, scenes: Vec<PathBuf>, validation: Vec<PathBuf>, cache: &Path) -> BenchOptions {
    BenchOptions {
        pipelines: vec![pipeline.to_path_buf()],
        sweeps: Vec::new(),
        size: (48, 27),
        frames: 1,
        rounds: 1,
        scenes,
        validation,
        ao: "ao".into(),
        raw_ao: None,
        baseline: pipeline.to_path_buf(),
        spp: 16,
        radius: 0.5,
        seed: 0,
        progress: false,
        reference_cache: Some(cache.to_path_buf()),
        error_maps: false,
    }
}

/// A tune of a file outside the repository over a two-scene train split and a one-scene validation split: it
/// writes `hemi.tuned-2.ron` because `hemi.tuned.ron` exists, changes none of its inputs, keeps the file's comments,
/// and a fresh bench of what it wrote measures exactly the train error it reported for the chosen point.
#[test]
fn tune_never_writes_over_an_input_and_its_chosen_train_error_is_a_fresh_bench_of_the_written_file() {
    let gpu = support::gpu();
    let dir = tempfile::tempdir().expect("temp dir");
    let pipeline = outside_pipeline(dir.path());
    let taken = dir.path().join("hemi.tuned.ron");
    std::fs::write(&taken, "// the user's own file\n").expect("write");
    let cache = dir.path().join("cache");
    let (train, validation) =
        (vec![scene("default.ron"), scene("hard/thin_and_touching.ron")], vec![scene("hard/edge_cut.ron")]);
    let inputs: Vec<PathBuf> =
        [pipeline.clone(), taken.clone()].into_iter().chain(train.clone()).chain(validation.clone()).collect();
    let before: Vec<Vec<u8>> = inputs.iter().map(|p| std::fs::read(p).expect("read input")).collect();
    let options = TuneOptions {
        pipeline: pipeline.clone(),
        train: train.clone(),
        validation,
        size: (48, 27),
        budget_ms: None,
        evaluations: 8,
        frames: 1,
        rounds: 1,
        ao: "ao".into(),
        spp: 16,
        radius: 0.5,
        seed: 0,
        reference_cache: Some(cache.clone()),
        progress: false,
    };
    let mut recorder = Recorder::default();
    let tuned = tune(gpu, &options, &mut recorder).unwrap_or_else(|e| panic!("{e}"));
    eprintln!("{}\n{}", recorder.lines.join("\n"), tuned.summary().join("\n"));

    assert_eq!(tuned.written, dir.path().join("hemi.tuned-2.ron"), "the first free name");
    for (path, bytes) in inputs.iter().zip(&before) {
        assert_eq!(&std::fs::read(path).expect("read input"), bytes, "{} changed", path.display());
    }
    // What the AO passes read (ssao and blur), not the lighting's or the outlines' uniforms.
    assert!(recorder.searched.contains(&"ssao_radius".to_owned()), "{:?}", recorder.searched);
    assert!(recorder.searched.contains(&"blur.repeat".to_owned()), "{:?}", recorder.searched);
    assert!(!recorder.searched.iter().any(|n| n.starts_with("outline") || n == "shininess"), "{:?}", recorder.searched);
    assert_eq!(recorder.lines.len(), tuned.path.len());
    assert!(tuned.path.len() <= 8 && recorder.judged && tuned.validation.is_some());

    let chosen = tuned.chosen();
    assert!(!chosen.settings.is_empty(), "the search found nothing better than the file: {:?}", recorder.lines);
    let text = std::fs::read_to_string(&tuned.written).expect("read tuned file");
    let original = std::fs::read_to_string(&pipeline).expect("read pipeline");
    assert!(text.starts_with("// pipelines/ssao_hemisphere.ron:"), "the header comment is kept");
    assert_eq!(text.lines().count(), original.lines().count(), "only values change, the layout stays");

    // A fresh bench of the written file (a new process's worth of state: loaded from disk, references from the
    // cache the tune filled) on the train split.
    let fresh = run(gpu, &bench(&tuned.written, train, Vec::new(), &cache)).unwrap_or_else(|e| panic!("{e}"));
    let reported = chosen.train.expect("the chosen point was measured");
    assert_eq!(
        fresh.points[0].ao.rmse.to_bits(),
        reported.rmse.to_bits(),
        "{} vs {}",
        fresh.points[0].ao.rmse,
        reported.rmse
    );
    assert_eq!(fresh.points[0].ao.pixels, reported.pixels);
    let file = tuned.path[0].train.expect("the file was measured");
    assert!(reported.rmse < file.rmse, "the chosen point beats the file on train: {} vs {}", reported.rmse, file.rmse);
}

/// `bench` over a set with a validation split: the headline error is pooled over the validation scene alone, the
/// train split's stands beside it, the per-scene table names each scene's split, and the table's headline column
/// is the validation one.
#[test]
fn a_bench_over_a_split_set_reports_both_splits_with_the_headline_from_validation() {
    let gpu = support::gpu();
    let dir = tempfile::tempdir().expect("temp dir");
    let pipeline = root().join("pipelines/ssao_hemisphere.ron");
    let options = bench(
        &pipeline,
        vec![scene("default.ron"), scene("hard/thin_and_touching.ron")],
        vec![scene("hard/edge_cut.ron")],
        dir.path(),
    );
    let result = run(gpu, &options).unwrap_or_else(|e| panic!("{e}"));
    for p in &result.points {
        let splits: Vec<(&str, Split)> = p.per_scene.iter().map(|s| (s.scene.as_str(), s.split)).collect();
        assert_eq!(
            splits,
            [("default", Split::Train), ("thin_and_touching", Split::Train), ("edge_cut", Split::Validation)],
            "{}",
            p.label
        );
        assert_eq!(p.ao, p.per_scene[2].error, "{}: the headline is the validation scene's", p.label);
        let train = p.train.expect("a train figure");
        let pooled = pipewright::bench::metrics::AoError::pooled(&[p.per_scene[0].error, p.per_scene[1].error]);
        assert_eq!(train, pooled, "{}", p.label);
        assert_ne!(train.rmse, p.ao.rmse, "{}", p.label);
    }
    let table = markdown_table(&result.points);
    assert!(table.contains("| validation AO RMSE | train AO RMSE |"), "{table}");
    let scenes = scene_table(&result.points);
    assert!(scenes.contains("| default (train) | thin_and_touching (train) | edge_cut (validation) |"), "{scenes}");
    // Three references traced and kept on disk, one per scene.
    let cached = std::fs::read_dir(dir.path()).expect("cache").count();
    assert_eq!(cached, 3);
}

/// Bad input to `tune` and `bench --scenes` is a located error with exit code 1, and nothing is written.
#[test]
fn tune_and_bench_refuse_bad_sets_and_pipelines_without_writing() {
    let dir = tempfile::tempdir().expect("temp dir");
    let set = dir.path().join("set.ron");
    std::fs::write(
        &set,
        format!("(\n    train: [\"{}\"],\n    validation: [\"missing.ron\"],\n)\n", scene("default.ron").display()),
    )
    .expect("write set");
    let set = set.to_string_lossy().into_owned();
    let pipeline = outside_pipeline(dir.path());
    let pipeline = pipeline.to_string_lossy().into_owned();
    let cache = dir.path().join("cache").to_string_lossy().into_owned();
    let cases: [(&[&str], &str); 4] = [
        (&["tune", &pipeline, "--scenes", &set, "--reference-cache", &cache], "set.ron:3:18"),
        (&["bench", &pipeline, "--scenes", &set, "--reference-cache", &cache], "set.ron:3:18"),
        (&["bench", &pipeline, "--scenes", &set, "--scene", "assets/scenes/default.ron"], "cannot be used with"),
        (&["tune", &pipeline, "--budget-ms", "0"], "a finite number > 0"),
    ];
    for (args, expected) in cases {
        let output = std::process::Command::new(env!("CARGO_BIN_EXE_pipewright"))
            .current_dir(root())
            .args(args)
            .output()
            .expect("run pipewright");
        let stderr = String::from_utf8_lossy(&output.stderr);
        assert_ne!(output.status.code(), Some(0), "{args:?}: {stderr}");
        assert!(stderr.contains(expected), "{args:?}: expected `{expected}` in\n{stderr}");
        assert!(!stderr.contains("panicked"), "{args:?}: {stderr}");
    }
    let names: Vec<String> = std::fs::read_dir(dir.path())
        .expect("list")
        .map(|e| e.expect("entry").file_name().to_string_lossy().into_owned())
        .collect();
    assert!(!names.iter().any(|n| n.contains("tuned")), "{names:?}");
}
