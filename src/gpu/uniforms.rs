//! Filling uniform-buffer bytes at naga's offsets from built-ins, pipeline uniforms and a pass's own values.

use glam::{Mat4, Vec2, Vec3, Vec4};

use crate::graph::{Builtin, FieldSource, UniformBlockPlan};
use crate::scene::{Camera, LightCamera, SceneObject};
use crate::spec::UniformSpec;

/// Per-frame values built-ins are computed from.
#[derive(Clone, Copy, Debug)]
pub struct FrameValues {
    /// Seconds since start.
    pub time: f32,
    /// Seconds from the previous frame to this one (the `time_delta` built-in).
    pub time_delta: f32,
    /// Frame index.
    pub frame: u32,
    /// The `date` built-in: year, month (0-based), day (1-based), seconds since midnight (Shadertoy's `iDate`).
    pub date: [f32; 4],
    /// Output size in pixels.
    pub output_size: (u32, u32),
    /// Camera (a default one when the pipeline has no scene).
    pub camera: Camera,
    /// Width / height of the camera's projection; `None`: the output's.
    pub aspect: Option<f32>,
    /// Unit vector towards the light, world space.
    pub towards_light: Vec3,
    /// Light colour.
    pub light_color: Vec3,
    /// The light's camera (`light_view`, `light_view_proj`; identity when the pipeline has no scene).
    pub light: LightCamera,
    /// The `mouse` built-in: pointer position in output pixels while a button is held (kept after release), and
    /// where the press began, negated once released (Shadertoy's `iMouse`); zero until the first press.
    pub mouse: [f32; 4],
}

/// What differs between copies of one block within a frame.
#[derive(Clone, Copy, Debug)]
pub struct CopyValues<'a> {
    /// Size of the pass's targets at the level this copy's iteration writes.
    pub target_size: (u32, u32),
    /// Repeat index.
    pub iteration: u32,
    /// The mip level the iteration writes.
    pub level: u32,
    /// The layer the iteration writes.
    pub layer: u32,
    /// The object drawn (scene passes).
    pub object: Option<(u32, &'a SceneObject)>,
}

