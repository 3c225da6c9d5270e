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
fn a_layered_target_needs_layer_and_a_volume_is_no_output() {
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
    assert!(error.contains("pass `fill` writes `faces`, a Cube texture, but has no `layer`"), "{error}");
    assert!(error.contains("give the pass `layer: At(n)` (one layer) or `layer: Each` (once per layer)"), "{error}");
    project.write(
        "pipeline.ron",
        "(\n    textures: {\"v\": (format: Rgba8Unorm, size: Absolute(4, 4), dimension: D3(2))},\n    \
         passes: [Fullscreen(name: \"fill\", shader: \"fill.wgsl\", writes: [\"v\"])],\n    output: \"v\",\n)\n",
    );
    let error = support::compile_error(&project.path(), (8, 8));
    assert!(error.contains("the output `v` is a 3D texture, which cannot be shown as one image"), "{error}");
    assert!(error.contains("render --texture v/SLICE"), "{error}");
}

/// A 5³ LUT whose entries are an irregular function of their indices (so interpolation between them is seen), in
/// the `.cube` order: red fastest, then green, then blue.
fn lut_entry(r: u32, g: u32, b: u32) -> [f32; 3] {
    let h = |k: u32| ((r * 7 + g * 13 + b * 29 + k * 5) % 17) as f32 / 16.0;
    [h(0), h(1), h(2)]
}

const LUT_N: u32 = 5;

fn lut_text() -> String {
    let mut text = format!("TITLE \"test\"\nLUT_3D_SIZE {LUT_N}\nDOMAIN_MIN 0.0 0.0 0.0\nDOMAIN_MAX 1.0 1.0 1.0\n");
    for b in 0..LUT_N {
        for g in 0..LUT_N {
            for r in 0..LUT_N {
                let [x, y, z] = lut_entry(r, g, b);
                text.push_str(&format!("{x} {y} {z}\n"));
            }
        }
    }
    text
}

/// The trilinear lookup of `c` in the LUT, on the CPU: position `c · (N − 1)` along each axis, the eight entries
/// around it weighted by the fractions.
fn trilinear(c: [f32; 3]) -> [f32; 3] {
    let last = (LUT_N - 1) as f32;
    let axis = |v: f32| {
        let p = v.clamp(0.0, 1.0) * last;
        let i = (p.floor() as u32).min(LUT_N - 2);
        (i, p - i as f32)
    };
    let ((r, fr), (g, fg), (b, fb)) = (axis(c[0]), axis(c[1]), axis(c[2]));
    let mut out = [0.0; 3];
    for (dr, wr) in [(0, 1.0 - fr), (1, fr)] {
        for (dg, wg) in [(0, 1.0 - fg), (1, fg)] {
            for (db, wb) in [(0, 1.0 - fb), (1, fb)] {
                let e = lut_entry(r + dr, g + dg, b + db);
                for k in 0..3 {
                    out[k] += wr * wg * wb * e[k];
                }
            }
        }
    }
    out
}

/// The colour the ramp pass writes at pixel (x, y) of a 16×16 target.
fn ramp(x: u32, y: u32) -> [f32; 3] {
    [x as f32 / 15.0, y as f32 / 15.0, ((x * 3 + y * 5) % 16) as f32 / 15.0]
}

const RAMP: &str = "@fragment
fn main(@builtin(position) p: vec4<f32>) -> @location(0) vec4<f32> {
    let xy = vec2<u32>(p.xy);
    return vec4<f32>(f32(xy.x) / 15.0, f32(xy.y) / 15.0, f32((xy.x * 3u + xy.y * 5u) % 16u) / 15.0, 1.0);
}
";

#[test]
fn the_lut_grade_matches_a_cpu_trilinear_lookup_of_the_cube_file() {
    let project = support::Project::new(&[("ramp.wgsl", RAMP), ("test.cube", &lut_text())]);
    let grade = support::root().join("shaders/lut_grade.wgsl");
    project.write(
        "pipeline.ron",
        &format!(
            r#"(
    textures: {{
        "lit":    (format: Rgba32Float),
        "lut":    (format: Rgba16Float, dimension: D3({LUT_N}), init: Image(path: "test.cube")),
        "graded": (format: Rgba32Float),
    }},
    uniforms: {{ "lut_strength": F32(value: 1.0) }},
    passes: [
        Fullscreen(name: "ramp", shader: "ramp.wgsl", writes: ["lit"]),
        Fullscreen(name: "grade", shader: "{}", reads: ["lit", "lut"], writes: ["graded"]),
    ],
    output: "graded",
)"#,
            grade.display()
        ),
    );
    let gpu = support::gpu();
    let pipeline = load(&project.path()).unwrap_or_else(|e| panic!("load: {e}"));
    let compiled = pipeline.compile(&CompileOptions::new(16, 16)).unwrap_or_else(|e| panic!("compile: {e}"));
    let mut renderer = Renderer::new(gpu, &pipeline, compiled.plan).expect("renderer");
    renderer.render(gpu, 1, false).expect("render");
    let graded = renderer.read_output(gpu).expect("read");
    let mut worst: f32 = 0.0;
    for y in 0..16 {
        for x in 0..16 {
            let want = trilinear(ramp(x, y));
            let got = graded.texels[(y * 16 + x) as usize];
            for k in 0..3 {
                worst = worst.max((got[k] - want[k]).abs());
            }
        }
    }
    // Filtering weights are fixed-point in Vulkan implementations (lavapipe: 8 fractional bits).
    assert!(worst < 4e-3, "largest difference from the CPU trilinear lookup: {worst}");
}

