//! Pass state (issue 13, item 4): `blend` and `load` of colour targets. Each blend equation against the CPU's on
//! constant colours (one shader, its colour given per pass with `set`), load versus clear, and the located errors.

mod support;

use std::path::PathBuf;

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

struct Fixture {
    dir: tempfile::TempDir,
}

impl Fixture {
    fn new(text: &str) -> Self {
        let dir = tempfile::tempdir().expect("temp dir");
        std::fs::write(dir.path().join("solid.wgsl"), SOLID_SHADER).expect("write shader");
        std::fs::write(dir.path().join("pipeline.ron"), text).expect("write pipeline");
        Self { dir }
    }

    fn path(&self) -> PathBuf {
        self.dir.path().join("pipeline.ron")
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
