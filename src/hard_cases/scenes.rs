//! The hard scenes (`assets/scenes/hard/*.ron`), what each one provokes, and the variants the suite derives from a
//! scene in memory (scaled about the camera target, translated) instead of committing copies.

use std::path::{Path, PathBuf};

use glam::{DVec3, DVec4};

use crate::scene::Camera;
use crate::spec::{MeshSpec, SceneSpec, UniformSpec};

/// Where the hard scenes live, relative to the crate root.
pub const SCENE_DIR: &str = "assets/scenes/hard";

/// A mesh path in a hard scene that starts with this reads from the shared models folder: the suite replaces the
/// prefix with [`super::SuiteOptions::models`] (from `PIPEWRIGHT_MODELS`), so no model is ever copied into the repo.
pub const MODELS_PREFIX: &str = crate::scene::MODELS_PREFIX;

/// A flat open region of a scene that must stay free of occlusion, outlines and depth error: the part of the plane
/// `y = height` within `half_extent` of `centre` (world X, Z), seen beyond `min_depth` view units.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PlaneRegion {
    /// World-space height of the plane (it faces +Y).
    pub height: f32,
    /// World X and Z of the plane's centre.
    pub centre: [f32; 2],
    /// Half the plane's side (the region stops there: beyond is sky).
    pub half_extent: f32,
    /// Only pixels whose analytic view depth is at least this count (0: the whole plane). Keeps the region clear of
    /// the objects standing on the floor, whose contact AO and silhouettes are not what the region tests.
    pub min_depth: f32,
}

/// One hard scene and what the suite checks on it besides the checks every scene gets.
#[derive(Clone, Copy, Debug)]
pub struct HardScene {
    /// File stem under [`SCENE_DIR`].
    pub name: &'static str,
    /// What it provokes, one line (the table's scene list).
    pub provokes: &'static str,
    /// Length scale of the scene relative to the ~5-unit scenes the pipelines' length uniforms are tuned for; the
    /// suite multiplies every length uniform of the contract ([`super::Contract::length_uniforms`]) by it (the Cornell box at 550 units: 100; `tiny`: 1e-3).
    pub length_scale: f32,
    /// The open plane checked for occlusion, outlines and depth error (`open plane` and `distant floor` checks).
    pub plane: Option<PlaneRegion>,
    /// The plane's intensity sits exactly on a toon band edge: check that it comes out in one band.
    pub band_edge: bool,
    /// Reads meshes from the shared models folder ([`MODELS_PREFIX`]).
    pub needs_models: bool,
    /// The offset of the translation check (world units; the far scenes move back to the origin).
    pub translate_by: [f32; 3],
    /// Why the scale checks do not apply, when they do not.
    pub no_scale: Option<&'static str>,
    /// Why the translation check does not apply, when it does not.
    pub no_translate: Option<&'static str>,
}

/// Why a scene 1e4+ units from the origin cannot be scaled by 1e-3: its scene file is f32.
const F32_FAR_TINY: &str = "scaled by 1e-3 about a point 1e4+ from the origin the objects are ~5e-3 units, a few f32 \
                            steps (9.8e-4 at 1e4) of the scene file's own coordinates: the input cannot hold it";

const T1E4: [f32; 3] = [1.0e4, 0.0, 1.0e4];

const fn scene(name: &'static str, provokes: &'static str) -> HardScene {
    HardScene {
        name,
        provokes,
        length_scale: 1.0,
        plane: None,
        band_edge: false,
        needs_models: false,
        translate_by: T1E4,
        no_scale: None,
        no_translate: None,
    }
}

const fn grazing(name: &'static str, provokes: &'static str) -> HardScene {
    let plane = PlaneRegion { height: 0.0, centre: [0.0, 0.0], half_extent: 5000.0, min_depth: 0.0 };
    HardScene { plane: Some(plane), ..scene(name, provokes) }
}

