//! The hard-case suite (`src/hard_cases/`): every pipeline file × every hard scene, on the adapter the environment
//! pins (lavapipe in CI). Every check must pass except the documented properties of the paper's method
//! (`known_properties` in `assets/hard-cases.ron`, matched by the shaders each plan runs), and for each of those every
//! pipeline running the shader named as its fix (instead of the one with the property) must pass the same check on
//! the same scene. The report is written to `<target>/hard-cases/*.md` for inspection;
//! `docs/hard-cases.md` is regenerated with `pipewright hard-cases` (see the doc's header).

mod support;

use std::path::PathBuf;

use pipewright::hard_cases::{self, HARD_SCENES, Status, SuiteOptions, SuiteReport};

fn report_dir() -> PathBuf {
    support::artifacts_dir().parent().map(|p| p.join("hard-cases")).unwrap_or_else(support::scratch_dir)
}

/// Fails with every unexpected failure listed; checks that each known property's fix passes.
fn assert_passes(report: &SuiteReport, label: &str) {
    let dir = report_dir();
    std::fs::create_dir_all(&dir).expect("create report dir");
    let path = dir.join(format!("{label}.md"));
    std::fs::write(&path, report.to_string()).expect("write report");
    println!("{report}\nreport written to {}", path.display());

    let failures = report.failures();
    assert!(
        failures.is_empty(),
        "{} checks failed (not known properties of the paper's method): {failures:#?}\nsee {}",
        failures.len(),
        path.display()
    );
    // Every known property must be shown fixed by its variant on the same scene: a fix missing from the report is a
    // failure, not a skip.
    for case in &report.cases {
        for result in case.checks.iter().filter(|r| r.status == Status::Known) {
            let known =
                report.contract.known_property(&case.shaders, &case.scene, result.check).expect("known property");
            let fixes: Vec<_> =
                report.cases.iter().filter(|c| c.scene == case.scene && known.fixed_in(&c.shaders)).collect();
            assert!(
                !fixes.is_empty(),
                "{} on {}: {} is a known property of {} fixed by {}, which no pipeline of this run runs on that scene",
                case.pipeline,
                case.scene,
                result.check,
                known.shader,
                known.fixed_by
            );
            for fix in fixes {
                let fixed = fix.get(result.check).expect("same checks");
                assert_eq!(
                    fixed.status,
                    Status::Pass,
                    "{} on {}: {} is a known property of {} fixed by {}, but {} (which runs it) measures {} (bound {})",
                    case.pipeline,
                    case.scene,
                    result.check,
                    known.shader,
                    known.fixed_by,
                    fix.pipeline,
                    fixed.value,
                    result.check.bound()
                );
            }
        }
    }
}

#[test]
fn hard_scene_list_matches_the_folder() {
    let dir = support::root().join(hard_cases::scenes::SCENE_DIR);
    let mut files: Vec<String> = std::fs::read_dir(&dir)
        .expect("read assets/scenes/hard")
        .map(|e| e.expect("entry").path())
        .filter(|p| p.extension().is_some_and(|e| e == "ron"))
        .map(|p| support::stem(&p))
        .collect();
    files.sort();
    let mut listed: Vec<String> = HARD_SCENES.iter().map(|s| s.name.to_owned()).collect();
    listed.sort();
    assert_eq!(files, listed, "every scene file must be in HARD_SCENES (with what it provokes) and vice versa");
    let contract = hard_cases::Contract::load(support::root()).unwrap_or_else(|e| panic!("{e}"));
    assert!(!contract.known_properties.is_empty(), "the contract lists the paper's known properties");
    for known in &contract.known_properties {
        for shader in [&known.shader, &known.fixed_by] {
            let path = support::root().join("shaders").join(shader);
            assert!(path.is_file(), "known property names {shader}, which is not in shaders/: {}", known.why);
        }
        for scene in &known.scenes {
            assert!(HARD_SCENES.iter().any(|s| s.name == scene), "known property names unknown scene {scene}");
        }
    }
}

/// Every pipeline on every hard scene that the project generates itself (no shared models needed).
#[test]
fn every_pipeline_is_stable_on_the_hard_scenes() {
    let gpu = support::gpu();
    let options = SuiteOptions::all(support::root(), None).unwrap_or_else(|e| panic!("{e}"));
    let report = hard_cases::run_suite(gpu, support::root(), &options).unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(report.cases.len(), options.pipelines.len() * HARD_SCENES.iter().filter(|s| !s.needs_models).count());
    assert_passes(&report, "generated-scenes");
}

/// The real meshes (bunny, fandisk, the Cornell box at native scale). Fails, never skips, when the folder is wrong.
#[test]
#[ignore = "reads ../shared/models: set PIPEWRIGHT_MODELS (.ci/run does) and run with --include-ignored"]
fn every_pipeline_is_stable_on_the_real_meshes() {
    let models = std::env::var_os("PIPEWRIGHT_MODELS")
        .map(PathBuf::from)
        .expect("PIPEWRIGHT_MODELS must point at the shared models folder (../shared/models) for this test");
    assert!(models.is_dir(), "PIPEWRIGHT_MODELS={} is not a folder", models.display());
    let gpu = support::gpu();
    let mut options = SuiteOptions::all(support::root(), Some(models)).unwrap_or_else(|e| panic!("{e}"));
    options.scenes = HARD_SCENES.iter().filter(|s| s.needs_models).collect();
    let report = hard_cases::run_suite(gpu, support::root(), &options).unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(report.cases.len(), options.pipelines.len() * options.scenes.len());
    assert_passes(&report, "real-meshes");
}
