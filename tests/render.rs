//! Headless renders on the adapter the environment pins (lavapipe in CI): the CLI end to end, ping-pong, culling,
//! the separable blur against ten 3×3 passes, real meshes.

mod support;

use std::path::{Path, PathBuf};
use std::process::Command;

use pipewright::gpu::{Gpu, TextureData};
use pipewright::graph::{CompileOptions, CullReason};

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

/// A copy of a pipeline file in `dir`, with its `../shaders` and `../assets` paths made absolute and `edits`
/// (`from`, `to`) applied, so a test can vary one thing without touching the committed file.
fn variant(dir: &Path, pipeline: &str, edits: &[(&str, &str)]) -> PathBuf {
    let original = std::fs::read_to_string(root().join("pipelines").join(pipeline)).expect("pipeline file");
    let mut text = original
        .replace("\"../shaders/", &format!("\"{}/shaders/", root().display()))
        .replace("\"../assets/", &format!("\"{}/assets/", root().display()));
    for (from, to) in edits {
        assert!(text.contains(from), "`{from}` is not in {pipeline}");
        text = text.replace(from, to);
    }
    let path = dir.join(pipeline);
    std::fs::write(&path, text).expect("write variant");
    path
}

fn render_texture(gpu: &Gpu, path: &Path, size: (u32, u32), texture: &str) -> TextureData {
    let job = support::Job { texture: Some(texture), ..support::Job::default() };
    support::render(gpu, path, size, &job).unwrap_or_else(|e| panic!("{e}"))
}

/// The CLI writes each texture as the library renders it (same pixels as the in-process render through the same
/// mapping), and each is a picture, not a blank: a black or constant PNG fails.
#[test]
fn cli_renders_every_intermediate_of_the_default_pipeline() {
    let gpu = support::gpu();
    let out = tempfile::tempdir().expect("temp dir");
    for texture in ["view_depth", "normals", "albedo", "ao@ssao", "ao", "lit", "final"] {
        let png = out.path().join(format!("{}.png", texture.replace('@', "_")));
        let result = Command::new(env!("CARGO_BIN_EXE_pipewright"))
            .current_dir(root())
            .args(["render", "pipelines/ssao_toon.ron", "--size", "96x54", "--texture", texture, "-o"])
            .arg(&png)
            .output()
            .expect("run pipewright");
        let stdout = String::from_utf8_lossy(&result.stdout);
        assert!(result.status.success(), "{texture}: {}", String::from_utf8_lossy(&result.stderr));
        assert!(stdout.contains("wrote"), "{stdout}");
        let image = image::open(&png).expect("a PNG").to_rgba8();
        assert_eq!(image.dimensions(), (96, 54), "{texture}");
        let data = render_texture(gpu, &root().join("pipelines/ssao_toon.ron"), (96, 54), texture);
        let expected = pipewright::output::to_rgba8(&data, pipewright::output::auto_mapping(&data));
        let differing = image.as_raw().chunks_exact(4).zip(expected.chunks_exact(4)).filter(|(a, b)| a != b).count();
        assert_eq!(differing, 0, "{texture}: {differing} pixels of the PNG differ from the in-process render");
        let colours: std::collections::BTreeSet<&[u8]> = image.as_raw().chunks_exact(4).collect();
        // The default scene has six objects of different colours on a background: even flat albedo has 7 colours.
        assert!(colours.len() >= 4, "{texture}: only {} distinct colours: not a picture", colours.len());
    }
}

