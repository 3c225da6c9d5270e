//! The scene as the executor draws it: camera matrices, light, objects with their meshes (loaded once, shared).
//!
//! May use: `diag`, `spec`, `mesh`. Loads only the vertex attributes the plan's scene shaders read.

use std::collections::HashMap;
use std::path::PathBuf;
use std::sync::Arc;

use codespan_reporting::diagnostic::Diagnostic;
use glam::{EulerRot, Mat4, Quat, Vec3, Vec4};

mod albedo;
pub mod instances;
pub mod light;
pub mod limits;

pub use light::LightCamera;

use crate::diag::{self, Report, Sources};
use crate::limits::DeviceLimits;
use crate::mesh::{AttributeNeeds, MeshData, MeshWarning, ObjOptions};
use crate::spec::image::ImageTexels;
use crate::spec::{CameraSpec, MeshSpec, SceneSource, SpecPath};

/// A perspective camera; a plain value so live mode can orbit it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Camera {
    /// Position, world space.
    pub eye: Vec3,
    /// Point looked at, world space.
    pub target: Vec3,
    /// Up, world space.
    pub up: Vec3,
    /// Vertical field of view, radians.
    pub fov_y: f32,
    /// Near clip distance, world units.
    pub near: f32,
    /// Far clip distance, world units.
    pub far: f32,
}

impl Camera {
    /// From the scene file's camera.
    pub fn from_spec(spec: &CameraSpec) -> Self {
        Self {
            eye: Vec3::from(spec.eye),
            target: Vec3::from(spec.target),
            up: Vec3::from(spec.up),
            fov_y: spec.fov_y_degrees.to_radians(),
            near: spec.near,
            far: spec.far,
        }
    }

    /// World → view (right-handed, looking down −Z).
    pub fn view(&self) -> Mat4 {
        glam::camera::rh::view::look_at_mat4(self.eye, self.target, self.up)
    }

    /// View → clip, reversed-Z: `near` maps to depth 1 and `far` to 0, which spreads float depth precision evenly
    /// over distance. (glam's right-handed, depth-0..1, Y-up perspective with near and far swapped; glam calls
    /// that convention `directx`, and it is WebGPU's too.)
    pub fn proj(&self, aspect: f32) -> Mat4 {
        glam::camera::rh::proj::directx::perspective(self.fov_y, aspect, self.far, self.near)
    }
}

/// Index of a mesh in [`Scene::meshes`].
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct MeshId(pub usize);

/// One drawable: a mesh placed in the world.
#[derive(Clone, Debug)]
pub struct SceneObject {
    /// Label.
    pub name: String,
    /// The geometry (shared between objects that use the same file or primitive).
    pub mesh: MeshId,
    /// Object → world.
    pub model: Mat4,
    /// Linear RGBA.
    pub color: Vec4,
    /// Index of its albedo texture in [`Scene::albedo_images`], if it names one.
    pub albedo: Option<usize>,
    /// Index of the scene file's object it comes from (an OBJ of several meshes makes several objects).
    pub source: usize,
    /// Each copy's `(offset x, y, z, scale)` (the `instance` vertex input, `instances::placements`); empty for an
    /// object drawn once, at its transform.
    pub instances: Vec<[f32; 4]>,
}

impl SceneObject {
    /// How many copies it draws (at least 1).
    pub fn copies(&self) -> u32 {
        self.instances.len().max(1) as u32
    }
}

/// A loaded scene.
#[derive(Clone, Debug)]
pub struct Scene {
    /// Camera.
    pub camera: Camera,
    /// The scene file's named cameras (`cameras`), in name order (a pass's `camera` picks one).
    pub cameras: Vec<(String, Camera)>,
    /// Unit vector towards the light, world space.
    pub towards_light: Vec3,
    /// Linear RGB.
    pub light_color: Vec3,
    /// The light's orthographic camera, fitted to every object's world-space bounding box (the `light_view` and
    /// `light_view_proj` built-ins; see [`light`]).
    pub light: LightCamera,
    /// Albedo textures the objects name, each decoded once, as the file stores them (sRGB-encoded colour; the GPU
    /// decodes it to linear when the shader samples).
    pub albedo_images: Vec<Arc<ImageTexels>>,
    /// Meshes, each loaded once.
    pub meshes: Vec<Arc<MeshData>>,
    /// Objects in draw order.
    pub objects: Vec<SceneObject>,
    /// Mesh files read (what live mode watches).
    pub mesh_files: Vec<PathBuf>,
    /// Non-fatal notes from loading meshes (degenerate triangles and short faces dropped...), with file and line.
    pub warnings: Vec<MeshWarning>,
}

