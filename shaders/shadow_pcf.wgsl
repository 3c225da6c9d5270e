// shadow_pcf.wgsl: shadow-map lookup with the hardware's percentage-closer filtering (include-only, no entry point):
// shadow.wgsl's lookup with a comparison sampler instead of textureLoad. The map is a reversed-Z depth texture
// rendered with `light_view_proj` (shadow_depth.wgsl): a larger depth is nearer the light, so the sampler's compare
// function is GreaterEqual (lit where the point's depth >= the stored one). One textureSampleCompare with a Linear
// comparison sampler compares the 2x2 texels around the point and blends the four results bilinearly; PCF averages
// (2 * radius + 1)^2 such taps one texel apart. Points outside the map are lit.

// Fraction of the light seen, in [0, 1]; arguments as shadow.wgsl's `shadow_visibility`, and `shadow_cmp` a
// comparison sampler with `compare: GreaterEqual`.
fn shadow_visibility_pcf(shadow_map: texture_depth_2d, shadow_cmp: sampler_comparison, light_view_proj: mat4x4<f32>,
                         world: vec3<f32>, normal: vec3<f32>, towards_light: vec3<f32>, bias: f32,
                         normal_offset: f32, radius: i32) -> f32 {
    let p = world + towards_light * bias + normal * normal_offset;
    let clip = light_view_proj * vec4<f32>(p, 1.0);
    let ndc = clip.xyz / clip.w;
    if any(abs(ndc.xy) > vec2<f32>(1.0)) || ndc.z < 0.0 || ndc.z > 1.0 {
        return 1.0;
    }
    let texel = 1.0 / vec2<f32>(textureDimensions(shadow_map));
    let uv = vec2<f32>(ndc.x * 0.5 + 0.5, 0.5 - ndc.y * 0.5); // NDC y up, texel rows down
    var lit = 0.0;
    var taps = 0.0;
    for (var dy = -radius; dy <= radius; dy++) {
        for (var dx = -radius; dx <= radius; dx++) {
            // Uniform control flow is not needed: textureSampleCompareLevel takes no derivatives.
            lit += textureSampleCompareLevel(shadow_map, shadow_cmp, uv + vec2<f32>(f32(dx), f32(dy)) * texel, ndc.z);
            taps += 1.0;
        }
    }
    return lit / max(taps, 1.0);
}