#[test]
fn cli_reports_user_errors_without_a_panic() {
    // `/dev/null` is refused as an output before anything else (tests/hostile.rs), so the output is a real path.
    let out = std::path::Path::new(env!("CARGO_TARGET_TMPDIR")).join("render-user-error.png");
    let _ = std::fs::remove_file(&out);
    let result = Command::new(env!("CARGO_BIN_EXE_pipewright"))
        .current_dir(root())
        .args(["render", "pipelines/ssao_toon.ron", "-o", &out.to_string_lossy(), "--set", "toon_bands=lots"])
        .output()
        .expect("run pipewright");
    let stderr = String::from_utf8_lossy(&result.stderr);
    assert_eq!(result.status.code(), Some(1), "{stderr}");
    assert!(stderr.contains("`lots` is not an f32 for `toon_bands`"), "{stderr}");
    assert!(!stderr.contains("panicked"), "{stderr}");
    assert!(!out.exists(), "nothing written on error");
}

#[test]
fn repeated_blur_ping_pongs_between_two_textures_and_culls_what_the_output_skips() {
    let pipeline = pipewright::load(&root().join("pipelines/ssao_toon.ron")).expect("load");
    let compiled = pipeline.compile(&CompileOptions::new(64, 36)).expect("compile");
    let plan = &compiled.plan;
    let ao = plan.texture_by_name("ao").expect("ao");
    assert_eq!(plan.textures[ao.0].physical.len(), 2, "repeat: 10 uses two textures, not eleven");
    let blur = plan.passes.iter().find(|p| p.name == "blur").expect("blur pass");
    assert_eq!(blur.repeat, 10);
    assert_eq!(blur.targets.len(), 2, "two bind-group sets, however large the repeat");
    assert_ne!(blur.targets[0].reads, blur.targets[1].reads);
    assert_eq!(blur.targets[0].writes, blur.targets[1].reads);

    // Asking for the raw AO culls everything after `ssao`; asking for normals culls all but the scene pass.
    let mut options = CompileOptions::new(64, 36);
    options.output = Some("normals".into());
    let normals_only = pipeline.compile(&options).expect("compile");
    let kept: Vec<&str> = normals_only.plan.passes.iter().map(|p| p.name.as_str()).collect();
    assert_eq!(kept, ["gbuffer"]);
    assert!(normals_only.plan.culled.iter().all(|c| c.reason == CullReason::NotNeeded));
    let lit = normals_only.plan.texture_by_name("lit").expect("lit");
    assert!(normals_only.plan.textures[lit.0].physical.is_empty(), "culled passes' textures are not allocated");
    assert!(normals_only.plan.total_bytes() < plan.total_bytes());
}

#[test]
fn a_disabled_pass_is_skipped_and_reported() {
    let dir = tempfile::tempdir().expect("temp dir");
    let path = variant(
        dir.path(),
        "ssao_toon.ron",
        &[("writes: [\"ao\"], repeat: 10", "writes: [\"ao\"], repeat: 10, enabled: false")],
    );
    let compiled = pipewright::load(&path).expect("load").compile(&CompileOptions::new(64, 36)).expect("compile");
    assert!(compiled.plan.culled.iter().any(|c| c.name == "blur" && c.reason == CullReason::Disabled));
    let ao = compiled.plan.texture_by_name("ao").expect("ao");
    assert_eq!(compiled.plan.textures[ao.0].physical.len(), 1, "no ping-pong partner without the blur");
}

/// Ten 3×3 binomial passes equal one 21-tap binomial per axis away from the image border (clamp-to-edge differs
/// within 10 px of it). Both run on an R32Float `ao` so that f16 rounding between passes does not blur the check.
#[test]
fn separable_binomial_matches_ten_3x3_passes_in_the_interior() {
    let gpu = support::gpu();
    let dir = tempfile::tempdir().expect("temp dir");
    let f32_ao = [("\"ao\":         (format: R16Float)", "\"ao\":         (format: R32Float)")];
    let ten = variant(dir.path(), "ssao_toon.ron", &f32_ao);
    let separable_dir = dir.path().join("separable");
    std::fs::create_dir_all(&separable_dir).expect("mkdir");
    let separable = variant(&separable_dir, "blur_separable.ron", &f32_ao);
    let size = (160, 90);
    let a = render_texture(gpu, &ten, size, "ao");
    let b = render_texture(gpu, &separable, size, "ao");
    let margin = 10;
    let mut worst = 0.0f32;
    let mut raw_spread = 0.0f32;
    for y in margin..size.1 - margin {
        for x in margin..size.0 - margin {
            worst = worst.max((a.at(x, y)[0] - b.at(x, y)[0]).abs());
            raw_spread = raw_spread.max(1.0 - a.at(x, y)[0]);
        }
    }
    println!("max |10×3×3 − 21-tap separable| in the interior: {worst:e} (AO spread {raw_spread})");
    assert!(raw_spread > 0.05, "the scene must have some AO to blur, or this test proves nothing");
    assert!(worst <= 1e-3, "max difference {worst} > 1e-3");
}

