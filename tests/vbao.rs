//! The visibility-bitmask AO (`shaders/vbao.wgsl`, `pipelines/vbao_toon.ron`, `pipelines/vbao_half.ron`): exactly 1
//! on open planes, the facet normal it judges by is the triangle's (the reference's hemisphere), and against the
//! ray-traced reference on thin plates above a floor it beats the height field by the margin its thickness makes.

mod support;

use std::path::{Path, PathBuf};

use glam::{Mat4, Vec3, Vec4};
use pipewright::bench::run::{BenchOptions, run};
use pipewright::bench::sweep::parse_sweep;
use pipewright::graph::CompileOptions;
use pipewright::reference::{reference_camera, scene_triangles};
use pipewright::spec::Cull;
use pipewright::texture_data::TextureData;

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

/// Renders `pipeline` (with `sets`) once at `size`, drawing `scene` or its own, and reads back `texture` (`NAME` or
/// `NAME@PASS`) and the G-buffer's `view_depth`.
fn render(
    pipeline: &str,
    sets: &[(&str, &str)],
    scene: Option<&Path>,
    size: (u32, u32),
    texture: &str,
) -> (TextureData, TextureData, pipewright::scene::Scene) {
    let gpu = support::gpu();
    let mut pipeline = pipewright::load(&root().join(pipeline)).unwrap_or_else(|e| panic!("{e}"));
    for (name, value) in sets {
        pipeline.set_uniform(name, value).unwrap_or_else(|e| panic!("{e}"));
    }
    if let Some(scene) = scene {
        pipeline.replace_scene(scene).unwrap_or_else(|e| panic!("{e}"));
    }
    let options = CompileOptions::new(size.0, size.1).showing(texture).retaining(["view_depth"]);
    let plan = pipeline.compile(&options).unwrap_or_else(|e| panic!("{e}")).plan;
    let mut renderer = pipewright::Renderer::new(gpu, &pipeline, plan).unwrap_or_else(|e| panic!("{e}"));
    renderer.render(gpu, 1, false).unwrap_or_else(|e| panic!("{e}"));
    let depth = renderer.executor.plan().texture_by_name("view_depth").expect("view_depth");
    let depth = renderer.executor.read(gpu, depth).unwrap_or_else(|e| panic!("{e}"));
    let shown = renderer.read_output(gpu).unwrap_or_else(|e| panic!("{e}"));
    let scene = renderer.executor.scene().expect("scene").clone();
    (shown, depth, scene)
}

/// The raw bitmask AO (right after the `vbao` pass, before any blur) of both files is exactly 1 on every pixel of an
/// open plane: seen 45° down with a 60° field of view (the view depth varies over the whole image) and at the
/// hard-case suite's grazing angles.
#[test]
fn the_bitmask_ao_reads_exactly_one_on_open_planes() {
    let dir = tempfile::tempdir().expect("temp dir");
    let tilted = dir.path().join("tilted_plane.ron");
    std::fs::write(
        &tilted,
        "(camera: (eye: (0.0, 2.0, 0.0), target: (0.0, 0.0, -2.0), fov_y_degrees: 60.0, near: 0.01, far: 1000.0),
          light: (towards_light: (0.3, 1.0, 0.5)),
          objects: [(mesh: Plane(size: (10000.0, 10000.0)))])",
    )
    .expect("write scene");
    let scenes =
        [tilted, root().join("assets/scenes/hard/grazing_80.ron"), root().join("assets/scenes/hard/grazing_85.ron")];
    for (pipeline, raw) in [("pipelines/vbao_toon.ron", "ao@vbao"), ("pipelines/vbao_half.ron", "ao_half@vbao")] {
        for scene in &scenes {
            let (ao, depth, _) = render(pipeline, &[], Some(scene), (160, 90), raw);
            let covered = depth.texels.iter().filter(|t| t[0] > 0.0).count();
            assert!(covered > 160 * 90 / 3, "{}: only {covered} plane pixels", scene.display());
            let dark: Vec<(usize, f32)> =
                ao.texels.iter().map(|t| t[0]).enumerate().filter(|&(_, a)| a != 1.0).take(5).collect();
            assert!(dark.is_empty(), "{pipeline} on {}: AO below 1 at (index, AO) {dark:?}", scene.display());
        }
    }
}

