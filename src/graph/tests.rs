//! Unit tests of the compiler's stages on small pipelines written to a temporary directory: name resolution and
//! "did you mean", culling, ping-pong assignment, aliasing and the read-back check. Every expected value is worked
//! out by hand from the pipeline text of its test (texture ids follow the file's sorted texture names).

use std::collections::BTreeSet;

use super::compiler::Compiler;
use super::*;
use crate::spec::{Filter, LoadedPipeline};

/// Writes a fragment shader that reads nothing.
const GEN: &str =
    "@fragment\nfn main(@location(0) uv: vec2<f32>) -> @location(0) vec4<f32> { return vec4<f32>(uv, 0.0, 1.0); }\n";
/// Reads `src`, writes one target.
const STEP: &str = "@group(0) @binding(0) var src: texture_2d<f32>;
@fragment
fn main(@builtin(position) p: vec4<f32>) -> @location(0) vec4<f32> { return textureLoad(src, vec2<i32>(p.xy), 0); }
";

/// A pipeline in a temporary directory with `gen.wgsl` and `step.wgsl` beside it, plus `extra` shaders.
fn load(ron: &str, extra: &[(&str, &str)]) -> (tempfile::TempDir, LoadedPipeline) {
    let dir = tempfile::tempdir().expect("temp dir");
    for (name, text) in [("gen.wgsl", GEN), ("step.wgsl", STEP)].iter().chain(extra) {
        std::fs::write(dir.path().join(name), text).expect("write shader");
    }
    let path = dir.path().join("pipeline.ron");
    std::fs::write(&path, ron).expect("write pipeline");
    let loaded = crate::spec::load_pipeline(&path).unwrap_or_else(|e| panic!("{e}"));
    (dir, loaded)
}

fn plan(ron: &str, options: &CompileOptions) -> Plan {
    let (_dir, loaded) = load(ron, &[]);
    compile(&loaded, options).unwrap_or_else(|e| panic!("{e}")).plan
}

/// The typed errors the compiler records for `ron` (it must fail).
fn errors(ron: &str, extra: &[(&str, &str)], options: &CompileOptions) -> Vec<GraphError> {
    let (_dir, loaded) = load(ron, extra);
    let mut compiler = Compiler { pipeline: &loaded, options, errors: Vec::new(), warnings: Vec::new() };
    let plan = super::compile::run(&mut compiler, &mut ShaderCache::default());
    assert!(plan.is_none() && !compiler.errors.is_empty(), "expected errors, the pipeline compiled");
    compiler.errors
}

fn unknowns(errors: &[GraphError]) -> Vec<(&'static str, String, Option<String>)> {
    errors
        .iter()
        .filter_map(|e| match e {
            GraphError::Unknown { what, name, suggestion, .. } => Some((*what, name.clone(), suggestion.clone())),
            _ => None,
        })
        .collect()
}

/// A chain a → b → c → d of fullscreen passes.
const CHAIN: &str = r#"(
    textures: { "a": (format: Rgba8Unorm), "b": (format: Rgba8Unorm), "c": (format: Rgba8Unorm), "d": (format: Rgba8Unorm) },
    passes: [
        Fullscreen(name: "p1", shader: "gen.wgsl", writes: ["a"]),
        Fullscreen(name: "p2", shader: "step.wgsl", reads: ["a"], writes: ["b"], bind: {"src": "a"}),
        Fullscreen(name: "p3", shader: "step.wgsl", reads: ["b"], writes: ["c"], bind: {"src": "b"}),
        Fullscreen(name: "p4", shader: "step.wgsl", reads: ["c"], writes: ["d"], bind: {"src": "c"}),
    ],
    output: "d",
)"#;

#[test]
fn names_resolve_to_handles_in_file_order_with_sizes() {
    let ron = r#"(
    textures: {
        "half": (format: Rgba8Unorm, size: Relative(0.5)),
        "odd":  (format: Rgba8Unorm, size: Relative(0.3)),
        "abs":  (format: Rgba8Unorm, size: Absolute(4, 4)),
    },
    samplers: { "linear_clamp": (filter: Nearest, address: Repeat), "mine": (filter: Linear, address: ClampToEdge) },
    passes: [Fullscreen(name: "p", shader: "gen.wgsl", writes: ["half"])],
    output: "half",
)"#;
    let plan = plan(ron, &CompileOptions::new(64, 36));
    // Sorted names: abs, half, odd. Relative(0.5) of 64×36 is 32×18; Relative(0.3) is 19.2×10.8, rounded 19×11.
    let textures: Vec<(&str, (u32, u32))> = plan.textures.iter().map(|t| (t.name.as_str(), t.size)).collect();
    assert_eq!(textures, [("abs", (4, 4)), ("half", (32, 18)), ("odd", (19, 11))]);
    assert_eq!(plan.output.0, TextureId(1));
    assert_eq!(plan.texture_by_name("odd"), Some(TextureId(2)));
    // The four defaults keep their places; the file's `linear_clamp` overrides the first, `mine` comes fifth.
    let samplers: Vec<&str> = plan.samplers.iter().map(|(n, _)| n.as_str()).collect();
    assert_eq!(samplers, ["linear_clamp", "nearest_clamp", "linear_repeat", "nearest_repeat", "mine"]);
    assert_eq!(plan.samplers[0].1.filter, Filter::Nearest);
}