fn models() -> PathBuf {
    let dir = std::env::var_os("PIPEWRIGHT_MODELS")
        .map(PathBuf::from)
        .expect("PIPEWRIGHT_MODELS must point at the shared models folder (../shared/models) for this test");
    assert!(dir.is_dir(), "PIPEWRIGHT_MODELS={} is not a folder", dir.display());
    dir
}

fn mesh_scene(dir: &Path, obj: &Path, scale: f32, translate: [f32; 3], eye: &str) -> PathBuf {
    let scene = format!(
        r#"(
    camera: (eye: {eye}, target: (0.0, 0.5, 0.0), fov_y_degrees: 45.0),
    light: (towards_light: (0.5, 1.0, 0.4)),
    objects: [
        (mesh: Plane(size: (8.0, 8.0)), color: Some((0.75, 0.75, 0.72))),
        (mesh: Obj(path: "{}", crease_degrees: Some(30.0)),
         transform: (translation: ({}, {}, {}), scale: ({scale}, {scale}, {scale})),
         color: Some((0.8, 0.5, 0.3))),
    ],
)"#,
        obj.display(),
        translate[0],
        translate[1],
        translate[2],
    );
    let path = dir.join("scene.ron");
    std::fs::write(&path, scene).expect("write scene");
    path
}

fn render_real_mesh(file: &str, scale: f32, translate: [f32; 3], eye: &str) -> TextureData {
    let gpu = support::gpu();
    let dir = tempfile::tempdir().expect("temp dir");
    let scene = mesh_scene(dir.path(), &models().join(file), scale, translate, eye);
    let scene_ref = format!("scene: File(\"{}\")", scene.display());
    let pipeline = variant(dir.path(), "ssao_toon.ron", &[("scene: File(\"", "scene_was: File(\"")]);
    // Point the copy at the test scene (the edit above keeps the original line out of the way of a plain replace).
    let text = std::fs::read_to_string(&pipeline)
        .expect("read")
        .replace(&format!("scene_was: File(\"{}/assets/scenes/default.ron\")", root().display()), &scene_ref);
    std::fs::write(&pipeline, text).expect("write");
    let data = render_texture(gpu, &pipeline, (160, 120), "final");
    let lit = data.texels.iter().filter(|t| t[0] + t[1] + t[2] > 0.05 && t[0] > t[2] + 0.1).count();
    println!("{file}: {lit} mesh-coloured pixels of {}", data.texels.len());
    assert!(lit > 500, "the mesh should cover part of the image");
    assert!(data.texels.iter().all(|t| t.iter().all(|c| c.is_finite())));
    if let Some(out) = std::env::var_os("PIPEWRIGHT_TEST_OUT") {
        let png = PathBuf::from(out).join(file.replace(".obj", ".png"));
        pipewright::output::save_png(&data, pipewright::output::Mapping::Unit, &png).expect("save");
    }
    data
}

#[test]
#[ignore = "reads ../shared/models: set PIPEWRIGHT_MODELS (CI does) and run with --include-ignored"]
fn fandisk_renders_through_the_paper_pipeline() {
    // fandisk spans x 0..4.8, y 12.6..17.9, z −2.7..0 in its own units: scale and move it onto the floor.
    render_real_mesh("fandisk.obj", 0.3, [-0.72, -3.78, 0.4], "(2.2, 2.0, 2.8)");
}

