// phong.wgsl: "Phong only" panel of the paper's figure: the paper's lighting with ssao = 1, no quantising:
//   colour = albedo * saturate(diffuse + ambient1 + specular + ambient2) * light_color.
// Inputs: `view_depth`, `normals`, `albedo`; uniforms shininess, specular_strength, ambient1, ambient2,
// background_color (see lighting.wgsl for the terms and where the defaults come from). Output: colour target.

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

@fragment
fn fs_main(@builtin(position) frag: vec4<f32>) -> @location(0) vec4<f32> {
    let s = load_surface(view_depth, normals, albedo, frag.xy, u.resolution, u.inv_proj);
    if !s.geometry {
        return u.background_color;
    }
    let t = phong_terms(s, u.light_direction_view, u.shininess, u.specular_strength);
    let i = paper_intensity(t, 1.0, u.ambient1, u.ambient2);
    return vec4<f32>(s.albedo * i * u.light_color, 1.0);
}
