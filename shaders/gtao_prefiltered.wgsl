// gtao_prefiltered.wgsl: gtao.wgsl (whose header derives the horizon-based AO, its conventions and its one
// assumption) with a depth prefilter chain read by far samples (gtao_chain.wgsl).
//
// A sample at s pixels from p also reads G-buffer mip level m = clamp(floor(log2(s) - gtao_mip_offset), 0,
// gtao_mip_levels - 1) of the chain `gtao_depth_mips` (gtao_prefilter.wgsl, gtao_prefilter_down.wgsl: level m >= 1
// holds the NEAREST view depth of its footprint and the G-buffer texel where it is), and the side's horizon is the
// max over both points, so the chain can only add occluders the marching missed between samples (XeGTAO reads a
// chain instead of the G-buffer for the cache; here it is the accuracy). The chain's point is a real surface point:
// its position is rebuilt from its own texel and depth, and the radius and tangent-plane tests are the same, so an
// open plane still reads exactly 1 (a plain min chain read at the footprint's centre would put the nearest depth in
// front of a tilted plane and occlude it). Such a point may lie off the slice plane, up to a footprint from the
// path: it counts only on its own side of p's view ray and when its distance from the slice plane is at most
// gtao_mip_max_slant times its distance within it (a point far to the side, projected into the slice, would rise
// steeply and occlude a direction it is not in), and at its 3D angle from v, which is never above its projected one.
// gtao_mip_levels 0 or 1 reads the G-buffer only (the same AO as gtao.wgsl). Measurements: pipelines/gtao_prefiltered.ron.
//
// Inputs: `view_depth` (0 = background), `normals` (view space, w = 1 on geometry), `gtao_depth_mips`. Output: the AO
// target (1 = open), written to all channels.

#include "common.wgsl"

struct Params {
    proj: mat4x4<f32>,
    inv_proj: mat4x4<f32>,
    resolution: vec2<f32>,
    gtao_radius: f32,
    gtao_slices: u32,
    gtao_steps: u32,
    gtao_step_power: f32,
    gtao_min_elevation: f32,
    gtao_mip_levels: u32,
    gtao_mip_offset: f32,
    gtao_mip_max_slant: f32,
}

@group(0) @binding(0) var<uniform> u: Params;
@group(0) @binding(1) var view_depth: texture_2d<f32>;
@group(0) @binding(2) var normals: texture_2d<f32>;
@group(0) @binding(3) var gtao_depth_mips: texture_2d<f32>; // gtao_prefilter.wgsl's chain

#include "gtao_body.wgsl"
#include "gtao_chain.wgsl"

@fragment
fn fs_main(@builtin(position) frag: vec4<f32>) -> @location(0) vec4<f32> {
    let ao = horizon_ao(frag.xy, 0.0);
    return vec4<f32>(ao, ao, ao, 1.0);
}
