//! Albedo textures (texture mapping, issue 13): a scene object's `albedo` image reaches the scene shader's
//! `albedo_map` at the mesh's UVs, checked against a CPU reference, and a shader that reads `uv` on a mesh without
//! UVs is a located error.

mod support;

use glam::{Vec3, Vec4};
use pipewright::scene::Camera;
use pipewright::spec::image::srgb_to_linear;

const SIZE: (u32, u32) = (160, 120);

/// assets/textures/make_checker.py's parameters: the texture's side, its squares' side (texels) and two sRGB colours.
const TEXTURE_SIDE: f32 = 256.0;
const SQUARE: f32 = 32.0;
const LIGHT: [u8; 3] = [240, 220, 170];
const DARK: [u8; 3] = [190, 80, 50];

/// A 2 × 2 plane at y = 0 seen from straight above (screen right +X, screen up −Z), its colour white times the
/// checker, and beside it a 0.3 cube with no `albedo` (the 1×1 white texture: its grey colour as it is); the
/// G-buffer's albedo target shown as it is written (Rgba8Unorm, linear).
const PIPELINE: &str = r#"(
    scene: Inline((
        camera: (eye: (0.0, 4.0, 0.0), target: (0.0, 0.0, 0.0), up: (0.0, 0.0, -1.0), fov_y_degrees: 40.0),
        objects: [(mesh: Plane(size: (2.0, 2.0)), color: Some((1.0, 1.0, 1.0)),
                   albedo: Some("../assets/textures/checker.png")),
                  (mesh: Cuboid(size: (0.3, 0.3, 0.3)), transform: (translation: (1.6, 0.15, 0.0)))],
    )),
    textures: {
        "depth": (format: Depth32Float),
        "view_depth": (format: R32Float),
        "normals": (format: Rgba16Float),
        "albedo": (format: Rgba8Unorm),
    },
    passes: [
        Scene(name: "gbuffer", shader: "../shaders/gbuffer_textured.wgsl",
              writes: ["view_depth", "normals", "albedo"], depth: Some("depth")),
    ],
    output: "albedo",
)"#;

/// Where the centre of pixel (x, y) meets the plane y = `height`, from the camera's own matrices.
fn floor_point(camera: &Camera, x: u32, y: u32, height: f32) -> Vec3 {
    let inverse = (camera.proj(SIZE.0 as f32 / SIZE.1 as f32) * camera.view()).inverse();
    let ndc_x = (x as f32 + 0.5) / SIZE.0 as f32 * 2.0 - 1.0;
    let ndc_y = 1.0 - (y as f32 + 0.5) / SIZE.1 as f32 * 2.0;
    let unproject = |z: f32| {
        let p = inverse * Vec4::new(ndc_x, ndc_y, z, 1.0);
        p.truncate() / p.w
    };
    let (near, far) = (unproject(1.0), unproject(0.5));
    let t = (near.y - height) / (near.y - far.y);
    near + (far - near) * t
}

#[test]
fn a_checker_on_a_plane_reads_the_texture_at_the_plane_uvs() {
    let original = support::pipelines_dir().join("ssao_toon.ron");
    let copy = support::TempPipeline::new(&original, "albedo-plane", PIPELINE);
    let data =
        support::render(support::gpu(), &copy.path, SIZE, &support::Job::default()).unwrap_or_else(|e| panic!("{e}"));
    let camera = Camera {
        eye: Vec3::new(0.0, 4.0, 0.0),
        target: Vec3::ZERO,
        up: Vec3::NEG_Z,
        fov_y: 40f32.to_radians(),
        near: 0.1,
        far: 100.0,
    };
    let (mut checked, mut cube, mut failures) = (0, 0, Vec::new());
    for y in 0..SIZE.1 {
        for x in 0..SIZE.0 {
            let top = floor_point(&camera, x, y, 0.3);
            if (top.x - 1.6).abs() < 0.13 && top.z.abs() < 0.13 {
                // The cube's top face: no albedo, so base colour (the default 0.8 grey) times white.
                let got = data.at(x, y);
                cube += 1;
                if (0..3).any(|c| (got[c] - pipewright::scene::DEFAULT_COLOR[c]).abs() > 1.5 / 255.0) {
                    failures.push(format!("cube top pixel ({x}, {y}): {got:?}, expected the default colour"));
                }
                continue;
            }
            let p = floor_point(&camera, x, y, 0.0);
            // docs/pipeline-format.md: a plane's UVs run 0..1 along +X (u) and +Z (v) over its size.
            let (u, v) = ((p.x + 1.0) / 2.0, (p.z + 1.0) / 2.0);
            let (tu, tv) = (u * TEXTURE_SIDE, v * TEXTURE_SIDE);
            let near_edge = |t: f32| {
                let f = t / SQUARE;
                (f - f.round()).abs() * SQUARE < 1.5
            };
            if !(0.0..1.0).contains(&u) || !(0.0..1.0).contains(&v) || near_edge(tu) || near_edge(tv) {
                continue; // off the plane, or where bilinear filtering mixes two squares
            }
            let light = ((tu / SQUARE).floor() + (tv / SQUARE).floor()) as i32 % 2 == 0;
            let srgb = if light { LIGHT } else { DARK };
            let expected = srgb.map(|c| srgb_to_linear(f32::from(c) / 255.0));
            let got = data.at(x, y);
            checked += 1;
            if (0..3).any(|c| (got[c] - expected[c]).abs() > 1.5 / 255.0) {
                failures.push(format!("pixel ({x}, {y}) uv ({u:.3}, {v:.3}): {got:?}, expected {expected:?}"));
            }
        }
    }
    println!("{checked} plane and {cube} cube pixels checked against the CPU lookup, {} differ", failures.len());
    assert!(cube > 20, "only {cube} pixels of the cube's top face were checked");
    assert!(checked > SIZE.0 * SIZE.1 / 4, "only {checked} pixels could be checked");
    assert!(
        failures.is_empty(),
        "{} of {checked} pixels differ:\n{}",
        failures.len(),
        failures[..failures.len().min(10)].join("\n")
    );
}

