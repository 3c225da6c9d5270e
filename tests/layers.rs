//! Passes that write layers (issue 24, item 1): `layer: At(n)` writes one layer of a 2D array, one face of a cube
//! map or one slice of a 3D texture; `layer: Each` runs once per layer with the `layer` built-in, also as a depth-only
//! Scene pass into a 2D-array depth texture (the shape of a cascaded shadow map). Every layer is read back and
//! compared with what the shaders must have written, computed here; every refusal is located.

mod support;

use pipewright::graph::CompileOptions;
use pipewright::{Renderer, load};

const PIPELINE: &str = r#"(
    scene: Inline((
        camera: (eye: (0.0, 0.0, 3.0), target: (0.0, 0.0, 0.0)),
        light: (towards_light: (0.0, 1.0, 0.0)),
        objects: [(mesh: Plane(size: (20.0, 20.0)), transform: (rotation_degrees: (90.0, 0.0, 0.0)))],
    )),
    textures: {
        "stack":   (format: Rgba32Float, size: Absolute(4, 4), dimension: D2Array(3)),
        "faces":   (format: Rgba32Float, size: Absolute(4, 4), dimension: Cube),
        "volume":  (format: Rgba32Float, size: Absolute(4, 4), dimension: D3(3)),
        "cascades": (format: Depth32Float, size: Absolute(8, 8), dimension: D2Array(2)),
        "out":     (format: Rgba16Float, size: Absolute(4, 4)),
    },
    passes: [
        Fullscreen(name: "each", shader: "tag.wgsl", writes: ["stack"], layer: Each, set: {"tag": F32(1.0)}),
        Fullscreen(name: "face", shader: "tag.wgsl", writes: ["faces"], layer: At(4), set: {"tag": F32(9.0)}),
        Fullscreen(name: "slice", shader: "tag.wgsl", writes: ["volume"], layer: At(1), set: {"tag": F32(7.0)}),
        Scene(name: "depths", shader: "depth.wgsl", writes: [], depth: "cascades", cull: None, layer: Each),
        Fullscreen(name: "use", shader: "use.wgsl", reads: ["stack", "faces", "volume", "cascades"], writes: ["out"]),
    ],
    output: "out",
)"#;

/// Writes (tag, layer, x, y) at every texel.
const TAG: &str = "struct P { tag: f32, layer: u32 }
@group(0) @binding(0) var<uniform> p: P;
@fragment
fn main(@builtin(position) q: vec4<f32>) -> @location(0) vec4<f32> {
    return vec4<f32>(p.tag, f32(p.layer), floor(q.x), floor(q.y));
}
";

/// Every fragment at depth 0.25 · (layer + 1), whatever the geometry's own depth.
const DEPTH: &str = "struct P { view_proj: mat4x4<f32>, model: mat4x4<f32>, layer: u32 }
@group(0) @binding(0) var<uniform> p: P;
@vertex
fn vs(@location(0) position: vec3<f32>) -> @builtin(position) vec4<f32> {
    let clip = p.view_proj * p.model * vec4<f32>(position, 1.0);
    return vec4<f32>(clip.xy, 0.25 * f32(p.layer + 1u) * clip.w, clip.w);
}
@fragment
fn fs() {}
";

const USE: &str = "@group(0) @binding(0) var stack: texture_2d_array<f32>;
@group(0) @binding(1) var faces: texture_cube<f32>;
@group(0) @binding(2) var volume: texture_3d<f32>;
@group(0) @binding(3) var cascades: texture_depth_2d_array;
@group(0) @binding(4) var nearest_clamp: sampler;
@fragment
fn main(@builtin(position) q: vec4<f32>) -> @location(0) vec4<f32> {
    let xy = vec2<i32>(q.xy);
    return vec4<f32>(textureLoad(stack, xy, 2, 0).x, textureSampleLevel(faces, nearest_clamp, vec3(0.0, 0.0, 1.0), 0.0).x,
                     textureLoad(volume, vec3<i32>(xy, 1), 0).x, textureLoad(cascades, xy, 1, 0));
}
";