#[test]
#[ignore = "reads ../shared/models: set PIPEWRIGHT_MODELS (CI does) and run with --include-ignored"]
fn stanford_bunny_renders_through_the_paper_pipeline() {
    // The bunny is ~0.15 units tall with its base near y = 0.03: scale ×8.
    render_real_mesh("stanford-bunny.obj", 8.0, [0.0, -0.26, 0.0], "(1.6, 1.4, 2.2)");
}

#[test]
#[ignore = "reads ../shared/models: set PIPEWRIGHT_MODELS (CI does) and run with --include-ignored"]
fn a_broken_obj_gives_a_clear_error() {
    let dir = tempfile::tempdir().expect("temp dir");
    let scene = mesh_scene(dir.path(), &models().join("invalid_index.obj"), 1.0, [0.0; 3], "(2.0, 2.0, 2.0)");
    let pipeline = variant(dir.path(), "ssao_toon.ron", &[]);
    let text = std::fs::read_to_string(&pipeline).expect("read").replace(
        &format!("scene: File(\"{}/assets/scenes/default.ron\")", root().display()),
        &format!("scene: File(\"{}\")", scene.display()),
    );
    std::fs::write(&pipeline, text).expect("write");
    let loaded = pipewright::load(&pipeline).expect("load");
    let compiled = loaded.compile(&CompileOptions::new(32, 32)).expect("compile");
    let error = match loaded.load_scene(&compiled.plan) {
        Ok(_) => panic!("invalid_index.obj must not load"),
        Err(e) => e.to_string(),
    };
    println!("{error}");
    assert!(error.contains("error: face index 7 is past the 6 vertices"), "{error}");
    assert!(error.contains("invalid_index.obj:12:7"), "a snippet of the OBJ line: {error}");
    assert!(error.contains("scene.ron:"), "names the scene line too: {error}");
}

/// A persistent texture that a pass reads and writes accumulates across frames, whatever the parity of its
/// ping-pong: with one iteration per frame the runner copies the result back at the end of the frame.
#[test]
fn persistent_textures_accumulate_across_frames() {
    let gpu = support::gpu();
    let dir = tempfile::tempdir().expect("temp dir");
    std::fs::write(
        dir.path().join("accumulate.wgsl"),
        "@group(0) @binding(0) var history: texture_2d<f32>;
@fragment
fn main(@builtin(position) p: vec4<f32>) -> @location(0) vec4<f32> {
    return textureLoad(history, vec2<i32>(p.xy), 0) + vec4<f32>(0.125);
}
",
    )
    .expect("write shader");
    for (repeat, frames, expected) in [(1u32, 3u32, 0.375f32), (2, 3, 0.75), (3, 2, 0.75)] {
        let path = dir.path().join(format!("accumulate-{repeat}.ron"));
        std::fs::write(
            &path,
            format!(
                r#"(
    textures: {{ "history": (format: Rgba16Float, size: Absolute(8, 8), persistent: true) }},
    passes: [Fullscreen(name: "acc", shader: "accumulate.wgsl", reads: ["history"], writes: ["history"], repeat: {repeat})],
    output: "history",
)"#
            ),
        )
        .expect("write pipeline");
        let pipeline = pipewright::load(&path).unwrap_or_else(|e| panic!("{e}"));
        let compiled = pipeline.compile(&CompileOptions::new(8, 8)).unwrap_or_else(|e| panic!("{e}"));
        assert_eq!(compiled.plan.frame_end_copies.len(), (repeat % 2) as usize, "a copy only for odd repeats");
        let mut renderer = pipewright::Renderer::new(gpu, &pipeline, compiled.plan).unwrap_or_else(|e| panic!("{e}"));
        renderer.render(gpu, frames, false).unwrap_or_else(|e| panic!("{e}"));
        let value = renderer.read_output(gpu).unwrap_or_else(|e| panic!("{e}")).at(3, 3)[0];
        assert_eq!(value, expected, "repeat {repeat}, {frames} frames");
    }
}

