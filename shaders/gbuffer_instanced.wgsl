// gbuffer_instanced.wgsl: gbuffer.wgsl for instanced objects (`instances:` in the scene): the same G-buffer, each
// copy placed by the vertex input `instance` (world offset xyz, scale w: world = w * (model * position) + xyz; an
// object drawn once reads (0, 0, 0, 1), so it draws exactly as under gbuffer.wgsl). The lighting and SSAO passes
// read its output unchanged.
// Outputs, in `writes` order: @location(0) `view_depth` (R32Float) = positive linear view depth -z_view, 0 on the
// background (clear value); @location(1) `normals` (Rgba16Float) = view-space unit normal in xyz, w = 1 on geometry
// (0 on the background); @location(2) `albedo` (Rgba8Unorm) = the object's `base_color`.
// Inputs: vertex `position`, `normal`, `instance`; built-ins `proj`, `view` (frame), `model_view`, `normal_view`,
// `base_color` (object). A uniform scale keeps normals' directions, so `normal_view` serves every copy.
// The interpolated normal is renormalised with a guard and falls back to the face normal from screen derivatives of
// the view position. No tunable constants.

#include "common.wgsl"

struct Frame {
    proj: mat4x4<f32>,
    view: mat4x4<f32>,
}

struct Object {
    model_view: mat4x4<f32>,
    normal_view: mat4x4<f32>,
    base_color: vec4<f32>,
}

@group(0) @binding(0) var<uniform> frame: Frame;
@group(0) @binding(1) var<uniform> obj: Object;

struct VsOut {
    @builtin(position) clip: vec4<f32>,
    @location(0) view_pos: vec3<f32>,
    @location(1) view_normal: vec3<f32>,
}

@vertex
fn vs_main(@location(0) position: vec3<f32>, @location(1) normal: vec3<f32>, @location(2) instance: vec4<f32>)
    -> VsOut {
    // In view space and camera-relative, as gbuffer.wgsl's `model_view` (precise far from the origin):
    // view · (w·(model·p) + o) = w·(model_view·p) + view·(o, 0) + (1 − w)·t, t the view's translation. A copy at
    // o = 0, w = 1 (an object without `instances`) is placed bit for bit as gbuffer.wgsl places it.
    let local = (obj.model_view * vec4<f32>(position, 1.0)).xyz;
    let offset = (frame.view * vec4<f32>(instance.xyz, 0.0)).xyz + (1.0 - instance.w) * frame.view[3].xyz;
    let p = vec4<f32>(instance.w * local + offset, 1.0);
    var out: VsOut;
    out.clip = frame.proj * p;
    out.view_pos = p.xyz;
    out.view_normal = (obj.normal_view * vec4<f32>(normal, 0.0)).xyz;
    return out;
}

struct GBuffer {
    @location(0) view_depth: vec4<f32>,
    @location(1) normals: vec4<f32>,
    @location(2) albedo: vec4<f32>,
}

@fragment
fn fs_main(in: VsOut) -> GBuffer {
    // Face normal: framebuffer y grows downwards, so dpdy points towards -y_view and cross(dpdy, dpdx) faces the
    // camera (+z_view). Derivatives are taken unconditionally (uniform control flow).
    let face = safe_normalize(cross(dpdy(in.view_pos), dpdx(in.view_pos)), vec3<f32>(0.0, 0.0, 1.0));
    let n = safe_normalize(in.view_normal, face);
    var out: GBuffer;
    out.view_depth = vec4<f32>(-in.view_pos.z, 0.0, 0.0, 1.0);
    out.normals = vec4<f32>(n, 1.0);
    out.albedo = obj.base_color;
    return out;
}
