// toon_lighting_shadow_pcf.wgsl: toon_lighting_shadow.wgsl with hardware PCF (shadow_pcf.wgsl: a comparison
// sampler `shadow_cmp`, compare GreaterEqual, instead of textureLoad and a compare in the shader). As there:
// toon_lighting.wgsl (the paper's lighting with the blurred AO, quantised to toon bands)
// with the directional light's shadow map: the light's own terms (diffuse and specular) are scaled by its
// visibility, the ambient terms are not:
//   colour = albedo * quantise(saturate(ao * (v * diffuse + ambient1) + v * specular + ambient2)) * light_color,
// v = the PCF-filtered fraction of the light seen (shadow_pcf.wgsl), 1 - shadow_strength * (1 - visibility).
// Inputs: `view_depth`, `normals`, `albedo`, `ao`, `shadow_map` (Depth32Float, rendered with `light_view_proj`);
// uniforms as toon_lighting.wgsl plus shadow_bias (world units towards the light), shadow_normal_offset (world
// units along the normal), shadow_pcf_radius (texels),
// shadow_strength (0 = no shadow, 1 = the light's terms vanish). Output: colour target.

#include "lighting.wgsl"
#include "shadow_pcf.wgsl"

struct Params {
    inv_proj: mat4x4<f32>,
    inv_view: mat4x4<f32>,
    light_view_proj: mat4x4<f32>,
    resolution: vec2<f32>,
    light_direction: vec3<f32>,
    light_direction_view: vec3<f32>,
    light_color: vec3<f32>,
    shininess: f32,
    specular_strength: f32,
    ambient1: f32,
    ambient2: f32,
    toon_bands: f32,
    shadow_bias: f32,
    shadow_normal_offset: f32,
    shadow_pcf_radius: u32,
    shadow_strength: f32,
    background_color: vec4<f32>,
}

@group(0) @binding(0) var<uniform> u: Params;
@group(0) @binding(1) var view_depth: texture_2d<f32>;
@group(0) @binding(2) var normals: texture_2d<f32>;
@group(0) @binding(3) var albedo: texture_2d<f32>;
@group(0) @binding(4) var ao: texture_2d<f32>;
@group(0) @binding(5) var shadow_map: texture_depth_2d;
@group(0) @binding(6) var shadow_cmp: sampler_comparison;

@fragment
fn fs_main(@builtin(position) frag: vec4<f32>) -> @location(0) vec4<f32> {
    let s = load_surface(view_depth, normals, albedo, frag.xy, u.resolution, u.inv_proj);
    if !s.geometry {
        return u.background_color;
    }
    let world = (u.inv_view * vec4<f32>(s.position, 1.0)).xyz;
    let world_normal = safe_normalize((u.inv_view * vec4<f32>(s.normal, 0.0)).xyz, u.light_direction);
    let seen = shadow_visibility_pcf(shadow_map, shadow_cmp, u.light_view_proj, world, world_normal,
                                     u.light_direction, u.shadow_bias, u.shadow_normal_offset,
                                     i32(u.shadow_pcf_radius));
    let v = 1.0 - clamp(u.shadow_strength, 0.0, 1.0) * (1.0 - seen);
    var t = phong_terms(s, u.light_direction_view, u.shininess, u.specular_strength);
    t.diffuse *= v;
    t.specular *= v;
    let i = toon_quantise(paper_intensity(t, load_ao(ao, frag.xy, u.resolution), u.ambient1, u.ambient2), u.toon_bands);
    return vec4<f32>(s.albedo * i * u.light_color, 1.0);
}