/// `PIPELINE` with the plane replaced by a one-triangle OBJ without `vt` (written to the scratch folder), with or
/// without the plane's albedo texture; the temporary pipeline and the OBJ path.
fn uvless_pipeline(label: &str, albedo: bool) -> (support::TempPipeline, std::path::PathBuf) {
    std::fs::create_dir_all(support::scratch_dir()).expect("scratch dir");
    let obj = support::scratch_dir().join(format!("no-uvs-{label}-{}.obj", std::process::id()));
    std::fs::write(&obj, "o tri\nv 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n").expect("write the OBJ");
    let mut text =
        PIPELINE.replace("mesh: Plane(size: (2.0, 2.0))", &format!("mesh: Obj(path: {:?})", obj.display().to_string()));
    if !albedo {
        text = text.replace("albedo: Some(\"../assets/textures/checker.png\")", "");
    }
    let original = support::pipelines_dir().join("ssao_toon.ron");
    (support::TempPipeline::new(&original, label, &text), obj)
}

#[test]
fn a_shader_reading_uv_to_map_an_albedo_on_a_mesh_without_uvs_is_a_located_error() {
    let (copy, obj) = uvless_pipeline("albedo-no-uvs", true);
    let pipeline = pipewright::load(&copy.path).unwrap_or_else(|e| panic!("{e}"));
    let compiled =
        pipeline.compile(&pipewright::graph::CompileOptions::new(SIZE.0, SIZE.1)).unwrap_or_else(|e| panic!("{e}"));
    let result = pipeline.load_scene(&compiled.plan);
    let _ = std::fs::remove_file(&obj);
    let error = match result {
        Ok(_) => panic!("the scene loaded, but its mesh has no UVs and the shader maps a texture with `uv`"),
        Err(e) => e.to_string(),
    };
    println!("{error}");
    assert!(error.contains("mesh `tri` has no texture coordinates"), "names the mesh: {error}");
    assert!(error.contains("vertex input `uv`"), "names the shader input: {error}");
    assert!(error.contains("the texture it cannot map"), "points at the object's `albedo`: {error}");
    let line = PIPELINE.lines().position(|l| l.contains("mesh: Plane")).expect("the mesh line") + 1;
    let file = copy.path.file_name().expect("file name").to_string_lossy().into_owned();
    assert!(error.contains(&format!("{file}:{line}:")), "located at the scene's `mesh` ({file}:{line}): {error}");
}

#[test]
fn a_mesh_without_uvs_and_no_albedo_is_a_warning_naming_the_fallback() {
    let (copy, obj) = uvless_pipeline("white-no-uvs", false);
    let pipeline = pipewright::load(&copy.path).unwrap_or_else(|e| panic!("{e}"));
    let compiled =
        pipeline.compile(&pipewright::graph::CompileOptions::new(SIZE.0, SIZE.1)).unwrap_or_else(|e| panic!("{e}"));
    let result = pipeline.load_scene(&compiled.plan);
    let _ = std::fs::remove_file(&obj);
    let scene = result.unwrap_or_else(|e| panic!("{e}")).expect("the plan draws the scene");
    let warnings: Vec<String> = scene.warnings.iter().map(ToString::to_string).collect();
    println!("{warnings:#?}");
    let expected = format!(
        "{}:0: mesh `tri` has no texture coordinates: the scene shader's vertex input `uv` reads (0, 0)",
        obj.display()
    );
    assert!(
        warnings.iter().any(|w| w.starts_with(&expected)),
        "expected a warning starting {expected:?}: {warnings:#?}"
    );
}