/// Writes one copy of `block` into `out` (`block.size` bytes).
pub fn fill_block(
    block: &UniformBlockPlan,
    uniforms: &[UniformSpec],
    frame: &FrameValues,
    copy: &CopyValues,
    out: &mut [u8],
) {
    let aspect = frame.aspect.unwrap_or(frame.output_size.0 as f32 / frame.output_size.1.max(1) as f32);
    let view = frame.camera.view();
    let proj = frame.camera.proj(aspect);
    for field in &block.fields {
        let at = field.offset as usize;
        match field.source {
            FieldSource::Uniform(id) => put_value(out, at, &uniforms[id.0]),
            FieldSource::Set(index) => {
                if let Some(value) = block.set.get(index) {
                    put_value(out, at, value);
                }
            }
            FieldSource::Builtin(builtin) => {
                let size = Vec2::new(copy.target_size.0 as f32, copy.target_size.1 as f32);
                let object_model = copy.object.map_or(Mat4::IDENTITY, |(_, o)| o.model);
                match builtin {
                    Builtin::Resolution => vec2(out, at, size),
                    Builtin::InvResolution => vec2(out, at, Vec2::ONE / size.max(Vec2::ONE)),
                    Builtin::OutputResolution => {
                        vec2(out, at, Vec2::new(frame.output_size.0 as f32, frame.output_size.1 as f32))
                    }
                    Builtin::Time => put(out, at, bytemuck::bytes_of(&frame.time)),
                    Builtin::TimeDelta => put(out, at, bytemuck::bytes_of(&frame.time_delta)),
                    Builtin::Frame => put(out, at, bytemuck::bytes_of(&frame.frame)),
                    Builtin::Date => put(out, at, bytemuck::bytes_of(&frame.date)),
                    Builtin::Mouse => put(out, at, bytemuck::bytes_of(&frame.mouse)),
                    Builtin::Iteration => put(out, at, bytemuck::bytes_of(&copy.iteration)),
                    Builtin::Level => put(out, at, bytemuck::bytes_of(&copy.level)),
                    Builtin::Layer => put(out, at, bytemuck::bytes_of(&copy.layer)),
                    Builtin::View => mat(out, at, view),
                    Builtin::Proj => mat(out, at, proj),
                    Builtin::ViewProj => mat(out, at, proj * view),
                    Builtin::InvView => mat(out, at, view.inverse()),
                    Builtin::InvProj => mat(out, at, proj.inverse()),
                    Builtin::InvViewProj => mat(out, at, (proj * view).inverse()),
                    Builtin::Near => put(out, at, bytemuck::bytes_of(&frame.camera.near)),
                    Builtin::Far => put(out, at, bytemuck::bytes_of(&frame.camera.far)),
                    Builtin::FovY => put(out, at, bytemuck::bytes_of(&frame.camera.fov_y)),
                    Builtin::CameraPosition => vec3(out, at, frame.camera.eye),
                    Builtin::LightDirection => vec3(out, at, frame.towards_light),
                    Builtin::LightDirectionView => {
                        vec3(out, at, view.transform_vector3(frame.towards_light).normalize_or_zero())
                    }
                    Builtin::LightColor => vec3(out, at, frame.light_color),
                    Builtin::LightView => mat(out, at, frame.light.view),
                    Builtin::LightViewProj => mat(out, at, frame.light.view_proj()),
                    Builtin::Model => mat(out, at, object_model),
                    Builtin::NormalMatrix => mat(out, at, object_model.inverse().transpose()),
                    Builtin::ModelView => mat(out, at, model_view(&frame.camera, object_model)),
                    Builtin::NormalView => mat(out, at, model_view(&frame.camera, object_model).inverse().transpose()),
                    Builtin::BaseColor => {
                        let color = copy.object.map_or(Vec4::ONE, |(_, o)| o.color);
                        put(out, at, bytemuck::cast_slice(&color.to_array()))
                    }
                    Builtin::ObjectIndex => put(out, at, bytemuck::bytes_of(&copy.object.map_or(0, |(i, _)| i))),
                }
            }
        }
    }
}

fn put_value(out: &mut [u8], at: usize, value: &UniformSpec) {
    match value {
        UniformSpec::F32 { value, .. } => put(out, at, bytemuck::bytes_of(value)),
        UniformSpec::I32 { value, .. } => put(out, at, bytemuck::bytes_of(value)),
        UniformSpec::U32 { value, .. } => put(out, at, bytemuck::bytes_of(value)),
        UniformSpec::Bool { value } => put(out, at, bytemuck::bytes_of(&u32::from(*value))),
        UniformSpec::Vec2 { value } => put(out, at, bytemuck::cast_slice(value)),
        UniformSpec::Vec3 { value } => put(out, at, bytemuck::cast_slice(value)),
        UniformSpec::Vec4 { value } | UniformSpec::Color { value } => put(out, at, bytemuck::cast_slice(value)),
    }
}

fn put(out: &mut [u8], at: usize, bytes: &[u8]) {
    if let Some(slot) = out.get_mut(at..at + bytes.len()) {
        slot.copy_from_slice(bytes);
    }
}

fn vec2(out: &mut [u8], at: usize, v: Vec2) {
    put(out, at, bytemuck::cast_slice(&v.to_array()));
}

fn vec3(out: &mut [u8], at: usize, v: Vec3) {
    put(out, at, bytemuck::cast_slice(&v.to_array()));
}

fn mat(out: &mut [u8], at: usize, m: Mat4) {
    put(out, at, bytemuck::cast_slice(&m.to_cols_array()));
}

