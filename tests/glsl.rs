//! GLSL passes (issue 13, item 8): a GLSL Fullscreen pass against a CPU expectation and the WGSL pass that computes
//! the same, a GLSL compute pass (storage image), every refusal and mismatch as rendered, located text (through an
//! `#include` too), `pipewright check` on the shipped GLSL pipeline, and that pipeline against `ssao_toon.ron`.

mod support;

use std::process::Command;

use pipewright::gpu::TextureData;

/// A scratch project: a pipeline file and its shaders in a temporary directory.
struct Fixture(support::Project);

impl std::ops::Deref for Fixture {
    type Target = support::Project;

    fn deref(&self) -> &support::Project {
        &self.0
    }
}

impl Fixture {
    /// The files of [`FILES`], each with its edits applied (`(file, from, to)`), and `pipeline.ron`.
    fn new(pipeline: &str, edits: &[(&str, &str, &str)]) -> Self {
        let fixture = Self(support::Project::new(&[]));
        for (name, text) in FILES.iter().chain([("pipeline.ron", pipeline)].iter()) {
            let mut text = (*text).to_owned();
            for (_, from, to) in edits.iter().filter(|(file, _, _)| file == name) {
                assert!(text.contains(from), "`{from}` is not in {name}");
                text = text.replacen(from, to, 1);
            }
            fixture.write(name, &text);
        }
        fixture
    }

    /// The rendered error of compiling at 37×21 (panics if it compiled).
    fn error(&self) -> String {
        support::compile_error(&self.path(), SIZE)
    }

    /// The 1-based line of the first line of `file` containing `needle`, as written to disk.
    fn line_of(&self, file: &str, needle: &str) -> usize {
        let text = std::fs::read_to_string(self.dir().join(file)).expect("fixture file");
        1 + text.lines().position(|l| l.contains(needle)).unwrap_or_else(|| panic!("`{needle}` not in {file}"))
    }
}

/// Not a multiple of the 8×8 workgroup, and not square, so a swapped axis or a missed bounds check shows.
const SIZE: (u32, u32) = (37, 21);

/// The runner's full-screen triangle gives `uv` at @location(0); GLSL reads it as an `in`.
const GEN_FRAG: &str = "#version 450
layout(location = 0) in vec2 uv;
layout(location = 0) out vec4 colour;
void main() {
    colour = vec4(uv, 0.0, 1.0);
}
";

/// Reads `a` by texel and through a sampler, with a uniform block of pipeline uniforms and a built-in, and a helper
/// from an include.
const SHADE_FRAG: &str = "#version 450
#include \"lib.glsl\"
layout(set = 0, binding = 0) uniform Params {
    float gain;
    uint count;
    vec2 resolution;
    vec4 tint;
};
layout(set = 0, binding = 1) uniform texture2D a;
layout(set = 0, binding = 2) uniform sampler nearest_clamp;
layout(location = 0) in vec2 uv;
layout(location = 0) out vec4 colour;
void main() {
    vec4 fetched = texelFetch(a, ivec2(gl_FragCoord.xy), 0);
    vec4 sampled = texture(sampler2D(a, nearest_clamp), uv);
    colour = vec4(weigh(fetched.xy, gain) + tint.xy * float(count), sampled.x, gl_FragCoord.y / resolution.y);
}
";

const LIB_GLSL: &str = "// lib.glsl: a helper for shade.frag
vec2 weigh(vec2 v, float gain) {
    return v * gain;
}
";

/// `shade.frag` in WGSL: the same bindings by name, the same arithmetic in the same order.
const SHADE_WGSL: &str = "struct Params {
    gain: f32,
    count: u32,
    resolution: vec2<f32>,
    tint: vec4<f32>,
}
@group(0) @binding(0) var<uniform> params: Params;
@group(0) @binding(1) var a: texture_2d<f32>;
@group(0) @binding(2) var nearest_clamp: sampler;
@fragment
fn fs_main(@builtin(position) frag: vec4<f32>, @location(0) uv: vec2<f32>) -> @location(0) vec4<f32> {
    let fetched = textureLoad(a, vec2<i32>(frag.xy), 0);
    let sampled = textureSample(a, nearest_clamp, uv);
    return vec4<f32>(fetched.xy * params.gain + params.tint.xy * f32(params.count), sampled.x, frag.y / params.resolution.y);
}
";