#[test]
fn unknown_names_suggest_the_closest_one_wherever_they_are_written() {
    let sampled = "@group(0) @binding(0) var a: texture_2d<f32>;
@group(0) @binding(1) var linear_clmap: sampler;
struct P { gainn: f32 }
@group(0) @binding(2) var<uniform> params: P;
@fragment
fn main(@location(0) uv: vec2<f32>) -> @location(0) vec4<f32> { return textureSample(a, linear_clmap, uv) * params.gainn; }
";
    let ron = r#"(
    textures: { "a": (format: Rgba8Unorm), "normals": (format: Rgba8Unorm), "final": (format: Rgba8Unorm) },
    uniforms: { "gain": F32(value: 1.0) },
    passes: [
        Fullscreen(name: "p1", shader: "gen.wgsl", writes: ["nromals"]),
        Fullscreen(name: "p2", shader: "sampled.wgsl", reads: ["a", "qqqqqqqq"], writes: ["final"]),
    ],
    output: "final",
)"#;
    let found = unknowns(&errors(ron, &[("sampled.wgsl", sampled)], &CompileOptions::new(8, 8)));
    let some = |s: &str| Some(s.to_owned());
    assert_eq!(
        found,
        [
            ("texture", "nromals".into(), some("normals")),
            ("texture", "qqqqqqqq".into(), None),
            ("sampler", "linear_clmap".into(), some("linear_clamp")),
            ("uniform", "gainn".into(), some("gain")),
        ]
    );

    // The options' names: the output, a retained texture, the pass to stop after (each stops resolution).
    // One edit is allowed per three letters (at least one): `dd` is one from `d`; `fnal` is three from every name.
    let options = CompileOptions::new(8, 8).showing("dd");
    assert_eq!(unknowns(&errors(CHAIN, &[], &options)), [("texture", "dd".into(), some("d"))]);
    let options = CompileOptions::new(8, 8).showing("fnal");
    assert_eq!(unknowns(&errors(CHAIN, &[], &options)), [("texture", "fnal".into(), None)]);
    let options = CompileOptions::new(8, 8).showing("c@p33");
    assert_eq!(unknowns(&errors(CHAIN, &[], &options)), [("pass", "p33".into(), some("p3"))]);
    let options = CompileOptions::new(8, 8).retaining(["bb"]);
    assert_eq!(unknowns(&errors(CHAIN, &[], &options)), [("texture", "bb".into(), some("b"))]);
}

#[test]
fn culling_drops_what_the_output_never_reads_and_keeps_feeders_of_persistent_history() {
    // `side` feeds nothing; `hist` is read by `use` before `feed` writes it, so `feed` matters for the next frame.
    let ron = r#"(
    textures: {
        "hist": (format: Rgba8Unorm, persistent: true),
        "out":  (format: Rgba8Unorm),
        "side": (format: Rgba8Unorm),
        "src":  (format: Rgba8Unorm),
    },
    passes: [
        Fullscreen(name: "make", shader: "gen.wgsl", writes: ["src"]),
        Fullscreen(name: "use", shader: "step.wgsl", reads: ["hist"], writes: ["out"], bind: {"src": "hist"}),
        Fullscreen(name: "side", shader: "step.wgsl", reads: ["src"], writes: ["side"]),
        Fullscreen(name: "feed", shader: "step.wgsl", reads: ["src"], writes: ["hist"]),
    ],
    output: "out",
)"#;
    let plan = plan(ron, &CompileOptions::new(8, 8));
    let kept: Vec<&str> = plan.passes.iter().map(|p| p.name.as_str()).collect();
    assert_eq!(kept, ["make", "use", "feed"]);
    let culled: Vec<(&str, &CullReason)> = plan.culled.iter().map(|c| (c.name.as_str(), &c.reason)).collect();
    assert_eq!(culled, [("side", &CullReason::NotNeeded)]);
    assert!(plan.textures[plan.texture_by_name("side").expect("side").0].physical.is_empty());

    // Stopping after `use` drops `side` and `feed` as after the requested point, keeps `make` out (nothing needs it).
    let plan = self::plan(ron, &CompileOptions::new(8, 8).showing("out@use"));
    let kept: Vec<&str> = plan.passes.iter().map(|p| p.name.as_str()).collect();
    assert_eq!(kept, ["use"]);
    let culled: Vec<(&str, &CullReason)> = plan.culled.iter().map(|c| (c.name.as_str(), &c.reason)).collect();
    assert_eq!(
        culled,
        [
            ("make", &CullReason::NotNeeded),
            ("side", &CullReason::AfterRequestedPoint),
            ("feed", &CullReason::AfterRequestedPoint)
        ]
    );
}

