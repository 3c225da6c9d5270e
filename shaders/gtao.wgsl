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
}

@group(0) @binding(0) var<uniform> u: Params;
@group(0) @binding(1) var view_depth: texture_2d<f32>;
@group(0) @binding(2) var normals: texture_2d<f32>;

#include "gtao_body.wgsl"
#include "gtao_no_chain.wgsl"

@fragment
fn fs_main(@builtin(position) frag: vec4<f32>) -> @location(0) vec4<f32> {
    let ao = horizon_ao(frag.xy, 0.0);
    return vec4<f32>(ao, ao, ao, 1.0);
}
