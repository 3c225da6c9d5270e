//! Issue 24, items 3–5: comparison samplers (the compare function in the file, checked against the shader's
//! `sampler_comparison`, results against a CPU compare), constant mip levels past a texture's last level (a located
//! error), and `@builtin(instance_index)` in a pass that draws one instance of each object (a warning). Every
//! numeric expectation is computed here from the geometry the fixture draws, not from the renderer's output.

mod support;

use pipewright::graph::CompileOptions;
use pipewright::{Renderer, load};

/// A scratch project with the fixture's shaders and a pipeline file.
fn project(pipeline: &str) -> support::Project {
    let project =
        support::Project::new(&[("ramp.wgsl", RAMP), ("compare.wgsl", COMPARE), ("positions.wgsl", POSITIONS)]);
    project.write("pipeline.ron", pipeline);
    project
}

/// A depth-only scene pass over a 2×2 plane that fills the view: its vertex stage puts the plane's x, z on the
/// screen and writes depth (x + 1) / 2, so the depth of texel column i of a W-wide map is (i + ½) / W.
const RAMP: &str = "struct U { model: mat4x4<f32> }
@group(0) @binding(0) var<uniform> u: U;
@vertex
fn vs(@location(0) position: vec3<f32>) -> @builtin(position) vec4<f32> {
    let p = (u.model * vec4<f32>(position, 1.0)).xyz;
    return vec4<f32>(p.x, -p.z, (p.x + 1.0) * 0.5, 1.0);
}
@fragment
fn fs() {}
";

/// Samples the map through the comparison sampler `cmp` at the pixel's uv moved `offset` texels right, against
/// `reference`.
const COMPARE: &str = "struct U { reference: f32, offset: f32, inv_resolution: vec2<f32> }
@group(0) @binding(0) var<uniform> u: U;
@group(0) @binding(1) var map: texture_depth_2d;
@group(0) @binding(2) var cmp: sampler_comparison;
@fragment
fn main(@location(0) uv: vec2<f32>) -> @location(0) vec4<f32> {
    let at = uv + vec2<f32>(u.offset * u.inv_resolution.x, 0.0);
    return vec4<f32>(textureSampleCompareLevel(map, cmp, at, u.reference), 0.0, 0.0, 1.0);
}
";

const WIDTH: u32 = 64;

/// The compare pipeline: `sampler` is the `cmp` entry of `samplers`, `offset` the sample's shift in texels.
fn compare_pipeline(sampler: &str, reference: f32, offset: f32) -> String {
    format!(
        r#"(
    scene: Inline((
        camera: (eye: (0.0, 3.0, 0.0), target: (0.0, 0.0, 0.0), up: (0.0, 0.0, -1.0)),
        objects: [(mesh: Plane(size: (2.0, 2.0)))],
    )),
    textures: {{
        "map": (format: Depth32Float, size: Absolute({WIDTH}, 4)),
        "out": (format: R32Float, size: Absolute({WIDTH}, 4)),
    }},
    uniforms: {{
        "reference": F32(value: {reference:?}, min: 0.0, max: 1.0),
        "offset": F32(value: {offset:?}, min: -1.0, max: 1.0),
    }},
    samplers: {{ "cmp": {sampler} }},
    passes: [
        Scene(name: "ramp", shader: "ramp.wgsl", writes: [], depth: Some("map"), cull: None),
        Fullscreen(name: "compare", shader: "compare.wgsl", reads: ["map"], writes: ["out"]),
    ],
    output: "out",
)
"#
    )
}

/// Renders `text` at `WIDTH`×4 and returns the red channel of row 1 of the output.
fn render_row(text: &str) -> Vec<f32> {
    let project = project(text);
    let gpu = support::gpu();
    let pipeline = load(&project.path()).unwrap_or_else(|e| panic!("load: {e}"));
    let compiled = pipeline.compile(&CompileOptions::new(WIDTH, 4)).unwrap_or_else(|e| panic!("compile: {e}"));
    let mut renderer = Renderer::new(gpu, &pipeline, compiled.plan).unwrap_or_else(|e| panic!("renderer: {e}"));
    renderer.render(gpu, 1, false).unwrap_or_else(|e| panic!("render: {e}"));
    let data = renderer.read_output(gpu).unwrap_or_else(|e| panic!("read: {e}"));
    (0..WIDTH).map(|x| data.at(x, 1)[0]).collect()
}