/// Transient aliasing: a chain A → B → C → D lets A and C share one allocation (A is dead before C is born); the
/// render is bit-identical with and without reuse, here and for every pipeline file.
#[test]
fn aliasing_saves_memory_and_never_changes_a_render() {
    let gpu = support::gpu();
    let dir = tempfile::tempdir().expect("temp dir");
    std::fs::write(
        dir.path().join("gen.wgsl"),
        "@fragment\nfn main(@location(0) uv: vec2<f32>) -> @location(0) vec4<f32> { return vec4<f32>(uv, 0.25, 1.0); }\n",
    )
    .expect("write");
    std::fs::write(
        dir.path().join("step.wgsl"),
        "@group(0) @binding(0) var src: texture_2d<f32>;
@fragment
fn main(@builtin(position) p: vec4<f32>) -> @location(0) vec4<f32> {
    return textureLoad(src, vec2<i32>(p.xy), 0).gbra;
}
",
    )
    .expect("write");
    let chain = dir.path().join("chain.ron");
    std::fs::write(
        &chain,
        r#"(
    textures: { "a": (format: Rgba8Unorm), "b": (format: Rgba8Unorm), "c": (format: Rgba8Unorm), "d": (format: Rgba8Unorm) },
    passes: [
        Fullscreen(name: "p1", shader: "gen.wgsl", writes: ["a"]),
        Fullscreen(name: "p2", shader: "step.wgsl", reads: ["a"], writes: ["b"], bind: {"src": "a"}),
        Fullscreen(name: "p3", shader: "step.wgsl", reads: ["b"], writes: ["c"], bind: {"src": "b"}),
        Fullscreen(name: "p4", shader: "step.wgsl", reads: ["c"], writes: ["d"], bind: {"src": "c"}),
    ],
    output: "d",
)"#,
    )
    .expect("write");
    let render_with = |path: &Path, size: (u32, u32), reuse: bool| {
        let pipeline = pipewright::load(path).unwrap_or_else(|e| panic!("{e}"));
        let mut options = CompileOptions::new(size.0, size.1);
        options.reuse = reuse;
        let plan = pipeline.compile(&options).unwrap_or_else(|e| panic!("{e}")).plan;
        let bytes = plan.total_bytes();
        let mut renderer = pipewright::Renderer::new(gpu, &pipeline, plan).unwrap_or_else(|e| panic!("{e}"));
        renderer.render(gpu, 1, false).unwrap_or_else(|e| panic!("{e}"));
        (renderer.read_output(gpu).unwrap_or_else(|e| panic!("{e}")), bytes)
    };
    let (shared, shared_bytes) = render_with(&chain, (64, 32), true);
    let (separate, separate_bytes) = render_with(&chain, (64, 32), false);
    assert_eq!(shared_bytes * 4, separate_bytes * 3, "a and c share one of four textures");
    assert_eq!(shared.texels, separate.texels);
    for path in support::pipeline_files() {
        let (a, _) = render_with(&path, (96, 54), true);
        let (b, _) = render_with(&path, (96, 54), false);
        assert_eq!(a.texels, b.texels, "{}", path.display());
    }
}

