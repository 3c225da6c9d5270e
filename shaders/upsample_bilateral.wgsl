// upsample_bilateral.wgsl: joint bilateral upsampling (Kopf et al. 2007) of a low-resolution AO to the full-resolution
// G-buffer, so AO computed at half resolution does not bleed across silhouettes. Low-resolution texel i was computed
// at the G-buffer texel under its centre, t(i) = floor((i + 0.5) * full / low) (`map_texel`, as gtao.wgsl and
// blur_bilateral.wgsl read it), so its depth and normal are that texel's, read here exactly. For a full-resolution
// pixel x with depth z and normal n, the 2x2 low texels around it (those whose t(i) centres bracket x's centre, per
// axis) contribute
//
//     w = tent(x - t(i)) * exp(-((z_i - z) / (upsample_depth_sigma * z))^2) * pow(max(dot(n, n_i), 0), upsample_normal_power)
//
// with tent(d) = prod over the axes of max(0, 1 - |d| * low / full): bilinear weights in low-texel units, measured
// between pixel centres (a pixel that is itself a t(i) takes that texel alone). Where the weights sum to less than
// `upsample_min_weight` (the pixel lies on a surface none of its four neighbours sampled: a thin object, a
// silhouette), it takes the one of the four whose depth is closest to its own (a nearest-depth fallback), never an
// average across the edge. Background pixels are 1 (open); background texels never contribute. Reads `ao` (low),
// `view_depth`, `normals` (full); writes the full-resolution AO target.

#include "common.wgsl"

struct Params {
    resolution: vec2<f32>,
    upsample_depth_sigma: f32,
    upsample_normal_power: f32,
    upsample_min_weight: f32,
}

@group(0) @binding(0) var<uniform> u: Params;
@group(0) @binding(1) var ao_low: texture_2d<f32>;
@group(0) @binding(2) var view_depth: texture_2d<f32>;
@group(0) @binding(3) var normals: texture_2d<f32>;

@fragment
fn fs_main(@builtin(position) frag: vec4<f32>) -> @location(0) vec4<f32> {
    let low = textureDimensions(ao_low);
    let full = textureDimensions(view_depth);
    let px = map_texel(frag.xy, u.resolution, full);
    let z = textureLoad(view_depth, px, 0).x;
    let n = textureLoad(normals, px, 0);
    if z <= 0.0 || n.w < 0.5 {
        return vec4<f32>(1.0); // background: open
    }
    let ratio = vec2<f32>(low) / vec2<f32>(full); // low texels per full pixel
    let centre = vec2<f32>(px) + 0.5;
    // Low texel i sits at full-resolution centre t(i) + 0.5 ~ (i + 0.5) / ratio + 0.5 (exact when full / low is an
    // integer), so x's centre lies between texels floor(i_x) and floor(i_x) + 1 with i_x = (centre - 0.5) * ratio - 0.5.
    let c = vec2<i32>(floor((centre - 0.5) * ratio - 0.5));
    let inv_sigma = 1.0 / max(u.upsample_depth_sigma * z, 1e-30);
    var sum = 0.0;
    var weight = 0.0;
    var nearest = textureLoad(ao_low, map_texel(centre, vec2<f32>(full), low), 0).x;
    var nearest_dz = 3.4e38;
    for (var dy = 0; dy <= 1; dy++) {
        for (var dx = 0; dx <= 1; dx++) {
            let q = clamp_texel(c + vec2<i32>(dx, dy), low);
            let t = map_texel(vec2<f32>(q) + 0.5, vec2<f32>(low), full);
            let zq = textureLoad(view_depth, t, 0).x;
            let nq = textureLoad(normals, t, 0);
            if zq <= 0.0 || nq.w < 0.5 {
                continue; // background texel: it holds no AO of a surface
            }
            let value = textureLoad(ao_low, q, 0).x;
            let dz_abs = abs(zq - z);
            if dz_abs < nearest_dz {
                nearest_dz = dz_abs;
                nearest = value;
            }
            let tent = max(vec2<f32>(0.0), vec2<f32>(1.0) - abs(centre - (vec2<f32>(t) + 0.5)) * ratio);
            let dz = dz_abs * inv_sigma;
            let w = tent.x * tent.y * exp(-dz * dz) * safe_pow(max(dot(n.xyz, nq.xyz), 0.0), u.upsample_normal_power);
            sum += w * value;
            weight += w;
        }
    }
    let v = select(nearest, sum / max(weight, 1e-30), weight >= max(u.upsample_min_weight, 1e-30));
    return vec4<f32>(v, v, v, 1.0);
}