/// The depth the ramp leaves in column `i`.
fn ramp_depth(i: u32) -> f32 {
    (i as f32 + 0.5) / WIDTH as f32
}

fn assert_row(got: &[f32], expected: &[f32], what: &str) {
    let wrong: Vec<String> = (0..got.len())
        .filter(|&i| (got[i] - expected[i]).abs() > 1e-3)
        .map(|i| format!("column {i}: {} (expected {})", got[i], expected[i]))
        .collect();
    assert!(wrong.is_empty(), "{what}:\n{}", wrong.join("\n"));
    // Not vacuous: both results occur.
    assert!(expected.contains(&0.0) && expected.contains(&1.0), "{what}: the row should hold both 0 and 1");
}

// The reference lies between two texel depths, so no comparison is an equality.
const REFERENCE: f32 = 0.4 + 0.25 / WIDTH as f32;

#[test]
fn a_comparison_sampler_compares_the_reference_with_each_texel_by_its_function() {
    for (compare, holds) in
        [("GreaterEqual", (|r: f32, d: f32| r >= d) as fn(f32, f32) -> bool), ("Less", |r, d| r < d)]
    {
        let text = compare_pipeline(&format!("(filter: Nearest, compare: {compare})"), REFERENCE, 0.0);
        let expected: Vec<f32> = (0..WIDTH).map(|i| f32::from(u8::from(holds(REFERENCE, ramp_depth(i))))).collect();
        assert_row(&render_row(&text), &expected, compare);
    }
}

#[test]
fn a_linear_comparison_sampler_blends_the_results_of_neighbouring_texels() {
    // Half a texel right of a column's centre, bilinear filtering weighs it and the next column ½ each: hardware
    // PCF. The comparison is made per texel, then filtered (not the depths filtered, then compared).
    let text = compare_pipeline("(filter: Linear, address: ClampToEdge, compare: GreaterEqual)", REFERENCE, 0.5);
    let lit = |i: u32| f32::from(u8::from(REFERENCE >= ramp_depth(i.min(WIDTH - 1))));
    let expected: Vec<f32> = (0..WIDTH).map(|i| (lit(i) + lit(i + 1)) / 2.0).collect();
    assert!(expected.contains(&0.5), "one column straddles the edge");
    assert_row(&render_row(&text), &expected, "linear GreaterEqual");
}

fn refusal(text: &str) -> String {
    let project = project(text);
    support::compile_error(&project.path(), (WIDTH, 4))
}

fn assert_located(error: &str, message: &str, snippets: &[&str]) {
    assert!(error.contains(message), "message `{message}` missing from:\n{error}");
    assert!(error.contains("pipeline.ron:"), "no file:line:column in:\n{error}");
    for snippet in snippets {
        assert!(error.contains(snippet), "snippet `{snippet}` missing from:\n{error}");
    }
}

#[test]
fn a_sampler_comparison_bound_to_a_sampler_without_compare_is_refused_on_both_sides() {
    let error = refusal(&compare_pipeline("(filter: Linear)", REFERENCE, 0.0));
    assert_located(
        &error,
        "`cmp` is a `sampler_comparison` in the shader, but the file's sampler has no compare function",
        &["compare.wgsl:", "var cmp: sampler_comparison", "\"cmp\": (filter: Linear)"],
    );
}