/// The read-back repro of issue 16 (`tests/fixtures/aliasing/pipeline.ron`): the planner shares `ao`'s memory with
/// `y` and `normals`' with `x`. Every texture, read back with it retained, is bit-identical to the same read from a
/// plan without any aliasing; the aliasing itself still happens for what is not retained.
#[test]
fn retained_textures_read_back_as_without_aliasing() {
    let gpu = support::gpu();
    let path = root().join("tests/fixtures/aliasing/pipeline.ron");
    let pipeline = pipewright::load(&path).unwrap_or_else(|e| panic!("{e}"));
    let size = (64, 36);
    let read_with = |options: CompileOptions, name: &str| {
        let plan = pipeline.compile(&options).unwrap_or_else(|e| panic!("{e}")).plan;
        let id = plan.texture_by_name(name).expect("texture of the fixture");
        let mut renderer = pipewright::Renderer::new(gpu, &pipeline, plan).unwrap_or_else(|e| panic!("{e}"));
        renderer.render(gpu, 1, false).unwrap_or_else(|e| panic!("{e}"));
        renderer.executor.read(gpu, id).unwrap_or_else(|e| panic!("{name}: {e}"))
    };
    let aliased = pipeline.compile(&CompileOptions::new(size.0, size.1)).unwrap_or_else(|e| panic!("{e}")).plan;
    let allocation = |plan: &pipewright::graph::Plan, name: &str| {
        let id = plan.texture_by_name(name).expect("texture");
        plan.allocation[plan.textures[id.0].physical[0].0]
    };
    assert_eq!(allocation(&aliased, "ao"), allocation(&aliased, "y"), "the fixture must alias ao with y");
    assert_eq!(allocation(&aliased, "normals"), allocation(&aliased, "x"), "and normals with x");
    let names: Vec<String> = aliased.textures.iter().map(|t| t.name.clone()).collect();
    for name in &names {
        let retained = read_with(CompileOptions::new(size.0, size.1).retaining([name.as_str()]), name);
        let mut unaliased = CompileOptions::new(size.0, size.1);
        unaliased.reuse = false;
        let expected = read_with(unaliased, name);
        let values: std::collections::BTreeSet<u32> = expected.texels.iter().map(|t| t[0].to_bits()).collect();
        assert!(values.len() >= 4, "{name} must vary across the image to prove anything: {} values", values.len());
        let differing = retained.texels.iter().zip(&expected.texels).filter(|(a, b)| a != b).count();
        assert_eq!(differing, 0, "{name}: {differing} texels differ between the retained and the unaliased read");
        println!("{name}: retained read = unaliased read ({} texels, {} values)", expected.texels.len(), values.len());
    }
}

/// Reading a texture whose memory a later texture reused is a plan-level error naming both and saying to retain
/// it, never the other texture's data; a texture that only reused an earlier one's memory reads fine.
#[test]
fn reading_an_overwritten_texture_is_an_error() {
    let gpu = support::gpu();
    let path = root().join("tests/fixtures/aliasing/pipeline.ron");
    let pipeline = pipewright::load(&path).unwrap_or_else(|e| panic!("{e}"));
    let plan = pipeline.compile(&CompileOptions::new(64, 36)).unwrap_or_else(|e| panic!("{e}")).plan;
    let id = |name: &str| plan.texture_by_name(name).expect("texture");
    assert_eq!(
        plan.readable(id("ao")),
        Err(pipewright::graph::ReadError::Overwritten { texture: "ao".into(), by: "y".into() })
    );
    assert_eq!(
        plan.readable(id("normals")),
        Err(pipewright::graph::ReadError::Overwritten { texture: "normals".into(), by: "x".into() })
    );
    for fine in ["y", "x", "view_depth", "albedo", "final"] {
        assert!(plan.readable(id(fine)).is_ok(), "{fine}: {:?}", plan.readable(id(fine)));
    }
    let (ao, y) = (id("ao"), id("y"));
    let mut renderer = pipewright::Renderer::new(gpu, &pipeline, plan).unwrap_or_else(|e| panic!("{e}"));
    renderer.render(gpu, 1, false).unwrap_or_else(|e| panic!("{e}"));
    let error = match renderer.executor.read(gpu, ao) {
        Ok(data) => panic!("reading the overwritten `ao` returned data (first texel {:?})", data.texels[0]),
        Err(e) => e.to_string(),
    };
    println!("{error}");
    assert!(error.contains("texture `ao` shares its memory with `y`"), "{error}");
    assert!(error.contains("CompileOptions::retained"), "says how to read it: {error}");
    renderer.executor.read(gpu, y).unwrap_or_else(|e| panic!("y reused ao's memory and must read fine: {e}"));
}

