// outline_paper.wgsl: the paper's cartoon outlining ("Cartoon Outlining" slides): compare the pixel with 8 neighbours
// on a square at distance `outline_width` px; a depth discontinuity is |dz| > `outline_depth_threshold` (view
// units), a normal discontinuity is dot(n, n_neighbour) < `outline_normal_threshold`; any discontinuity paints the
// pixel `outline_color` (alpha = opacity; default opaque black, as in the paper). A background neighbour of a
// geometry pixel (and vice versa) counts as a depth discontinuity, so silhouettes get lines.
// Inputs: `view_depth`, `normals`, `lit` (the shaded image). Output: colour target.
// Defaults: normal threshold 0.8 and black are this project's reading of the paper (it gives no numbers); the depth
// threshold 0.1 is chosen for a scene ~5 units away (see pipelines/ssao_toon.ron).

#include "common.wgsl"

struct Params {
    resolution: vec2<f32>,
    outline_width: u32,
    outline_depth_threshold: f32,
    outline_normal_threshold: f32,
    outline_color: vec4<f32>,
}

@group(0) @binding(0) var<uniform> u: Params;
@group(0) @binding(1) var view_depth: texture_2d<f32>;
@group(0) @binding(2) var normals: texture_2d<f32>;
@group(0) @binding(3) var lit: texture_2d<f32>;

@fragment
fn fs_main(@builtin(position) frag: vec4<f32>) -> @location(0) vec4<f32> {
    let colour = textureLoad(lit, map_texel(frag.xy, u.resolution, textureDimensions(lit)), 0);
    let size = textureDimensions(view_depth);
    let c = map_texel(frag.xy, u.resolution, size);
    let zc = textureLoad(view_depth, c, 0).x;
    let nc = textureLoad(normals, c, 0).xyz;
    let w = i32(max(u.outline_width, 1u));
    var edge = false;
    for (var dy = -1; dy <= 1; dy++) {
        for (var dx = -1; dx <= 1; dx++) {
            if dx == 0 && dy == 0 {
                continue;
            }
            let q = clamp_texel(c + vec2<i32>(dx, dy) * w, size);
            let zq = textureLoad(view_depth, q, 0).x;
            let nq = textureLoad(normals, q, 0).xyz;
            let bc = zc <= 0.0;
            let bq = zq <= 0.0;
            if bc != bq {
                edge = true; // silhouette against the background
            } else if !bc {
                edge = edge || abs(zq - zc) > u.outline_depth_threshold
                            || dot(nc, nq) < u.outline_normal_threshold;
            }
        }
    }
    if edge {
        return vec4<f32>(mix(colour.rgb, u.outline_color.rgb, u.outline_color.a), colour.a);
    }
    return colour;
}