#[test]
fn a_plain_sampler_bound_to_a_comparison_sampler_is_refused_on_both_sides() {
    let text = compare_pipeline("(filter: Linear, compare: Less)", REFERENCE, 0.0)
        .replace("compare.wgsl", "plain.wgsl")
        .replace(r#"reads: ["map"]"#, r#"reads: ["out_src"]"#)
        .replace(r#""out": ("#, r#""out_src": (format: Rgba8Unorm, init: Constant((1.0, 1.0, 1.0, 1.0))), "out": ("#);
    let project = project(&text);
    project.write(
        "plain.wgsl",
        "@group(0) @binding(0) var out_src: texture_2d<f32>;\n@group(0) @binding(1) var cmp: sampler;\n@fragment\n\
         fn main(@location(0) uv: vec2<f32>) -> @location(0) vec4<f32> { return textureSample(out_src, cmp, uv); }\n",
    );
    let error = support::compile_error(&project.path(), (WIDTH, 4));
    assert_located(
        &error,
        "`cmp` is a comparison sampler in the file, but the shader declares a plain `sampler`",
        &["plain.wgsl:", "var cmp: sampler", "compare: Less"],
    );
}

#[test]
fn an_unknown_compare_function_is_refused_at_the_sampler() {
    let error = refusal(&compare_pipeline("(filter: Linear, compare: Lesser)", REFERENCE, 0.0));
    assert_located(&error, "Unexpected variant named `Lesser`", &["compare: Lesser"]);
}

// ---------------------------------------------------------------------------------------------------------------
// Constant mip levels

/// A fullscreen pass reading `t` (with `mips`) at a constant level through `call`.
fn level_pipeline(mips: &str, call: &str) -> String {
    let project_shader = format!(
        "@group(0) @binding(0) var t: texture_2d<f32>;\n@group(0) @binding(1) var linear_clamp: sampler;\n\
         @fragment\nfn main(@location(0) uv: vec2<f32>) -> @location(0) vec4<f32> {{\n    return {call};\n}}\n"
    );
    format!(
        r#"(
    textures: {{
        "t": (format: Rgba8Unorm, size: Absolute(16, 16), init: Constant((1.0, 0.0, 0.0, 1.0)){mips}),
        "c": (format: Rgba8Unorm),
    }},
    passes: [ Fullscreen(name: "read", shader: "read.wgsl", reads: ["t"], writes: ["c"]) ],
    output: "c",
)
//SHADER {project_shader}"#
    )
}

fn level_refusal(mips: &str, call: &str) -> Result<(), String> {
    let text = level_pipeline(mips, call);
    let (pipeline, shader) = text.split_once("//SHADER ").expect("marker");
    let project = project(pipeline);
    project.write("read.wgsl", shader);
    let loaded = load(&project.path()).map_err(|e| e.to_string())?;
    match loaded.compile(&CompileOptions::new(16, 16)) {
        Ok(_) => Ok(()),
        Err(e) => Err(e.to_string()),
    }
}

#[test]
fn a_constant_level_past_the_last_is_refused_at_the_call_and_the_texture() {
    let sample = "textureSampleLevel(t, linear_clamp, uv, 5.0)";
    let error = level_refusal(", mips: Levels(5)", sample).expect_err("level 5 of 5 levels");
    println!("{error}");
    assert_located(
        &error,
        "pass `read` reads level 5 of `t`, which has 5 mip levels (the last is level 4)",
        &["read.wgsl:", sample, "mips: Levels(5)"],
    );
    let load_call = "textureLoad(t, vec2<i32>(0), 1)";
    let error = level_refusal("", load_call).expect_err("level 1 of a texture without mips");
    assert_located(&error, "reads level 1 of `t`, which has 1 mip level", &["read.wgsl:", load_call, "\"t\": ("]);
    // The last level itself, and a level that is no constant, pass.
    level_refusal(", mips: Levels(5)", "textureSampleLevel(t, linear_clamp, uv, 4.0)").expect("level 4 of 5");
    level_refusal(", mips: Full", "textureLoad(t, vec2<i32>(0), 4)").expect("level 4 of Full (5 levels)");
    level_refusal("", "textureSampleLevel(t, linear_clamp, uv, uv.x * 3.0)").expect("a level computed at run time");
}

#[test]
fn a_module_constant_level_is_followed() {
    let call = "textureLoad(t, vec2<i32>(0), LAST + 1)";
    let text = level_pipeline(", mips: Levels(3)", call);
    let (pipeline, shader) = text.split_once("//SHADER ").expect("marker");
    let project = project(pipeline);
    project.write("read.wgsl", &format!("const LAST: i32 = 2;\n{shader}"));
    let error = support::compile_error(&project.path(), (16, 16));
    assert_located(&error, "reads level 3 of `t`, which has 3 mip levels", &["read.wgsl:", call]);
}

// ---------------------------------------------------------------------------------------------------------------
// Instancing, named cameras, object subsets

/// Writes each fragment's world position and `instance_index` (xyz, w) and the object's index... from the vertex
/// input `instance` (offset xyz, scale w).
const POSITIONS: &str = "struct U { model: mat4x4<f32>, view_proj: mat4x4<f32>, object_index: u32 }
@group(0) @binding(0) var<uniform> u: U;
struct Out {
    @builtin(position) clip: vec4<f32>,
    @location(0) world: vec3<f32>,
    @location(1) @interpolate(flat) copy: u32,
}
@vertex
fn vs(@location(0) position: vec3<f32>, @location(1) instance: vec4<f32>,
      @builtin(instance_index) copy: u32) -> Out {
    let world = instance.w * (u.model * vec4<f32>(position, 1.0)).xyz + instance.xyz;
    return Out(u.view_proj * vec4<f32>(world, 1.0), world, copy);
}
@fragment
fn fs(v: Out) -> @location(0) vec4<f32> {
    return vec4<f32>(v.world, f32(v.copy) + 1000.0 * f32(u.object_index));
}
";

/// A scene of small boxes: `grid` copies (`instances` of object "boxes", translated by `base`), a single box
/// "marker", and the named camera "top" straight above; `pass` is the Scene pass's extra fields.
fn instanced_pipeline(instances: &str, pass: &str) -> String {
    format!(
        r#"(
    scene: Inline((
        camera: (eye: (0.0, 6.0, 8.0), target: (0.0, 0.0, 0.0)),
        cameras: {{ "top": (eye: (0.0, 10.0, 0.0), target: (0.0, 0.0, 0.0), up: (0.0, 0.0, -1.0), fov_y_degrees: 60.0) }},
        objects: [
            (name: Some("boxes"), mesh: Cuboid(size: (0.3, 0.3, 0.3)), transform: (translation: (0.5, 0.0, 0.25)),
             {instances}),
            (name: Some("marker"), mesh: Cuboid(size: (0.3, 0.3, 0.3)), transform: (translation: (-4.0, 0.0, 3.0))),
        ],
    )),
    textures: {{ "depth": (format: Depth32Float), "pos": (format: Rgba32Float) }},
    passes: [
        Scene(name: "draw", shader: "positions.wgsl", writes: ["pos"], depth: Some("depth"), {pass}),
    ],
    output: "pos",
)
"#
    )
}