/// Object → view in f64, rounded to f32 once at the end (camera-relative rendering): the view and model
/// translations are large and nearly cancel for a scene far from the origin (1e5 units: f32 steps of 7.8e-3), and an
/// f32 product would move each object by a few of those steps. Bit-identical to the f32 product near the origin up
/// to rounding; docs/hard-cases.md measures the difference on far_1e5.
fn model_view(camera: &crate::scene::Camera, model: Mat4) -> Mat4 {
    let view =
        glam::dcamera::rh::view::look_at_mat4(camera.eye.as_dvec3(), camera.target.as_dvec3(), camera.up.as_dvec3());
    (view * model.as_dmat4()).as_mat4()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::graph::UniformId;
    use crate::shader::reflect::Slot;

    /// Member offsets of struct `name` as naga lays them out.
    fn naga_offsets(wgsl: &str, name: &str) -> (Vec<u32>, u32) {
        let module = naga::front::wgsl::parse_str(wgsl).expect("parses");
        let (_, ty) = module.types.iter().find(|(_, t)| t.name.as_deref() == Some(name)).expect("the struct");
        match &ty.inner {
            naga::TypeInner::Struct { members, span } => (members.iter().map(|m| m.offset).collect(), *span),
            _ => panic!("not a struct"),
        }
    }

    #[test]
    fn fields_land_at_naga_offsets() {
        // f32, then vec3 (aligned to 16), then u32 packed after it, then mat4x4 (aligned to 16), then vec2.
        let wgsl = "struct P { a: f32, b: vec3<f32>, n: u32, m: mat4x4<f32>, r: vec2<f32> }
                    @group(0) @binding(0) var<uniform> u: P;";
        let (offsets, size) = naga_offsets(wgsl, "P");
        assert_eq!(offsets, vec![0, 16, 28, 32, 96]);
        let source = |s| FieldSource::Uniform(UniformId(s));
        let block = UniformBlockPlan {
            name: "u".into(),
            slot: Slot { group: 0, binding: 0 },
            size,
            fields: vec![
                crate::graph::UniformField { offset: offsets[0], source: source(0) },
                crate::graph::UniformField { offset: offsets[1], source: source(1) },
                crate::graph::UniformField { offset: offsets[2], source: source(2) },
                crate::graph::UniformField { offset: offsets[3], source: FieldSource::Builtin(Builtin::View) },
                crate::graph::UniformField { offset: offsets[4], source: FieldSource::Builtin(Builtin::Resolution) },
            ],
            per_object: false,
            set: Vec::new(),
        };
        let uniforms = [
            UniformSpec::F32 { value: 0.5, min: None, max: None, step: None },
            UniformSpec::Vec3 { value: [1.0, 2.0, 3.0] },
            UniformSpec::U32 { value: 7, min: None, max: None },
        ];
        let camera = Camera {
            eye: Vec3::new(0.0, 0.0, 5.0),
            target: Vec3::ZERO,
            up: Vec3::Y,
            fov_y: 0.8,
            near: 0.1,
            far: 100.0,
        };
        let frame = FrameValues {
            time: 0.0,
            time_delta: 0.0,
            frame: 0,
            date: [2000.0, 0.0, 1.0, 0.0],
            output_size: (64, 32),
            camera,
            aspect: None,
            towards_light: Vec3::Y,
            light_color: Vec3::ONE,
            light: LightCamera::IDENTITY,
            mouse: [0.0; 4],
        };
        let copy = CopyValues { target_size: (32, 16), iteration: 0, level: 0, layer: 0, object: None };
        let mut out = vec![0xAAu8; size as usize];
        fill_block(&block, &uniforms, &frame, &copy, &mut out);
        let f32_at = |at: usize| f32::from_le_bytes(out[at..at + 4].try_into().expect("4 bytes"));
        assert_eq!(f32_at(0), 0.5);
        assert_eq!(&out[4..16], &[0xAA; 12], "padding after `a` is left alone");
        assert_eq!([f32_at(16), f32_at(20), f32_at(24)], [1.0, 2.0, 3.0]);
        assert_eq!(u32::from_le_bytes(out[28..32].try_into().expect("4 bytes")), 7);
        let view = camera.view().to_cols_array();
        for (i, v) in view.iter().enumerate() {
            assert_eq!(f32_at(32 + 4 * i), *v, "view matrix column-major element {i}");
        }
        assert_eq!([f32_at(96), f32_at(100)], [32.0, 16.0], "resolution is the pass's target size");
    }
}