/// Default colour of objects that name none and whose mesh has no material.
pub const DEFAULT_COLOR: [f32; 3] = [0.8, 0.8, 0.8];

/// Builds the scene, loading meshes with only the attributes in `needs`, without device limits (the CPU tracer's
/// path; see [`build_scene_within`]).
pub fn build_scene(source: &SceneSource, needs: AttributeNeeds, sources: &Sources) -> Result<Scene, Report> {
    build_scene_within(source, needs, sources, None)
}

/// [`build_scene`], and when `limits` are given, every mesh's GPU buffers checked against them (an error at the
/// object's `mesh`).
pub fn build_scene_within(
    source: &SceneSource,
    needs: AttributeNeeds,
    sources: &Sources,
    limits: Option<&DeviceLimits>,
) -> Result<Scene, Report> {
    let spec = &source.spec;
    let root = SpecPath::root();
    let error = |path: SpecPath, message: String, label: &str| {
        Report::single(
            sources,
            Diagnostic::error().with_message(message).with_labels(vec![diag::primary(&source.span(&path), label)]),
        )
    };
    let towards_light = check_camera_and_light(source, &error)?;
    let finite = |v: &[f32]| v.iter().all(|x| x.is_finite());

    let mut meshes: Vec<Arc<MeshData>> = Vec::new();
    let mut cache: HashMap<String, Vec<MeshId>> = HashMap::new();
    let mut objects = Vec::new();
    let mut mesh_files = Vec::new();
    let mut warnings = Vec::new();
    let mut albedo_images: Vec<Arc<ImageTexels>> = Vec::new();
    // Meshes without UVs in a plan that reads `uv`, and whether the warning about each was given.
    let mut uvless: HashMap<usize, bool> = HashMap::new();
    for (index, object) in spec.objects.iter().enumerate() {
        let at = root.field("objects").index(index);
        let key = format!("{:?}", object.mesh);
        let ids = match cache.get(&key) {
            Some(ids) => ids.clone(),
            None => {
                let loaded: Vec<MeshData> = match &object.mesh {
                    MeshSpec::Obj { path, crease_degrees } => {
                        let full = mesh_path(&source.dir, path)
                            .map_err(|e| error(at.field("mesh"), e.to_string(), "this mesh"))?;
                        mesh_files.push(full.clone());
                        let options = ObjOptions { needs, crease_degrees: *crease_degrees };
                        let obj = crate::mesh::load_obj(&full, &options)
                            .map_err(|e| mesh_file_error(sources, source.span(&at.field("mesh")), e))?;
                        warnings.extend(obj.warnings);
                        mesh_files.extend(obj.material_libraries);
                        obj.meshes
                    }
                    MeshSpec::Procedural(procedural) => {
                        if let Some(limits) = limits {
                            limits::check_procedural(procedural, limits)
                                .map_err(|e| error(at.field("mesh"), e.to_string(), "this mesh"))?;
                        }
                        vec![procedural.build(needs).map_err(|e| error(at.field("mesh"), e.to_string(), "this mesh"))?]
                    }
                };
                if let Some(limits) = limits {
                    for mesh in &loaded {
                        limits::check_mesh(mesh, needs, limits)
                            .map_err(|e| error(at.field("mesh"), e.to_string(), "this mesh"))?;
                    }
                }
                let ids: Vec<MeshId> = loaded
                    .into_iter()
                    .map(|mesh| {
                        if needs.uvs && mesh.uvs.is_none() {
                            uvless.insert(meshes.len(), false);
                        }
                        meshes.push(Arc::new(mesh));
                        MeshId(meshes.len() - 1)
                    })
                    .collect();
                cache.insert(key, ids.clone());
                ids
            }
        };
        let t = &object.transform;
        if !finite(&t.translation) || !finite(&t.rotation_degrees) || !finite(&t.scale) || t.scale.contains(&0.0) {
            return Err(error(
                at.field("transform"),
                "transform values must be finite and scales non-zero".into(),
                "here",
            ));
        }
        let rotation = Quat::from_euler(
            EulerRot::XYZ,
            t.rotation_degrees[0].to_radians(),
            t.rotation_degrees[1].to_radians(),
            t.rotation_degrees[2].to_radians(),
        );
        let model = Mat4::from_scale_rotation_translation(Vec3::from(t.scale), rotation, Vec3::from(t.translation));
        let albedo = albedo::load(source, sources, &at, object, &mut albedo_images, &mut mesh_files)?;
        let triangles = ids.iter().map(|id| meshes[id.0].indices.len() as u64 / 3).sum::<u64>();
        let placements = instances::of_object(object, triangles)
            .map_err(|e| error(at.field("instances"), e.to_string(), "these instances"))?;
        for id in &ids {
            if let Some(warned) = uvless.get_mut(&id.0) {
                albedo::check_uvs(
                    source,
                    sources,
                    &at,
                    object,
                    &meshes[id.0].name,
                    albedo.is_some(),
                    warned,
                    &mut warnings,
                )?;
            }
        }
        for id in &ids {
            let mesh = &meshes[id.0];
            let rgb = object.color.or(mesh.material_color).unwrap_or(DEFAULT_COLOR);
            let base = object.name.clone().unwrap_or_else(|| format!("object{index}"));
            let name = if ids.len() > 1 { format!("{base}/{}", mesh.name) } else { base };
            let color = Vec4::new(rgb[0], rgb[1], rgb[2], 1.0);
            let instances = placements.clone();
            objects.push(SceneObject { name, mesh: *id, model, color, albedo, source: index, instances });
        }
    }
    let light = fit_light(towards_light, &meshes, &objects);
    let cameras = spec.cameras.iter().map(|(name, c)| (name.clone(), Camera::from_spec(c))).collect();
    Ok(Scene {
        camera: Camera::from_spec(&spec.camera),
        cameras,
        towards_light: towards_light.normalize(),
        light_color: Vec3::from(spec.light.color),
        light,
        albedo_images,
        meshes,
        objects,
        mesh_files,
        warnings,
    })
}

