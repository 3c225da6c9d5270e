//! Pass state (issue 13, item 4): `blend` and `load` of colour targets. Each blend equation against the CPU's on
//! constant colours (one shader, its colour given per pass with `set`), load versus clear, and the located errors.

mod support;

use pipewright::graph::CompileOptions;

const SOLID_SHADER: &str = "struct P { color: vec4<f32> }
@group(0) @binding(0) var<uniform> p: P;
@fragment
fn main() -> @location(0) vec4<f32> {
    return p.color;
}
";

const BASE: [f32; 4] = [0.2, 0.4, 0.6, 0.5];
const OVER: [f32; 4] = [0.5, 0.25, 0.125, 0.25];

/// `base` paints BASE into `t`; `over` paints OVER into `t` with `over_state` (e.g. `blend: Additive, load: Load`).
fn pipeline_text(format: &str, over_state: &str) -> String {
    format!(
        r#"(
    textures: {{ "t": (format: {format}) }},
    passes: [
        Fullscreen(name: "base", shader: "solid.wgsl", writes: ["t"], set: {{"color": Vec4(({}, {}, {}, {}))}}),
        Fullscreen(name: "over", shader: "solid.wgsl", writes: ["t"], set: {{"color": Vec4(({}, {}, {}, {}))}}, {over_state}),
    ],
    output: "t",
)
"#,
        BASE[0], BASE[1], BASE[2], BASE[3], OVER[0], OVER[1], OVER[2], OVER[3]
    )
}

struct Fixture(support::Project);

impl std::ops::Deref for Fixture {
    type Target = support::Project;

    fn deref(&self) -> &support::Project {
        &self.0
    }
}

impl Fixture {
    fn new(text: &str) -> Self {
        Self(support::Project::new(&[("solid.wgsl", SOLID_SHADER), ("pipeline.ron", text)]))
    }

    fn error(&self) -> String {
        support::compile_error(&self.path(), (8, 8))
    }

    fn texel(&self) -> [f32; 4] {
        let job = support::Job::default();
        let data = support::render(support::gpu(), &self.path(), (8, 8), &job).unwrap_or_else(|e| panic!("{e}"));
        assert!(data.texels.iter().all(|t| *t == data.texels[0]), "a constant colour everywhere");
        data.texels[0]
    }
}

fn lerp(
    src: [f32; 4],
    dst: [f32; 4],
    src_factor: impl Fn(usize) -> f32,
    dst_factor: impl Fn(usize) -> f32,
) -> [f32; 4] {
    std::array::from_fn(|i| src[i] * src_factor(i) + dst[i] * dst_factor(i))
}

/// The blend equations of the docs, on the CPU: `src` is what the pass writes, `dst` what the target held.
fn expected(blend: &str, src: [f32; 4], dst: [f32; 4]) -> [f32; 4] {
    let a = src[3];
    match blend {
        "Replace" => src,
        "Additive" => lerp(src, dst, |_| 1.0, |_| 1.0),
        // colour: src·a + dst·(1 − a); alpha: a + dst.a·(1 − a)
        "Alpha" => lerp(src, dst, |i| if i < 3 { a } else { 1.0 }, |_| 1.0 - a),
        "Premultiplied" => lerp(src, dst, |_| 1.0, |_| 1.0 - a),
        other => panic!("no blend {other}"),
    }
}

fn assert_close(got: [f32; 4], want: [f32; 4], what: &str) {
    for (g, w) in got.iter().zip(want) {
        assert!((g - w).abs() <= 2e-3, "{what}: got {got:?}, expected {want:?}");
    }
}

#[test]
fn each_blend_equation_over_the_loaded_target_matches_the_cpu() {
    for blend in ["Replace", "Additive", "Alpha", "Premultiplied"] {
        let f = Fixture::new(&pipeline_text("Rgba16Float", &format!("blend: {blend}, load: Load")));
        assert_close(f.texel(), expected(blend, OVER, BASE), blend);
    }
}

