// gtao_body.wgsl: the horizon-based AO of gtao.wgsl (whose header derives it) as an include-only function,
// `horizon_ao(frag, shift)`, shared by gtao.wgsl, gtao_prefiltered.wgsl and gtao_temporal.wgsl. The includer
// declares `u` (with proj, inv_proj, resolution and the gtao_* members of gtao.wgsl's Params), `view_depth` and
// `normals`, includes common.wgsl first, and defines `chain_candidate(q, offset, p, n, v, axis, side, low) -> f32`:
// what a far sample adds from a depth prefilter chain (gtao_chain.wgsl, with its texture and uniforms;
// gtao_prefiltered.wgsl), or -2 where there is none (gtao_no_chain.wgsl: gtao.wgsl, gtao_temporal.wgsl).

#include "slice_pattern.wgsl"

// The cos(theta) of the surface point at G-buffer texel `qt` and view depth `z` if it counts for the horizon (see
// `march`), else -2. `carried`: a point from the prefilter chain, tested against `side` and `max_slant` (its
// distance from the slice plane over its distance within it) and taken at its 3D angle.
fn candidate(qt: vec2<i32>, z: f32, carried: bool, max_slant: f32, p: vec3<f32>, n: vec3<f32>, v: vec3<f32>, axis: vec3<f32>, side: vec3<f32>, low: f32) -> f32 {
    if z <= 0.0 {
        return -2.0; // background: open
    }
    let radius = max(u.gtao_radius, 1e-30);
    let min_dist = 1e-4 * length(p); // the pixel itself (and rounding): relative, so every scene scale behaves alike
    let delta = view_position(texel_uv(qt, textureDimensions(view_depth)), z, u.inv_proj) - p;
    let dist = length(delta);
    let in_slice = delta - axis * dot(delta, axis);
    let len = length(in_slice);
    let on_side = !carried || (dot(in_slice, side) > 0.0 && abs(dot(delta, axis)) <= max_slant * len);
    if on_side && len > min_dist && dist < radius && dot(delta, n) > u.gtao_min_elevation * dist {
        // A G-buffer sample's angle in the slice plane; a carried point's in 3D, never above it.
        let c = dot(in_slice, v) / select(len, dist, carried);
        if c > low {
            return c;
        }
    }
    return -2.0;
}

// The highest cos(theta) (theta from v) of a sample within the radius on one side of a slice, above `low` (the
// hemisphere's edge on that side); -2 when no sample rises above the edge, so the caller uses the edge angle itself
// (acos(cos(x)) is not exactly x in f32, and an open surface must read exactly 1). `step` is the screen direction in
// pixels per unit of t, `side` the view-space direction of that side in the slice plane (+-d_orth). A sample is
// read at the centre of the texel it falls in, up to half a texel off the slice plane, so its offset is projected
// onto the slice plane (the component along `axis` removed) before its angle is taken: otherwise a point of an open
// plane seen at a grazing angle, sideways of the slice, reads as rising above the plane's edge and occludes it.
// The projection itself can lift a point of p's own tangent plane a little (when n is not in the slice plane), and
// the normal is stored at 16-bit precision, so only samples that rise above p's tangent plane by more than
// `gtao_min_elevation` (the sine of the elevation angle) count: nothing below the tangent plane can occlude the
// hemisphere, in the reference either.
// A far sample also reads the prefilter chain where there is one (`chain_candidate`, gtao_chain.wgsl and
// gtao_prefiltered.wgsl's header): the nearest surface point of
// the chain texel under it, tested by `candidate` as a G-buffer sample is, plus two tests of its own: a carried
// point lies up to a footprint from the march's path, so one on the far side of p's view ray (dot with `side` <= 0)
// belongs to the other side's horizon, and one further from the slice plane than gtao_mip_max_slant times its
// distance within it would, projected, rise steeply in a direction it is not in; both are skipped.
fn march(frag: vec2<f32>, step: vec2<f32>, p: vec3<f32>, n: vec3<f32>, v: vec3<f32>, axis: vec3<f32>, side: vec3<f32>, low: f32, jitter: f32) -> f32 {
    let size = textureDimensions(view_depth);
    let steps = clamp(u.gtao_steps, 1u, 64u);
    var best = -2.0;
    for (var j = 0u; j < steps; j++) {
        let t = pow((f32(j) + jitter) / f32(steps), max(u.gtao_step_power, 1.0));
        let q = frag + step * t;
        if any(q < vec2<f32>(0.0)) || any(q >= vec2<f32>(size)) {
            break;
        }
        let qt = vec2<i32>(floor(q));
        best = max(best, candidate(qt, textureLoad(view_depth, qt, 0).x, false, 0.0, p, n, v, axis, side, low));
        best = max(best, chain_candidate(q, length(step) * t, p, n, v, axis, side, low));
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
    let plus = march(frag, screen, p, n, v, axis, d_orth, cos(gamma + HALF_PI), jitter);
    let minus = march(frag, -screen, p, n, v, axis, -d_orth, cos(gamma - HALF_PI), jitter);
    let edge1 = gamma + HALF_PI;
    let edge0 = gamma - HALF_PI;
    let h1 = select(edge1, gamma + clamp(acos(clamp(plus, -1.0, 1.0)) - gamma, -HALF_PI, HALF_PI), plus > -1.5);
    let h0 = select(edge0, gamma + clamp(-acos(clamp(minus, -1.0, 1.0)) - gamma, -HALF_PI, HALF_PI), minus > -1.5);
    let visible = arc(h0, gamma, cos_gamma) + arc(h1, gamma, cos_gamma);
    let open = arc(edge0, gamma, cos_gamma) + arc(edge1, gamma, cos_gamma);
    return n_len * vec2<f32>(visible, open);
}

// The AO of the target pixel whose centre is `frag` (background: 1), with every slice turned by shift / 16 of pi and
// the step jitter shifted by `shift` (0 for gtao.wgsl; gtao_temporal.wgsl turns it per frame).
fn horizon_ao(frag: vec2<f32>, shift: f32) -> f32 {
    let size = textureDimensions(view_depth);
    let px = map_texel(frag, u.resolution, size);
    let z = textureLoad(view_depth, px, 0).x;
    let nrm = textureLoad(normals, map_texel(frag, u.resolution, textureDimensions(normals)), 0);
    if z <= 0.0 || nrm.w < 0.5 {
        return 1.0; // background: open
    }
    let p = view_position(texel_uv(px, size), z, u.inv_proj);
    let n = safe_normalize(nrm.xyz, vec3<f32>(0.0, 0.0, 1.0));
    // The radius R at depth z spans R * proj[1][1] / z in NDC, half of that in uv, times the height in texels.
    let screen_radius = max(u.gtao_radius, 0.0) * u.proj[1][1] * 0.5 * f32(size.y) / z;
    let centre = vec2<f32>(px) + 0.5;
    // The pattern of the target's own pixel, not of the G-buffer texel it reads: at half resolution every target
    // pixel reads an odd texel (2i + 1), whose 4x4 pattern would take only 4 of the 16 rotations.
    let target_px = vec2<u32>(max(frag, vec2<f32>(0.0)));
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
    return clamp(sum.x / max(sum.y, 1e-30), 0.0, 1.0);
}
