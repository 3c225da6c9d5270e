//! Texture dimensions (issue 24, item 1): 2D-array, cube and 3D textures created, sampled through
//! `texture_2d_array`, `texture_cube` and `texture_3d`, read back one layer at a time, counted in plan memory, and
//! every refusal located. Texels are uploaded from here and each sampled value is checked against a CPU computation
//! of which face, layer or slice and texel the shader must have read.

mod support;

use pipewright::graph::CompileOptions;
use pipewright::{Renderer, load};

/// Face and layer side, in texels.
const SIDE: u32 = 4;
/// Layers of the 2D array, slices of the volume.
const LAYERS: u32 = 3;

const PIPELINE: &str = r#"(
    textures: {
        "sky":     (format: Rgba32Float, size: Absolute(4, 4), dimension: Cube, init: Constant((0.0, 0.0, 0.0, 0.0))),
        "stack":   (format: Rgba32Float, size: Absolute(4, 4), dimension: D2Array(3), init: Constant((0.0, 0.0, 0.0, 0.0))),
        "volume":  (format: Rgba32Float, size: Absolute(4, 4), dimension: D3(3), init: Constant((0.0, 0.0, 0.0, 0.0))),
        "from_sky":    (format: Rgba16Float, size: Absolute(12, 1)),   // every value is a small integer: exact
        "from_stack":  (format: Rgba16Float, size: Absolute(12, 1)),
        "from_volume": (format: Rgba16Float, size: Absolute(12, 1)),
    },
    passes: [
        Fullscreen(name: "look", shader: "look.wgsl", reads: ["sky", "stack", "volume"],
                   writes: ["from_sky", "from_stack", "from_volume"]),
    ],
    output: "from_sky",
)"#;

/// Pixel `i` samples the cube in direction `DIRECTIONS[i]` (nearest, level 0), loads texel `(i % 4, i / 4)` of
/// layer `i % 3` of the array and texel `(i % 4, (i + 1) % 4, i % 3)` of the volume.
const LOOK: &str =
    "struct Out { @location(0) sky: vec4<f32>, @location(1) stack: vec4<f32>, @location(2) volume: vec4<f32> }
@group(0) @binding(0) var sky: texture_cube<f32>;
@group(0) @binding(1) var stack: texture_2d_array<f32>;
@group(0) @binding(2) var volume: texture_3d<f32>;
@group(0) @binding(3) var nearest_clamp: sampler;

const DIRECTIONS = array<vec3<f32>, 12>(
    vec3(1.0, 0.3, -0.6), vec3(-1.0, -0.7, 0.2), vec3(0.1, 1.0, 0.6), vec3(-0.4, -1.0, -0.9),
    vec3(0.55, 0.2, 1.0), vec3(-0.3, 0.8, -1.0), vec3(2.0, -0.1, 0.9), vec3(-0.6, 3.0, 0.3),
    vec3(0.2, 0.3, -0.5), vec3(-0.9, 0.1, -0.3), vec3(0.6, -0.9, 0.1), vec3(0.35, -0.4, 0.7),
);

@fragment
fn main(@builtin(position) p: vec4<f32>) -> Out {
    let i = u32(p.x);
    var out: Out;
    out.sky = textureSampleLevel(sky, nearest_clamp, DIRECTIONS[i], 0.0);
    out.stack = textureLoad(stack, vec2<u32>(i % 4u, i / 4u), i % 3u, 0);
    out.volume = textureLoad(volume, vec3<u32>(i % 4u, (i + 1u) % 4u, i % 3u), 0);
    return out;
}
";

/// The cube directions of the shader, on the CPU.
const DIRECTIONS: [[f32; 3]; 12] = [
    [1.0, 0.3, -0.6],
    [-1.0, -0.7, 0.2],
    [0.1, 1.0, 0.6],
    [-0.4, -1.0, -0.9],
    [0.55, 0.2, 1.0],
    [-0.3, 0.8, -1.0],
    [2.0, -0.1, 0.9],
    [-0.6, 3.0, 0.3],
    [0.2, 0.3, -0.5],
    [-0.9, 0.1, -0.3],
    [0.6, -0.9, 0.1],
    [0.35, -0.4, 0.7],
];

/// The texel uploaded at `(x, y)` of layer `layer` of a texture tagged `tag`: every value distinct.
fn texel(tag: f32, layer: u32, x: u32, y: u32) -> [f32; 4] {
    [tag, layer as f32, x as f32, y as f32]
}

