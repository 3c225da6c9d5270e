// gtao_prefilter.wgsl: the first level of GTAO's depth prefilter chain (`gtao_depth_mips`, Rgba32Float, half the
// G-buffer's size: its level k is the G-buffer's mip level k + 1), read by gtao_body.wgsl for far samples. Each
// texel holds the NEAREST positive view depth in its footprint of `view_depth` and where that depth is:
//
//     (z_min, x, y, 1)   x, y: the level-0 (G-buffer) texel holding z_min, as exact integers in f32
//     (0, 0, 0, 0)       when the whole footprint is background (view depth 0): open, as in the G-buffer
//
// so a prefiltered sample is a real surface point: gtao reconstructs its view position from (x, y) and z_min with
// the same function as a level-0 sample, and the tangent-plane test stays exact (an open plane reads exactly 1).
// A plain min chain read at the footprint's centre would put the nearest depth where it is not: on a tilted plane
// that point lies in front of the plane and occludes it. Why the nearest: along one view ray the elevation seen
// from p rises monotonically as the point comes towards the camera, so within a footprint the nearest depth is the
// best single candidate for the horizon (a max over the footprint, like the max over the march's samples).
// The footprint is that of hiz_down.wgsl and `texture_data::footprint` (2 texels a side, 3 along an odd side), so
// every G-buffer texel lies in some footprint. Ties keep the first texel in row-major order. The down levels are
// gtao_prefilter_down.wgsl. Reads `view_depth`; writes level 0 of `gtao_depth_mips`.

#include "common.wgsl"

struct Params {
    resolution: vec2<f32>,
}

@group(0) @binding(0) var<uniform> u: Params;
@group(0) @binding(1) var view_depth: texture_2d<f32>;

@fragment
fn fs_main(@builtin(position) frag: vec4<f32>) -> @location(0) vec4<f32> {
    let big = textureDimensions(view_depth);
    let small = vec2<u32>(u.resolution);
    let xy = vec2<u32>(frag.xy);
    let cols = footprint_span(xy.x, big.x, small.x);
    let rows = footprint_span(xy.y, big.y, small.y);
    var best = vec4<f32>(0.0);
    for (var y = rows.x; y < rows.y; y++) {
        for (var x = cols.x; x < cols.y; x++) {
            let z = textureLoad(view_depth, vec2<u32>(x, y), 0).x;
            if z > 0.0 && (best.w == 0.0 || z < best.x) {
                best = vec4<f32>(z, f32(x), f32(y), 1.0);
            }
        }
    }
    return best;
}