/// Every hard scene, in table order. `tests/hard_cases.rs` checks that this list and the folder agree.
pub const HARD_SCENES: &[HardScene] = &[
    HardScene {
        plane: Some(PlaneRegion { height: 0.0, centre: [0.0, 0.0], half_extent: 1.0e5, min_depth: 8.0 }),
        no_translate: Some(
            "its 4 mm sphere 2 cm from the eye is 4 f32 steps (9.8e-4) wide 1e4 from the origin: the scene file's \
             own coordinates cannot hold it (FLIP 0.008-0.012 for every pipeline, the pipelines' maths is view-space)",
        ),
        ..scene("near_far_horizon", "near 1e-3 / far 1e5 and a floor to the horizon: depth precision, distant floor")
    },
    grazing("grazing_80", "an open plane at 75–85° from its normal: SSAO acne, depth outlines on a smooth surface"),
    grazing("grazing_85", "an open plane at 80–90°"),
    grazing("grazing_89_5", "an open plane at 84.5–89.5° and beyond, up to the horizon against the sky"),
    HardScene {
        translate_by: [-1.0e4, 0.0, -1.0e4],
        no_scale: Some(F32_FAR_TINY),
        ..scene("far_1e4", "camera and objects 1e4 units from the origin: large world coordinates")
    },
    HardScene {
        translate_by: [-1.0e5, 0.0, -1.0e5],
        no_scale: Some(F32_FAR_TINY),
        ..scene("far_1e5", "camera and objects 1e5 units from the origin (f32 step 7.8e-3)")
    },
    HardScene {
        length_scale: 1.0e-3,
        no_translate: Some(
            "1e-3-unit objects 1e4 from the origin are one f32 step (9.8e-4) wide in the scene file's coordinates",
        ),
        ..scene("tiny", "objects of 1e-3 units, near 1e-4: absolute epsilons")
    },
    scene("thin_and_touching", "1 cm walls 3 cm apart, a 1 mm gap between boxes: depth outlines and AO haloes"),
    scene("sky_small_object", "a small sphere, > 99 % sky: background depth and normals"),
    scene("edge_cut", "a torus cut by all four screen edges, sky in its hole: off-screen reads"),
    scene("degenerate", "zero-area triangles, repeated indices, duplicate vertices and faces, no / zero normals"),
    HardScene {
        plane: Some(PlaneRegion { height: 0.0, centre: [0.0, 0.0], half_extent: 20.0, min_depth: 0.0 }),
        band_edge: true,
        ..scene("toon_band_edge", "an open floor lit to intensity exactly 3/4, a toon band edge")
    },
    HardScene { needs_models: true, ..scene("bunny", "the Stanford bunny from below: its open bottom, thin ears") },
    HardScene { needs_models: true, ..scene("fandisk", "fandisk's sharp creases next to smooth blends") },
    HardScene {
        needs_models: true,
        length_scale: 100.0,
        ..scene("cornell_box", "the Cornell box at its native ~550 units (length uniforms ×100)")
    },
];

impl HardScene {
    /// The scene file under `root` (the crate root).
    pub fn path(&self, root: &Path) -> PathBuf {
        root.join(SCENE_DIR).join(format!("{}.ron", self.name))
    }
}

/// How the suite changes a scene before rendering it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Variant {
    /// The scene as written.
    Base,
    /// Everything scaled by the factor about the camera eye: target, objects' positions and sizes, near and far,
    /// and the pipeline's length uniforms ([`super::Contract::length_uniforms`]; light direction and angles unchanged). The image must not change.
    Scaled(f32),
    /// Camera and objects moved by the offset (world units). The image must not change.
    Translated([f32; 3]),
}

impl Variant {
    /// The factor length uniforms get on top of the scene's length scale.
    pub fn length_factor(&self) -> f32 {
        match self {
            Variant::Scaled(s) => *s,
            _ => 1.0,
        }
    }

    /// Applies the variant to a scene spec in place.
    pub fn apply(&self, spec: &mut SceneSpec) {
        match *self {
            Variant::Base => {}
            Variant::Scaled(s) => {
                // About the eye, so the camera stays exactly where it is (and a scene far from the origin stays
                // there) while the scene's extent and distances change.
                let c = spec.camera.eye;
                let about = |p: [f32; 3]| -> [f32; 3] {
                    let p = [0, 1, 2].map(|i| f64::from(c[i]) + f64::from(s) * (f64::from(p[i]) - f64::from(c[i])));
                    p.map(|v| v as f32)
                };
                spec.camera.target = about(spec.camera.target);
                spec.camera.near *= s;
                spec.camera.far *= s;
                for object in &mut spec.objects {
                    object.transform.translation = about(object.transform.translation);
                    object.transform.scale = object.transform.scale.map(|k| k * s);
                }
            }
            Variant::Translated(d) => {
                let by = |p: [f32; 3]| -> [f32; 3] { [0, 1, 2].map(|i| (f64::from(p[i]) + f64::from(d[i])) as f32) };
                spec.camera.eye = by(spec.camera.eye);
                spec.camera.target = by(spec.camera.target);
                for object in &mut spec.objects {
                    object.transform.translation = by(object.transform.translation);
                }
            }
        }
    }

