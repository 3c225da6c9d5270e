//! Mutation fuzzing on stable Rust, no GPU: pipeline files (spec parse + graph compile + scene), WGSL (include
//! expansion, naga, reflection), OBJ/MTL files and scene files, each seeded from the files the repository ships;
//! GLSL shaders, compute passes with storage declarations, image headers and live scripts (`fuzz/more.rs`).
//! Mutations: byte flips, truncations, deletions, splices from other seeds, repeated ranges, huge / NaN / infinite
//! numbers, deep nesting, `#include` cycles.
//!
//! Every case must end without a panic, within [`CASE_LIMIT`], and every error must point into a registered file at
//! a line and column inside it. `cargo test --test fuzz` runs [`DEFAULT_CASES`] cases per target; set
//! `PIPEWRIGHT_FUZZ_CASES=N` for N per target (and `PIPEWRIGHT_FUZZ_SEED` for another sequence), run with
//! `--nocapture` to see the case count, time and outcome classes. A failing case is saved under
//! `target/tmp/fuzz-failures/` (see docs/fuzzing.md).

use std::collections::BTreeMap;
use std::panic::{AssertUnwindSafe, catch_unwind};
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

use pipewright::diag::{Report, Sources};
use pipewright::graph::{CompileOptions, ShaderCache};
use pipewright::limits::DeviceLimits;
use pipewright::mesh::{AttributeNeeds, MeshError, ObjOptions};

/// Cases per target in a plain `cargo test`.
const DEFAULT_CASES: usize = 750;
/// Longest one case may take (a hang or quadratic blow-up shows here; normal cases take milliseconds).
const CASE_LIMIT: Duration = Duration::from_secs(20);
/// Mutated inputs are cut to this size, so a case stays cheap.
const MAX_INPUT: usize = 256 << 10;

/// splitmix64: small, seedable, good enough to pick mutations.
struct Rng(u64);

impl Rng {
    fn next(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9e37_79b9_7f4a_7c15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        z ^ (z >> 31)
    }

    fn below(&mut self, n: usize) -> usize {
        if n == 0 { 0 } else { (self.next() % n as u64) as usize }
    }

    fn pick<'a, T>(&mut self, items: &'a [T]) -> &'a T {
        &items[self.below(items.len())]
    }
}

/// Tokens worth inserting: numbers at and past every limit, non-finite values, nesting, quotes, includes.
fn dictionary() -> Vec<Vec<u8>> {
    let mut words: Vec<Vec<u8>> = [
        "NaN",
        "inf",
        "-inf",
        "-0.0",
        "1e39",
        "-1e39",
        "4294967295",
        "4294967296",
        "18446744073709551616",
        "-2147483649",
        "0",
        "3345",
        "1e-45",
        "\"",
        ")",
        "]",
        "}",
        ",",
        "Some(",
        "None",
        "#include \"case.wgsl\"\n",
        "#include \"cycle.wgsl\"\n",
        "#include \"/dev/zero\"\n",
        "#include \"missing.wgsl\"\n",
        "f 1 2\n",
        "f -1 -2 -3\n",
        "f 0 1 2\n",
        "v nan 0 0\n",
        "vn 0 0 0\n",
        "mtllib case.mtl\n",
        "usemtl m\n",
        "Kd nan 0 0\n",
        "Kd 1\n",
        "\u{feff}",
        "\u{fffd}",
    ]
    .iter()
    .map(|w| w.as_bytes().to_vec())
    .collect();
    for (open, close, depth) in [("(", ")", 300), ("[", "]", 300), ("{", "}", 200), ("(", "", 5000)] {
        words.push(format!("{}x{}", open.repeat(depth), close.repeat(depth)).into_bytes());
    }
    words.push(vec![b'x'; 1].into_iter().chain(" + x".repeat(30_000).into_bytes()).collect());
    words.push(vec![0xff, 0xfe, 0x00, 0xc3]);
    words
}