/// `c = 1 - a`, one invocation per texel, with a bounds check (37×21 is no multiple of 8×8).
const INVERT_COMP: &str = "#version 450
layout(local_size_x = 8, local_size_y = 8) in;
layout(set = 0, binding = 0) uniform texture2D a;
layout(set = 0, binding = 1, rgba16f) uniform writeonly image2D c;
void main() {
    ivec2 p = ivec2(gl_GlobalInvocationID.xy);
    ivec2 size = imageSize(c);
    if (p.x >= size.x || p.y >= size.y) {
        return;
    }
    imageStore(c, p, vec4(1.0) - texelFetch(a, p, 0));
}
";

const FILES: [(&str, &str); 6] = [
    ("gen.frag", GEN_FRAG),
    ("shade.frag", SHADE_FRAG),
    ("lib.glsl", LIB_GLSL),
    ("shade.wgsl", SHADE_WGSL),
    ("invert.comp", INVERT_COMP),
    ("invert.glsl", INVERT_COMP),
];

const GAIN: f32 = 0.75;
const COUNT: u32 = 3;
const TINT: [f32; 4] = [0.25, 0.5, 0.125, 1.0];

const FRAGMENT_PIPELINE: &str = r#"(
    textures: {
        "a": (format: Rgba32Float),
        "b": (format: Rgba32Float),
    },
    uniforms: {
        "gain":  F32(value: 0.75, min: 0.0, max: 2.0, step: 0.01),
        "count": U32(value: 3, min: 0, max: 8),
        "tint":  Vec4(value: (0.25, 0.5, 0.125, 1.0)),
    },
    passes: [
        Fullscreen(name: "gen", shader: "gen.frag", writes: ["a"]),
        Fullscreen(name: "shade", shader: "shade.frag", reads: ["a"], writes: ["b"]),
    ],
    output: "b",
)
"#;

const COMPUTE_PIPELINE: &str = r#"(
    textures: {
        "a": (format: Rgba16Float),
        "c": (format: Rgba16Float),
    },
    passes: [
        Fullscreen(name: "gen", shader: "gen.frag", writes: ["a"]),
        Compute(name: "invert", shader: "invert.comp", reads: ["a"], writes: ["c"], dispatch: PerPixel("c")),
    ],
    output: "c",
)
"#;

fn render(path: &std::path::Path, texture: &str) -> TextureData {
    let job = support::Job { texture: Some(texture), ..support::Job::default() };
    support::render(support::gpu(), path, SIZE, &job).unwrap_or_else(|e| panic!("{e}"))
}

/// The largest per-channel difference between `data` and `expected(x, y)` over every texel.
fn worst_error(data: &TextureData, expected: impl Fn(u32, u32) -> [f32; 4]) -> f32 {
    assert_eq!((data.width, data.height), SIZE);
    let mut worst = 0.0f32;
    for y in 0..data.height {
        for x in 0..data.width {
            for (got, want) in data.at(x, y).iter().zip(expected(x, y)) {
                worst = worst.max((got - want).abs());
            }
        }
    }
    worst
}

/// How many texels of `a` and `b` differ in any channel, and the largest difference.
fn differences(a: &TextureData, b: &TextureData) -> (usize, f32) {
    assert_eq!((a.width, a.height), (b.width, b.height));
    let channels = || a.texels.iter().zip(&b.texels).flat_map(|(x, y)| x.iter().zip(y));
    let differing = a.texels.iter().zip(&b.texels).filter(|(x, y)| x != y).count();
    (differing, channels().map(|(x, y)| (x - y).abs()).fold(0.0f32, f32::max))
}

/// The pixel centre's uv, as the runner's full-screen triangle interpolates it.
fn uv(x: u32, y: u32) -> (f32, f32) {
    ((x as f32 + 0.5) / SIZE.0 as f32, (y as f32 + 0.5) / SIZE.1 as f32)
}

// ---------------------------------------------------------------------------------------------------------------
// Renders

