// vbao.wgsl: ambient occlusion from a visibility bitmask (vbao_body.wgsl, whose header derives it): per slice a mask
// of `vbao_sectors` equal-weight sectors, each depth sample occluding the sectors between its front face and a back
// face `vbao_thickness` behind it along the camera ray, within `vbao_radius`. A fragment pass; vbao_compute.wgsl is
// the same body as a compute pass. Inputs: `view_depth` (0 = background), `normals` (view space, w = 1 on geometry;
// pipelines/vbao_toon.ron binds the G-buffer's facet normals here). Output: the AO target (1 = open), written to all
// channels; it may be smaller than the G-buffer.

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

#include "vbao_body.wgsl"

@fragment
fn fs_main(@builtin(position) frag: vec4<f32>) -> @location(0) vec4<f32> {
    let ao = bitmask_ao(frag.xy);
    return vec4<f32>(ao, ao, ao, 1.0);
}