/// The camera's values (finite, 0 < near < far, fov in (0, 180), a usable view direction) and the light's direction
/// (finite, non-zero), which it returns as given; `error` makes the located report.
fn check_camera_and_light(
    source: &SceneSource,
    error: &impl Fn(SpecPath, String, &str) -> Report,
) -> Result<Vec3, Report> {
    let spec = &source.spec;
    let root = SpecPath::root();
    check_camera(&spec.camera, root.field("camera"), error)?;
    for (name, camera) in &spec.cameras {
        check_camera(camera, root.field("cameras").key(name), error)?;
    }
    let towards_light = Vec3::from(spec.light.towards_light);
    if !towards_light.is_finite() || towards_light.length_squared() < 1e-20 {
        return Err(error(
            root.field("light").field("towards_light"),
            "light direction must be a non-zero vector".into(),
            "here",
        ));
    }
    Ok(towards_light)
}

/// One camera's values (finite, 0 < near < far, fov in (0, 180), a usable view direction), at `at`.
fn check_camera(c: &CameraSpec, at: SpecPath, error: &impl Fn(SpecPath, String, &str) -> Report) -> Result<(), Report> {
    let finite = |v: &[f32]| v.iter().all(|x| x.is_finite());
    if !finite(&c.eye) || !finite(&c.target) || !finite(&c.up) || !c.fov_y_degrees.is_finite() {
        return Err(error(at, "camera values must be finite".into(), "here"));
    }
    if !(c.near > 0.0 && c.far > c.near && c.far.is_finite()) {
        return Err(error(
            at.field("near"),
            format!("camera clip range must satisfy 0 < near < far (near {}, far {})", c.near, c.far),
            "here",
        ));
    }
    if !(c.fov_y_degrees > 0.0 && c.fov_y_degrees < 180.0) {
        return Err(error(at.field("fov_y_degrees"), "fov_y_degrees must be in (0, 180)".into(), "here"));
    }
    let forward = Vec3::from(c.target) - Vec3::from(c.eye);
    if forward.length_squared() < 1e-20
        || forward.cross(Vec3::from(c.up)).length_squared() < 1e-20 * forward.length_squared()
    {
        return Err(error(
            at,
            "camera `eye` and `target` must differ, and `up` must not be parallel to the view direction".into(),
            "here",
        ));
    }
    Ok(())
}

