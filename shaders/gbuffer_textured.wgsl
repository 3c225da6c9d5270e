// gbuffer_textured.wgsl: gbuffer.wgsl with texture mapping (the paper's future work): the object's colour is its
// `base_color` times its albedo texture at the mesh's UVs, through the reserved per-object global `albedo_map`
// (the scene object's `albedo`, a 1x1 white texture when it names none), sampled with `linear_repeat`.
// Outputs, in `writes` order: @location(0) `view_depth` (R32Float) = positive linear view depth -z_view, 0 on the
// background; @location(1) `normals` (Rgba16Float) = view-space unit normal, w = 1 on geometry; @location(2)
// `albedo` (Rgba8Unorm) = base_color * albedo_map(uv), linear.
// Inputs: vertex `position`, `normal`, `uv`; built-ins `proj` (frame), `model_view`, `normal_view`, `base_color`
// (object). No tunable constants.

#include "common.wgsl"

struct Frame {
    proj: mat4x4<f32>,
}

struct Object {
    model_view: mat4x4<f32>,
    normal_view: mat4x4<f32>,
    base_color: vec4<f32>,
}

@group(0) @binding(0) var<uniform> frame: Frame;
@group(0) @binding(1) var<uniform> obj: Object;
@group(0) @binding(2) var linear_repeat: sampler;
@group(1) @binding(0) var albedo_map: texture_2d<f32>;

struct VsOut {
    @builtin(position) clip: vec4<f32>,
    @location(0) view_pos: vec3<f32>,
    @location(1) view_normal: vec3<f32>,
    @location(2) uv: vec2<f32>,
}

@vertex
fn vs_main(@location(0) position: vec3<f32>, @location(1) normal: vec3<f32>, @location(2) uv: vec2<f32>) -> VsOut {
    let p = obj.model_view * vec4<f32>(position, 1.0);
    var out: VsOut;
    out.clip = frame.proj * p;
    out.view_pos = p.xyz;
    out.view_normal = (obj.normal_view * vec4<f32>(normal, 0.0)).xyz;
    out.uv = uv;
    return out;
}

struct GBuffer {
    @location(0) view_depth: vec4<f32>,
    @location(1) normals: vec4<f32>,
    @location(2) albedo: vec4<f32>,
}

@fragment
fn fs_main(in: VsOut) -> GBuffer {
    // As gbuffer.wgsl: the face normal from screen derivatives, the fallback for a degenerate interpolated normal.
    let face = safe_normalize(cross(dpdy(in.view_pos), dpdx(in.view_pos)), vec3<f32>(0.0, 0.0, 1.0));
    let n = safe_normalize(in.view_normal, face);
    let texel = textureSample(albedo_map, linear_repeat, in.uv);
    var out: GBuffer;
    out.view_depth = vec4<f32>(-in.view_pos.z, 0.0, 0.0, 1.0);
    out.normals = vec4<f32>(n, 1.0);
    out.albedo = obj.base_color * texel;
    return out;
}
