// vbao.wgsl: ambient occlusion from a visibility bitmask per slice (after Therrien, Levesque & Gilet 2023, "Screen
// Space Indirect Lighting with Visibility Bitmask"), as a compute pass. It integrates the ray-traced reference's
// quantity (src/reference/, docs/speed-vs-error.md):
//
//     AO(p) = (1/pi) * integral over the hemisphere around n of V_R(p, w) * dot(n, w) dw,
//
// V_R = 0 where the ray from p along w hits geometry within R = vbao_radius (occlusion within R counts fully, none
// beyond it), so 1 on an open plane. The slices are gtao.wgsl's (its header derives them): slice k through v =
// normalize(-p) has the view direction d = (cos phi, sin phi, 0), angles theta in the slice measured from v towards
// +d (unit e = d_orth / |d_orth|, axis = normalize(cross(d_orth, v))), the normal projected onto the slice n_p at
// angle gamma, and the slice's cosine- and sin-weighted measure w(theta) = |sin theta| cos(theta - gamma) on the
// hemisphere [gamma - pi/2, gamma + pi/2]. Its antiderivative is
//
//     C(theta) = sign(theta) * (cos(gamma) + 2 theta sin(gamma) - cos(2 theta - gamma)) / 4
//
// (C' = w; gtao_body.wgsl's `arc` is sign(theta) C), so the open slice weighs |n_p| (C(gamma + pi/2) -
// C(gamma - pi/2)), exactly GTAO's.
//
// The bitmask: where GTAO keeps one horizon per side (everything below it solid: infinite thickness), this keeps
// `vbao_sectors` bits per slice, each an equal share of the slice's cosine weight: the bit of an angle theta is
// floor(N * u) with u = (C(theta) - C(edge0)) / (C(edge1) - C(edge0)), so bits are narrow in angle near the normal
// and wide near the tangent plane and towards v, and a slice's visibility is exactly its open weight times the
// fraction of bits left clear (the paper's sectors are uniform in angle and count alike: not the cosine-weighted
// integral the reference takes). A depth sample S is a surface seen from the camera; the solid behind it is the
// segment [S, S + t * normalize(S)] along the camera ray through S, t its thickness. That segment is clipped to the
// ball of radius R around p (only occluders within R count, as in the reference; a segment whose front is beyond R
// but whose back reaches into the ball counts for its part inside) and to the slice's hemisphere (n_p . x >= 0), and
// the bits between the angles of its two ends in the slice plane (their coordinates along v and e) are set, ends
// rounded to the nearest sector boundary, so the union of abutting segments is exact up to its outer ends.
//
// The thickness t is measured, not assumed, where it can be: `back_depth` holds the view depth of the nearest back
// face under each pixel (backface_depth.wgsl, a scene pass with `cull: Front`), and for a closed mesh that is where
// the camera ray through S leaves the object, so t = (back - z) |S| / z, exactly the object's extent along that ray
// (a table top 0.06 thick is 0.06 thick, a box standing on the floor reaches down to the floor). Where no back face
// lies behind S (an open surface: the floor, a single-sided wall, an open shell's rim) t = `vbao_thickness`: a sheet
// is thin. vbao_thickness is in view units (world units: the view is rigid), as the radius is, because how far a
// sheet extends behind what the camera sees is a property of the object, not of its distance from the camera (a
// thickness relative to depth would thicken a table leg as the camera backs off); it scales with the scene as the
// radius does (assets/hard-cases.ron lists both as lengths).
//
// A measured thickness is capped at `vbao_max_thickness` (view units; the files' 100 caps nothing at the scale of
// their scenes). The cap exists for one class: an open shell (single-sided sheets, hollow, open to the floor: a car
// body, shell_gap15) gives the nearest back face of its far wall, so the hollow between its walls counts as solid and
// the floor under it reads far too dark (docs/speed-vs-error.md). A cap fixes that class and breaks closed solids
// (a box on wheels, the fandisk): the two look the same in the depth and back-face buffers, so no file uses it.
//
// Thin solids sampled sparsely would leave gaps between their samples' segments (a 0.02 plate seen by 16 samples is
// 16 slivers), so consecutive samples of one march that lie on one surface are linked: when the chord between their
// front points lies within vbao_link_slope (a sine) of both their facet tangent planes, the bits of the hull of
// their two intervals are set, the solid between them. A depth step onto another object (the floor, then a leg)
// rises steeply out of both planes and is not bridged: that is what keeps the gap under a table open.
//
// As in gtao.wgsl: samples on each side at ((j + jitter) / steps)^vbao_step_power of the projected radius, read at
// the centre of the G-buffer texel they fall in; the pixel's own texel (and anything within 1e-4 |p|) is skipped; a
// sample whose front does not rise above p's tangent plane by vbao_min_elevation (a sine; the guard of gtao_toon.ron)
// is skipped (for a front-facing normal its whole segment lies deeper still); off-screen ends a side's march,
// background samples are open; a 4x4 Bayer pattern turns the slices and interleaved gradient noise jitters the
// steps, for a 4x4 denoise to average. The normal is the facet normal packed into `view_depth` by gbuffer_ao.wgsl
// (the reference's hemisphere: see docs/speed-vs-error.md), its angle gamma clamped to [-pi/2, pi/2] (a normal facing
// away from the camera, possible only for an interpolated normal, is taken as perpendicular to v). AO = the sum of
// the visible slice weights over the sum of the open ones (exactly 1 on an open surface at any slice count).
//
// A compute pass (one invocation per AO texel, 8x8 workgroups, dispatched per pixel of the AO target; on lavapipe it
// measured faster than the same body as a fragment pass), storing through `ao` (R32Float: R16Float is not a
// WebGPU storage format). The target may be smaller than the G-buffer: each texel reads the G-buffer texel under its
// centre (`map_texel`) and marches in full-resolution texels. Inputs: `view_depth` (Rgba32Float: linear view depth,
// octahedral facet normal, 1; all 0 on the background), `back_depth` (R32Float, 0 = no back face). Output: AO (1 =
// open) in every channel. Numbers that matter are the vbao_* uniforms (pipelines/vbao_half.ron has the measurements
// behind their defaults); the epsilons here are numerical guards.