/// The light camera over the world-space corners of every object's bounding box.
fn fit_light(towards_light: Vec3, meshes: &[Arc<MeshData>], objects: &[SceneObject]) -> LightCamera {
    let boxes: Vec<(Vec3, Vec3)> =
        meshes.iter().map(|m| light::mesh_bounds(&m.positions).unwrap_or_default()).collect();
    let identity = [[0.0, 0.0, 0.0, 1.0]];
    let points = objects.iter().flat_map(|o| {
        let (lo, hi) = boxes[o.mesh.0];
        let copies: &[[f32; 4]] = if o.instances.is_empty() { &identity } else { &o.instances };
        copies.iter().flat_map(move |&[x, y, z, scale]| {
            light::corners(lo, hi).map(move |c| o.model.transform_point3(c) * scale + Vec3::new(x, y, z))
        })
    });
    LightCamera::fit(towards_light, points)
}

/// The prefix an OBJ path in a scene file may start with to read from the folder the environment variable
/// `PIPEWRIGHT_MODELS` names (the shared test meshes, never copied into a project); a relative value of the variable
/// resolves against the working directory.
pub const MODELS_PREFIX: &str = "$PIPEWRIGHT_MODELS/";

/// Where an OBJ path of a scene file in `dir` points: [`MODELS_PREFIX`] expanded, anything else relative to `dir`.
/// A mesh file's error as a report: an OBJ (or MTL) error at a line renders as a snippet of that file, at its line
/// and column, with the scene's `mesh` as the secondary label; any other error hangs on the scene's `mesh`.
fn mesh_file_error(sources: &Sources, mesh: diag::Span, error: crate::mesh::MeshError) -> Report {
    if let crate::mesh::MeshError::Obj { path, line, column, message } = &error
        && *line > 0
        && let Ok(text) = crate::fsio::read_text(path, crate::fsio::FileKind::Obj)
    {
        let start = diag::offset_of(&text, *line, *column);
        // The token at the column (up to the next blank), at least one character.
        let token = text[start..].find(char::is_whitespace).unwrap_or(text.len() - start);
        let end = start + token.max(text[start..].chars().next().map_or(0, char::len_utf8));
        let file = sources.add(path, text);
        let diagnostic = Diagnostic::error().with_message(message.clone()).with_labels(vec![
            diag::primary(&diag::Span::new(file, start..end), "here"),
            diag::secondary(&mesh, "the mesh this scene loads"),
        ]);
        return Report::single(sources, diagnostic);
    }
    Report::single(
        sources,
        Diagnostic::error().with_message(error.to_string()).with_labels(vec![diag::primary(&mesh, "this mesh")]),
    )
}

/// A mesh path under `models/` with no models folder set.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error(
    "`{prefix}` needs the environment variable PIPEWRIGHT_MODELS set to the shared models folder \
     (e.g. PIPEWRIGHT_MODELS=../shared/models)"
)]
pub struct ModelsUnset {
    /// The prefix that names the shared models folder.
    pub prefix: &'static str,
}

pub(crate) fn mesh_path(dir: &std::path::Path, path: &str) -> Result<std::path::PathBuf, ModelsUnset> {
    let Some(rest) = path.strip_prefix(MODELS_PREFIX) else {
        return Ok(crate::spec::resolve(dir, path));
    };
    match std::env::var_os("PIPEWRIGHT_MODELS") {
        Some(models) if !models.is_empty() => Ok(crate::spec::resolve(std::path::Path::new(&models), rest)),
        _ => Err(ModelsUnset { prefix: MODELS_PREFIX }),
    }
}