/// One to four mutations of `seed`.
fn mutate(rng: &mut Rng, seed: &[u8], seeds: &[Vec<u8>], dictionary: &[Vec<u8>]) -> Vec<u8> {
    let mut bytes = seed.to_vec();
    for _ in 0..1 + rng.below(4) {
        let len = bytes.len();
        let at = rng.below(len + 1);
        match rng.below(8) {
            0 if len > 0 => {
                let i = rng.below(len);
                bytes[i] ^= 1 << rng.below(8);
            }
            1 => bytes.truncate(at),
            2 => {
                let end = (at + 1 + rng.below(64)).min(len);
                bytes.drain(at..end.max(at));
            }
            3 => {
                let other = rng.pick(seeds);
                let start = rng.below(other.len());
                let end = (start + 1 + rng.below(256)).min(other.len());
                bytes.splice(at..at, other[start..end].iter().copied());
            }
            4 => {
                let end = (at + 1 + rng.below(32)).min(len);
                let piece = bytes[at.min(end)..end].to_vec();
                for _ in 0..rng.below(200) {
                    bytes.splice(at..at, piece.iter().copied());
                }
            }
            5 => {
                // Replace a number by a dictionary number.
                let digits: Vec<usize> = (0..len).filter(|&i| bytes[i].is_ascii_digit()).collect();
                if !digits.is_empty() {
                    let start = *rng.pick(&digits);
                    let end = (start..len).find(|&i| !bytes[i].is_ascii_digit() && bytes[i] != b'.').unwrap_or(len);
                    bytes.splice(start..end, rng.pick(&dictionary[..13]).iter().copied());
                }
            }
            _ => bytes.splice(at..at, rng.pick(dictionary).iter().copied()).for_each(drop),
        }
        bytes.truncate(MAX_INPUT);
    }
    bytes
}

/// What one case ended in.
enum Outcome {
    Ok { warnings: usize },
    Error(String),
}

/// A case that broke a rule: what and the input.
struct Finding {
    target: &'static str,
    problem: String,
    input: Vec<u8>,
}

/// Checks that every diagnostic of `report` points inside a registered file; returns the outcome class.
fn located(report: &Report) -> Result<String, String> {
    let first = report.diagnostics.first().ok_or("an error report without diagnostics")?;
    for diagnostic in &report.diagnostics {
        let label = diagnostic.labels.first().ok_or_else(|| format!("no location: {}", diagnostic.message))?;
        let text = report.sources.text(label.file_id);
        if report.sources.path(label.file_id).as_os_str().is_empty() {
            return Err(format!("label in an unregistered file: {}", diagnostic.message));
        }
        if label.range.start > text.len() || label.range.end > text.len() || label.range.start > label.range.end {
            return Err(format!("span {:?} outside a {}-byte file: {}", label.range, text.len(), diagnostic.message));
        }
        let (line, column) = report.sources.line_column(label.file_id, label.range.start);
        let lines = text.split('\n').count();
        if line == 0 || line > lines || column == 0 {
            return Err(format!("line {line} column {column} outside the file: {}", diagnostic.message));
        }
    }
    Ok(class(&first.message))
}

/// The outcome class of an error message: its kind without the names in it.
fn class(message: &str) -> String {
    for prefix in ["invalid RON", "WGSL parse error", "WGSL validation error", "cannot read", "#include cycle"] {
        if message.starts_with(prefix) {
            return prefix.to_owned();
        }
    }
    // Drop what the file named (`quoted` names, numbers, paths), keep the kind of message.
    let unquoted: String = message.split('`').step_by(2).collect::<Vec<_>>().join(" ");
    let named = |w: &&str| w.contains('/') || w.contains("inf") || w.contains("NaN") || w.contains(char::is_numeric);
    let words: Vec<&str> = unquoted.split_whitespace().filter(|w| !named(w)).take(5).collect();
    words.join(" ")
}

/// A mesh error's location, checked against the OBJ text.
fn mesh_located(error: &MeshError, text: &str) -> Result<String, String> {
    match error {
        MeshError::Obj { line, column, message, .. } => {
            let Some(raw) = text.lines().nth(line.wrapping_sub(1)) else {
                return Err(format!("OBJ line {line} outside the file: {message}"));
            };
            if *column == 0 || *column > raw.chars().count() + 1 {
                return Err(format!("OBJ column {column} outside line {line}: {message}"));
            }
            Ok("OBJ error".to_owned())
        }
        MeshError::Io { .. } => Ok("OBJ unreadable".to_owned()),
        MeshError::Empty { .. } => Ok("OBJ without triangles".to_owned()),
        MeshError::BadParameter { .. } | MeshError::Invalid { .. } => Ok("mesh parameter".to_owned()),
    }
}

/// The scratch copy of the repository's inputs the cases run in.
struct Workspace {
    dir: tempfile::TempDir,
}