#include "common.wgsl"
#include "octahedral.wgsl"

struct Params {
    proj: mat4x4<f32>,
    inv_proj: mat4x4<f32>,
    resolution: vec2<f32>,
    vbao_radius: f32,
    vbao_thickness: f32,
    vbao_slices: u32,
    vbao_steps: u32,
    vbao_sectors: u32,
    vbao_step_power: f32,
    vbao_min_elevation: f32,
    vbao_link_slope: f32,
    vbao_max_thickness: f32,
}

@group(0) @binding(0) var<uniform> u: Params;
@group(0) @binding(1) var view_depth: texture_2d<f32>;
@group(0) @binding(2) var back_depth: texture_2d<f32>;
@group(0) @binding(3) var ao: texture_storage_2d<r32float, write>;

#include "slice_pattern.wgsl"
const TAU: f32 = 6.28318530717959;

// What one slice needs to turn a point into its sector: the slice frame (v, e), the projected unit normal n_p, gamma
// and its sine and cosine, C at the lower edge and 1 / (C(edge1) - C(edge0)).
struct Slice {
    v: vec3<f32>,
    e: vec3<f32>,
    n_p: vec3<f32>,
    gamma: f32,
    sin_gamma: f32,
    cos_gamma: f32,
    c0: f32,
    inv_open: f32,
}

// atan(y / x) in (-pi, pi], as atan2, from a polynomial for atan on [0, 1] (Abramowitz & Stegun 4.4.49's form; error
// below 2e-5 rad, a thousandth of the narrowest of 32 sectors of a 4-slice pixel).
fn fast_atan2(y: f32, x: f32) -> f32 {
    let ax = abs(x);
    let ay = abs(y);
    let a = min(ax, ay) / max(max(ax, ay), 1e-30);
    let q = a * a;
    var r = a * (0.9998660 + q * (-0.3302995 + q * (0.1801410 + q * (-0.0851330 + q * 0.0208351))));
    r = select(r, HALF_PI - r, ay > ax);
    r = select(r, PI - r, x < 0.0);
    return select(r, -r, y < 0.0);
}

// C(theta) of the header for theta in [-pi, pi], given cos(2 theta) and sin(2 theta).
fn antiderivative(theta: f32, cos2: f32, sin2: f32, s: Slice) -> f32 {
    let a = (s.cos_gamma + 2.0 * theta * s.sin_gamma - (cos2 * s.cos_gamma + sin2 * s.sin_gamma)) * 0.25;
    return select(a, -a, theta < 0.0);
}