/// Every layer's texels, layer after layer (what `Executor::upload` takes).
fn layered(tag: f32, layers: u32) -> Vec<[f32; 4]> {
    let mut texels = Vec::new();
    for layer in 0..layers {
        for y in 0..SIDE {
            for x in 0..SIDE {
                texels.push(texel(tag, layer, x, y));
            }
        }
    }
    texels
}

/// The face and texel a nearest lookup in direction `d` reads (the cube-map selection of the Vulkan and WebGPU
/// specifications: the major axis picks the face in the order +X, −X, +Y, −Y, +Z, −Z; `sc`, `tc` and `ma` per face).
fn cube_texel(d: [f32; 3]) -> (u32, u32, u32) {
    let [x, y, z] = d;
    let (face, sc, tc, ma) = if x.abs() >= y.abs() && x.abs() >= z.abs() {
        if x > 0.0 { (0, -z, -y, x) } else { (1, z, -y, x) }
    } else if y.abs() >= z.abs() {
        if y > 0.0 { (2, x, z, y) } else { (3, x, -z, y) }
    } else if z > 0.0 {
        (4, x, -y, z)
    } else {
        (5, -x, -y, z)
    };
    let u = (sc / ma.abs() + 1.0) / 2.0;
    let v = (tc / ma.abs() + 1.0) / 2.0;
    let texel = |c: f32| ((c * SIDE as f32).floor() as u32).min(SIDE - 1);
    (face, texel(u), texel(v))
}

#[test]
fn cube_array_and_volume_texels_match_a_cpu_lookup_and_read_back_per_layer() {
    let project = support::Project::new(&[("look.wgsl", LOOK)]);
    project.write("pipeline.ron", PIPELINE);
    let gpu = support::gpu();
    let pipeline = load(&project.path()).expect("load");
    let options = CompileOptions::new(12, 1).retaining(["from_sky", "from_stack", "from_volume", "sky"]);
    let compiled = pipeline.compile(&options).unwrap_or_else(|e| panic!("compile: {e}"));
    let plan = compiled.plan.clone();
    // Plan memory counts every layer: 6 faces, 3 layers, 3 slices of 4×4 RGBA32F, and three 12×1 RGBA16F targets.
    assert_eq!(plan.total_bytes(), (6 + 3 + 3) * 16 * 16 + 3 * 12 * 8);
    let mut renderer = Renderer::new(gpu, &pipeline, compiled.plan).expect("renderer");
    let id = |name: &str| plan.texture_by_name(name).expect(name);
    renderer.executor.upload(gpu, id("sky"), &layered(1.0, 6)).expect("upload sky");
    renderer.executor.upload(gpu, id("stack"), &layered(2.0, LAYERS)).expect("upload stack");
    renderer.executor.upload(gpu, id("volume"), &layered(3.0, LAYERS)).expect("upload volume");
    renderer.render(gpu, 1, false).expect("render");

    let read = |name: &str| renderer.executor.read(gpu, id(name)).expect(name).texels;
    let (sky, stack, volume) = (read("from_sky"), read("from_stack"), read("from_volume"));
    let mut faces_seen = [false; 6];
    for i in 0..12u32 {
        let (face, x, y) = cube_texel(DIRECTIONS[i as usize]);
        faces_seen[face as usize] = true;
        assert_eq!(sky[i as usize], texel(1.0, face, x, y), "cube direction {:?}", DIRECTIONS[i as usize]);
        assert_eq!(stack[i as usize], texel(2.0, i % 3, i % 4, i / 4), "array pixel {i}");
        assert_eq!(volume[i as usize], texel(3.0, i % 3, i % 4, (i + 1) % 4), "volume pixel {i}");
    }
    assert_eq!(faces_seen, [true; 6], "the directions reach every face");

    // `--texture sky/4`: one face read back, as uploaded.
    let face = renderer.executor.read_layer_bytes(gpu, id("sky"), 0, 4).expect("face 4").decode();
    assert_eq!((face.width, face.height), (SIDE, SIDE));
    assert_eq!(face.texels, layered(1.0, 6)[(4 * SIDE * SIDE) as usize..(5 * SIDE * SIDE) as usize]);
    assert!(renderer.executor.read_layer_bytes(gpu, id("sky"), 0, 6).is_err(), "a cube has faces 0..=5");
}

