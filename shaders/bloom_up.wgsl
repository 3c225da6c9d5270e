// bloom_up.wgsl: one level up the bloom chain (`mip: Up`: reads level l + 1 of `bloom`, adds onto level l with
// `blend: Additive` and `load: Load`). A 3×3 tent filter (weights [1 2 1] ⊗ [1 2 1] / 16) of bilinear taps spaced
// `spread` source texels apart, scaled by `scatter`: how much of each smaller level carries into the next larger.
// Reads `bloom` (level l + 1 alone) through `linear_clamp`.

struct Params {
    resolution: vec2<f32>,
    spread: f32,
    scatter: f32,
}

@group(0) @binding(0) var<uniform> u: Params;
@group(0) @binding(1) var bloom: texture_2d<f32>;
@group(0) @binding(2) var linear_clamp: sampler;

@fragment
fn fs_main(@builtin(position) frag: vec4<f32>) -> @location(0) vec4<f32> {
    let uv = frag.xy / u.resolution;
    let step = u.spread / vec2<f32>(textureDimensions(bloom));
    var sum = vec3<f32>(0.0);
    for (var dy = -1; dy <= 1; dy++) {
        for (var dx = -1; dx <= 1; dx++) {
            let w = f32((2 - abs(dx)) * (2 - abs(dy)));
            sum += w * textureSampleLevel(bloom, linear_clamp, uv + step * vec2<f32>(f32(dx), f32(dy)), 0.0).rgb;
        }
    }
    return vec4<f32>(sum / 16.0 * u.scatter, 0.0);
}
