// vbao_compute.wgsl: vbao.wgsl as a compute pass (the same body, vbao_body.wgsl, and the same Params), one invocation
// per AO texel in 8x8 workgroups, dispatched per pixel of the AO target; it stores through `ao` (R32Float: R16Float
// is not a WebGPU storage format). `resolution` is the size of the texture it writes, as a fragment pass's target.
// Inputs: `view_depth`, `normals` (pipelines bind the facet normals here), as vbao.wgsl.

#include "common.wgsl"
#include "octahedral.wgsl"

struct Params {
    proj: mat4x4<f32>,
    inv_proj: mat4x4<f32>,
    resolution: vec2<f32>,
    vbao_radius: f32,
    vbao_thickness: f32,
    vbao_slices: u32,
    vbao_steps: u32,
    vbao_sectors: u32,
    vbao_step_power: f32,
    vbao_min_elevation: f32,
    vbao_link_slope: f32,
}

@group(0) @binding(0) var<uniform> u: Params;
@group(0) @binding(1) var view_depth: texture_2d<f32>;
@group(0) @binding(2) var back_depth: texture_2d<f32>;
@group(0) @binding(3) var ao: texture_storage_2d<r32float, write>;

#include "vbao_body.wgsl"

@compute @workgroup_size(8, 8, 1)
fn cs_main(@builtin(global_invocation_id) id: vec3<u32>) {
    let size = textureDimensions(ao);
    if id.x >= size.x || id.y >= size.y {
        return;
    }
    let a = bitmask_ao(vec2<f32>(id.xy) + 0.5);
    textureStore(ao, vec2<i32>(id.xy), vec4<f32>(a, a, a, 1.0));
}