#[test]
fn without_load_the_target_is_cleared_first_and_blended_against_the_clear_colour() {
    let f = Fixture::new(&pipeline_text("Rgba16Float", "blend: Additive"));
    assert_close(f.texel(), OVER, "cleared to 0, then OVER added");
    let f = Fixture::new(&pipeline_text("Rgba16Float", "blend: Additive, load: Clear((0.25, 0.25, 0.25, 0.25))"));
    assert_close(f.texel(), expected("Additive", OVER, [0.25; 4]), "cleared to 0.25, then OVER added");
}

#[test]
fn a_loading_pass_keeps_its_writer_alive() {
    let f = Fixture::new(&pipeline_text("Rgba16Float", "blend: Additive, load: Load"));
    let pipeline = pipewright::load(&f.path()).unwrap_or_else(|e| panic!("{e}"));
    let compiled = pipeline.compile(&CompileOptions::new(8, 8)).unwrap_or_else(|e| panic!("{e}"));
    let names: Vec<&str> = compiled.plan.passes.iter().map(|p| p.name.as_str()).collect();
    assert_eq!(names, ["base", "over"], "`over` loads what `base` wrote: neither is culled");
    // Without `load: Load`, `over` overwrites `t` and `base` is culled.
    let f = Fixture::new(&pipeline_text("Rgba16Float", "blend: Additive"));
    let pipeline = pipewright::load(&f.path()).unwrap_or_else(|e| panic!("{e}"));
    let compiled = pipeline.compile(&CompileOptions::new(8, 8)).unwrap_or_else(|e| panic!("{e}"));
    let names: Vec<&str> = compiled.plan.passes.iter().map(|p| p.name.as_str()).collect();
    assert_eq!(names, ["over"]);
}

#[test]
fn blending_into_a_format_that_cannot_blend_is_refused_at_the_format_and_the_blend() {
    let f = Fixture::new(&pipeline_text("Rgba32Float", "blend: Additive, load: Load"));
    let text = f.error();
    assert!(text.contains("pass `over` blends into `t`, whose format Rgba32Float cannot be blended"), "{text}");
    assert!(text.contains("pipeline.ron:2:31"), "the format: {text}");
    // The same file: codespan shows the blend's line (5) under the format's header, with its label.
    assert!(text.contains("5 │") && text.contains("-------- blend: Additive"), "the blend: {text}");
}

#[test]
fn loading_a_target_nothing_wrote_is_a_read_before_write() {
    let text = pipeline_text("Rgba16Float", "blend: Additive, load: Load")
        .replace(r#"Fullscreen(name: "base""#, r#"Fullscreen(name: "base", load: Load"#);
    let text = Fixture::new(&text).error();
    assert!(text.contains("pass `base` reads `t` before anything wrote it this frame"), "{text}");
    assert!(text.contains("pipeline.ron:4:"), "{text}");
}

#[test]
fn a_scene_pass_takes_its_clear_colour_from_clear() {
    let text = r#"(
    scene: Inline((camera: (eye: (0.0, 0.0, 5.0), target: (0.0, 0.0, 0.0)), light: (towards_light: (0.0, 1.0, 0.0)), objects: [])),
    textures: { "t": (format: Rgba8Unorm) },
    passes: [ Scene(name: "draw", shader: "solid.wgsl", writes: ["t"], load: Clear((1.0, 0.0, 0.0, 1.0))) ],
    output: "t",
)"#;
    let text = Fixture::new(text).error();
    assert!(text.contains("a Scene pass clears to its `clear` colour"), "{text}");
    assert!(text.contains("pipeline.ron:4:"), "{text}");
}

/// Writes OVER to both `@location`s.
const TWO_TARGETS_SHADER: &str = "struct P { color: vec4<f32> }
@group(0) @binding(0) var<uniform> p: P;
struct Out { @location(0) a: vec4<f32>, @location(1) b: vec4<f32> }
@fragment
fn main() -> Out {
    return Out(p.color, p.color);
}
";

