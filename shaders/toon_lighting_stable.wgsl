// toon_lighting_stable.wgsl: toon_lighting.wgsl (the paper's lighting and floor(intensity * bands) / bands) with a
// band-edge guard: intensities within `toon_edge_snap` of a band (in band units) below an edge are snapped up to it,
//   level = floor(saturate(i) * toon_bands + toon_edge_snap) / toon_bands.
// Why: a uniformly lit surface whose intensity sits exactly on an edge (3/4 for n.l = 0.45 with the default ambients)
// gets last-bit noise from the interpolated normal and the view transform of the light, and floor() turns that noise
// into speckle of two bands (docs/hard-cases.md, scene toon_band_edge: ~50 % of the floor flips). The snap moves the
// edge by a tiny amount, so designed intensities (exact fractions) are stable; the paper's files keep plain floor().
// Default 1e-3 band = 2.5e-4 of intensity with 4 bands: 1000x the noise measured, invisible as a shift.
// Inputs and other uniforms as toon_lighting.wgsl.

#include "lighting.wgsl"

struct Params {
    inv_proj: mat4x4<f32>,
    resolution: vec2<f32>,
    light_direction_view: vec3<f32>,
    light_color: vec3<f32>,
    shininess: f32,
    specular_strength: f32,
    ambient1: f32,
    ambient2: f32,
    toon_bands: f32,
    toon_edge_snap: f32,
    background_color: vec4<f32>,
}

@group(0) @binding(0) var<uniform> u: Params;
@group(0) @binding(1) var view_depth: texture_2d<f32>;
@group(0) @binding(2) var normals: texture_2d<f32>;
@group(0) @binding(3) var albedo: texture_2d<f32>;
@group(0) @binding(4) var ao: texture_2d<f32>;

@fragment
fn fs_main(@builtin(position) frag: vec4<f32>) -> @location(0) vec4<f32> {
    let s = load_surface(view_depth, normals, albedo, frag.xy, u.resolution, u.inv_proj);
    if !s.geometry {
        return u.background_color;
    }
    let t = phong_terms(s, u.light_direction_view, u.shininess, u.specular_strength);
    let i = paper_intensity(t, load_ao(ao, frag.xy, u.resolution), u.ambient1, u.ambient2);
    let b = max(u.toon_bands, 1.0);
    let level = min(floor(i * b + max(u.toon_edge_snap, 0.0)), b) / b; // min: i = 1 stays the top level
    return vec4<f32>(s.albedo * level * u.light_color, 1.0);
}