const GRID: &str = "instances: Some(Grid(counts: (5, 1, 4), spacing: (1.0, 0.0, 1.25)))";
const VIEW: (u32, u32) = (160, 120);

/// Renders `text` (with the positions shader) at `VIEW` and returns the `pos` texture.
fn render_positions(text: &str) -> pipewright::texture_data::TextureData {
    let project = project(text);
    project.write("positions.wgsl", POSITIONS);
    let gpu = support::gpu();
    let pipeline = load(&project.path()).unwrap_or_else(|e| panic!("load: {e}"));
    let compiled = pipeline.compile(&CompileOptions::new(VIEW.0, VIEW.1)).unwrap_or_else(|e| panic!("compile: {e}"));
    let mut renderer = Renderer::new(gpu, &pipeline, compiled.plan).unwrap_or_else(|e| panic!("renderer: {e}"));
    renderer.render(gpu, 1, false).unwrap_or_else(|e| panic!("render: {e}"));
    renderer.read_output(gpu).unwrap_or_else(|e| panic!("read: {e}"))
}

/// The pixel the world point `p` lands on through `camera` at `VIEW`.
fn pixel(camera: &pipewright::scene::Camera, p: glam::Vec3) -> (u32, u32) {
    let clip = camera.proj(VIEW.0 as f32 / VIEW.1 as f32) * camera.view() * p.extend(1.0);
    let ndc = clip.truncate() / clip.w;
    (((ndc.x * 0.5 + 0.5) * VIEW.0 as f32) as u32, ((0.5 - ndc.y * 0.5) * VIEW.1 as f32) as u32)
}

fn top_camera() -> pipewright::scene::Camera {
    pipewright::scene::Camera {
        eye: glam::Vec3::new(0.0, 10.0, 0.0),
        target: glam::Vec3::ZERO,
        up: glam::Vec3::new(0.0, 0.0, -1.0),
        fov_y: 60f32.to_radians(),
        near: 0.1,
        far: 100.0,
    }
}