#[test]
fn a_cube_map_from_a_horizontal_cross_has_its_faces_in_webgpu_order() {
    // A 4s × 3s cross (s = 2) whose every pixel encodes its own position; unused cells are grey.
    let s = 2u32;
    let mut cross = image::RgbaImage::new(4 * s, 3 * s);
    for (x, y, p) in cross.enumerate_pixels_mut() {
        *p = image::Rgba([(x * 30) as u8, (y * 40) as u8, 200, 255]);
    }
    let project = support::Project::new(&[(
        "read.wgsl",
        "@group(0) @binding(0) var sky: texture_cube<f32>;\n@group(0) @binding(1) var nearest_clamp: sampler;\n\
         @fragment\nfn main() -> @location(0) vec4<f32> {\n    \
         return textureSampleLevel(sky, nearest_clamp, vec3<f32>(1.0, 0.0, 0.0), 0.0);\n}\n",
    )]);
    cross.save(project.dir().join("cross.png")).expect("write the cross");
    project.write(
        "pipeline.ron",
        r#"(
    textures: {
        "sky": (format: Rgba8Unorm, dimension: Cube, init: Image(path: "cross.png")),
        "out": (format: Rgba8Unorm, size: Absolute(1, 1)),
    },
    passes: [Fullscreen(name: "read", shader: "read.wgsl", reads: ["sky"], writes: ["out"])],
    output: "out",
)"#,
    );
    let gpu = support::gpu();
    let pipeline = load(&project.path()).unwrap_or_else(|e| panic!("load: {e}"));
    let options = CompileOptions::new(1, 1).retaining(["sky"]);
    let compiled = pipeline.compile(&options).unwrap_or_else(|e| panic!("compile: {e}"));
    let plan = compiled.plan.clone();
    let mut renderer = Renderer::new(gpu, &pipeline, compiled.plan).expect("renderer");
    renderer.render(gpu, 1, false).expect("render");
    let sky = plan.texture_by_name("sky").expect("sky");
    assert_eq!(plan.textures[sky.0].size, (s, s), "the texture takes the face size");
    // The cross's cells, column and row, for +X, −X, +Y, −Y, +Z, −Z.
    let cells = [(2, 1), (0, 1), (1, 0), (1, 2), (1, 1), (3, 1)];
    for (face, (column, row)) in cells.into_iter().enumerate() {
        let read = renderer.executor.read_layer_bytes(gpu, sky, 0, face as u32).expect("face").decode();
        for y in 0..s {
            for x in 0..s {
                let p = cross.get_pixel(column * s + x, row * s + y).0;
                let want = [p[0], p[1], p[2], p[3]].map(|c| f32::from(c) / 255.0);
                assert_eq!(read.texels[(y * s + x) as usize], want, "face {face} texel ({x}, {y})");
            }
        }
    }
}

#[test]
fn a_bad_lut_line_is_an_error_in_the_lut_file_and_the_depth_must_match() {
    let project = support::Project::new(&[(
        "read.wgsl",
        "@group(0) @binding(0) var lut: texture_3d<f32>;\n@fragment\nfn main() -> @location(0) vec4<f32> {\n    \
         return textureLoad(lut, vec3<i32>(0), 0);\n}\n",
    )]);
    let pipeline = |depth: u32| {
        format!(
            "(\n    textures: {{\n        \"lut\": (format: Rgba16Float, dimension: D3({depth}), init: Image(path: \
             \"t.cube\")),\n        \"out\": (format: Rgba8Unorm),\n    }},\n    passes: [Fullscreen(name: \"read\", \
             shader: \"read.wgsl\", reads: [\"lut\"], writes: [\"out\"])],\n    output: \"out\",\n)\n"
        )
    };
    project.write("pipeline.ron", &pipeline(2));
    project.write("t.cube", "LUT_3D_SIZE 2\n0 0 0\n1 0 0\n0 1 nope\n");
    let error = support::compile_error(&project.path(), (4, 4));
    assert!(error.contains("expected three finite numbers") && error.contains("t.cube:4:1"), "{error}");
    assert!(error.contains("pipeline.ron:3:"), "the texture too: {error}");
    project.write("t.cube", &lut_text());
    let error = support::compile_error(&project.path(), (4, 4));
    assert!(error.contains("is a 5³ LUT; write `dimension: D3(5)` (it says D3(2))"), "{error}");
}