impl Workspace {
    fn new() -> Self {
        let dir = tempfile::tempdir().expect("temp dir");
        let root = Path::new(env!("CARGO_MANIFEST_DIR"));
        for sub in ["shaders", "assets/scenes", "assets/scenes/hard", "assets/scenes/hard/meshes", "pipelines"] {
            std::fs::create_dir_all(dir.path().join(sub)).expect("mkdir");
            for entry in std::fs::read_dir(root.join(sub)).expect("read dir") {
                let path = entry.expect("entry").path();
                if path.is_file() {
                    std::fs::copy(&path, dir.path().join(sub).join(path.file_name().expect("name"))).expect("copy");
                }
            }
        }
        std::fs::write(dir.path().join("shaders/cycle.wgsl"), "#include \"case.wgsl\"\n").expect("write");
        Self { dir }
    }

    fn path(&self, relative: &str) -> PathBuf {
        self.dir.path().join(relative)
    }
}

fn seeds(dir: &Path, extension: &str) -> Vec<Vec<u8>> {
    let mut paths: Vec<PathBuf> = std::fs::read_dir(dir)
        .expect("read seeds")
        .map(|e| e.expect("entry").path())
        .filter(|p| p.extension().is_some_and(|e| e == extension) && !p.ends_with(format!("case.{extension}")))
        .collect();
    paths.sort();
    paths.iter().map(|p| std::fs::read(p).expect("read seed")).collect()
}

const OBJ_SEEDS: [&str; 2] = [
    "mtllib case.mtl\no quad\nv 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nvt 0 0\nvt 1 0\nvt 1 1\nvt 0 1\nvn 0 0 1\nusemtl m\n\
     f 1/1/1 2/2/1 3/3/1 4/4/1\ng back\nf -1 -2 -3\n",
    "# cube\nv -1 -1 -1\nv 1 -1 -1\nv 1 1 -1\nv -1 1 -1\nv -1 -1 1\nv 1 -1 1\nv 1 1 1\nv -1 1 1\n\
     f 1 4 3 2\nf 5 6 7 8\nf 1 2 6 5\nf 2 3 7 6\nf 3 4 8 7\nf 4 1 5 8\nl 1 2\np 3\n",
];
const MTL_SEED: &str = "newmtl m\nKa 0 0 0\nKd 0.8 0.2 0.1\nKs 1 1 1\nNs 10\nd 1\n";

/// The targets: each writes its input into the workspace and runs the library on it.
#[derive(Clone, Copy)]
enum Target {
    Pipeline,
    Shader,
    Obj,
    Scene,
    Glsl,
    Compute,
    Image,
    Script,
}

#[path = "fuzz/more.rs"]
mod more;

