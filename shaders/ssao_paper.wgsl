// ssao_paper.wgsl: screen-space ambient occlusion exactly as the paper describes it (Nottingham & Lajzer, "SSAO
// Implementation" slides).
// Inputs: `view_depth` (linear depth, 0 = background), `noise` (4x4 random unit vectors, tiled over the screen).
// Output: the AO target (1 = open, 0 = fully occluded), possibly at a different size than `view_depth`.
// Method: a fixed set of 8 points in a sphere of radius `ssao_radius` (view units) around the pixel's view position,
// each reflected around the pixel's random vector. A sample occludes when it lies behind the stored depth at its
// screen position (sample depth > stored + `ssao_bias`); how far behind is ignored (the paper's choice, no range
// check). Off-screen samples, samples behind the camera and samples over the background count as open. Counts
// under `ssao_threshold` are thrown out (ao = 1); the rest map quadratically:
//   t = (count - threshold + 1) / (samples - threshold + 1),  ao = 1 - ssao_strength * t^2.
// Constants: 8 samples and threshold 5 from the paper; radius 0.5, bias 0.01 and strength 1 are this project's
// defaults (the paper gives none). The kernel: the 8 corners of a cube, i.e. 8 well-spread directions, scaled to the
// distinct lengths 1/8 .. 8/8 in a permuted order so that length and direction are uncorrelated.

#include "common.wgsl"

struct Params {
    proj: mat4x4<f32>,
    inv_proj: mat4x4<f32>,
    resolution: vec2<f32>,
    ssao_radius: f32,
    ssao_bias: f32,
    ssao_samples: u32,
    ssao_threshold: u32,
    ssao_strength: f32,
}

@group(0) @binding(0) var<uniform> u: Params;
@group(0) @binding(1) var view_depth: texture_2d<f32>;
@group(0) @binding(2) var noise: texture_2d<f32>;

// Kernel point i (0..7): cube corner direction, length (1 + (5 i mod 8)) / 8 -> 1/8, 6/8, 3/8, 1, 5/8, 2/8, 7/8, 4/8.
fn kernel_point(i: u32) -> vec3<f32> {
    let corner = vec3<f32>(f32(i & 1u), f32((i >> 1u) & 1u), f32((i >> 2u) & 1u)) * 2.0 - 1.0;
    let len = f32(1u + (5u * i) % 8u) / 8.0;
    return corner * (len / sqrt(3.0));
}

@fragment
fn fs_main(@builtin(position) frag: vec4<f32>) -> @location(0) vec4<f32> {
    let size = textureDimensions(view_depth);
    let px = map_texel(frag.xy, u.resolution, size);
    let z = textureLoad(view_depth, px, 0).x;
    if z <= 0.0 {
        return vec4<f32>(1.0); // background: open
    }
    let p = view_position(texel_uv(px, size), z, u.inv_proj);
    let rnd = tiled_noise(noise, frag.xy);

    let n = min(u.ssao_samples, 8u);
    var count = 0u;
    for (var i = 0u; i < n; i++) {
        let s = p + reflect(kernel_point(i), rnd) * u.ssao_radius;
        let q = project_to_uv(s, u.proj);
        if !q.in_front || !uv_on_screen(q.uv) {
            continue; // off-screen / behind the camera: open
        }
        let stored = textureLoad(view_depth, uv_texel(q.uv, size), 0).x;
        if stored > 0.0 && -s.z > stored + u.ssao_bias {
            count++;
        }
    }

    if count < u.ssao_threshold {
        return vec4<f32>(1.0);
    }
    let t = f32(count - u.ssao_threshold + 1u) / f32(max(n - u.ssao_threshold + 1u, 1u));
    let ao = clamp(1.0 - u.ssao_strength * t * t, 0.0, 1.0);
    return vec4<f32>(ao, ao, ao, 1.0);
}
