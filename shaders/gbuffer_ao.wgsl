// gbuffer_ao.wgsl: gbuffer.wgsl with the facet normal packed into the depth texel, so that the bitmask AO
// (vbao.wgsl) reads a sample's depth and normal in one texture read: `view_depth` (Rgba32Float) = (positive linear
// view depth, the facet normal in octahedral form, 1), all 0 on the background (clear value); passes that read only
// the depth read its x, as they read an R32Float view_depth. (A fourth target would pass WebGPU's 32 bytes of colour
// attachments per sample.)
// The facet normal is the triangle's: the cross product of the screen derivatives of the view position, which is
// affine over a triangle (perspective-correct interpolation reproduces it, also at the helper invocations of a 2x2
// quad on the triangle's edge), so it lies in the triangle's plane whatever the mesh's vertex normals, and
// cross(dpdy, dpdx) faces the camera whatever the winding (framebuffer y grows downwards): the hemisphere the
// ray-traced reference integrates over (src/reference/: the geometric normal turned to face the ray), where lighting
// and outlines keep the interpolated normal. `ao_facet_normal` 0 packs the interpolated normal instead (to measure
// what the choice does: docs/speed-vs-error.md).
// Outputs, in `writes` order: @location(0) `view_depth` as above; @location(1) `normals` (Rgba16Float) = the
// interpolated view-space unit normal, w = 1 on geometry (0 on the background); @location(2) `albedo` (Rgba8Unorm)
// = `base_color`. Inputs: vertex `position`, `normal`; built-ins `proj`, `model_view`, `normal_view`, `base_color`;
// the uniform `ao_facet_normal`. No tunable constants.

#include "common.wgsl"
#include "octahedral.wgsl"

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

struct Params {
    ao_facet_normal: u32, // 1: the triangle's normal (the reference's hemisphere), 0: the interpolated normal
}

@group(0) @binding(2) var<uniform> u: Params;

struct VsOut {
    @builtin(position) clip: vec4<f32>,
    @location(0) view_pos: vec3<f32>,
    @location(1) view_normal: vec3<f32>,
}

@vertex
fn vs_main(@location(0) position: vec3<f32>, @location(1) normal: vec3<f32>) -> VsOut {
    let p = obj.model_view * vec4<f32>(position, 1.0);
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
    // Derivatives taken unconditionally (uniform control flow).
    // Each derivative is made unit length before the cross product, so its length is the sine of the angle between
    // them at any scene scale (safe_normalize's guard is absolute: at 1e-3 units the raw product is ~1e-10).
    let dx = dpdx(in.view_pos);
    let dy = dpdy(in.view_pos);
    let unit_dx = dx * inverseSqrt(max(dot(dx, dx), 1e-37));
    let unit_dy = dy * inverseSqrt(max(dot(dy, dy), 1e-37));
    let face = safe_normalize(cross(unit_dy, unit_dx), vec3<f32>(0.0, 0.0, 1.0));
    let z = -in.view_pos.z;
    let interpolated = safe_normalize(in.view_normal, face);
    var out: GBuffer;
    out.view_depth = vec4<f32>(z, oct_encode(select(interpolated, face, u.ao_facet_normal != 0u)), 1.0);
    out.normals = vec4<f32>(interpolated, 1.0);
    out.albedo = obj.base_color;
    return out;
}
