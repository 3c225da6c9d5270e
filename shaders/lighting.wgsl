// lighting.wgsl: the paper's lighting terms, shared by phong.wgsl, phong_ao.wgsl and toon_lighting.wgsl
// (include-only, no entry point; the entry files declare their own uniforms and textures and pass them in).
// Paper ("Cartoon Rendering Implementation"): Phong diffuse and specular, combined as
//   intensity = ssao * (diffuse + ambient1) + specular + ambient2,
// saturated (the sum can leave [0, 1]) and, for toon shading, quantised as floor(intensity * bands) / bands
// (bands = 4 gives the paper's five levels). Colour = albedo.rgb * intensity * light_color.
// Specular is Phong's reflection lobe pow(max(r.v, 0), shininess) * specular_strength, zero where the light is behind
// the surface (n.l <= 0). All values come from uniforms; nothing tunable is hard-coded here.

#include "common.wgsl"

struct Surface {
    geometry: bool,      // false on the background
    position: vec3<f32>, // view space
    normal: vec3<f32>,   // view space, unit
    albedo: vec3<f32>,
}

// G-buffer surface under the pixel centre `frag` of a target of `target_size` pixels.
fn load_surface(view_depth: texture_2d<f32>, normals: texture_2d<f32>, albedo: texture_2d<f32>,
                frag: vec2<f32>, target_size: vec2<f32>, inv_proj: mat4x4<f32>) -> Surface {
    let dsize = textureDimensions(view_depth);
    let dpx = map_texel(frag, target_size, dsize);
    let z = textureLoad(view_depth, dpx, 0).x;
    let nrm = textureLoad(normals, map_texel(frag, target_size, textureDimensions(normals)), 0);
    let col = textureLoad(albedo, map_texel(frag, target_size, textureDimensions(albedo)), 0).rgb;
    var s: Surface;
    s.geometry = z > 0.0 && nrm.w > 0.5;
    s.position = view_position(texel_uv(dpx, dsize), max(z, 0.0), inv_proj);
    s.normal = safe_normalize(nrm.xyz, vec3<f32>(0.0, 0.0, 1.0));
    s.albedo = col;
    return s;
}

struct Phong {
    diffuse: f32,
    specular: f32, // already scaled by specular_strength
}

// `light_dir`: towards the light, view space (the built-in light_direction_view).
fn phong_terms(s: Surface, light_dir: vec3<f32>, shininess: f32, specular_strength: f32) -> Phong {
    let l = safe_normalize(light_dir, vec3<f32>(0.0, 0.0, 1.0));
    let v = safe_normalize(-s.position, vec3<f32>(0.0, 0.0, 1.0)); // the camera is at the view-space origin
    let ndl = dot(s.normal, l);
    let r = reflect(-l, s.normal);
    let spec = select(0.0, safe_pow(max(dot(r, v), 0.0), shininess) * specular_strength, ndl > 0.0);
    return Phong(max(ndl, 0.0), spec);
}

// The paper's intensity, saturated. ao = 1 for the AO-free variant.
fn paper_intensity(t: Phong, ao: f32, ambient1: f32, ambient2: f32) -> f32 {
    return clamp(ao * (t.diffuse + ambient1) + t.specular + ambient2, 0.0, 1.0);
}

// floor(i * bands) / bands, bands >= 1.
fn toon_quantise(i: f32, bands: f32) -> f32 {
    let b = max(bands, 1.0);
    return floor(i * b) / b;
}

// AO at the pixel centre `frag` of the target; the AO texture may be smaller (bilinear upsampling, exact when the
// sizes are equal).
fn load_ao(ao_tex: texture_2d<f32>, frag: vec2<f32>, target_size: vec2<f32>) -> f32 {
    return clamp(load_bilinear(ao_tex, frag / max(target_size, vec2<f32>(1.0))).x, 0.0, 1.0);
}