// The fraction u in [0, 1] of the slice's open weight below the direction of `x` (an offset from p), measured
// from the edge gamma - pi/2: the angle of x projected onto the slice plane (its coordinates along v and e, which
// are the projection's, as both are perpendicular to the slice's axis), taken within pi of gamma; 0 or 1 beyond the
// hemisphere's edges.
fn weight_fraction(x: vec3<f32>, s: Slice) -> f32 {
    let xv = dot(x, s.v);
    let xe = dot(x, s.e);
    var theta = fast_atan2(xe, xv);
    theta -= TAU * floor((theta - s.gamma + PI) / TAU); // within pi of gamma
    if theta <= s.gamma - HALF_PI {
        return 0.0;
    }
    if theta >= s.gamma + HALF_PI {
        return 1.0;
    }
    let r2 = max(xv * xv + xe * xe, 1e-30);
    let c = antiderivative(theta, (xv * xv - xe * xe) / r2, 2.0 * xv * xe / r2, s);
    return clamp((c - s.c0) * s.inv_open, 0.0, 1.0);
}

// The bits [round(lo * N), round(hi * N)) of an N-sector mask (N <= 32).
fn sector_bits(lo: f32, hi: f32, sectors: u32) -> u32 {
    let n = f32(sectors);
    let start = u32(clamp(round(lo * n), 0.0, n));
    let end = u32(clamp(round(hi * n), 0.0, n));
    if end <= start {
        return 0u;
    }
    let count = end - start;
    let ones = select((1u << count) - 1u, 0xffffffffu, count >= 32u);
    return ones << start;
}

// The view ray (depth 1) through the centre of G-buffer texel `qt`, from the pixel's own and its steps per texel:
// view_ray (common.wgsl) is affine in uv for every projection whose inverse maps screen points to a view z that does
// not depend on x and y (perspective and orthographic alike), so this is view_ray(texel_uv(qt)) up to rounding.
var<private> ray_centre: vec3<f32>;
var<private> ray_dx: vec3<f32>;
var<private> ray_dy: vec3<f32>;
var<private> centre_texel: vec2<f32>;

fn texel_ray(qt: vec2<i32>) -> vec3<f32> {
    let d = vec2<f32>(qt) - centre_texel;
    return ray_centre + ray_dx * d.x + ray_dy * d.y;
}

// The interval (lo, hi) of weight fractions that the solid behind the sample `front` (view position, offset `df`
// from p; `back`: the view depth of the nearest back face behind it, 0 for none) occludes, as in the header; lo >= hi
// when it occludes none. The caller has checked that the front rises above p's tangent plane.
fn sample_interval(front: vec3<f32>, df: vec3<f32>, back: f32, p: vec3<f32>, s: Slice) -> vec2<f32> {
    const NONE = vec2<f32>(1.0, 0.0);
    let z = -front.z;
    let front_len = length(front);
    // A measured thickness is capped at vbao_max_thickness: behind the near wall of an open shell the nearest back
    // face is its far wall, and the hollow between them is open (see the header).
    let measured = min((back - z) * front_len / max(z, 1e-30), max(u.vbao_max_thickness, 0.0));
    let to_back = select(u.vbao_thickness, measured, back > z);
    let seg = front * (max(to_back, 1e-6 * length(p)) / max(front_len, 1e-30));
    // front + l * seg within the ball: |df + l seg|^2 <= R^2, a quadratic in l.
    let radius = max(u.vbao_radius, 0.0);
    let b = dot(df, seg);
    let a = dot(seg, seg);
    let disc = b * b - a * (dot(df, df) - radius * radius);
    if disc < 0.0 {
        return NONE;
    }
    let root = sqrt(disc);
    var lo = max((-b - root) / a, 0.0);
    var hi = min((-b + root) / a, 1.0);
    // ... and above the slice's hemisphere edge: n_p . (df + l seg) >= 0 (the 3D tangent-plane test does not make
    // n_p . df positive).
    let h0 = dot(s.n_p, df);
    let h1 = dot(s.n_p, seg);
    if abs(h1) > 1e-30 {
        let cross_at = -h0 / h1;
        if h1 > 0.0 {
            lo = max(lo, cross_at);
        } else {
            hi = min(hi, cross_at);
        }
    } else if h0 < 0.0 {
        return NONE;
    }
    if hi <= lo {
        return NONE;
    }
    let ua = weight_fraction(df + seg * lo, s);
    let ub = weight_fraction(df + seg * hi, s);
    return vec2<f32>(min(ua, ub), max(ua, ub));
}