/// Decodes the octahedral normal of `view_depth`'s y and z (`shaders/octahedral.wgsl`).
fn oct_decode(e: [f32; 2]) -> Vec3 {
    let z = 1.0 - e[0].abs() - e[1].abs();
    let (x, y) =
        if z >= 0.0 { (e[0], e[1]) } else { ((1.0 - e[1].abs()) * e[0].signum(), (1.0 - e[0].abs()) * e[1].signum()) };
    Vec3::new(x, y, z).normalize()
}

/// The view-space normal, facing the camera, of the nearest triangle under pixel `(x, y)`, by brute force.
fn traced_normal(tris: &[[Vec3; 3]], inv_proj: Mat4, size: (u32, u32), x: u32, y: u32) -> Option<Vec3> {
    let ndc = |z: f32| {
        let v = inv_proj
            * Vec4::new(
                (x as f32 + 0.5) / size.0 as f32 * 2.0 - 1.0,
                1.0 - (y as f32 + 0.5) / size.1 as f32 * 2.0,
                z,
                1.0,
            );
        v.truncate() / v.w
    };
    let (a, b) = (ndc(1.0), ndc(0.5));
    let dir = (b - a).normalize();
    let mut best: Option<(f32, Vec3)> = None;
    for [p0, p1, p2] in tris {
        let (e1, e2) = (*p1 - *p0, *p2 - *p0);
        let h = dir.cross(e2);
        let det = e1.dot(h);
        if det.abs() < 1e-12 {
            continue;
        }
        let s = a - *p0;
        let u = s.dot(h) / det;
        let q = s.cross(e1);
        let v = dir.dot(q) / det;
        let t = e2.dot(q) / det;
        // Back faces are culled, as by the scene pass (counter-clockwise front faces: det > 0 facing the ray).
        if det > 0.0 && u >= 0.0 && v >= 0.0 && u + v <= 1.0 && t > 0.0 && best.is_none_or(|(bt, _)| t < bt) {
            let n = e1.cross(e2).normalize();
            best = Some((t, if n.dot(dir) > 0.0 { -n } else { n }));
        }
    }
    best.map(|(_, n)| n)
}

/// `gbuffer_ao.wgsl` packs the facet normal into `view_depth` (y, z): on a coarse sphere (8 × 4 facets) and a floor
/// it is the normal of the triangle the pixel shows, facing the camera (the reference's hemisphere), within 1e-3 rad
/// on almost every pixel (a pixel whose centre lies on an edge may show either triangle), while the interpolated
/// normal (`ao_facet_normal` 0) is tens of degrees off on the sphere.
#[test]
fn the_ao_normal_is_the_facet_normal_of_the_triangle_under_the_pixel() {
    let dir = tempfile::tempdir().expect("temp dir");
    let scene = dir.path().join("coarse_sphere.ron");
    std::fs::write(
        &scene,
        "(camera: (eye: (1.6, 1.2, 2.2), target: (0.0, 0.4, 0.0), fov_y_degrees: 45.0, near: 0.05, far: 100.0),
          objects: [(mesh: Plane(size: (4.0, 4.0))),
                    (mesh: Sphere(radius: 0.5, segments: 8, rings: 4), transform: (translation: (0.0, 0.5, 0.0)))])",
    )
    .expect("write scene");
    let size = (96, 54);
    let angle_errors = |facet: &str| {
        let (_, depth, scene) =
            render("pipelines/vbao_toon.ron", &[("ao_facet_normal", facet)], Some(&scene), size, "ao");
        let camera = reference_camera(&scene.camera, size, Cull::Back);
        let tris: Vec<[Vec3; 3]> =
            scene_triangles(&scene).iter().map(|t| t.map(|p| camera.view.transform_point3(p))).collect();
        let inv_proj = camera.proj.inverse();
        let mut errors = Vec::new();
        for y in 0..size.1 {
            for x in 0..size.0 {
                let t = depth.texels[(y * size.0 + x) as usize];
                if let (true, Some(n)) = (t[0] > 0.0, traced_normal(&tris, inv_proj, size, x, y)) {
                    errors.push(oct_decode([t[1], t[2]]).dot(n).clamp(-1.0, 1.0).acos());
                }
            }
        }
        errors
    };
    let facet = angle_errors("1");
    assert!(facet.len() > 96 * 54 / 2, "only {} geometry pixels", facet.len());
    let off = facet.iter().filter(|e| **e > 1e-3).count();
    eprintln!("facet normal: {off} of {} pixels more than 1e-3 rad off", facet.len());
    assert!(off * 100 <= facet.len(), "{off} of {} pixels have a facet normal more than 1e-3 rad off", facet.len());
    let interpolated = angle_errors("0");
    let far = interpolated.iter().filter(|e| **e > 0.1).count();
    assert!(far * 10 > interpolated.len(), "the interpolated normal is within 0.1 rad on all but {far} pixels");
}