/// One shader in two passes with different `set` values (and no file uniform of that name): `gain` 2 then 0.25 halve
/// the generated gradient, against the CPU's.
#[test]
fn one_shader_serves_two_passes_with_their_own_values() {
    let dir = tempfile::tempdir().expect("temp dir");
    let write = |name: &str, text: &str| std::fs::write(dir.path().join(name), text).expect("write");
    write(
        "gen.wgsl",
        "@fragment\nfn main(@location(0) uv: vec2<f32>) -> @location(0) vec4<f32> {\n    return vec4<f32>(uv, 0.0, 1.0);\n}\n",
    );
    write(
        "scale.wgsl",
        "struct P { gain: f32 }\n@group(0) @binding(0) var<uniform> p: P;\n@group(0) @binding(1) var src: texture_2d<f32>;\n\
         @fragment\nfn main(@builtin(position) frag: vec4<f32>) -> @location(0) vec4<f32> {\n    return \
         textureLoad(src, vec2<i32>(frag.xy), 0) * p.gain;\n}\n",
    );
    write(
        "pipeline.ron",
        r#"(
    textures: { "a": (format: Rgba16Float), "b": (format: Rgba16Float), "c": (format: Rgba16Float) },
    passes: [
        Fullscreen(name: "gen", shader: "gen.wgsl", writes: ["a"]),
        Fullscreen(name: "double", shader: "scale.wgsl", reads: ["a"], writes: ["b"], bind: {"src": "a"}, set: {"gain": F32(2.0)}),
        Fullscreen(name: "quarter", shader: "scale.wgsl", reads: ["b"], writes: ["c"], bind: {"src": "b"}, set: {"gain": F32(0.25)}),
    ],
    output: "c",
)
"#,
    );
    let (w, h) = (24u32, 16u32);
    let data = render_texture(support::gpu(), &dir.path().join("pipeline.ron"), (w, h), "c");
    for y in 0..h {
        for x in 0..w {
            let (u, v) = ((x as f32 + 0.5) / w as f32, (y as f32 + 0.5) / h as f32);
            let expected = [u * 0.5, v * 0.5, 0.0, 0.5];
            let got = data.texels[(y * w + x) as usize];
            for (g, e) in got.iter().zip(expected) {
                assert!((g - e).abs() <= 1e-3, "({x}, {y}): {got:?}, expected {expected:?}");
            }
        }
    }
}

/// `render --time T --fps F --frames N` renders the last frame at `time` = T + (N − 1)/F, and `--time` alone at T:
/// a shader writing `fract(time)` into an R8Unorm output reads back as that value (the PNG's byte).
#[test]
fn headless_time_is_set_by_time_and_fps() {
    let dir = tempfile::tempdir().expect("temp dir");
    let write = |name: &str, text: &str| std::fs::write(dir.path().join(name), text).expect("write");
    write(
        "clock.wgsl",
        "struct F { time: f32 }\n@group(0) @binding(0) var<uniform> f: F;\n@fragment\nfn main() -> @location(0) \
         vec4<f32> {\n    return vec4<f32>(fract(f.time));\n}\n",
    );
    write(
        "pipeline.ron",
        r#"(textures: {"t": (format: R8Unorm)}, passes: [Fullscreen(name: "clock", shader: "clock.wgsl", writes: ["t"])], output: "t")"#,
    );
    let byte = |args: &[&str]| -> u8 {
        let png = dir.path().join("out.png");
        let _ = std::fs::remove_file(&png);
        let result = Command::new(env!("CARGO_BIN_EXE_pipewright"))
            .args(["render", &dir.path().join("pipeline.ron").to_string_lossy(), "--size", "4x4", "-o"])
            .arg(&png)
            .args(args)
            .output()
            .expect("run pipewright");
        assert!(result.status.success(), "{args:?}: {}", String::from_utf8_lossy(&result.stderr));
        image::open(&png).expect("a PNG").to_rgba8().as_raw()[0]
    };
    assert_eq!(byte(&[]), 0, "time 0 without --time");
    assert_eq!(byte(&["--time", "0.25"]), 64, "fract(0.25) · 255 = 63.75");
    assert_eq!(byte(&["--time", "0.25", "--frames", "3"]), 64, "without --fps time stands still");
    assert_eq!(byte(&["--time", "0.25", "--fps", "4", "--frames", "3"]), 191, "0.25 + 2/4 = 0.75");
}