/// `gen` writes `t` (its first GPU texture, P0); `blur` reads and writes `t`, so `t` gets a partner P1 and the
/// iterations alternate P0 → P1, P1 → P0, ... The version left after `repeat` iterations is P1 for odd counts.
#[test]
fn ping_pong_alternates_two_gpu_textures() {
    let ron = |repeat: u32| {
        format!(
            r#"(
    textures: {{ "t": (format: Rgba16Float) }},
    passes: [
        Fullscreen(name: "gen", shader: "gen.wgsl", writes: ["t"]),
        Fullscreen(name: "blur", shader: "step.wgsl", reads: ["t"], writes: ["t"], bind: {{"src": "t"}}, repeat: {repeat}),
    ],
    output: "t",
)"#
        )
    };
    let (p0, p1) = (PhysicalId(0), PhysicalId(1));
    for (repeat, last) in [(1, p1), (2, p0), (3, p1), (10, p0)] {
        let plan = plan(&ron(repeat), &CompileOptions::new(8, 8));
        let labels: Vec<&str> = plan.physical.iter().map(|p| p.label.as_str()).collect();
        assert_eq!(labels, ["t", "t#1"], "repeat {repeat}");
        let set = |reads: Vec<PhysicalId>, writes: Vec<PhysicalId>| IterationTargets {
            read_levels: vec![None; reads.len()],
            reads,
            writes,
            storage: vec![],
            storage_levels: vec![],
            level: 0,
            layer: 0,
            size: (8, 8),
        };
        assert_eq!(plan.passes[0].targets, [set(vec![], vec![p0])]);
        let mut expected = vec![set(vec![p0], vec![p1])];
        if repeat > 1 {
            expected.push(set(vec![p1], vec![p0]));
        }
        assert_eq!(plan.passes[1].targets, expected, "repeat {repeat}: at most two sets");
        assert_eq!(plan.textures[0].last, Some(last), "repeat {repeat}");
        assert_eq!(plan.output, (TextureId(0), last), "repeat {repeat}");
        assert!(plan.frame_end_copies.is_empty(), "not persistent: no copy back");
    }

    // A persistent texture ending the frame in P1 is copied back into P0.
    let persistent = ron(1).replace("(format: Rgba16Float)", "(format: Rgba16Float, persistent: true)");
    let plan = plan(&persistent, &CompileOptions::new(8, 8));
    assert_eq!(plan.frame_end_copies, [FrameEndCopy { from: p1, to: p0 }]);
}

/// Lifetimes in the chain: a passes 1–2, b 2–3, c 3–4, d 4. `c` is born after `a` died and matches its format and
/// size, so it takes `a`'s allocation; `b` overlaps both; `d` is the output and never shared.
#[test]
fn aliasing_shares_disjoint_lifetimes_except_retained_textures() {
    let physical_of = |plan: &Plan, name: &str| plan.textures[plan.texture_by_name(name).expect("name").0].physical[0];
    let allocations = |plan: &Plan| ["a", "b", "c", "d"].map(|n| plan.allocation[physical_of(plan, n).0]);

    let shared = plan(CHAIN, &CompileOptions::new(8, 8));
    assert_eq!(super::alias::lifetimes(&shared), [Some((0, 1)), Some((1, 2)), Some((2, 3)), Some((3, 3))]);
    assert_eq!(allocations(&shared), [0, 1, 0, 2]);
    assert_eq!(shared.total_bytes() * 4, shared.unaliased_bytes() * 3);
    let id = |name: &str| shared.texture_by_name(name).expect("name");
    assert_eq!(shared.readable(id("a")), Err(ReadError::Overwritten { texture: "a".into(), by: "c".into() }));
    for fine in ["b", "c", "d"] {
        assert_eq!(shared.readable(id(fine)), Ok(physical_of(&shared, fine)), "{fine}");
    }

    // Retaining `a` pins it: `c` finds no free allocation (b's is busy until pass 3) and gets its own.
    let retained = plan(CHAIN, &CompileOptions::new(8, 8).retaining(["a"]));
    assert_eq!(retained.retained, BTreeSet::from([TextureId(0)]));
    assert_eq!(allocations(&retained), [0, 1, 2, 3]);
    assert!(retained.readable(id("a")).is_ok());

    let mut options = CompileOptions::new(8, 8);
    options.reuse = false;
    assert_eq!(allocations(&plan(CHAIN, &options)), [0, 1, 2, 3]);
}