/// The centre of copy `i` of the 5×1×4 grid, spacing (1, 0, 1.25), centred on (0.5, 0, 0.25): computed here.
fn copy_centre(i: u32) -> glam::Vec3 {
    let (ix, iz) = ((i % 5) as f32, (i / 5) as f32);
    glam::Vec3::new(0.5 + (ix - 2.0) * 1.0, 0.0, 0.25 + (iz - 1.5) * 1.25)
}

#[test]
fn every_copy_of_a_grid_lands_at_its_cpu_position_with_its_instance_index() {
    let data = render_positions(&instanced_pipeline(GRID, r#"camera: "top""#));
    let camera = top_camera();
    let mut failures = Vec::new();
    for i in 0..20 {
        // The top face of the box (0.15 above its centre) at the centre's pixel.
        let top = copy_centre(i) + glam::Vec3::new(0.0, 0.15, 0.0);
        let (x, y) = pixel(&camera, top);
        let [wx, wy, wz, id] = data.at(x, y);
        let got = glam::Vec3::new(wx, wy, wz);
        // A pixel of this 160×120 view covers ~0.1 world units at this distance.
        if id != i as f32 || (got - top).abs().max_element() > 0.12 {
            failures.push(format!("copy {i}: pixel ({x}, {y}) holds {got} and index {id}, expected {top} and {i}"));
        }
    }
    // The marker (object 1, one copy) at its own place, with instance_index 0.
    let marker = glam::Vec3::new(-4.0, 0.15, 3.0);
    let (x, y) = pixel(&camera, marker);
    let [_, _, _, id] = data.at(x, y);
    if id != 1000.0 {
        failures.push(format!("marker: pixel ({x}, {y}) holds index {id}, expected object 1, copy 0 (1000)"));
    }
    // Between the copies is empty floor-less background (cleared to 0).
    let gap = pixel(&camera, glam::Vec3::new(0.0, 0.0, 0.25 - 0.625));
    if data.at(gap.0, gap.1) != [0.0; 4] {
        failures.push(format!("between copies at {gap:?}: {:?}, expected the clear colour", data.at(gap.0, gap.1)));
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}

#[test]
fn a_pass_draws_only_the_objects_it_names() {
    let data = render_positions(&instanced_pipeline(GRID, r#"camera: "top", objects: ["marker"]"#));
    let camera = top_camera();
    let (x, y) = pixel(&camera, glam::Vec3::new(-4.0, 0.15, 3.0));
    assert_eq!(data.at(x, y)[3], 1000.0, "the marker is drawn");
    for i in [0, 7, 19] {
        let (x, y) = pixel(&camera, copy_centre(i) + glam::Vec3::new(0.0, 0.15, 0.0));
        assert_eq!(data.at(x, y), [0.0; 4], "copy {i} of `boxes` is not drawn at ({x}, {y})");
    }
}

#[test]
fn without_a_named_camera_the_scene_camera_is_used() {
    // The scene's own camera looks from (0, 6, 8): the top camera's pixel of copy 0 shows something else.
    let data = render_positions(&instanced_pipeline(GRID, ""));
    let scene_camera = pipewright::scene::Camera {
        eye: glam::Vec3::new(0.0, 6.0, 8.0),
        target: glam::Vec3::ZERO,
        up: glam::Vec3::Y,
        fov_y: 45f32.to_radians(),
        near: 0.1,
        far: 100.0,
    };
    let top = copy_centre(12) + glam::Vec3::new(0.0, 0.15, 0.0);
    let (x, y) = pixel(&scene_camera, top);
    let [wx, wy, wz, id] = data.at(x, y);
    assert_eq!(id, 12.0, "copy 12 at ({x}, {y}) through the scene camera");
    assert!((glam::Vec3::new(wx, wy, wz) - top).abs().max_element() < 0.2, "{wx} {wy} {wz} vs {top}");
}

fn warnings_of(text: &str, shader: &str) -> Vec<String> {
    let project = project(text);
    project.write("positions.wgsl", shader);
    let pipeline = load(&project.path()).unwrap_or_else(|e| panic!("load: {e}"));
    let compiled = pipeline.compile(&CompileOptions::new(VIEW.0, VIEW.1)).unwrap_or_else(|e| panic!("compile: {e}"));
    compiled.warnings.iter().map(|w| w.message.clone()).collect()
}

#[test]
fn instance_index_in_a_pass_that_draws_one_copy_is_a_warning() {
    let warnings = warnings_of(&instanced_pipeline("", ""), POSITIONS);
    assert!(
        warnings
            .iter()
            .any(|w| w.contains("pass `draw` draws one copy of each object") && w.contains("instance_index")),
        "{warnings:?}"
    );
    // Drawing the instanced object, no warning.
    assert!(warnings_of(&instanced_pipeline(GRID, ""), POSITIONS).is_empty());
}

#[test]
fn an_instanced_object_under_a_shader_that_ignores_its_copies_is_a_warning() {
    let plain = POSITIONS
        .replace(", @location(1) instance: vec4<f32>,\n      @builtin(instance_index) copy: u32", "")
        .replace("instance.w * ", "")
        .replace(" + instance.xyz", "")
        .replace("world, copy)", "world, 0u)");
    let warnings = warnings_of(&instanced_pipeline(GRID, ""), &plain);
    assert!(warnings.iter().any(|w| w.contains("object `boxes` has `instances`")), "{warnings:?}");
}

#[test]
fn unknown_cameras_objects_and_oversized_grids_are_refused_where_written() {
    let error = refusal(&instanced_pipeline(GRID, r#"camera: "topp""#));
    assert_located(&error, "unknown camera `topp`", &["camera: \"topp\"", "did you mean `top`?", "cameras: {"]);
    let error = refusal(&instanced_pipeline(GRID, r#"objects: ["boxes", "marekr"]"#));
    assert_located(&error, "unknown scene object `marekr`", &["\"marekr\"", "did you mean `marker`?"]);
    // Past the cap on copies: an error at the object's `instances` when the scene loads (as `check` loads it).
    let grid = "instances: Some(Grid(counts: (300, 1, 300), spacing: (1.0, 0.0, 1.0)))";
    let project = project(&instanced_pipeline(grid, ""));
    let pipeline = load(&project.path()).unwrap_or_else(|e| panic!("load: {e}"));
    let compiled = pipeline.compile(&CompileOptions::new(VIEW.0, VIEW.1)).unwrap_or_else(|e| panic!("compile: {e}"));
    let error = pipeline.load_scene_within(&compiled.plan, None).expect_err("90 000 copies").to_string();
    assert_located(&error, "a grid of [300, 1, 300] copies is 90000; an object has 1..=65536 copies", &[grid]);
}

/// Writes the pass's `camera_position` and `fov_y`.
const CAMERA_OUT: &str = "struct U { camera_position: vec3<f32>, fov_y: f32 }
@group(0) @binding(0) var<uniform> u: U;
@fragment
fn main() -> @location(0) vec4<f32> { return vec4<f32>(u.camera_position, u.fov_y); }
";

#[test]
fn a_fullscreen_pass_with_a_camera_sees_that_cameras_built_ins() {
    // The scene pass is culled (the output is `cam`): the named camera alone makes the runner load the scene.
    let text = instanced_pipeline(GRID, "")
        .replace(r#""pos": (format: Rgba32Float)"#, r#""pos": (format: Rgba32Float), "cam": (format: Rgba32Float)"#)
        .replace(
            "    ],\n    output: \"pos\",",
            "        Fullscreen(name: \"cam\", shader: \"camera.wgsl\", writes: [\"cam\"], camera: \"top\"),\n    ],\n    \
             output: \"cam\",",
        );
    let project = project(&text);
    project.write("camera.wgsl", CAMERA_OUT);
    let data = support::render(support::gpu(), &project.path(), (8, 8), &support::Job::default())
        .unwrap_or_else(|e| panic!("{e}"));
    let got = data.at(3, 3);
    let expected = [0.0, 10.0, 0.0, 60f32.to_radians()];
    assert!(got.iter().zip(&expected).all(|(g, e)| (g - e).abs() < 1e-5), "{got:?}, expected {expected:?}");
}
