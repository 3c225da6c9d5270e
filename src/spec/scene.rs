//! The scene file's schema: camera, light and objects, as plain values (the live camera orbit edits them).

use std::collections::BTreeMap;

use serde::Deserialize;

use crate::mesh::ProceduralMesh;

/// A scene: what scene passes draw.
#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct SceneSpec {
    /// The camera.
    pub camera: CameraSpec,
    /// More cameras, by name: a pass picks one with `camera: "NAME"` (a second view: a probe, split screen).
    #[serde(default)]
    pub cameras: BTreeMap<String, CameraSpec>,
    /// The one directional light.
    #[serde(default)]
    pub light: LightSpec,
    /// The objects, drawn in this order.
    #[serde(default)]
    pub objects: Vec<ObjectSpec>,
}

/// A perspective camera looking from `eye` at `target`. World units throughout.
#[derive(Clone, Copy, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct CameraSpec {
    /// Camera position, world space.
    pub eye: [f32; 3],
    /// The point looked at, world space.
    pub target: [f32; 3],
    /// Up direction, world space.
    #[serde(default = "y_up")]
    pub up: [f32; 3],
    /// Vertical field of view, degrees.
    #[serde(default = "default_fov")]
    pub fov_y_degrees: f32,
    /// Near clip distance (> 0).
    #[serde(default = "default_near")]
    pub near: f32,
    /// Far clip distance (> near).
    #[serde(default = "default_far")]
    pub far: f32,
}

/// A directional light.
#[derive(Clone, Copy, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct LightSpec {
    /// Direction from the scene towards the light, world space (normalised by the runner).
    pub towards_light: [f32; 3],
    /// Linear RGB colour.
    #[serde(default = "white")]
    pub color: [f32; 3],
}

impl Default for LightSpec {
    fn default() -> Self {
        Self { towards_light: [0.4, 1.0, 0.6], color: white() }
    }
}

/// One object: a mesh, a transform and a colour.
#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct ObjectSpec {
    /// Name for labels and messages (defaults to the mesh kind and index).
    #[serde(default)]
    pub name: Option<String>,
    /// The geometry.
    pub mesh: MeshSpec,
    /// Placement in the world.
    #[serde(default)]
    pub transform: TransformSpec,
    /// Linear RGB base colour; defaults to the OBJ material's `Kd`, else light grey.
    #[serde(default)]
    pub color: Option<[f32; 3]>,
    /// An albedo texture (PNG, JPEG or HDR, relative to the scene file, decoded from sRGB) that scene shaders read
    /// through the reserved global `albedo_map` at the mesh's UVs; objects without one read a 1×1 white texture.
    #[serde(default)]
    pub albedo: Option<String>,
    /// Copies of the object drawn in one draw call: `@builtin(instance_index)` counts them, and the vertex input
    /// `instance` holds each copy's placement (one copy when left out).
    #[serde(default)]
    pub instances: Option<Instances>,
}

/// Where the copies of an instanced object go. Each copy `i` gets `instance = (offset, scale)`: its world position
/// is `scale · (model · position) + offset`.
#[derive(Clone, Copy, Debug, Deserialize, PartialEq)]
pub enum Instances {
    /// `counts` copies along X, Y and Z, `spacing` world units apart and centred on the object: copy
    /// `(ix, iy, iz)` (index `ix + nx · (iy + ny · iz)`) is offset by `(i_k − (n_k − 1) / 2) · spacing_k` on each
    /// axis `k`, scale 1.
    Grid {
        /// Copies along X, Y and Z (each at least 1).
        counts: [u32; 3],
        /// World units between neighbouring copies on each axis.
        spacing: [f32; 3],
    },
}

/// Where an object's triangles come from.
#[derive(Clone, Debug, Deserialize, PartialEq)]
pub enum MeshSpec {
    /// An OBJ file (relative to the scene file), every object in it; normals computed when the file has none.
    Obj {
        /// Path to the `.obj`.
        path: String,
        /// Faces meeting at more than this angle (degrees) keep a hard edge when normals are computed.
        #[serde(default)]
        crease_degrees: Option<f32>,
    },
    /// A mesh the project generates itself.
    #[serde(untagged)]
    Procedural(ProceduralMesh),
}

/// Translation, rotation (degrees about X, then Y, then Z) and scale.
#[derive(Clone, Copy, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct TransformSpec {
    /// World-space offset.
    #[serde(default)]
    pub translation: [f32; 3],
    /// Euler angles in degrees, applied X then Y then Z.
    #[serde(default)]
    pub rotation_degrees: [f32; 3],
    /// Per-axis scale.
    #[serde(default = "unit_scale")]
    pub scale: [f32; 3],
}

impl Default for TransformSpec {
    fn default() -> Self {
        Self { translation: [0.0; 3], rotation_degrees: [0.0; 3], scale: unit_scale() }
    }
}

fn y_up() -> [f32; 3] {
    [0.0, 1.0, 0.0]
}
fn default_fov() -> f32 {
    45.0
}
fn default_near() -> f32 {
    0.1
}
fn default_far() -> f32 {
    100.0
}
fn white() -> [f32; 3] {
    [1.0; 3]
}
fn unit_scale() -> [f32; 3] {
    [1.0; 3]
}