#[test]
fn an_unused_texture_is_not_readable() {
    let ron =
        CHAIN.replace(r#""d": (format: Rgba8Unorm) }"#, r#""d": (format: Rgba8Unorm), "spare": (format: R8Unorm) }"#);
    let plan = plan(&ron, &CompileOptions::new(8, 8));
    let spare = plan.texture_by_name("spare").expect("spare");
    assert_eq!(plan.readable(spare), Err(ReadError::NotAllocated { texture: "spare".into() }));
}

#[test]
fn the_printed_plan_numbers_lifetimes_as_the_pass_list_does() {
    // p2 disabled and p3 made to read `a`: the pass list says 1, 3, 4 (the file's numbers), and `a`, used by p1 and
    // p3, lives over "passes 1..=3", not over positions 1..=2 among the surviving passes.
    let ron = CHAIN
        .replace(r#"Fullscreen(name: "p2", shader: "step.wgsl", reads: ["a"], writes: ["b"], bind: {"src": "a"})"#,
            r#"Fullscreen(name: "p2", shader: "step.wgsl", reads: ["a"], writes: ["b"], bind: {"src": "a"}, enabled: false)"#)
        .replace(r#"reads: ["b"], writes: ["c"], bind: {"src": "b"}"#, r#"reads: ["a"], writes: ["c"], bind: {"src": "a"}"#);
    let printed = plan(&ron, &CompileOptions::new(8, 8)).to_string();
    assert!(printed.contains("   3. p3"), "{printed}");
    let line =
        printed.lines().find(|l| l.trim_start().starts_with("a ") && l.contains("passes")).expect("a's lifetime");
    assert!(line.contains("passes 1..=3"), "numbered as the pass list: {line}\n{printed}");
}

#[test]
fn a_capture_point_is_the_version_its_pass_leaves() {
    // `a` ping-pongs: p1 writes it, p2 reads and rewrites it; after p1 it is in its first GPU texture, after p2 in
    // the second. A disabled pass and an unknown one are refused with why.
    let ron = r#"(
    textures: { "a": (format: Rgba8Unorm) },
    passes: [
        Fullscreen(name: "p1", shader: "gen.wgsl", writes: ["a"]),
        Fullscreen(name: "p2", shader: "step.wgsl", reads: ["a"], writes: ["a"], bind: {"src": "a"}),
        Fullscreen(name: "off", shader: "step.wgsl", reads: ["a"], writes: ["a"], bind: {"src": "a"}, enabled: false),
    ],
    output: "a",
)"#;
    let plan = plan(ron, &CompileOptions::new(8, 8));
    let a = plan.texture_by_name("a").expect("a");
    let versions = &plan.textures[a.0].physical;
    assert_eq!(versions.len(), 2, "ping-pong");
    let after_p1 = plan.capture_point(a, "p1", 0).expect("p1 runs");
    let after_p2 = plan.capture_point(a, "p2", 0).expect("p2 runs");
    assert_eq!((after_p1.after, after_p2.after), (0, 1));
    assert_ne!(after_p1.physical, after_p2.physical, "p2 wrote the other GPU texture");
    assert_eq!(Some(after_p2.physical), plan.textures[a.0].last, "after the last writer: the final version");
    assert_eq!(
        plan.capture_point(a, "off", 0),
        Err(CaptureError::Culled { pass: "off".into(), reason: "disabled".into() })
    );
    assert_eq!(plan.capture_point(a, "nope", 0), Err(CaptureError::NoPass { pass: "nope".into() }));
    assert!(matches!(plan.capture_point(a, "p1", 1), Err(CaptureError::NoLevel { levels: 1, level: 1, .. })));
}
