// hiz_down.wgsl: one level down the depth pyramid (`mip: Down`: reads level l − 1 of `hiz`, writes level l): min of
// the mins and max of the maxes over every texel of level l − 1 this texel covers. On an odd side that is three
// texels (`floor(x · big / small)` to `ceil((x + 1) · big / small)`, the footprint of `texture_data::footprint`), so
// every texel of the larger level is covered and the bounds stay conservative. Reads `hiz` (one level); the level's
// size is the per-level `resolution`.

#include "common.wgsl"

struct Params {
    resolution: vec2<f32>,
}

@group(0) @binding(0) var<uniform> u: Params;
@group(0) @binding(1) var hiz: texture_2d<f32>;

@fragment
fn fs_main(@builtin(position) frag: vec4<f32>) -> @location(0) vec4<f32> {
    let big = textureDimensions(hiz);
    let small = vec2<u32>(u.resolution);
    let xy = vec2<u32>(frag.xy);
    let cols = footprint_span(xy.x, big.x, small.x);
    let rows = footprint_span(xy.y, big.y, small.y);
    var lo = 3.4e38;
    var hi = -3.4e38;
    for (var y = rows.x; y < rows.y; y++) {
        for (var x = cols.x; x < cols.y; x++) {
            let t = textureLoad(hiz, vec2<u32>(x, y), 0).rg;
            lo = min(lo, t.x);
            hi = max(hi, t.y);
        }
    }
    return vec4<f32>(lo, hi, 0.0, 1.0);
}
