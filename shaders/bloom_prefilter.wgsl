// bloom_prefilter.wgsl: level 0 of the bloom chain (half the output's size): the 2×2 mean of `lit` under each texel
// (one bilinear tap at the texel's centre), scaled by `exposure`, keeping what lies above `threshold` with a soft
// knee of width `knee` (the quadratic knee of Karis, "Real Shading in Unreal Engine 4", 2013):
//   soft = clamp(b − threshold + knee, 0, 2·knee)² / (4·knee);  kept = max(soft, b − threshold) / max(b, ε)
// where b is the brightest channel. Reads `lit` through `linear_clamp`; writes `bloom` (level 0).

struct Params {
    resolution: vec2<f32>,
    exposure: f32,
    threshold: f32,
    knee: f32,
}

@group(0) @binding(0) var<uniform> u: Params;
@group(0) @binding(1) var lit: texture_2d<f32>;
@group(0) @binding(2) var linear_clamp: sampler;

@fragment
fn fs_main(@builtin(position) frag: vec4<f32>) -> @location(0) vec4<f32> {
    let uv = frag.xy / u.resolution;
    let color = textureSampleLevel(lit, linear_clamp, uv, 0.0).rgb * u.exposure;
    let brightness = max(color.r, max(color.g, color.b));
    let knee = max(u.knee, 1e-4);
    let soft = clamp(brightness - u.threshold + knee, 0.0, 2.0 * knee);
    let kept = max(soft * soft / (4.0 * knee), brightness - u.threshold) / max(brightness, 1e-4);
    return vec4<f32>(color * kept, 1.0);
}