/// A bench on one scene at 128 × 72 against a 64-sample reference: no sweeps but `sweeps`, one round of one frame.
fn bench(pipelines: &[&str], sweeps: &[&str], scene: &Path) -> pipewright::bench::run::BenchResult {
    let pipelines: Vec<PathBuf> = pipelines.iter().map(|p| root().join(p)).collect();
    let options = BenchOptions {
        baseline: pipelines[0].clone(),
        pipelines,
        sweeps: sweeps.iter().map(|s| parse_sweep(s).expect("sweep")).collect(),
        size: (128, 72),
        frames: 1,
        rounds: 1,
        scenes: vec![scene.to_path_buf()],
        validation: Vec::new(),
        ao: "ao".into(),
        raw_ao: None,
        spp: 64,
        radius: 0.5,
        seed: 0,
        progress: false,
        reference_cache: None,
        error_maps: false,
    };
    run(support::gpu(), &options).unwrap_or_else(|e| panic!("{e}"))
}

/// Thin plates above a floor, the failure class of the height field: a closed plate (a cuboid 0.02 thick, 0.2 up,
/// whose back faces give its thickness) and a single-sided sheet (0.25 up, no back face: `vbao_thickness` thick).
/// Measured at 128 × 72, 64 spp: vbao_toon 0.0175 unfitted RMSE (skill 0.975), gtao_toon 0.0473, and vbao_toon with
/// `vbao_thickness` 4 (a sheet as a height field within the radius) 0.0458. Bounds: the bitmask within 0.6 of
/// GTAO's error and skill 0.9, and the thick sheet at least twice the file's error.
#[test]
fn thin_plates_above_a_floor_occlude_only_what_is_behind_them() {
    let dir = tempfile::tempdir().expect("temp dir");
    let scene = dir.path().join("plates.ron");
    std::fs::write(
        &scene,
        "(camera: (eye: (2.4, 1.7, 3.0), target: (0.0, 0.3, 0.0), fov_y_degrees: 45.0, near: 0.05, far: 100.0),
          light: (towards_light: (0.5, 1.0, 0.4)),
          objects: [(mesh: Plane(size: (12.0, 12.0))),
                    (mesh: Cuboid(size: (1.0, 0.02, 0.8)), transform: (translation: (-0.6, 0.2, 0.0))),
                    (mesh: Plane(size: (0.9, 0.8)), transform: (translation: (0.7, 0.25, 0.2)))])",
    )
    .expect("write scene");
    let result =
        bench(&["pipelines/vbao_toon.ron", "pipelines/gtao_toon.ron"], &["vbao_toon:vbao_thickness=4"], &scene);
    let rmse = |label: &str| {
        let point = result.points.iter().find(|p| p.label == label).unwrap_or_else(|| panic!("no point {label}"));
        (point.ao.rmse, point.ao.skill)
    };
    let (vbao, skill) = rmse("vbao_toon");
    let (gtao, _) = rmse("gtao_toon");
    let (thick, _) = rmse("vbao_toon vbao_thickness=4");
    eprintln!("unfitted RMSE: vbao_toon {vbao:.4} (skill {skill:.3}), gtao_toon {gtao:.4}, thickness 4 {thick:.4}");
    assert!(vbao.is_finite() && gtao.is_finite() && thick.is_finite());
    assert!(vbao <= 0.6 * gtao, "the bitmask's error {vbao} is not well below the height field's {gtao}");
    assert!(skill >= 0.9, "skill {skill}");
    assert!(thick >= 2.0 * vbao, "a 4-unit-thick sheet ({thick}) should err far more than a thin one ({vbao})");
}