    /// Short label for the table ("×1e-3", "+1e4").
    pub fn label(&self) -> String {
        match self {
            Variant::Base => "base".into(),
            Variant::Scaled(s) => format!("×{s:e}"),
            Variant::Translated(d) => format!("+{:e}", d.iter().fold(0.0f32, |m, v| m.max(v.abs()))),
        }
    }
}

/// Multiplies the length-like uniforms of a pipeline spec by `factor` (value and range alike, so the range check of
/// `--set` and the live sliders still hold).
pub fn scale_length_uniforms(
    uniforms: &mut std::collections::BTreeMap<String, UniformSpec>,
    lengths: &[String],
    factor: f32,
) {
    for name in lengths {
        if let Some(UniformSpec::F32 { value, min, max, step }) = uniforms.get_mut(name) {
            *value *= factor;
            for b in [min, max, step].into_iter().flatten() {
                *b *= factor;
            }
        }
    }
}

/// Replaces [`MODELS_PREFIX`] in the scene's mesh paths with `models`; an error names what is missing.
pub fn resolve_models(
    spec: &mut SceneSpec,
    scene: &str,
    models: Option<&Path>,
) -> Result<(), super::error::HardCaseError> {
    for object in &mut spec.objects {
        if let MeshSpec::Obj { path, .. } = &mut object.mesh
            && let Some(rest) = path.strip_prefix(MODELS_PREFIX)
        {
            let Some(dir) = models else {
                return Err(super::error::HardCaseError::ModelsUnset { scene: scene.to_owned() });
            };
            let full = dir.join(rest);
            if !full.is_file() {
                return Err(super::error::HardCaseError::ModelMissing { scene: scene.to_owned(), path: full });
            }
            *path = full.to_string_lossy().into_owned();
        }
    }
    Ok(())
}

/// The analytic view depth of the plane region under each pixel centre of a `size` image, row-major, top row
/// first; `None` where the ray misses the region (sky, beyond its edge or the far plane, nearer than `min_depth`).
/// In f64, so it is a reference for the f32 G-buffer.
pub fn plane_depths(camera: &Camera, region: &PlaneRegion, size: (u32, u32)) -> Vec<Option<f64>> {
    let (w, h) = size;
    let eye = camera.eye.as_dvec3();
    let view = glam::dcamera::rh::view::look_at_mat4(eye, camera.target.as_dvec3(), camera.up.as_dvec3());
    let inv_view = view.inverse();
    let aspect = f64::from(w) / f64::from(h.max(1));
    let tan_half = (f64::from(camera.fov_y) * 0.5).tan();
    let mut out = Vec::with_capacity((w * h) as usize);
    for y in 0..h {
        for x in 0..w {
            let ndc_x = (f64::from(x) + 0.5) / f64::from(w) * 2.0 - 1.0;
            let ndc_y = 1.0 - (f64::from(y) + 0.5) / f64::from(h) * 2.0;
            // View-space ray with linear depth 1 (camera looks down -Z), then to world space.
            let d = DVec3::new(ndc_x * tan_half * aspect, ndc_y * tan_half, -1.0);
            let world = (inv_view * DVec4::new(d.x, d.y, d.z, 0.0)).truncate();
            let t = (f64::from(region.height) - eye.y) / world.y;
            let hit = eye + world * t;
            let inside = (hit.x - f64::from(region.centre[0])).abs() < f64::from(region.half_extent)
                && (hit.z - f64::from(region.centre[1])).abs() < f64::from(region.half_extent);
            let ok = t.is_finite()
                && t > 0.0
                && inside
                && t >= f64::from(region.min_depth)
                && t < f64::from(camera.far) * 0.99
                && t > f64::from(camera.near);
            out.push(ok.then_some(t));
        }
    }
    out
}