impl Target {
    fn name(self) -> &'static str {
        match self {
            Target::Pipeline => "pipeline (spec + graph + scene)",
            Target::Shader => "shader (include + naga + reflection)",
            Target::Obj => "OBJ + MTL",
            Target::Scene => "scene file + meshes",
            Target::Glsl => "GLSL shader (.frag, .comp)",
            Target::Compute => "compute pass (storage textures + buffers)",
            Target::Image => "image header (PNG, JPEG, HDR init)",
            Target::Script => "live script",
        }
    }

    fn seeds(self, workspace: &Workspace) -> Vec<Vec<u8>> {
        match self {
            Target::Pipeline => seeds(&workspace.path("pipelines"), "ron"),
            Target::Shader => seeds(&workspace.path("shaders"), "wgsl"),
            Target::Obj => {
                let mut all: Vec<Vec<u8>> = OBJ_SEEDS.iter().map(|s| s.as_bytes().to_vec()).collect();
                all.extend(seeds(&workspace.path("assets/scenes/hard/meshes"), "obj"));
                all
            }
            Target::Scene => {
                let mut all = seeds(&workspace.path("assets/scenes"), "ron");
                all.extend(seeds(&workspace.path("assets/scenes/hard"), "ron"));
                all
            }
            Target::Glsl => {
                let mut all = seeds(&workspace.path("shaders"), "frag");
                all.extend(seeds(&workspace.path("shaders"), "glsl"));
                all.push(more::GLSL_COMPUTE_SEED.as_bytes().to_vec());
                all
            }
            Target::Compute => more::compute_seeds(),
            Target::Image => more::image_seeds(),
            Target::Script => more::SCRIPT_SEEDS.iter().map(|s| s.as_bytes().to_vec()).collect(),
        }
    }

    /// Runs one case on `input`; `Err` is a broken rule.
    fn run(
        self,
        workspace: &Workspace,
        input: &[u8],
        extra: &[u8],
        cache: &mut ShaderCache,
    ) -> Result<Outcome, String> {
        let limits = DeviceLimits::webgpu_default();
        let report = |report: Report| located(&report).map(Outcome::Error);
        match self {
            Target::Pipeline => {
                let path = workspace.path("pipelines/case.ron");
                std::fs::write(&path, input).map_err(|e| e.to_string())?;
                let pipeline = match pipewright::load(&path) {
                    Ok(pipeline) => pipeline,
                    Err(pipewright::Error::File(error)) => return report(error),
                    Err(other) => return Err(format!("not a file error: {other}")),
                };
                // A fresh cache per case: a cached shader's spans index the registry of the case that parsed it.
                *cache = ShaderCache::default();
                let compiled = match pipeline.compile_with_cache(&CompileOptions::new(64, 48), cache) {
                    Ok(compiled) => compiled,
                    Err(pipewright::Error::File(error)) => return report(error),
                    Err(other) => return Err(format!("not a file error: {other}")),
                };
                match pipeline.load_scene_within(&compiled.plan, Some(&limits)) {
                    Ok(scene) => Ok(Outcome::Ok { warnings: scene.map_or(0, |s| s.warnings.len()) }),
                    Err(pipewright::Error::File(error)) => report(error),
                    Err(other) => Err(format!("not a file error: {other}")),
                }
            }
            Target::Shader => {
                let path = workspace.path("shaders/case.wgsl");
                std::fs::write(&path, input).map_err(|e| e.to_string())?;
                let sources = Sources::new();
                match pipewright::shader::load_shader(&sources, &path, None) {
                    Ok(_) => Ok(Outcome::Ok { warnings: 0 }),
                    Err(error) => report(error.into_report(&sources)),
                }
            }
            Target::Obj => {
                let path = workspace.path("assets/scenes/hard/meshes/case.obj");
                std::fs::write(&path, input).map_err(|e| e.to_string())?;
                std::fs::write(workspace.path("assets/scenes/hard/meshes/case.mtl"), extra)
                    .map_err(|e| e.to_string())?;
                let needs =
                    AttributeNeeds { normals: input.len().is_multiple_of(2), uvs: input.len().is_multiple_of(3) };
                let options = ObjOptions { needs, crease_degrees: input.len().is_multiple_of(5).then_some(30.0) };
                let text = String::from_utf8_lossy(input.strip_prefix("\u{feff}".as_bytes()).unwrap_or(input));
                match pipewright::mesh::load_obj(&path, &options) {
                    Ok(loaded) => {
                        let mtl = String::from_utf8_lossy(extra);
                        let lines = |w: &pipewright::mesh::MeshWarning| {
                            let named = if w.path.extension().is_some_and(|e| e == "mtl") { &mtl } else { &text };
                            named.split('\n').count()
                        };
                        if let Some(w) = loaded.warnings.iter().find(|w| w.line > lines(w)) {
                            return Err(format!("warning past the end of the file: {w}"));
                        }
                        if let Some(problem) = loaded.meshes.iter().find_map(|m| m.validate().err()) {
                            return Err(format!("an invalid mesh was returned: {problem}"));
                        }
                        Ok(Outcome::Ok { warnings: loaded.warnings.len() })
                    }
                    Err(error) => mesh_located(&error, &text).map(Outcome::Error),
                }
            }
            Target::Scene => {
                let path = workspace.path("assets/scenes/hard/case.ron");
                std::fs::write(&path, input).map_err(|e| e.to_string())?;
                let sources = Sources::new();
                let source = match pipewright::spec::load_scene_file(&sources, &path, None) {
                    Ok(source) => source,
                    Err(error) => return report(error),
                };
                match pipewright::scene::build_scene_within(&source, AttributeNeeds::ALL, &sources, Some(&limits)) {
                    Ok(scene) => Ok(Outcome::Ok { warnings: scene.warnings.len() }),
                    Err(error) => report(error),
                }
            }
            Target::Glsl => more::glsl(workspace, input),
            Target::Compute => more::compute(workspace, input),
            Target::Image => more::image(workspace, input),
            Target::Script => more::script(workspace, input),
        }
    }
}