// Whether two consecutive samples of a march lie on one surface, so that the solid between them is solid too: the
// chord between their front points lies within vbao_link_slope (a sine) of both their tangent planes. A depth
// step onto another object (the floor, then a leg) rises steeply out of both; the same texel read twice links.
fn linked(a: vec3<f32>, na: vec3<f32>, b: vec3<f32>, nb: vec3<f32>) -> bool {
    let chord = b - a;
    let limit = u.vbao_link_slope * length(chord);
    return abs(dot(chord, na)) <= limit && abs(dot(chord, nb)) <= limit;
}

// The sectors one side of a slice occludes: `step` is the screen direction in pixels per unit of t. A sample linked
// to the one before it (`linked`) occludes the hull of both intervals: the solid between two samples of one surface.
// The pixel's own texel (and anything within 1e-4 |p|) and samples that do not rise above p's tangent plane by
// vbao_min_elevation (a sine) occlude nothing.
// One march state: the last sample's interval and, when it hit, its position and normal (for linking).
struct March {
    prev: vec2<f32>,
    prev_front: vec3<f32>,
    prev_n: vec3<f32>,
    live: bool,
}

// The sample at offset `t` of the march from `frag` along `step`; ORs its sectors into `mask`.
fn march_step(
    m: ptr<function, March>,
    mask: ptr<function, u32>,
    frag: vec2<f32>,
    step: vec2<f32>,
    t: f32,
    p: vec3<f32>,
    n: vec3<f32>,
    s: Slice,
    sectors: u32,
) {
    let size = textureDimensions(view_depth);
    let q = frag + step * t;
    if any(q < vec2<f32>(0.0)) || any(q >= vec2<f32>(size)) {
        (*m).live = false;
        return;
    }
    let qt = vec2<i32>(floor(q));
    let g = textureLoad(view_depth, qt, 0);
    let front = texel_ray(qt) * g.x;
    let df = front - p;
    let dist2 = dot(df, df);
    var here = vec2<f32>(1.0, 0.0);
    if g.x > 0.0 && dist2 > 1e-8 * dot(p, p) && dot(df, n) > u.vbao_min_elevation * sqrt(dist2) {
        here = sample_interval(front, df, textureLoad(back_depth, qt, 0).x, p, s);
    }
    if here.x < here.y {
        let ns = oct_decode(g.yz);
        var span = here;
        if (*m).prev.x < (*m).prev.y && linked((*m).prev_front, (*m).prev_n, front, ns) {
            span = vec2<f32>(min(here.x, (*m).prev.x), max(here.y, (*m).prev.y));
        }
        *mask |= sector_bits(span.x, span.y, sectors);
        (*m).prev_front = front;
        (*m).prev_n = ns;
    }
    (*m).prev = here;
}

// Both halves of a slice in one loop: the step offsets (and their pow) are shared, and a side that leaves the
// screen stops while the other goes on.
fn march_both(
    frag: vec2<f32>,
    step: vec2<f32>,
    p: vec3<f32>,
    n: vec3<f32>,
    s: Slice,
    jitter: f32,
    sectors: u32,
) -> u32 {
    let steps = clamp(u.vbao_steps, 1u, 64u);
    var mask = 0u;
    var a = March(vec2<f32>(1.0, 0.0), vec3<f32>(0.0), vec3<f32>(0.0), true);
    var b = a;
    for (var j = 0u; j < steps; j++) {
        if !a.live && !b.live {
            break;
        }
        let t = pow((f32(j) + jitter) / f32(steps), max(u.vbao_step_power, 1.0));
        if a.live {
            march_step(&a, &mask, frag, step, t, p, n, s, sectors);
        }
        if b.live {
            march_step(&b, &mask, frag, -step, t, p, n, s, sectors);
        }
    }
    return mask;
}