/// `base` paints BASE into `a` and `b`; `over` paints OVER into both with the pass-level `over_state` and the
/// per-target `targets` map.
fn two_targets(over_state: &str) -> Fixture {
    let text = format!(
        r#"(
    textures: {{ "a": (format: Rgba16Float), "b": (format: Rgba16Float) }},
    passes: [
        Fullscreen(name: "base", shader: "two.wgsl", writes: ["a", "b"], set: {{"color": Vec4(({}, {}, {}, {}))}}),
        Fullscreen(name: "over", shader: "two.wgsl", writes: ["a", "b"], set: {{"color": Vec4(({}, {}, {}, {}))}}, {over_state}),
        Fullscreen(name: "show", shader: "pick.wgsl", reads: ["a", "b"], writes: ["both"]),
    ],
    output: "both",
)
"#,
        BASE[0], BASE[1], BASE[2], BASE[3], OVER[0], OVER[1], OVER[2], OVER[3]
    )
    .replace(r#""b": (format: Rgba16Float) }"#, r#""b": (format: Rgba16Float), "both": (format: Rgba32Float, size: Absolute(2, 1)) }"#);
    let fixture = Fixture::new(&text);
    fixture.write("two.wgsl", TWO_TARGETS_SHADER);
    // Pixel 0 shows `a`, pixel 1 shows `b`.
    let pick = "@group(0) @binding(0) var a: texture_2d<f32>;
@group(0) @binding(1) var b: texture_2d<f32>;
@fragment
fn main(@builtin(position) p: vec4<f32>) -> @location(0) vec4<f32> {
    return select(textureLoad(a, vec2<u32>(0u), 0), textureLoad(b, vec2<u32>(0u), 0), p.x > 1.0);
}
";
    fixture.write("pick.wgsl", pick);
    fixture
}

#[test]
fn each_colour_target_takes_its_own_blend_and_load() {
    // `a` adds onto what it held (its own entry), `b` is replaced (the pass's default): a = BASE + OVER, b = OVER.
    let fixture = two_targets(r#"targets: {"a": (blend: Additive, load: Load)}"#);
    let data = support::render(support::gpu(), &fixture.path(), (4, 4), &support::Job::default()).expect("render");
    let close = |actual: [f32; 4], want: [f32; 4]| actual.iter().zip(want).all(|(x, y)| (x - y).abs() < 1e-3);
    let (a, b) = (data.texels[0], data.texels[1]);
    assert!(close(a, expected("Additive", OVER, BASE)), "a: {a:?}");
    assert!(close(b, expected("Replace", OVER, BASE)), "b: {b:?}");
    // The other way round: the pass adds, `b` opts out to replace and clear.
    let fixture = two_targets(
        r#"blend: Additive, load: Load, targets: {"b": (blend: Replace, load: Clear((0.0, 0.0, 0.0, 0.0)))}"#,
    );
    let data = support::render(support::gpu(), &fixture.path(), (4, 4), &support::Job::default()).expect("render");
    assert!(close(data.texels[0], expected("Additive", OVER, BASE)), "a: {:?}", data.texels[0]);
    assert!(close(data.texels[1], OVER), "b: {:?}", data.texels[1]);
}

#[test]
fn a_target_entry_for_a_texture_the_pass_does_not_write_is_refused() {
    let error = two_targets(r#"targets: {"c": (blend: Additive)}"#).error();
    assert!(error.contains("pass `over` has no colour target `c`"), "{error}");
    assert!(error.contains("pipeline.ron:") && error.contains("\"c\""), "not located at the key:\n{error}");
}

#[test]
fn a_target_that_blends_needs_a_blendable_format_located_at_its_own_entry() {
    let fixture = two_targets(r#"targets: {"a": (blend: Additive, load: Load)}"#);
    let text = std::fs::read_to_string(fixture.path()).expect("read").replacen(
        r#""a": (format: Rgba16Float)"#,
        r#""a": (format: Rgba32Float)"#,
        1,
    );
    std::fs::write(fixture.path(), text).expect("write");
    let error = fixture.error();
    assert!(error.contains("pass `over` blends into `a`, whose format Rgba32Float cannot be blended"), "{error}");
    assert!(error.contains("(blend: Additive"), "not located at the target's entry:\n{error}");
}