/// A pipeline with one texture `t` of `spec`, read by a fullscreen pass whose shader declares it `declared`
/// (`t` is the output unless `output` says otherwise).
fn one_texture(spec: &str, declared: &str, load: &str) -> String {
    let project = support::Project::new(&[(
        "read.wgsl",
        &format!(
            "@group(0) @binding(0) var t: {declared};\n@fragment\nfn main() -> @location(0) vec4<f32> {{\n    \
             return {load};\n}}\n"
        ),
    )]);
    project.write(
        "pipeline.ron",
        &format!(
            "(\n    textures: {{\n        \"t\": {spec},\n        \"out\": (format: Rgba8Unorm),\n    }},\n    \
             passes: [Fullscreen(name: \"read\", shader: \"read.wgsl\", reads: [\"t\"], writes: [\"out\"])],\n    \
             output: \"out\",\n)\n"
        ),
    );
    support::compile_error(&project.path(), (8, 8))
}

#[test]
fn a_view_dimension_other_than_the_textures_is_located_on_both_sides() {
    let error = one_texture(
        "(format: Rgba8Unorm, size: Absolute(4, 4), dimension: Cube, init: Constant((1.0, 0.0, 0.0, 1.0)))",
        "texture_2d<f32>",
        "textureLoad(t, vec2<i32>(0), 0)",
    );
    assert!(error.contains("texture `t` is Cube, which a `texture_2d<f32>` cannot read"), "{error}");
    assert!(error.contains("declare it as `texture_cube<f32>`"), "{error}");
    assert!(error.contains("pipeline.ron:3:") && error.contains("read.wgsl:1:"), "both sides: {error}");
    let error = one_texture(
        "(format: Rgba8Unorm, size: Absolute(4, 4), init: Constant((1.0, 0.0, 0.0, 1.0)))",
        "texture_2d_array<f32>",
        "textureLoad(t, vec2<i32>(0), 0, 0)",
    );
    assert!(error.contains("texture `t` is D2, which a `texture_2d_array<f32>` cannot read"), "{error}");
}

#[test]
fn sizes_and_layer_counts_past_the_limits_are_refused_at_the_dimension() {
    let cube = "texture_cube<f32>";
    let sample = "textureLoad(t, vec3<i32>(0), 0)";
    let cases = [
        ("(format: Rgba8Unorm, size: Absolute(4, 2), dimension: Cube)", cube, "vec4<f32>(0.0)", "faces are square"),
        (
            "(format: Rgba8Unorm, size: Absolute(4, 4), dimension: D2Array(300))",
            "texture_2d_array<f32>",
            "vec4<f32>(0.0)",
            "300 layers; 1..=256 are allowed (the WebGPU default limits",
        ),
        (
            "(format: Rgba8Unorm, size: Absolute(4, 4), dimension: D2Array(0))",
            "texture_2d_array<f32>",
            "vec4<f32>(0.0)",
            "0 layers",
        ),
        (
            "(format: Rgba8Unorm, size: Absolute(4, 4), dimension: D3(4096))",
            "texture_3d<f32>",
            sample,
            "4×4×4096; a 3D texture's sides are within 1..=2048",
        ),
        (
            "(format: Rgba8Unorm, size: Absolute(4, 4), dimension: D3(4), mips: Full)",
            "texture_3d<f32>",
            sample,
            "a 3D texture has one mip level",
        ),
    ];
    for (spec, declared, load, message) in cases {
        let error = one_texture(spec, declared, load);
        assert!(error.contains(message), "{spec}: {error}");
        assert!(error.contains("pipeline.ron:3:"), "at the texture: {error}");
    }
}

#[test]
fn passes_write_2d_textures_only_and_a_volume_is_no_output() {
    let project = support::Project::new(&[(
        "fill.wgsl",
        "@fragment\nfn main() -> @location(0) vec4<f32> {\n    return vec4<f32>(1.0);\n}\n",
    )]);
    project.write(
        "pipeline.ron",
        "(\n    textures: {\"faces\": (format: Rgba8Unorm, size: Absolute(4, 4), dimension: Cube)},\n    \
         passes: [Fullscreen(name: \"fill\", shader: \"fill.wgsl\", writes: [\"faces\"])],\n    output: \"faces\",\n)\n",
    );
    let error = support::compile_error(&project.path(), (8, 8));
    assert!(error.contains("pass `fill` writes `faces`, a Cube texture; passes write 2D textures only"), "{error}");
    project.write(
        "pipeline.ron",
        "(\n    textures: {\"v\": (format: Rgba8Unorm, size: Absolute(4, 4), dimension: D3(2))},\n    \
         passes: [Fullscreen(name: \"fill\", shader: \"fill.wgsl\", writes: [\"v\"])],\n    output: \"v\",\n)\n",
    );
    let error = support::compile_error(&project.path(), (8, 8));
    assert!(error.contains("the output `v` is a 3D texture, which cannot be shown as one image"), "{error}");
    assert!(error.contains("render --texture v/SLICE"), "{error}");
}
