//! Compute passes (issue 13, item 1): the plan (dispatch sizes, ping-pong, storage usage), every check as a rendered,
//! located diagnostic on both the RON and the WGSL side, and renders against references computed independently: a
//! CPU inversion of a generated gradient, the fragment blur on the same texture, and a CPU blur of the raw AO.

mod support;

use std::path::{Path, PathBuf};

use pipewright::graph::{CompileOptions, PlannedPassKind};

/// A scratch project: a pipeline file and shaders in a temporary directory.
struct Fixture(support::Project);

impl std::ops::Deref for Fixture {
    type Target = support::Project;

    fn deref(&self) -> &support::Project {
        &self.0
    }
}

impl Fixture {
    /// `gen` (fullscreen, writes `a`: uv in rg) then `invert` (compute, `b = 1 - a`), with `edits` applied to the
    /// pipeline text and `shader_edits` to the compute shader.
    fn new(edits: &[(&str, &str)], shader_edits: &[(&str, &str)]) -> Self {
        let fixture = Self(support::Project::new(&[]));
        fixture.write("gen.wgsl", GEN_SHADER);
        fixture.write("invert.wgsl", &edited(INVERT_SHADER, shader_edits));
        fixture.write("pipeline.ron", &edited(PIPELINE, edits));
        fixture
    }

    /// The rendered error of compiling at 37×21 (panics if it compiled).
    fn error(&self) -> String {
        support::compile_error(&self.path(), (37, 21))
    }
}

fn edited(text: &str, edits: &[(&str, &str)]) -> String {
    let mut text = text.to_owned();
    for (from, to) in edits {
        assert!(text.contains(from), "`{from}` is not in the fixture");
        text = text.replacen(from, to, 1);
    }
    text
}

const GEN_SHADER: &str = "@fragment
fn main(@location(0) uv: vec2<f32>) -> @location(0) vec4<f32> {
    return vec4<f32>(uv, 0.0, 1.0);
}
";

const INVERT_SHADER: &str = "@group(0) @binding(0) var a: texture_2d<f32>;
@group(0) @binding(1) var b: texture_storage_2d<rgba16float, write>;

@compute @workgroup_size(8, 8, 1)
fn main(@builtin(global_invocation_id) id: vec3<u32>) {
    let size = textureDimensions(b);
    if (id.x >= size.x || id.y >= size.y) {
        return;
    }
    let v = textureLoad(a, vec2<i32>(id.xy), 0);
    textureStore(b, vec2<i32>(id.xy), vec4<f32>(1.0) - v);
}
";

const PIPELINE: &str = r#"(
    textures: {
        "a": (format: Rgba16Float),
        "b": (format: Rgba16Float),
    },
    passes: [
        Fullscreen(name: "gen", shader: "gen.wgsl", writes: ["a"]),
        Compute(name: "invert", shader: "invert.wgsl", reads: ["a"], writes: ["b"], dispatch: PerPixel("b")),
    ],
    output: "b",
)
"#;

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

fn compute_kind(plan: &pipewright::graph::Plan, name: &str) -> ([u32; 3], usize) {
    let pass = plan.passes.iter().find(|p| p.name == name).unwrap_or_else(|| panic!("no pass `{name}`"));
    match &pass.kind {
        PlannedPassKind::Compute { groups, storage } => {
            assert_eq!(groups.len(), 1, "`{name}` runs at one level");
            (groups[0], storage.len())
        }
        other => panic!("`{name}` is {other:?}, not a compute pass"),
    }
}

// ---------------------------------------------------------------------------------------------------------------
// The plan

#[test]
fn per_pixel_dispatch_rounds_up_to_whole_workgroups() {
    let f = Fixture::new(&[], &[]);
    let pipeline = pipewright::load(&f.path()).unwrap_or_else(|e| panic!("{e}"));
    let plan = pipeline.compile(&CompileOptions::new(37, 21)).unwrap_or_else(|e| panic!("{e}")).plan;
    // 37 / 8 → 5 groups (40 invocations), 21 / 8 → 3 (24).
    assert_eq!(compute_kind(&plan, "invert"), ([5, 3, 1], 1));
    let b = plan.texture_by_name("b").expect("b");
    let physical = &plan.physical[plan.textures[b.0].physical[0].0];
    assert!(physical.storage, "a texture a compute pass stores into needs STORAGE_BINDING");
    assert!(!physical.render_target, "and is no render target");
    let printed = plan.to_string();
    assert!(printed.contains("compute") && printed.contains("groups 5×3×1"), "{printed}");
}

