// phong_ao.wgsl: "Phong and AO" panel of the paper's figure: the paper's lighting with the blurred AO, no quantising:
//   colour = albedo * saturate(ao * (diffuse + ambient1) + specular + ambient2) * light_color.
// Inputs: `view_depth`, `normals`, `albedo`, `ao`; uniforms shininess, specular_strength, ambient1, ambient2,
// background_color (see lighting.wgsl). Output: colour target.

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
    return vec4<f32>(s.albedo * i * u.light_color, 1.0);
}
