// outline_relative.wgsl: improved, anti-aliased outlines (the paper's future work: "anti-aliased outlines, and better
// outline detection"). Same 8 neighbours at `outline_width` px as outline_paper.wgsl, but the depth threshold is
// relative to depth and widened at grazing angles, where a smooth surface's own neighbour depth step grows as
// z * (rad/px) * width * tan(theta):
//   threshold = outline_relative_threshold * z * width / max(max(|n.v|, |n_q.v|), outline_min_cos)
// (the larger |n.v| of the two pixels: a pair is exempt only when both surfaces are seen at a grazing angle), so a
// flat floor seen at a low angle or far away draws no lines, while a gap between objects still does. A depth step
// also needs each point off the other's tangent plane by outline_relative_threshold * z * width (tangent-plane test:
// a plane beyond the widening cap, ~84 degrees, still draws nothing; docs/hard-cases.md).
// Each neighbour's edge strength is soft: smoothstep(1 - s, 1 + s, metric) with s = `outline_softness` and
// metric = |dz| / threshold (depth) or (1 - dot(n, n_q)) / (1 - outline_normal_threshold) (normals: 1 at the
// threshold); background against geometry is a full edge. Coverage = saturate(sum of strengths /
// `outline_full_coverage`) (3 = the neighbours across a straight edge), blended: mix(lit, outline_color, coverage * a).
// Inputs: `view_depth`, `normals`, `lit`; output: colour target. Defaults: relative threshold 0.02 (= the paper
// pipeline's 0.1 at z = 5 facing the camera), min cos 0.1 (threshold at most 10x), normal threshold 0.8 as the
// paper pipeline, softness 0.5, full coverage 3.

#include "common.wgsl"

struct Params {
    inv_proj: mat4x4<f32>,
    resolution: vec2<f32>,
    outline_width: u32,
    outline_relative_threshold: f32,
    outline_min_cos: f32,
    outline_normal_threshold: f32,
    outline_softness: f32,
    outline_full_coverage: f32,
    outline_color: vec4<f32>,
}

@group(0) @binding(0) var<uniform> u: Params;
@group(0) @binding(1) var view_depth: texture_2d<f32>;
@group(0) @binding(2) var normals: texture_2d<f32>;
@group(0) @binding(3) var lit: texture_2d<f32>;

fn soft_edge(metric: f32) -> f32 {
    let s = clamp(u.outline_softness, 0.0, 0.99);
    return select(step(1.0, metric), smoothstep(1.0 - s, 1.0 + s, metric), s > 0.0);
}

@fragment
fn fs_main(@builtin(position) frag: vec4<f32>) -> @location(0) vec4<f32> {
    let colour = textureLoad(lit, map_texel(frag.xy, u.resolution, textureDimensions(lit)), 0);
    let size = textureDimensions(view_depth);
    let c = map_texel(frag.xy, u.resolution, size);
    let zc = textureLoad(view_depth, c, 0).x;
    let nc = textureLoad(normals, c, 0).xyz;
    let w = i32(max(u.outline_width, 1u));
    let bc = zc <= 0.0;
    let vc = safe_normalize(-view_ray(texel_uv(c, size), u.inv_proj), vec3<f32>(0.0, 0.0, 1.0));
    let cos_c = abs(dot(nc, vc));
    let min_cos = clamp(u.outline_min_cos, 1e-3, 1.0);
    let inv_normal_range = 1.0 / max(1.0 - u.outline_normal_threshold, 1e-6);
    let pc = view_ray(texel_uv(c, size), u.inv_proj) * zc;
    let plane_threshold = max(u.outline_relative_threshold * zc * f32(w), 1e-30);

    var strength = 0.0;
    for (var dy = -1; dy <= 1; dy++) {
        for (var dx = -1; dx <= 1; dx++) {
            if dx == 0 && dy == 0 {
                continue;
            }
            let q = clamp_texel(c + vec2<i32>(dx, dy) * w, size);
            let zq = textureLoad(view_depth, q, 0).x;
            let nq = textureLoad(normals, q, 0).xyz;
            let bq = zq <= 0.0;
            if bc != bq {
                strength += 1.0;
            } else if !bc {
                let vq = safe_normalize(-view_ray(texel_uv(q, size), u.inv_proj), vec3<f32>(0.0, 0.0, 1.0));
                let cos_max = max(max(cos_c, abs(dot(nq, vq))), min_cos);
                let threshold = max(u.outline_relative_threshold * zc * f32(w) / cos_max, 1e-30);
                // Tangent-plane test: a depth step is an edge only when each pixel's point lies off the other's
                // tangent plane, so a smooth plane draws no line at any angle (the widening above is capped).
                let pq = view_ray(texel_uv(q, size), u.inv_proj) * zq;
                let off_plane = max(abs(dot(pq - pc, nc)), abs(dot(pc - pq, nq)));
                let e_depth = soft_edge(abs(zq - zc) / threshold) * soft_edge(off_plane / plane_threshold);
                let e_normal = soft_edge((1.0 - dot(nc, nq)) * inv_normal_range);
                strength += max(e_depth, e_normal);
            }
        }
    }
    let coverage = clamp(strength / max(u.outline_full_coverage, 1e-3), 0.0, 1.0);
    return vec4<f32>(mix(colour.rgb, u.outline_color.rgb, coverage * u.outline_color.a), colour.a);
}