/// Runs `cases` mutated inputs of `target`; returns the outcome classes and the broken rules.
fn campaign(target: Target, cases: usize, seed: u64) -> (BTreeMap<String, usize>, Vec<Finding>, Duration) {
    let workspace = Workspace::new();
    let seeds = target.seeds(&workspace);
    assert!(!seeds.is_empty(), "{}: no seed files", target.name());
    let dictionary = dictionary();
    let mut rng = Rng(seed ^ target as u64);
    let mut classes = BTreeMap::new();
    let mut findings = Vec::new();
    let mut slowest = Duration::ZERO;
    let mut cache = ShaderCache::default();
    for _ in 0..cases {
        let seed_input = rng.pick(&seeds).clone();
        let input = mutate(&mut rng, &seed_input, &seeds, &dictionary);
        let extra = mutate(&mut rng, MTL_SEED.as_bytes(), &[MTL_SEED.as_bytes().to_vec()], &dictionary);
        let started = Instant::now();
        let result = catch_unwind(AssertUnwindSafe(|| target.run(&workspace, &input, &extra, &mut cache)));
        let took = started.elapsed();
        slowest = slowest.max(took);
        let problem = match result {
            Ok(Ok(Outcome::Ok { warnings: 0 })) => {
                *classes.entry("ok".to_owned()).or_insert(0) += 1;
                None
            }
            Ok(Ok(Outcome::Ok { .. })) => {
                *classes.entry("ok with warnings".to_owned()).or_insert(0) += 1;
                None
            }
            Ok(Ok(Outcome::Error(class))) => {
                *classes.entry(format!("error: {class}")).or_insert(0) += 1;
                None
            }
            Ok(Err(problem)) => Some(problem),
            Err(panic) => Some(format!(
                "panic: {}",
                panic
                    .downcast_ref::<String>()
                    .cloned()
                    .or_else(|| panic.downcast_ref::<&str>().map(|s| s.to_string()))
                    .unwrap_or_default()
            )),
        };
        let problem = problem.or_else(|| (took > CASE_LIMIT).then(|| format!("took {took:?}")));
        if let Some(problem) = problem {
            findings.push(Finding { target: target.name(), problem, input });
        }
    }
    (classes, findings, slowest)
}

fn save(findings: &[Finding]) -> Vec<String> {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join("fuzz-failures");
    let _ = std::fs::create_dir_all(&dir);
    findings
        .iter()
        .enumerate()
        .map(|(i, f)| {
            let path = dir.join(format!("{i}.input"));
            let _ = std::fs::write(&path, &f.input);
            format!("{}: {} (input saved to {})", f.target, f.problem, path.display())
        })
        .collect()
}

#[test]
fn mutated_inputs_never_panic_hang_or_lose_their_location() {
    let cases = std::env::var("PIPEWRIGHT_FUZZ_CASES").ok().and_then(|n| n.parse().ok()).unwrap_or(DEFAULT_CASES);
    let seed = std::env::var("PIPEWRIGHT_FUZZ_SEED").ok().and_then(|n| n.parse().ok()).unwrap_or(15);
    let mut all_findings = Vec::new();
    let started = Instant::now();
    let targets = [
        Target::Pipeline,
        Target::Shader,
        Target::Obj,
        Target::Scene,
        Target::Glsl,
        Target::Compute,
        Target::Image,
        Target::Script,
    ];
    for target in targets {
        let (classes, findings, slowest) = campaign(target, cases, seed);
        let total: usize = classes.values().sum::<usize>() + findings.len();
        println!("{}: {total} cases, slowest {slowest:.2?}, {} broken rules", target.name(), findings.len());
        for (class, count) in &classes {
            println!("    {count:>7}  {class}");
        }
        // Each target must reach both sides: a fuzzer that only ever fails parsing tests nothing deeper.
        assert!(classes.keys().any(|c| c.starts_with("ok")), "{}: no case succeeded: {classes:?}", target.name());
        assert!(classes.keys().any(|c| c.starts_with("error")), "{}: no case failed: {classes:?}", target.name());
        all_findings.extend(findings);
    }
    println!("{} targets × {cases} cases in {:.1?} (seed {seed})", targets.len(), started.elapsed());
    let saved = save(&all_findings);
    assert!(saved.is_empty(), "{} broken rules:\n{}", saved.len(), saved.join("\n"));
}
