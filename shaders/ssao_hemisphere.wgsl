// ssao_hemisphere.wgsl: improved SSAO (the paper's future work: no self-occlusion, occluder distance accounted for),
// in the style of Crytek / LearnOpenGL's normal-oriented hemisphere SSAO.
// Inputs: `view_depth` (0 = background), `normals` (view space), `noise` (4x4 random unit vectors, tiled).
// Output: the AO target, ao = 1 - ssao_strength * occluded / samples (1 = open). The paper's threshold-and-square
// remap is NOT used: with samples only in the hemisphere above the surface an open plane already reads 1, so the
// plain fraction is the estimate (cosine-weighted, as the ground-truth AO integral).
// Kernel: `ssao_samples` points (uniform loop count, 1..64) generated in the shader: cosine-weighted directions from a
// Hammersley-style sequence (elevation = radical inverse of i, azimuth = i * golden angle), lengths
// mix(0.1, 1, ((i + 0.5) / N)^2) * ssao_radius (more samples near the centre, as LearnOpenGL). The hemisphere is
// oriented on the normal with a tangent frame rotated by the per-pixel random vector (Gram-Schmidt), so every sample
// has dot(s, n) >= 0 by construction (what flipping samples with dot(s, n) < 0 achieves, but keeping the cosine
// distribution). A sample occludes when the stored depth at its screen position lies in front of it by more than
// the bias ssao_bias_relative * z (bias scaled with depth); the occluder's weight is the smooth range check
// smoothstep(0, 1, radius / |z - stored|) (LearnOpenGL), so occluders much further than the radius in z do not count,
// and the stored point must lie above the pixel's tangent plane by more than the bias (tangent-plane test: an open
// plane reads 1 at any angle, distance and resolution; docs/hard-cases.md).
// Off-screen samples, samples behind the camera and samples over the background count as open. Defaults: 16 samples,
// radius 0.5 as the paper pipeline, relative bias 0.002: it covers half a texel's depth change on a slope,
// 0.5 * z * 1.45e-3 rad/px * tan(theta) at 60 degrees FOV and 720 px, up to theta ~ 70 degrees.

#include "common.wgsl"

struct Params {
    proj: mat4x4<f32>,
    inv_proj: mat4x4<f32>,
    resolution: vec2<f32>,
    ssao_radius: f32,
    ssao_bias_relative: f32,
    ssao_samples: u32,
    ssao_strength: f32,
}

@group(0) @binding(0) var<uniform> u: Params;
@group(0) @binding(1) var view_depth: texture_2d<f32>;
@group(0) @binding(2) var normals: texture_2d<f32>;
@group(0) @binding(3) var noise: texture_2d<f32>;

const GOLDEN_ANGLE: f32 = 2.39996323; // pi * (3 - sqrt(5))

fn radical_inverse(i: u32) -> f32 {
    return f32(reverseBits(i)) * 2.3283064365386963e-10; // / 2^32
}

// Kernel point i of n in the +z hemisphere (tangent space), length <= 1.
fn kernel_point(i: u32, n: u32) -> vec3<f32> {
    let e = radical_inverse(i);
    let r = sqrt(e);                 // cosine-weighted: sin(theta) = sqrt(e)
    let h = sqrt(max(1.0 - e, 0.0)); // cos(theta)
    let phi = f32(i) * GOLDEN_ANGLE;
    let t = (f32(i) + 0.5) / f32(n);
    return vec3<f32>(r * cos(phi), r * sin(phi), h) * mix(0.1, 1.0, t * t);
}

@fragment
fn fs_main(@builtin(position) frag: vec4<f32>) -> @location(0) vec4<f32> {
    let size = textureDimensions(view_depth);
    let px = map_texel(frag.xy, u.resolution, size);
    let z = textureLoad(view_depth, px, 0).x;
    let nrm = textureLoad(normals, map_texel(frag.xy, u.resolution, textureDimensions(normals)), 0);
    if z <= 0.0 || nrm.w < 0.5 {
        return vec4<f32>(1.0); // background: open
    }
    let p = view_position(texel_uv(px, size), z, u.inv_proj);
    let n = safe_normalize(nrm.xyz, vec3<f32>(0.0, 0.0, 1.0));

    // Tangent frame around n, rotated by the random vector; fall back to a fixed axis when rnd is parallel to n.
    let rnd = tiled_noise(noise, frag.xy);
    let alt = select(vec3<f32>(1.0, 0.0, 0.0), vec3<f32>(0.0, 1.0, 0.0), abs(n.x) > 0.9);
    let fallback = safe_normalize(alt - n * dot(alt, n), vec3<f32>(1.0, 0.0, 0.0));
    let tangent = safe_normalize(rnd - n * dot(rnd, n), fallback);
    let tbn = mat3x3<f32>(tangent, cross(n, tangent), n);

    let count = clamp(u.ssao_samples, 1u, 64u);
    let radius = max(u.ssao_radius, 1e-30); // guards only: an absolute floor would break tiny scenes
    let bias = u.ssao_bias_relative * z;
    var occlusion = 0.0;
    for (var i = 0u; i < count; i++) {
        let s = p + tbn * kernel_point(i, count) * radius;
        let q = project_to_uv(s, u.proj);
        if !q.in_front || !uv_on_screen(q.uv) {
            continue;
        }
        let qt = uv_texel(q.uv, size);
        let stored = textureLoad(view_depth, qt, 0).x;
        if stored > 0.0 && stored < -s.z - bias {
            // Tangent-plane test: the occluder must rise above p's tangent plane by more than the bias. On a flat
            // surface the stored point under a sample lies in that plane whatever the angle and the pixel size, so
            // an open plane never self-occludes (depth alone does at grazing angles and low resolutions).
            let pq = view_position(texel_uv(qt, size), stored, u.inv_proj);
            if dot(pq - p, n) > bias {
                occlusion += smoothstep(0.0, 1.0, radius / max(abs(z - stored), 1e-30));
            }
        }
    }
    let ao = clamp(1.0 - u.ssao_strength * occlusion / f32(count), 0.0, 1.0);
    return vec4<f32>(ao, ao, ao, 1.0);
}
