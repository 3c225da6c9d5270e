// shadow.wgsl: shadow-map lookup with percentage-closer filtering, done in the shader (include-only, no entry point).
// The map is a reversed-Z depth texture rendered with `light_view_proj` (shadow_depth.wgsl): a larger depth is nearer
// the light. A world-space point is lit when it is at least as near the light as the map's occluder at its texel.
// Compared in the shader with textureLoad (no comparison sampler): PCF averages the lit/shadowed result over the
// (2 * radius + 1)^2 texels around the point's texel. Points outside the map are lit.

// Fraction of PCF taps that see the light, in [0, 1]. `world`, `normal`: the surface point and its unit normal;
// `towards_light`: unit, world space. Against self-shadowing "acne" the point is moved `bias` world units towards
// the light and `normal_offset` world units along its normal before the comparison (the normal offset grows with
// the surface's slope to the light, where a constant bias falls short); `radius`: PCF half-width in texels
// (0 = one tap).
fn shadow_visibility(shadow_map: texture_depth_2d, light_view_proj: mat4x4<f32>, world: vec3<f32>, normal: vec3<f32>,
                     towards_light: vec3<f32>, bias: f32, normal_offset: f32, radius: i32) -> f32 {
    let p = world + towards_light * bias + normal * normal_offset;
    let clip = light_view_proj * vec4<f32>(p, 1.0);
    let ndc = clip.xyz / clip.w;
    if any(abs(ndc.xy) > vec2<f32>(1.0)) || ndc.z < 0.0 || ndc.z > 1.0 {
        return 1.0;
    }
    let size = textureDimensions(shadow_map);
    let uv = vec2<f32>(ndc.x * 0.5 + 0.5, 0.5 - ndc.y * 0.5); // NDC y up, texel rows down
    let centre = vec2<i32>(floor(uv * vec2<f32>(size)));
    var lit = 0.0;
    var taps = 0.0;
    for (var dy = -radius; dy <= radius; dy++) {
        for (var dx = -radius; dx <= radius; dx++) {
            let occluder = textureLoad(shadow_map, clamp_texel(centre + vec2<i32>(dx, dy), size), 0);
            lit += select(0.0, 1.0, ndc.z >= occluder);
            taps += 1.0;
        }
    }
    return lit / max(taps, 1.0);
}
