// gtao_temporal.wgsl: gtao.wgsl (see its header for the method) with the slices turned every frame, for
// temporal accumulation (pipelines/gtao_temporal.ron, temporal_accumulate.wgsl). The frame index is not the `frame`
// built-in but the count of frames the persistent history `ao` holds (its .g channel, written by
// temporal_accumulate.wgsl; 0 before the first frame): a uniform that changes every frame would be a queue write per
// frame, and the history already knows. Frame k adds fract(k * GOLDEN) / 16 of a turn of pi to every slice (within
// one step of the 4x4 pattern, so the 16 * frames rotations stay evenly spread) and fract(k * GOLDEN) to the step
// jitter, both times gtao_frame_rotation (0: the same AO on every frame). Reads `view_depth`, `normals`, `ao`.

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
    gtao_frame_rotation: f32,
}

@group(0) @binding(0) var<uniform> u: Params;
@group(0) @binding(1) var view_depth: texture_2d<f32>;
@group(0) @binding(2) var normals: texture_2d<f32>;
@group(0) @binding(3) var ao: texture_2d<f32>; // the history: .g counts the frames accumulated

const GOLDEN: f32 = 0.61803398874989; // (sqrt(5) - 1) / 2: the most evenly spread sequence fract(k * GOLDEN)

#include "gtao_body.wgsl"
#include "gtao_no_chain.wgsl"

@fragment
fn fs_main(@builtin(position) frag: vec4<f32>) -> @location(0) vec4<f32> {
    let count = textureLoad(ao, clamp_texel(vec2<i32>(floor(frag.xy)), textureDimensions(ao)), 0).g;
    let k = f32(u32(max(count, 0.0)) % 4096u);
    let value = horizon_ao(frag.xy, u.gtao_frame_rotation * fract(k * GOLDEN));
    return vec4<f32>(value, value, value, 1.0);
}