fn slice_visibility(frag: vec2<f32>, screen: vec2<f32>, d: vec3<f32>, p: vec3<f32>, n: vec3<f32>, jitter: f32, sectors: u32) -> vec2<f32> {
    let v = safe_normalize(-p, vec3<f32>(0.0, 0.0, 1.0));
    let d_orth = d - v * dot(d, v);
    let e = safe_normalize(d_orth, vec3<f32>(1.0, 0.0, 0.0));
    let axis = safe_normalize(cross(d_orth, v), vec3<f32>(0.0, 1.0, 0.0));
    let n_p = n - axis * dot(n, axis);
    let n_len = length(n_p);
    if n_len < 1e-6 {
        return vec2<f32>(0.0); // the normal is perpendicular to the slice: no cosine weight here
    }
    let cos_gamma = max(dot(n_p, v) / n_len, 0.0); // gamma within [-pi/2, pi/2] (header)
    let gamma = select(-1.0, 1.0, dot(e, n_p) >= 0.0) * acos(min(cos_gamma, 1.0));
    var s = Slice(v, e, n_p / n_len, gamma, sin(gamma), cos_gamma, 0.0, 0.0);
    // cos(2 theta) = -cos(2 gamma), sin(2 theta) = -sin(2 gamma) at both edges theta = gamma -+ pi/2.
    let cos2 = -(cos_gamma * cos_gamma - s.sin_gamma * s.sin_gamma);
    let sin2 = -2.0 * s.sin_gamma * cos_gamma;
    s.c0 = antiderivative(gamma - HALF_PI, cos2, sin2, s);
    let open = antiderivative(gamma + HALF_PI, cos2, sin2, s) - s.c0;
    if open <= 1e-30 {
        return vec2<f32>(0.0);
    }
    s.inv_open = 1.0 / open;
    let mask = march_both(frag, screen, p, n, s, jitter, sectors);
    let visible = 1.0 - f32(countOneBits(mask)) / f32(sectors);
    return n_len * open * vec2<f32>(visible, 1.0);
}

// The AO of the target pixel whose centre is `frag` (background: 1).
fn bitmask_ao(frag: vec2<f32>) -> f32 {
    let size = textureDimensions(view_depth);
    let px = map_texel(frag, u.resolution, size);
    let g = textureLoad(view_depth, px, 0);
    let z = g.x;
    if z <= 0.0 {
        return 1.0; // background: open
    }
    ray_centre = view_ray(texel_uv(px, size), u.inv_proj);
    ray_dx = view_ray(texel_uv(px + vec2<i32>(1, 0), size), u.inv_proj) - ray_centre;
    ray_dy = view_ray(texel_uv(px + vec2<i32>(0, 1), size), u.inv_proj) - ray_centre;
    centre_texel = vec2<f32>(px);
    let p = ray_centre * z;
    let n = oct_decode(g.yz);
    // The radius R at depth z spans R * proj[1][1] / z in NDC, half of that in uv, times the height in texels.
    let screen_radius = max(u.vbao_radius, 0.0) * u.proj[1][1] * 0.5 * f32(size.y) / z;
    let centre = vec2<f32>(px) + 0.5;
    // The pattern of the target's own pixel (at half resolution the G-buffer texels it reads are all odd).
    let target_px = vec2<u32>(max(frag, vec2<f32>(0.0)));
    let rotation = bayer4(target_px);
    let jitter = gradient_noise(vec2<f32>(target_px));
    let slices = clamp(u.vbao_slices, 1u, 32u);
    let sectors = clamp(u.vbao_sectors, 1u, 32u);
    var sum = vec2<f32>(0.0);
    for (var k = 0u; k < slices; k++) {
        let phi = (f32(k) + rotation) * PI / f32(slices);
        let d = vec3<f32>(cos(phi), sin(phi), 0.0);
        let screen = vec2<f32>(d.x, -d.y) * screen_radius;
        sum += slice_visibility(centre, screen, d, p, n, jitter, sectors);
    }
    return clamp(sum.x / max(sum.y, 1e-30), 0.0, 1.0);
}

@compute @workgroup_size(8, 8, 1)
fn cs_main(@builtin(global_invocation_id) id: vec3<u32>) {
    let size = textureDimensions(ao);
    if id.x >= size.x || id.y >= size.y {
        return;
    }
    let a = bitmask_ao(vec2<f32>(id.xy) + 0.5);
    textureStore(ao, vec2<i32>(id.xy), vec4<f32>(a, a, a, 1.0));
}
