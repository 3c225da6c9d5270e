// A 3D LUT colour grade (pipelines/lut_grade.ron): each pixel's colour, clamped to [0, 1], is looked up in `lut`
// (an N×N×N texture from a `.cube` file: x red, y green, z blue) with trilinear filtering, the colour c mapping to
// texture coordinate c·(N−1)/N + 0.5/N so that 0 and 1 land on the first and last entries' texel centres; the
// result is mixed with the ungraded colour by `lut_strength` (0: ungraded, 1: the LUT's colour). Alpha is kept.
struct Grade {
    lut_strength: f32,
}

@group(0) @binding(0) var<uniform> grade: Grade;
@group(0) @binding(1) var lit: texture_2d<f32>;
@group(0) @binding(2) var lut: texture_3d<f32>;
@group(0) @binding(3) var linear_clamp: sampler;

@fragment
fn main(@builtin(position) p: vec4<f32>) -> @location(0) vec4<f32> {
    let c = textureLoad(lit, vec2<i32>(p.xy), 0);
    let n = f32(textureDimensions(lut).x);
    let uvw = clamp(c.rgb, vec3<f32>(0.0), vec3<f32>(1.0)) * ((n - 1.0) / n) + 0.5 / n;
    let graded = textureSampleLevel(lut, linear_clamp, uvw, 0.0).rgb;
    return vec4<f32>(mix(c.rgb, graded, grade.lut_strength), c.a);
}