/// `b = (a.xy · gain + tint.xy · count, a.x sampled, y / height)` with `a = uv`: the GLSL pass against the CPU
/// (within 1e-5: uv comes from interpolation, every other step is exact in f32 or rounds once), and against the
/// WGSL pass that computes the same (bit-identical: the same operations in the same order reach the same SPIR-V
/// arithmetic).
#[test]
fn a_glsl_fullscreen_pass_renders_what_the_cpu_and_the_wgsl_pass_compute() {
    let expected = |x: u32, y: u32| {
        let (u, v) = uv(x, y);
        let count = COUNT as f32;
        [u * GAIN + TINT[0] * count, v * GAIN + TINT[1] * count, u, (y as f32 + 0.5) / SIZE.1 as f32]
    };
    let glsl = render(&Fixture::new(FRAGMENT_PIPELINE, &[]).path(), "b");
    let error = worst_error(&glsl, expected);
    println!("max |GLSL − CPU| = {error:e}");
    assert!(error <= 1e-5, "GLSL pass vs CPU: {error}");

    let wgsl = Fixture::new(FRAGMENT_PIPELINE, &[("pipeline.ron", "shade.frag", "shade.wgsl")]);
    let wgsl = render(&wgsl.path(), "b");
    let (differing, largest) = differences(&glsl, &wgsl);
    assert_eq!(differing, 0, "the GLSL and the WGSL pass write the same bits; largest difference {largest:e}");
}

/// `c = 1 - a` from a GLSL compute shader storing into an `image2D`, `.comp` and `.glsl` (whose stage the Compute
/// pass gives) alike: every texel, within Rgba16Float's rounding (11 significant bits: 2^-11).
#[test]
fn a_glsl_compute_pass_stores_every_texel() {
    let expected = |x: u32, y: u32| {
        let (u, v) = uv(x, y);
        [1.0 - u, 1.0 - v, 1.0, 0.0]
    };
    for shader in ["invert.comp", "invert.glsl"] {
        let fixture = Fixture::new(COMPUTE_PIPELINE, &[("pipeline.ron", "invert.comp", shader)]);
        let error = worst_error(&render(&fixture.path(), "c"), expected);
        println!("{shader}: max |GPU − CPU| = {error:e}");
        assert!(error <= 1.0 / 2048.0, "{shader}: largest error {error}");
    }
}

/// The Shadertoy block of docs/pipeline-format.md ("GLSL shaders"), as it stands, over a constant white `channel0`
/// at time 0: `(u, 1 − v, 0.5 + 0.5 · sin 0, 1)` with Shadertoy's bottom-left origin (within 1e-5: the pixel centre
/// divided by the size, and a linear sample of a constant texture, which is exact).
#[test]
fn the_documented_shadertoy_port_renders_with_a_bottom_left_origin() {
    let docs = std::fs::read_to_string(support::root().join("docs/pipeline-format.md")).expect("pipeline-format.md");
    let start = docs.find("```glsl\n").expect("a ```glsl block in pipeline-format.md") + "```glsl\n".len();
    let block = &docs[start..start + docs[start..].find("```").expect("its end")];
    assert!(block.contains("mainImage"), "the block is the Shadertoy port: {block}");
    let pipeline = r#"(
    textures: {
        "channel0": (format: Rgba8Unorm, size: Absolute(4, 4), init: Constant((1.0, 1.0, 1.0, 1.0))),
        "out": (format: Rgba32Float),
    },
    passes: [Fullscreen(name: "toy", shader: "toy.frag", reads: ["channel0"], writes: ["out"])],
    output: "out",
)
"#;
    let fixture = Fixture::new(pipeline, &[]);
    fixture.write("toy.frag", block);
    let expected = |x: u32, y: u32| {
        let (u, v) = uv(x, y);
        [u, 1.0 - v, 0.5, 1.0]
    };
    let error = worst_error(&render(&fixture.path(), "out"), expected);
    println!("Shadertoy port: max |GPU − CPU| = {error:e}");
    assert!(error <= 1e-5, "largest error {error}");
}

// ---------------------------------------------------------------------------------------------------------------
// Located errors, as rendered text

#[test]
fn the_fixtures_compile() {
    for pipeline in [FRAGMENT_PIPELINE, COMPUTE_PIPELINE] {
        let fixture = Fixture::new(pipeline, &[]);
        let loaded = pipewright::load(&fixture.path()).unwrap_or_else(|e| panic!("{e}"));
        loaded.compile(&pipewright::graph::CompileOptions::new(SIZE.0, SIZE.1)).unwrap_or_else(|e| panic!("{e}"));
    }
}

/// A missing `;`: naga reports the token after it, `vec4` at the start of the next statement.
#[test]
fn a_glsl_syntax_error_is_located_with_its_snippet() {
    let f = Fixture::new(FRAGMENT_PIPELINE, &[("shade.frag", "gl_FragCoord.xy), 0);", "gl_FragCoord.xy), 0)")]);
    let line = f.line_of("shade.frag", "vec4 sampled");
    let text = f.error();
    assert!(text.contains("GLSL parse error: expected Comma or Semicolon, found `vec4`"), "{text}");
    assert!(text.contains(&format!("shade.frag:{line}:5")), "`vec4` on line {line}, column 5: {text}");
    assert!(text.contains("vec4 sampled = texture("), "the snippet: {text}");
}