/// The raw AO (`ao@vbao`) of vbao_toon.ron at 160 × 90 on `scene` with the uniforms `sets`; `no_back_faces` disables
/// the `backfaces` pass and starts `back_depth` at 0 (no back face under any pixel).
fn raw_vbao(scene: &Path, sets: &[(&str, &str)], no_back_faces: bool) -> Vec<f32> {
    let gpu = support::gpu();
    let mut pipeline = pipewright::load(&root().join("pipelines/vbao_toon.ron")).unwrap_or_else(|e| panic!("{e}"));
    for (name, value) in sets {
        pipeline.set_uniform(name, value).unwrap_or_else(|e| panic!("{e}"));
    }
    if no_back_faces {
        let off = [("backfaces.repeat".to_string(), "0".to_string())];
        pipewright::bench::sweep::apply(&mut pipeline, &off).unwrap_or_else(|e| panic!("{e}"));
        let back = pipeline.loaded.doc.value.textures.get_mut("back_depth").expect("back_depth");
        back.init = Some(pipewright::spec::TextureInit::Constant([0.0; 4]));
    }
    pipeline.replace_scene(scene).unwrap_or_else(|e| panic!("{e}"));
    let options = CompileOptions::new(160, 90).showing("ao@vbao").retaining(["view_depth"]);
    let plan = pipeline.compile(&options).unwrap_or_else(|e| panic!("{e}")).plan;
    let mut renderer = pipewright::Renderer::new(gpu, &pipeline, plan).unwrap_or_else(|e| panic!("{e}"));
    renderer.render(gpu, 1, false).unwrap_or_else(|e| panic!("{e}"));
    let depth = renderer.executor.plan().texture_by_name("view_depth").expect("view_depth");
    let depth = renderer.executor.read(gpu, depth).unwrap_or_else(|e| panic!("{e}"));
    let covered = depth.texels.iter().filter(|t| t[0] > 0.0).count();
    assert!(covered > 160 * 90 / 3, "only {covered} geometry pixels");
    let ao = renderer.read_output(gpu).unwrap_or_else(|e| panic!("{e}"));
    ao.texels.iter().map(|t| t[0]).collect()
}

/// `vbao_max_thickness` caps the thickness measured from the back faces (behind an open shell's near wall the nearest
/// back face is its far wall, and the hollow between them is not solid). On a closed box 0.3 thick floating 0.2 above
/// a floor, with `vbao_thickness` 0: a cap of 0 makes every sample as thin as a sheet with no back face, so the raw AO
/// is bit-identical to the same file with `back_depth` all 0; without the cap the box's measured thickness darkens
/// the floor under it, so the two differ on many pixels (the check can tell a cap from none).
#[test]
fn a_thickness_cap_of_zero_is_the_same_as_no_back_faces() {
    let dir = tempfile::tempdir().expect("temp dir");
    let scene = dir.path().join("box.ron");
    std::fs::write(
        &scene,
        "(camera: (eye: (2.4, 1.7, 3.0), target: (0.0, 0.3, 0.0), fov_y_degrees: 45.0, near: 0.05, far: 100.0),
          light: (towards_light: (0.5, 1.0, 0.4)),
          objects: [(mesh: Plane(size: (12.0, 12.0))),
                    (mesh: Cuboid(size: (0.8, 0.3, 0.6)), transform: (translation: (0.0, 0.35, 0.0)))])",
    )
    .expect("write scene");
    let thin = ("vbao_thickness", "0");
    let no_back_faces = raw_vbao(&scene, &[thin], true);
    let capped = raw_vbao(&scene, &[thin, ("vbao_max_thickness", "0")], false);
    let uncapped = raw_vbao(&scene, &[thin], false);
    assert!(no_back_faces.iter().chain(&capped).all(|a| a.is_finite()), "a non-finite AO pixel");
    let differ = |a: &[f32], b: &[f32]| a.iter().zip(b).filter(|(x, y)| x != y).count();
    assert_eq!(differ(&capped, &no_back_faces), 0, "a cap of 0 should read as no back faces at all");
    let measured = differ(&uncapped, &no_back_faces);
    assert!(measured > 100, "the box's measured thickness changed only {measured} pixels");
}