#[test]
fn layer_passes_write_the_layers_their_shaders_say_and_nothing_else() {
    let project = support::Project::new(&[("tag.wgsl", TAG), ("depth.wgsl", DEPTH), ("use.wgsl", USE)]);
    project.write("pipeline.ron", PIPELINE);
    let gpu = support::gpu();
    let pipeline = load(&project.path()).unwrap_or_else(|e| panic!("load: {e}"));
    let options = CompileOptions::new(4, 4).retaining(["stack", "faces", "volume", "cascades"]);
    let compiled = pipeline.compile(&options).unwrap_or_else(|e| panic!("compile: {e}"));
    let plan = compiled.plan.clone();
    let each = plan.passes.iter().find(|p| p.name == "each").expect("each");
    assert_eq!(each.repeat, 3, "`layer: Each` runs once per layer");
    let mut renderer = Renderer::new(gpu, &pipeline, compiled.plan).expect("renderer");
    renderer.render(gpu, 1, false).expect("render");
    let read = |name: &str, layer: u32| {
        let id = plan.texture_by_name(name).expect(name);
        renderer.executor.read_layer_bytes(gpu, id, 0, layer).unwrap_or_else(|e| panic!("{name}/{layer}: {e}")).decode()
    };
    let texel = |tag: f32, layer: u32, i: usize| [tag, layer as f32, (i % 4) as f32, (i / 4) as f32];
    for layer in 0..3 {
        let got = read("stack", layer).texels;
        assert!(got.iter().enumerate().all(|(i, t)| *t == texel(1.0, layer, i)), "stack/{layer}: {got:?}");
    }
    // `At(4)` is the +Z face, written with layer 4; the other faces are untouched (zero).
    let face = read("faces", 4).texels;
    assert!(face.iter().enumerate().all(|(i, t)| *t == texel(9.0, 4, i)), "faces/4: {face:?}");
    assert!(read("faces", 3).texels.iter().all(|t| *t == [0.0; 4]), "faces/3 untouched");
    let slice = read("volume", 1).texels;
    assert!(slice.iter().enumerate().all(|(i, t)| *t == texel(7.0, 1, i)), "volume/1: {slice:?}");
    assert!(read("volume", 0).texels.iter().all(|t| *t == [0.0; 4]), "volume/0 untouched");
    // The plane covers the whole view: every depth texel of layer l is 0.25 · (l + 1).
    for layer in 0..2 {
        let depth = read("cascades", layer).texels;
        let want = 0.25 * (layer + 1) as f32;
        assert!(depth.iter().all(|t| (t[0] - want).abs() < 1e-6), "cascades/{layer}: want {want}, got {depth:?}");
    }
    // The last pass sampled them: array layer 2's tag, the +Z face's tag, slice 1's tag, cascade 1's depth.
    let out = renderer.read_output(gpu).expect("out").texels;
    assert!(out.iter().all(|t| *t == [1.0, 9.0, 7.0, 0.5]), "{out:?}");
}

/// The error of [`PIPELINE`] with `from` replaced by `to`.
fn error_with(from: &str, to: &str) -> String {
    let project = support::Project::new(&[("tag.wgsl", TAG), ("depth.wgsl", DEPTH), ("use.wgsl", USE)]);
    assert!(PIPELINE.contains(from), "{from}");
    project.write("pipeline.ron", &PIPELINE.replace(from, to));
    support::compile_error(&project.path(), (4, 4))
}

#[test]
fn layers_out_of_range_repeats_and_2d_targets_are_refused_at_the_layer() {
    let cases = [
        ("layer: At(4)", "layer: At(6)", "pass `face` writes layer 6, but its targets have 6 layer(s)"),
        ("layer: Each, set", "layer: Each, repeat: 2, set", "pass `each` runs once per layer; it cannot also `repeat`"),
        (r#"writes: ["stack"], layer: Each"#, r#"writes: ["out"], layer: Each"#, "but `out` is a 2D texture"),
        (r#""faces"], layer: At(4)"#, r#""faces"], layer: At(4), mip: At(0)"#, "cannot also read its targets"),
    ];
    for (from, to, message) in cases {
        let error = error_with(from, to);
        assert!(error.contains(message), "{to}: {error}");
        assert!(error.contains("layer:"), "points at the pass's `layer`: {error}");
    }
}

#[test]
fn a_pass_writing_one_layer_keeps_the_pass_that_wrote_another() {
    let project = support::Project::new(&[("tag.wgsl", TAG)]);
    project.write(
        "pipeline.ron",
        r#"(
    textures: {"pair": (format: Rgba32Float, size: Absolute(2, 2), dimension: D2Array(2)),
               "out": (format: Rgba32Float, size: Absolute(2, 2))},
    passes: [
        Fullscreen(name: "first", shader: "tag.wgsl", writes: ["pair"], layer: At(0), set: {"tag": F32(3.0)}),
        Fullscreen(name: "second", shader: "tag.wgsl", writes: ["pair"], layer: At(1), set: {"tag": F32(5.0)}),
        Fullscreen(name: "sum", shader: "sum.wgsl", reads: ["pair"], writes: ["out"]),
    ],
    output: "out",
)"#,
    );
    project.write(
        "sum.wgsl",
        "@group(0) @binding(0) var pair: texture_2d_array<f32>;\n@fragment\nfn main(@builtin(position) q: vec4<f32>) \
         -> @location(0) vec4<f32> {\n    let xy = vec2<i32>(q.xy);\n    \
         return textureLoad(pair, xy, 0, 0) + textureLoad(pair, xy, 1, 0);\n}\n",
    );
    let gpu = support::gpu();
    let pipeline = load(&project.path()).unwrap_or_else(|e| panic!("load: {e}"));
    let compiled = pipeline.compile(&CompileOptions::new(2, 2)).unwrap_or_else(|e| panic!("compile: {e}"));
    let kept: Vec<&str> = compiled.plan.passes.iter().map(|p| p.name.as_str()).collect();
    assert_eq!(kept, ["first", "second", "sum"], "layer 0's writer is still needed");
    let mut renderer = Renderer::new(gpu, &pipeline, compiled.plan).expect("renderer");
    renderer.render(gpu, 1, false).expect("render");
    let out = renderer.read_output(gpu).expect("out").texels;
    // (3, 0, x, y) + (5, 1, x, y).
    let want: Vec<[f32; 4]> = (0..4).map(|i| [8.0, 1.0, 2.0 * (i % 2) as f32, 2.0 * (i / 2) as f32]).collect();
    assert_eq!(out, want);
}
