// gtao.wgsl: horizon-based ambient occlusion (ground-truth AO, after Jimenez et al. 2016, "Practical Realtime
// Strategies for Accurate Indirect Occlusion", and the structure of Intel's XeGTAO), integrating the same quantity as
// the ray-traced reference (src/reference/, docs/speed-vs-error.md):
//
//     AO(p) = (1/pi) * integral over the hemisphere around n of V_R(p, w) * dot(n, w) dw
//
// with V_R(p, w) = 0 when the ray from p along w hits geometry within distance R = gtao_radius, 1 otherwise: cosine
// weighted, no falloff, 1 on an open plane.
//
// Conventions (derived here, and next to the reference's in docs/speed-vs-error.md): view space is right-handed, the
// camera looks down -Z, v = normalize(-p) points from p to the camera. The hemisphere is cut into `gtao_slices`
// planes that contain v; slice k has the screen direction phi_k = (k + jitter) * pi / slices, which is the
// view-space direction d = (cos phi, sin phi, 0) (screen y points down, view y up: the screen step is
// (cos phi, -sin phi)). In a slice, angles theta are measured from v, positive towards +d. The normal projected onto
// the slice plane, n_p, has length |n_p| and angle gamma = sign(dot(n_p, d_orth)) * acos(dot(n_p, v) / |n_p|), where
// d_orth = d - dot(d, v) v. The visible arc is [h0, h1]: h1 = acos(the highest cos(theta) of a sample within R on the
// +d side), h0 = -acos(the same on the -d side), each clamped to the hemisphere [gamma - pi/2, gamma + pi/2] (which is
// also where a side with no occluder ends). The slice's cosine- and sin(theta)-weighted visible integral is
//
//     a(h0, h1) = |n_p| * sum over h in {h0, h1} of (cos(gamma) + 2 h sin(gamma) - cos(2 h - gamma)) / 4
//
// and AO is its mean over the slices (1 for any normal when nothing occludes, in the limit of many slices: checked
// numerically for arbitrary normals before this shader was written). With a few slices the shader divides the sum
// of the visible integrals by the sum of the open ones over the same slices, which is exactly 1 on an open surface
// and tends to the same value. This is exact for a height field: the one assumption (stated, as XeGTAO
// states its thickness heuristic) is that everything behind a visible sample within R is solid (infinite
// thickness), so thin objects occlude more than the reference says behind them, and occluders that the depth buffer
// does not see (hidden, or off screen) do not occlude at all. Samples beyond R do not raise the horizon (a hard
// cut, where XeGTAO fades them out: the reference has no falloff).
//
// Sampling: on each side `gtao_steps` samples at screen distances ((j + jitter) / steps)^gtao_step_power times the
// projected radius (R * proj[1][1] * height / (2 z) pixels), more of them near the pixel where occluders matter
// most for the cosine weight. The slice rotation and the step jitter come from a 4x4 pattern (slices) and
// interleaved gradient noise (steps) of the target pixel, so a 4x4 spatial denoise afterwards averages every
// rotation. The target may be smaller than the G-buffer (pipelines/gtao_half.ron): each target pixel then reads
// the G-buffer texel under its centre (`map_texel`), and marches in that texel's full-resolution coordinates.
// Off-screen samples end a side's march; background samples are open. Inputs: `view_depth` (0 = background),
// `normals` (view space, w = 1 on geometry). Output: the AO target (1 = open), written to all channels.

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
    frame: u32,
    gtao_frame_rotation: f32,
}

@group(0) @binding(0) var<uniform> u: Params;
@group(0) @binding(1) var view_depth: texture_2d<f32>;
@group(0) @binding(2) var normals: texture_2d<f32>;

const PI: f32 = 3.14159265358979;
const HALF_PI: f32 = 1.57079632679490;
const GOLDEN: f32 = 0.61803398874989; // (sqrt(5) - 1) / 2: the most evenly spread sequence fract(k * GOLDEN)

// A 4x4 ordered (Bayer) pattern in [0, 1): the slice rotation of a pixel, so every 4x4 block covers 16 rotations.
fn bayer4(p: vec2<u32>) -> f32 {
    let m = array<f32, 16>(0.0, 8.0, 2.0, 10.0, 12.0, 4.0, 14.0, 6.0, 3.0, 11.0, 1.0, 9.0, 15.0, 7.0, 13.0, 5.0);
    return (m[(p.y % 4u) * 4u + (p.x % 4u)] + 0.5) / 16.0;
}

// Interleaved gradient noise (Jimenez 2014) in [0, 1): the step jitter.
fn gradient_noise(p: vec2<f32>) -> f32 {
    return fract(52.9829189 * fract(dot(p, vec2<f32>(0.06711056, 0.00583715))));
}

