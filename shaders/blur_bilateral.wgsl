// blur_bilateral.wgsl: depth- and normal-aware AO blur (the paper's future work: "better blurring (bilateral
// filtering?)"), so AO no longer bleeds across silhouettes. 5x5 binomial spatial weights [1 4 6 4 1]/16 per axis,
// times depth similarity exp(-(dz / (bilateral_depth_sigma * z))^2) (relative to the centre depth z, so it behaves
// the same near and far) and normal similarity pow(max(dot(n, n_q), 0), bilateral_normal_power). Background pixels
// neither contribute nor change (they keep their value). Reads `ao`, `view_depth`, `normals`; writes the AO target
// (same size as `ao`; the G-buffer may be larger: coordinates map by the ratio of sizes). Clamp-to-edge reads.
// Run with `repeat: 4`: 4 passes of variance 1 px^2 per axis give sigma 2 px, close to the paper's 10 x 3x3
// (sigma 2.24 px). Defaults: depth sigma 0.02 (a 2 px step on a 60-degree slope at 720 px changes z by ~0.5% of z:
// weight ~0.94; a 0.2 gap at z = 5 gives weight ~0.02), normal power 8 (a 30-degree crease weighs 0.32, 90 degrees 0).

#include "common.wgsl"

struct Params {
    bilateral_depth_sigma: f32,
    bilateral_normal_power: f32,
}

@group(0) @binding(0) var<uniform> u: Params;
@group(0) @binding(1) var ao: texture_2d<f32>;
@group(0) @binding(2) var view_depth: texture_2d<f32>;
@group(0) @binding(3) var normals: texture_2d<f32>;

const BINOMIAL4 = array<f32, 3>(6.0, 4.0, 1.0); // indexed by |offset|

@fragment
fn fs_main(@builtin(position) frag: vec4<f32>) -> @location(0) vec4<f32> {
    let asize = textureDimensions(ao);
    let gsize = textureDimensions(view_depth);
    let c = vec2<i32>(floor(frag.xy));
    let centre = textureLoad(ao, clamp_texel(c, asize), 0).x;
    let gc = map_texel(frag.xy, vec2<f32>(asize), gsize);
    let zc = textureLoad(view_depth, gc, 0).x;
    let nc = textureLoad(normals, gc, 0);
    if zc <= 0.0 || nc.w < 0.5 {
        return vec4<f32>(centre, centre, centre, 1.0); // background: unchanged
    }
    let inv_sigma = 1.0 / max(u.bilateral_depth_sigma * zc, 1e-30);
    var sum = 0.0;
    var weight = 0.0;
    for (var dy = -2; dy <= 2; dy++) {
        for (var dx = -2; dx <= 2; dx++) {
            let q = clamp_texel(c + vec2<i32>(dx, dy), asize);
            let gq = map_texel(vec2<f32>(q) + 0.5, vec2<f32>(asize), gsize);
            let zq = textureLoad(view_depth, gq, 0).x;
            let nq = textureLoad(normals, gq, 0);
            let dz = (zq - zc) * inv_sigma;
            let w = BINOMIAL4[abs(dx)] * BINOMIAL4[abs(dy)]
                  * exp(-dz * dz)
                  * safe_pow(max(dot(nc.xyz, nq.xyz), 0.0), u.bilateral_normal_power)
                  * select(0.0, 1.0, zq > 0.0 && nq.w > 0.5);
            sum += w * textureLoad(ao, q, 0).x;
            weight += w;
        }
    }
    // The centre always has weight 36 > 0 (dz = 0, unit normal), so the division is safe; guarded anyway.
    let v = select(centre, sum / weight, weight > 1e-12);
    return vec4<f32>(v, v, v, 1.0);
}