/// `**` in lib.glsl, included by shade.frag: located in lib.glsl at the second `*`, not in the expanded text.
#[test]
fn a_glsl_syntax_error_inside_an_include_is_located_in_the_included_file() {
    let f = Fixture::new(FRAGMENT_PIPELINE, &[("lib.glsl", "v * gain", "v ** gain")]);
    let text = f.error();
    assert!(text.contains("GLSL parse error"), "{text}");
    // "    return v ** gain;": the second `*` is column 15 of lib.glsl's line 3.
    assert!(text.contains("lib.glsl:3:15"), "{text}");
    assert!(text.contains("return v ** gain;"), "the snippet is lib.glsl's line: {text}");
    assert!(!text.contains("shade.frag:3:"), "nothing is located at the expanded text's line 3: {text}");
}

#[test]
fn a_glsl_texture_the_pass_does_not_list_names_both_sides() {
    let f = Fixture::new(FRAGMENT_PIPELINE, &[("pipeline.ron", r#"reads: ["a"], "#, "")]);
    let text = f.error();
    assert!(text.contains("shader reads texture `a`, which pass `shade` does not list in `reads`"), "{text}");
    let line = f.line_of("shade.frag", "uniform texture2D a;");
    assert!(text.contains(&format!("shade.frag:{line}:")), "the GLSL side, line {line}: {text}");
    assert!(text.contains("pipeline.ron:"), "the RON side: {text}");
}

#[test]
fn a_glsl_uniform_member_of_the_wrong_type_names_the_member_line() {
    let f = Fixture::new(FRAGMENT_PIPELINE, &[("pipeline.ron", "U32(value: 3, min: 0, max: 8)", "F32(value: 3.0)")]);
    let text = f.error();
    assert!(text.contains("`count`"), "{text}");
    let line = f.line_of("shade.frag", "uint count;");
    // "    uint count;": the name is column 10.
    assert!(text.contains(&format!("shade.frag:{line}:10")), "the member on line {line}: {text}");
    assert!(text.contains("pipeline.ron:"), "the RON side: {text}");
}

#[test]
fn a_combined_sampler_is_refused_with_a_help_line() {
    let edits = [
        ("shade.frag", "uniform texture2D a;", "uniform sampler2D a;"),
        ("shade.frag", "texelFetch(a, ivec2(gl_FragCoord.xy), 0)", "texture(a, uv)"),
        ("shade.frag", "texture(sampler2D(a, nearest_clamp), uv)", "texture(a, uv)"),
    ];
    let f = Fixture::new(FRAGMENT_PIPELINE, &edits);
    let text = f.error();
    assert!(text.contains("combined image sampler `sampler2D` is not supported"), "{text}");
    let line = f.line_of("shade.frag", "uniform sampler2D a;");
    // "layout(set = 0, binding = 1) uniform sampler2D a;": the type is column 38.
    assert!(text.contains(&format!("shade.frag:{line}:38")), "{text}");
    assert!(text.contains("help: declare the texture and the sampler apart"), "{text}");
    assert!(text.contains("uniform texture2D NAME;"), "{text}");
}

#[test]
fn a_glsl_scene_pass_is_refused_at_the_pipeline_s_shader_field() {
    let scene = support::root().join("assets/scenes/default.ron");
    let pipeline = FRAGMENT_PIPELINE
        .replace("    textures: {", &format!("    scene: File(\"{}\"),\n    textures: {{", scene.display()))
        .replace(
            r#"Fullscreen(name: "gen", shader: "gen.frag", writes: ["a"]),"#,
            r#"Scene(name: "gen", shader: "gen.frag", writes: ["a"]),"#,
        );
    let f = Fixture::new(&pipeline, &[]);
    let text = f.error();
    assert!(text.contains("a GLSL shader cannot run in a Scene pass"), "{text}");
    let line = f.line_of("pipeline.ron", "Scene(name: \"gen\"");
    // `        Scene(name: "gen", shader: "gen.frag"`: the shader's string starts at column 36.
    assert!(text.contains(&format!("pipeline.ron:{line}:36")), "{text}");
    assert!(text.contains("help: write the Scene pass's shader in WGSL"), "{text}");
}

#[test]
fn a_glsl_workgroup_too_large_is_located_at_its_layout() {
    let edits = [("invert.comp", "local_size_x = 8, local_size_y = 8", "local_size_x = 64, local_size_y = 64")];
    let f = Fixture::new(COMPUTE_PIPELINE, &edits);
    let text = f.error();
    assert!(text.contains("is 4096 invocations"), "{text}");
    assert!(text.contains("invert.comp:2:1"), "the `layout(local_size_x ...)` line: {text}");
}

// ---------------------------------------------------------------------------------------------------------------
// The shipped GLSL pipeline

fn pipewright_check(path: &std::path::Path) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_pipewright"))
        .arg("check")
        .arg(path)
        .output()
        .unwrap_or_else(|e| panic!("cannot run pipewright: {e}"))
}

#[test]
fn pipewright_check_accepts_the_glsl_pipeline_and_rejects_a_broken_glsl_pass() {
    let shipped = support::pipelines_dir().join("ssao_toon_glsl.ron");
    let result = pipewright_check(&shipped);
    let stderr = String::from_utf8_lossy(&result.stderr);
    assert!(result.status.success(), "check refused the shipped GLSL pipeline: {stderr}");

    // The same file with its GLSL blur replaced by a copy missing a `;` (beside a copy of its include).
    let dir = tempfile::tempdir().expect("temp dir");
    let shaders = support::root().join("shaders");
    let blur = std::fs::read_to_string(shaders.join("blur_gauss3x3.frag")).expect("blur_gauss3x3.frag");
    assert!(blur.contains("float sum = 0.0;"));
    std::fs::write(dir.path().join("blur.frag"), blur.replace("float sum = 0.0;", "float sum = 0.0")).expect("write");
    std::fs::copy(shaders.join("common.glsl"), dir.path().join("common.glsl")).expect("copy common.glsl");
    let text = std::fs::read_to_string(&shipped).expect("ssao_toon_glsl.ron");
    let broken_path = dir.path().join("blur.frag");
    let edited = text.replace("\"../shaders/blur_gauss3x3.frag\"", &format!("\"{}\"", broken_path.display()));
    assert_ne!(edited, text, "the blur pass names blur_gauss3x3.frag");
    let broken = support::TempPipeline::new(&shipped, "broken-glsl", &edited);
    let result = pipewright_check(&broken.path);
    let stderr = String::from_utf8_lossy(&result.stderr);
    assert!(!result.status.success(), "check accepted a GLSL pass with a syntax error");
    let line = 1 + blur.lines().position(|l| l.contains("float sum = 0.0;")).expect("the line") + 1;
    assert!(stderr.contains("GLSL parse error"), "{stderr}");
    assert!(stderr.contains(&format!("blur.frag:{line}:")), "the next statement, line {line}: {stderr}");
}

/// ssao_toon_glsl.ron (the blur in GLSL) against ssao_toon.ron (in WGSL) at the snapshot size: the blurred AO and
/// the final image are bit-identical. The threshold is zero because nothing may differ: the GLSL blur makes the same
/// texel reads and the same additions in the same order, and every other pass is the same file.
#[test]
fn the_glsl_pipeline_renders_what_ssao_toon_renders() {
    let gpu = support::gpu();
    let size = (256, 144);
    let render = |file: &str, texture: &str| {
        let job = support::Job { texture: Some(texture), ..support::Job::default() };
        support::render(gpu, &support::pipelines_dir().join(file), size, &job).unwrap_or_else(|e| panic!("{e}"))
    };
    let raw = render("ssao_toon.ron", "ao@ssao");
    let wgsl_ao = render("ssao_toon.ron", "ao");
    let glsl_ao = render("ssao_toon_glsl.ron", "ao");
    assert!(differences(&raw, &wgsl_ao).1 > 0.05, "the blur changes the AO: otherwise nothing would be compared");
    let (ao_texels, ao_largest) = differences(&wgsl_ao, &glsl_ao);
    let (final_texels, final_largest) =
        differences(&render("ssao_toon.ron", "final"), &render("ssao_toon_glsl.ron", "final"));
    println!("AO: {ao_texels} texels differ (max {ao_largest:e}); final: {final_texels} (max {final_largest:e})");
    assert_eq!(ao_texels, 0, "the GLSL blur writes the WGSL blur's values; largest difference {ao_largest:e}");
    assert_eq!(final_texels, 0, "the final images are the same; largest difference {final_largest:e}");
}