// The highest cos(theta) (theta from v) of a sample within the radius on one side of a slice, above `low` (the
// hemisphere's edge on that side); -2 when no sample rises above the edge, so the caller uses the edge angle itself
// (acos(cos(x)) is not exactly x in f32, and an open surface must read exactly 1). `step` is the screen direction in pixels per unit of t. A sample is
// read at the centre of the texel it falls in, up to half a texel off the slice plane, so its offset is projected
// onto the slice plane (the component along `axis` removed) before its angle is taken: otherwise a point of an open
// plane seen at a grazing angle, sideways of the slice, reads as rising above the plane's edge and occludes it.
// The projection itself can lift a point of p's own tangent plane a little (when n is not in the slice plane), and
// the normal is stored at 16-bit precision, so only samples that rise above p's tangent plane by more than
// `gtao_min_elevation` (the sine of the elevation angle) count: nothing below the tangent plane can occlude the
// hemisphere, in the reference either.
fn march(frag: vec2<f32>, step: vec2<f32>, p: vec3<f32>, n: vec3<f32>, v: vec3<f32>, axis: vec3<f32>, low: f32, jitter: f32) -> f32 {
    let size = textureDimensions(view_depth);
    let steps = clamp(u.gtao_steps, 1u, 64u);
    let radius = max(u.gtao_radius, 1e-30);
    let min_dist = 1e-4 * length(p); // the pixel itself (and rounding): relative, so every scene scale behaves alike
    var best = -2.0;
    for (var j = 0u; j < steps; j++) {
        let t = pow((f32(j) + jitter) / f32(steps), max(u.gtao_step_power, 1.0));
        let q = frag + step * t;
        if any(q < vec2<f32>(0.0)) || any(q >= vec2<f32>(size)) {
            break;
        }
        let qt = vec2<i32>(floor(q));
        let z = textureLoad(view_depth, qt, 0).x;
        if z <= 0.0 {
            continue; // background: open
        }
        let delta = view_position(texel_uv(qt, size), z, u.inv_proj) - p;
        let dist = length(delta);
        let in_slice = delta - axis * dot(delta, axis);
        let len = length(in_slice);
        if len > min_dist && dist < radius && dot(delta, n) > u.gtao_min_elevation * dist {
            let c = dot(in_slice, v) / len;
            if c > low {
                best = max(best, c);
            }
        }
    }
    return best;
}

// The slice integral of the cosine- and sin-weighted arc from h to gamma (one side), as in the header.
fn arc(h: f32, gamma: f32, cos_gamma: f32) -> f32 {
    return (cos_gamma + 2.0 * h * sin(gamma) - cos(2.0 * h - gamma)) * 0.25;
}

// One slice (direction `d` in view space, `screen` on screen): (visible integral, the same with nothing occluding).
fn slice_visibility(frag: vec2<f32>, screen: vec2<f32>, d: vec3<f32>, p: vec3<f32>, n: vec3<f32>, jitter: f32) -> vec2<f32> {
    let v = safe_normalize(-p, vec3<f32>(0.0, 0.0, 1.0));
    let d_orth = d - v * dot(d, v);
    let axis = safe_normalize(cross(d_orth, v), vec3<f32>(0.0, 1.0, 0.0));
    let n_p = n - axis * dot(n, axis);
    let n_len = length(n_p);
    if n_len < 1e-6 {
        return vec2<f32>(0.0); // the normal is perpendicular to the slice: this slice carries no cosine weight
    }
    let cos_gamma = clamp(dot(n_p, v) / n_len, -1.0, 1.0);
    let gamma = select(-1.0, 1.0, dot(d_orth, n_p) >= 0.0) * acos(cos_gamma);
    let plus = march(frag, screen, p, n, v, axis, cos(gamma + HALF_PI), jitter);
    let minus = march(frag, -screen, p, n, v, axis, cos(gamma - HALF_PI), jitter);
    let edge1 = gamma + HALF_PI;
    let edge0 = gamma - HALF_PI;
    let h1 = select(edge1, gamma + clamp(acos(clamp(plus, -1.0, 1.0)) - gamma, -HALF_PI, HALF_PI), plus > -1.5);
    let h0 = select(edge0, gamma + clamp(-acos(clamp(minus, -1.0, 1.0)) - gamma, -HALF_PI, HALF_PI), minus > -1.5);
    let visible = arc(h0, gamma, cos_gamma) + arc(h1, gamma, cos_gamma);
    let open = arc(edge0, gamma, cos_gamma) + arc(edge1, gamma, cos_gamma);
    return n_len * vec2<f32>(visible, open);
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
    // The radius R at depth z spans R * proj[1][1] / z in NDC, half of that in uv, times the height in texels.
    let screen_radius = max(u.gtao_radius, 0.0) * u.proj[1][1] * 0.5 * f32(size.y) / z;
    let centre = vec2<f32>(px) + 0.5;
    // The pattern of the target's own pixel, not of the G-buffer texel it reads: at half resolution every target
    // pixel reads an odd texel (2i + 1), whose 4x4 pattern would take only 4 of the 16 rotations.
    let target_px = vec2<u32>(max(frag.xy, vec2<f32>(0.0)));
    // Temporal variant (gtao_frame_rotation > 0): frame k adds fract(k * GOLDEN) / 16 of a turn of pi to every
    // slice (within one step of the 4x4 pattern, so the 16 * frames rotations stay evenly spread) and fract(k * GOLDEN)
    // to the step jitter; 0 gives the same AO on every frame.
    let shift = u.gtao_frame_rotation * fract(f32(u.frame % 4096u) * GOLDEN);
    let rotation = fract(bayer4(target_px) + shift / 16.0);
    let jitter = fract(gradient_noise(vec2<f32>(target_px)) + shift);
    let slices = clamp(u.gtao_slices, 1u, 32u);
    var sum = vec2<f32>(0.0);
    for (var k = 0u; k < slices; k++) {
        let phi = (f32(k) + rotation) * PI / f32(slices);
        let d = vec3<f32>(cos(phi), sin(phi), 0.0);
        let screen = vec2<f32>(d.x, -d.y) * screen_radius;
        sum += slice_visibility(centre, screen, d, p, n, jitter);
    }
    // Visible over open, on the same slices: exactly 1 with nothing occluding at any slice count (the plain mean
    // of the visible integrals is 1 only in the limit of many slices, and a tilted plane seen through 4 slices
    // would read 0.97 or 1.03 by rotation), and the same integral in the limit (the open sum tends to 1).
    let ao = clamp(sum.x / max(sum.y, 1e-30), 0.0, 1.0);
    return vec4<f32>(ao, ao, ao, 1.0);
}