#[test]
fn groups_dispatch_is_taken_as_written() {
    let f = Fixture::new(&[(r#"PerPixel("b")"#, "Groups(2, 1, 1)")], &[]);
    let pipeline = pipewright::load(&f.path()).unwrap_or_else(|e| panic!("{e}"));
    let plan = pipeline.compile(&CompileOptions::new(37, 21)).unwrap_or_else(|e| panic!("{e}")).plan;
    assert_eq!(compute_kind(&plan, "invert").0, [2, 1, 1]);
}

#[test]
fn a_compute_pass_reading_and_writing_one_texture_ping_pongs() {
    let pipeline = pipewright::load(&root().join("pipelines/compute_blur.ron")).unwrap_or_else(|e| panic!("{e}"));
    let plan = pipeline.compile(&CompileOptions::new(256, 144)).unwrap_or_else(|e| panic!("{e}")).plan;
    assert_eq!(compute_kind(&plan, "blur"), ([32, 18, 1], 1));
    let ao = plan.texture_by_name("ao").expect("ao");
    assert_eq!(plan.textures[ao.0].physical.len(), 2, "ao ping-pongs between two GPU textures");
    let blur = plan.passes.iter().find(|p| p.name == "blur").expect("blur");
    assert_eq!(blur.targets.len(), 2, "two bind-group sets for repeat 10");
    for targets in &blur.targets {
        assert_ne!(targets.reads[0], targets.storage[0], "each iteration reads one version and stores the other");
        assert_eq!(targets.writes, targets.storage);
    }
    assert_eq!(blur.targets[0].reads[0], blur.targets[1].storage[0], "iteration 1 overwrites what 0 read");
    // Ten iterations end where they started: the lighting pass reads the first GPU texture.
    let lighting = plan.passes.iter().find(|p| p.name == "lighting").expect("lighting");
    let ao_binding = lighting.textures.iter().position(|t| t.texture == ao).expect("lighting reads ao");
    assert_eq!(lighting.targets[0].reads[ao_binding], blur.targets[0].reads[0]);
}

#[test]
fn a_compute_pass_nothing_reads_is_culled_and_one_stopped_after_is_the_output() {
    let path = root().join("pipelines/compute_blur.ron");
    let pipeline = pipewright::load(&path).unwrap_or_else(|e| panic!("{e}"));
    let plan = pipeline.compile(&CompileOptions::new(64, 36).showing("ao@ssao")).unwrap_or_else(|e| panic!("{e}"));
    assert!(plan.plan.passes.iter().all(|p| p.name != "blur"), "the blur comes after ao@ssao");
    let plan = pipeline.compile(&CompileOptions::new(64, 36).showing("ao@blur")).unwrap_or_else(|e| panic!("{e}"));
    let names: Vec<&str> = plan.plan.passes.iter().map(|p| p.name.as_str()).collect();
    assert_eq!(names, ["gbuffer", "ssao", "blur"]);
}

// ---------------------------------------------------------------------------------------------------------------
// Located errors, as rendered text

#[test]
fn the_fixture_itself_compiles() {
    let f = Fixture::new(&[], &[]);
    let pipeline = pipewright::load(&f.path()).unwrap_or_else(|e| panic!("{e}"));
    pipeline.compile(&CompileOptions::new(37, 21)).unwrap_or_else(|e| panic!("{e}"));
}

#[test]
fn a_format_webgpu_cannot_store_is_refused_on_both_sides() {
    let f = Fixture::new(&[(r#""b": (format: Rgba16Float)"#, r#""b": (format: Rgba8UnormSrgb)"#)], &[]);
    let text = f.error();
    assert!(text.contains("texture `b` is Rgba8UnormSrgb, which WebGPU cannot bind as a storage texture"), "{text}");
    assert!(text.contains("pipeline.ron:4:23"), "RON side, the format: {text}");
    assert!(text.contains("invert.wgsl:2:"), "WGSL side, the storage global: {text}");
    assert!(text.contains("storage formats: rgba8unorm, rgba16float"), "{text}");
}

#[test]
fn a_storage_format_other_than_the_textures_names_both_sides() {
    let f = Fixture::new(&[], &[("rgba16float, write", "rgba32float, write")]);
    let text = f.error();
    assert!(
        text.contains(
            "texture `b` is Rgba16Float, but the shader declares it `texture_storage_2d<rgba32float, write>`"
        ),
        "{text}"
    );
    assert!(text.contains("pipeline.ron:4:23"), "{text}");
    assert!(text.contains("invert.wgsl:2:"), "{text}");
    assert!(text.contains("help: declare it as `texture_storage_2d<rgba16float, write>`"), "{text}");
}

#[test]
fn read_write_access_only_where_webgpu_allows_it() {
    let f = Fixture::new(&[], &[("rgba16float, write", "rgba16float, read_write")]);
    let text = f.error();
    assert!(text.contains("texture `b` is Rgba16Float, which WebGPU cannot bind with `read_write` access"), "{text}");
    assert!(text.contains("pipeline.ron:4:23") && text.contains("invert.wgsl:2:"), "{text}");
}

#[test]
fn a_storage_global_naming_no_texture_says_did_you_mean() {
    let renamed = [("var b:", "var bb:"), ("textureDimensions(b)", "textureDimensions(bb)"), ("(b, vec2", "(bb, vec2")];
    let f = Fixture::new(&[], &renamed);
    let text = f.error();
    assert!(text.contains("error: unknown texture `bb`"), "{text}");
    assert!(text.contains("invert.wgsl:2:"), "the WGSL global: {text}");
    assert!(text.contains("pipeline.ron:8:"), "the pass's writes as context: {text}");
    assert!(text.contains("help: did you mean `b`?"), "{text}");
}

#[test]
fn a_stored_texture_missing_from_writes_names_both_sides() {
    let f = Fixture::new(&[(r#"writes: ["b"], dispatch"#, r#"writes: ["a"], dispatch"#)], &[]);
    let text = f.error();
    assert!(text.contains("shader writes texture `b`, which pass `invert` does not list in `writes`"), "{text}");
    assert!(text.contains("pipeline.ron:8:") && text.contains("invert.wgsl:2:"), "{text}");
}

#[test]
fn a_written_texture_without_a_storage_global_is_an_error() {
    let f = Fixture::new(
        &[
            (r#""b": (format: Rgba16Float),"#, "\"b\": (format: Rgba16Float),\n        \"c\": (format: Rgba16Float),"),
            (r#"writes: ["b"], dispatch"#, r#"writes: ["b", "c"], dispatch"#),
        ],
        &[],
    );
    let text = f.error();
    assert!(
        text.contains("pass `invert` lists `c` in `writes`, but its shader has no storage texture that writes it"),
        "{text}"
    );
    assert!(text.contains("pipeline.ron:9:"), "{text}");
    assert!(text.contains("help: declare `var c: texture_storage_2d<rgba16float, write>`"), "{text}");
}

#[test]
fn an_unknown_dispatch_texture_says_did_you_mean() {
    let f = Fixture::new(&[(r#"PerPixel("b")"#, r#"PerPixel("bb")"#)], &[]);
    let text = f.error();
    assert!(text.contains("error: unknown texture `bb`"), "{text}");
    assert!(text.contains("pipeline.ron:8:104"), "the name inside PerPixel: {text}");
    assert!(text.contains("help: did you mean `b`?"), "{text}");
}

#[test]
fn a_dispatch_of_no_workgroups_is_refused_at_its_axis() {
    let f = Fixture::new(&[(r#"PerPixel("b")"#, "Groups(4, 0, 1)")], &[]);
    let text = f.error();
    assert!(text.contains("pass `invert` dispatches no workgroups on y; 1..=65535 are allowed"), "{text}");
    assert!(text.contains("pipeline.ron:8:105"), "the 0: {text}");
}

#[test]
fn a_workgroup_over_the_limit_points_at_workgroup_size() {
    let f = Fixture::new(&[], &[("@workgroup_size(8, 8, 1)", "@workgroup_size(32, 32, 1)")]);
    let text = f.error();
    assert!(text.contains("@workgroup_size(32, 32, 1) of `main` is 1024 invocations"), "{text}");
    assert!(text.contains("invert.wgsl:4:10"), "the attribute: {text}");
    assert!(text.contains("pipeline.ron:8:"), "{text}");
}

#[test]
fn a_compute_pass_needs_a_compute_entry_point() {
    let f = Fixture::new(&[(r#"shader: "invert.wgsl""#, r#"shader: "gen.wgsl""#)], &[]);
    let text = f.error();
    assert!(text.contains("a Compute pass needs one @compute entry point"), "{text}");
    assert!(text.contains("pipeline.ron:8:41"), "{text}");
    assert!(text.contains("help: a shader with @vertex/@fragment entry points runs in a Scene or Fullscreen pass"));
}

#[test]
fn storage_textures_are_refused_in_fullscreen_passes() {
    let f = Fixture::new(&[(r#"shader: "gen.wgsl""#, r#"shader: "store.wgsl""#)], &[]);
    f.write(
        "store.wgsl",
        "@group(0) @binding(0) var s: texture_storage_2d<rgba16float, write>;\n@fragment\nfn main() -> \
         @location(0) vec4<f32> {\n    textureStore(s, vec2<i32>(0), vec4<f32>(1.0));\n    return vec4<f32>(1.0);\n}\n",
    );
    let text = f.error();
    assert!(text.contains("storage texture `s` in a Fullscreen pass"), "{text}");
    assert!(text.contains("store.wgsl:1:") && text.contains("pipeline.ron:7:"), "{text}");
}

#[test]
fn a_missing_dispatch_and_an_unknown_field_are_located() {
    let f = Fixture::new(&[(r#", dispatch: PerPixel("b")"#, "")], &[]);
    let text = f.error();
    assert!(text.contains("missing field named `dispatch` in `Compute`"), "{text}");
    assert!(text.contains("pipeline.ron:8:"), "{text}");
    let f = Fixture::new(&[(r#"dispatch: PerPixel("b")"#, r#"dispatch: PerPixel("b"), depth: "b""#)], &[]);
    let text = f.error();
    assert!(text.contains("unknown field") && text.contains("depth"), "{text}");
    assert!(text.contains("pipeline.ron:8:"), "{text}");
}

// ---------------------------------------------------------------------------------------------------------------
// Renders against independent references

fn render(path: &Path, size: (u32, u32), texture: &str) -> pipewright::gpu::TextureData {
    let job = support::Job { texture: Some(texture), ..support::Job::default() };
    support::render(support::gpu(), path, size, &job).unwrap_or_else(|e| panic!("{e}"))
}

/// `b = 1 - a` where `a` is the fullscreen pass's uv at each pixel centre; every texel is written once (37×21 is no
/// multiple of the 8×8 workgroup, so the bounds check matters). With `Groups(2, 1, 1)` only the first 16×8 texels are.
#[test]
fn a_compute_pass_stores_every_texel_per_pixel_and_only_its_groups_otherwise() {
    let (w, h) = (37u32, 21u32);
    let expected = |x: u32, y: u32| [1.0 - (x as f32 + 0.5) / w as f32, 1.0 - (y as f32 + 0.5) / h as f32, 1.0, 0.0];
    let f = Fixture::new(&[], &[]);
    let data = render(&f.path(), (w, h), "b");
    let mut worst = 0.0f32;
    for y in 0..h {
        for x in 0..w {
            let got = data.texels[(y * w + x) as usize];
            for (g, e) in got.iter().zip(expected(x, y)) {
                worst = worst.max((g - e).abs());
            }
        }
    }
    // Rgba16Float holds 11 significant bits: 1 - uv rounds within 2^-11 of the exact value.
    assert!(worst <= 1.0 / 2048.0, "largest error {worst}");

    let f = Fixture::new(&[(r#"PerPixel("b")"#, "Groups(2, 1, 1)")], &[]);
    let data = render(&f.path(), (w, h), "b");
    for y in 0..h {
        for x in 0..w {
            let got = data.texels[(y * w + x) as usize];
            if x < 16 && y < 8 {
                assert!((got[2] - 1.0).abs() < 1e-3, "({x}, {y}) is in a dispatched group: {got:?}");
            } else {
                assert_eq!(got, [0.0; 4], "({x}, {y}) is outside the 2×1 groups and must stay cleared");
            }
        }
    }
}

/// The paper's 3×3 binomial on the CPU, clamp-to-edge, in the shader's order of additions.
fn cpu_blur(src: &[f32], w: usize, h: usize) -> Vec<f32> {
    let mut out = vec![0.0f32; src.len()];
    for y in 0..h {
        for x in 0..w {
            let mut sum = 0.0f32;
            for dy in -1i32..=1 {
                for dx in -1i32..=1 {
                    let weight = ((2 - dx.abs()) * (2 - dy.abs())) as f32;
                    let sx = (x as i32 + dx).clamp(0, w as i32 - 1) as usize;
                    let sy = (y as i32 + dy).clamp(0, h as i32 - 1) as usize;
                    sum += weight * src[sy * w + sx];
                }
            }
            out[y * w + x] = sum / 16.0;
        }
    }
    out
}

fn max_difference(a: &[f32], b: &[f32]) -> f32 {
    assert_eq!(a.len(), b.len());
    a.iter().zip(b).map(|(x, y)| (x - y).abs()).fold(0.0, f32::max)
}

/// compute_blur.ron's blurred AO against (1) the same file with the paper's fragment blur, on the same R32Float
/// texture, and (2) ten CPU blurs of the raw AO the file's own SSAO pass wrote: both within 1e-6.
#[test]
fn the_compute_blur_equals_the_fragment_blur_and_a_cpu_blur() {
    let size = (256u32, 144u32);
    let original = root().join("pipelines/compute_blur.ron");
    let text = std::fs::read_to_string(&original).expect("compute_blur.ron");
    let start = text.find("        Compute(\n            name: \"blur\"").expect("the compute blur pass");
    let end = start + text[start..].find("        ),\n").expect("its end") + "        ),\n".len();
    let fragment_blur = "        Fullscreen(name: \"blur\", shader: \"../shaders/blur_gauss3x3.wgsl\", reads: [\"ao\"], \
                         writes: [\"ao\"], repeat: 10),\n";
    let fragment = support::TempPipeline::new(
        &original,
        "fragment-blur",
        &format!("{}{fragment_blur}{}", &text[..start], &text[end..]),
    );

    let first = |data: pipewright::gpu::TextureData| -> Vec<f32> { data.texels.iter().map(|t| t[0]).collect() };
    let compute_ao = first(render(&original, size, "ao"));
    let fragment_ao = first(render(&fragment.path, size, "ao"));
    let raw_ao = first(render(&original, size, "ao@ssao"));

    let mut cpu_ao = raw_ao.clone();
    for _ in 0..10 {
        cpu_ao = cpu_blur(&cpu_ao, size.0 as usize, size.1 as usize);
    }
    // The blur does something on this image: the references differ from the raw AO, and across the image.
    assert!(max_difference(&raw_ao, &cpu_ao) > 0.05, "the raw AO is not blurred flat: nothing would be tested");
    let fragment_error = max_difference(&compute_ao, &fragment_ao);
    let cpu_error = max_difference(&compute_ao, &cpu_ao);
    println!("max |compute − fragment| = {fragment_error:e}, max |compute − CPU| = {cpu_error:e}");
    assert!(fragment_error <= 1e-6, "compute blur vs fragment blur: {fragment_error}");
    assert!(cpu_error <= 1e-6, "compute blur vs CPU blur: {cpu_error}");
}
