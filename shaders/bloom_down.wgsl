// bloom_down.wgsl: one level down the bloom chain (`mip: Down`: reads level l − 1 of `bloom`, writes level l). The
// 13-tap filter of Jimenez, "Next Generation Post Processing in Call of Duty: Advanced Warfare" (SIGGRAPH 2014):
// five overlapping 2×2 box means, 13 bilinear taps at offsets of 0, 1 and 2 source texels, the centre box weighted
// 0.5 and the four corner boxes 0.125 each, which keeps the chain free of the aliasing a single box tap shows.
// Reads `bloom` (one level: the view holds level l − 1 alone) through `linear_clamp`.

struct Params {
    resolution: vec2<f32>,
}

@group(0) @binding(0) var<uniform> u: Params;
@group(0) @binding(1) var bloom: texture_2d<f32>;
@group(0) @binding(2) var linear_clamp: sampler;

fn tap(uv: vec2<f32>, texel: vec2<f32>, x: f32, y: f32) -> vec3<f32> {
    return textureSampleLevel(bloom, linear_clamp, uv + texel * vec2<f32>(x, y), 0.0).rgb;
}

@fragment
fn fs_main(@builtin(position) frag: vec4<f32>) -> @location(0) vec4<f32> {
    let uv = frag.xy / u.resolution;
    let texel = 1.0 / vec2<f32>(textureDimensions(bloom));
    let a = tap(uv, texel, -2.0, -2.0);
    let b = tap(uv, texel, 0.0, -2.0);
    let c = tap(uv, texel, 2.0, -2.0);
    let d = tap(uv, texel, -1.0, -1.0);
    let e = tap(uv, texel, 1.0, -1.0);
    let f = tap(uv, texel, -2.0, 0.0);
    let g = tap(uv, texel, 0.0, 0.0);
    let h = tap(uv, texel, 2.0, 0.0);
    let i = tap(uv, texel, -1.0, 1.0);
    let j = tap(uv, texel, 1.0, 1.0);
    let k = tap(uv, texel, -2.0, 2.0);
    let l = tap(uv, texel, 0.0, 2.0);
    let m = tap(uv, texel, 2.0, 2.0);
    // Centre box (d e i j) 0.5; corner boxes (a b f g), (b c g h), (f g k l), (g h l m) 0.125 each.
    let centre = (d + e + i + j) * 0.25;
    let corners = (a + b + f + g) + (b + c + g + h) + (f + g + k + l) + (g + h + l + m);
    return vec4<f32>(centre * 0.5 + corners * (0.125 * 0.25), 1.0);
}
