// gtao_prefilter_down.wgsl: one level down GTAO's depth prefilter chain (`mip: Down`: reads level l - 1 of
// `gtao_depth_mips`, writes level l): of the texels of level l - 1 this texel covers (the footprint of
// gtao_prefilter.wgsl), the one with the nearest depth, carried whole: (z_min, x, y, 1) with x, y the G-buffer texel
// holding z_min, or (0, 0, 0, 0) when every covered texel is background. See gtao_prefilter.wgsl for why. Ties keep
// the first texel in row-major order. The level's size is the per-level `resolution`.

#include "common.wgsl"

struct Params {
    resolution: vec2<f32>,
}

@group(0) @binding(0) var<uniform> u: Params;
@group(0) @binding(1) var gtao_depth_mips: texture_2d<f32>;

@fragment
fn fs_main(@builtin(position) frag: vec4<f32>) -> @location(0) vec4<f32> {
    let big = textureDimensions(gtao_depth_mips);
    let small = vec2<u32>(u.resolution);
    let xy = vec2<u32>(frag.xy);
    let cols = footprint_span(xy.x, big.x, small.x);
    let rows = footprint_span(xy.y, big.y, small.y);
    var best = vec4<f32>(0.0);
    for (var y = rows.x; y < rows.y; y++) {
        for (var x = cols.x; x < cols.y; x++) {
            let t = textureLoad(gtao_depth_mips, vec2<u32>(x, y), 0);
            if t.w > 0.0 && (best.w == 0.0 || t.x < best.x) {
                best = t;
            }
        }
    }
    return best;
}