/// The `mouse` built-in: what `Executor::set_mouse` sets reaches the shader, four components in order, and a headless
/// render leaves it at zero.
#[test]
fn the_mouse_built_in_reaches_the_shader() {
    let dir = tempfile::tempdir().expect("temp dir");
    let write = |name: &str, text: &str| std::fs::write(dir.path().join(name), text).expect("write");
    write(
        "mouse.wgsl",
        "struct F { mouse: vec4<f32> }\n@group(0) @binding(0) var<uniform> f: F;\n@fragment\nfn main() -> \
         @location(0) vec4<f32> {\n    return f.mouse;\n}\n",
    );
    write(
        "pipeline.ron",
        r#"(textures: {"t": (format: Rgba32Float)}, passes: [Fullscreen(name: "m", shader: "mouse.wgsl", writes: ["t"])], output: "t")"#,
    );
    let gpu = support::gpu();
    let pipeline = pipewright::load(&dir.path().join("pipeline.ron")).unwrap_or_else(|e| panic!("{e}"));
    let plan = pipeline.compile(&pipewright::graph::CompileOptions::new(4, 4)).unwrap_or_else(|e| panic!("{e}")).plan;
    let mut renderer = pipewright::Renderer::new(gpu, &pipeline, plan).unwrap_or_else(|e| panic!("{e}"));
    renderer.render(gpu, 1, false).unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(renderer.read_output(gpu).expect("read").texels[0], [0.0; 4], "zero headless");
    renderer.executor.set_mouse([12.5, 3.0, -7.0, -1.5]);
    renderer.render(gpu, 1, false).unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(renderer.read_output(gpu).expect("read").texels[0], [12.5, 3.0, -7.0, -1.5]);
}

/// Two threads rendering with GPU timings on one shared device (as the test binaries and any multi-threaded host
/// do): every frame's timings come back. wgpu runs a buffer's map callback in whichever thread's `poll` collects it,
/// so a frame's wait can return before another thread has run its callback; the wait must then poll again rather
/// than report the timings lost (it did: "the frame finished but its timestamp buffer was not mapped").
#[test]
fn timings_survive_another_thread_polling_the_same_device() {
    let gpu = support::gpu();
    let path = root().join("pipelines/ssao_toon.ron");
    let pipeline = pipewright::load(&path).unwrap_or_else(|e| panic!("{e}"));
    let render = || {
        let plan = pipeline.compile(&CompileOptions::new(32, 18)).unwrap_or_else(|e| panic!("{e}")).plan;
        let mut renderer = pipewright::Renderer::new(gpu, &pipeline, plan).unwrap_or_else(|e| panic!("{e}"));
        for round in 0..40 {
            let timings = renderer.render(gpu, 3, true).unwrap_or_else(|e| panic!("round {round}: {e}"));
            assert!(timings.is_some_and(|t| t.passes.len() == 5), "round {round}: no timings");
        }
    };
    std::thread::scope(|scope| {
        let threads: Vec<_> = (0..3).map(|_| scope.spawn(render)).collect();
        for thread in threads {
            thread.join().expect("a rendering thread panicked");
        }
    });
}
