// bloom_composite.wgsl: the lit image plus `intensity` × level 0 of the bloom chain (sampled through the view of
// every level at level 0, bilinearly upscaled from half size), exposed by `exposure` and tone-mapped to [0, 1) with
// Reinhard's operator per channel, c / (1 + c). Reads `lit`, `bloom`; writes the output.

struct Params {
    resolution: vec2<f32>,
    exposure: f32,
    intensity: f32,
}

@group(0) @binding(0) var<uniform> u: Params;
@group(0) @binding(1) var lit: texture_2d<f32>;
@group(0) @binding(2) var bloom: texture_2d<f32>;
@group(0) @binding(3) var linear_clamp: sampler;

@fragment
fn fs_main(@builtin(position) frag: vec4<f32>) -> @location(0) vec4<f32> {
    let uv = frag.xy / u.resolution;
    let color = textureSampleLevel(lit, linear_clamp, uv, 0.0).rgb * u.exposure;
    let glow = textureSampleLevel(bloom, linear_clamp, uv, 0.0).rgb;
    let c = color + u.intensity * glow;
    return vec4<f32>(c / (vec3<f32>(1.0) + c), 1.0);
}
