// blur_gauss3x3.wgsl: the paper's AO blur, a 3x3 Gaussian with the binomial kernel [1 2 1]^T [1 2 1] / 16, run with
// `repeat: 10` (paper: "repeatedly apply a 3x3 Gaussian blur filter", 10 times). Every pixel is blurred, background
// included (faithful to the paper). Reads `ao`, writes the AO target (same size); texel reads clamp to the edge.
// No tunable constants: the kernel is the paper's.

#include "common.wgsl"

@group(0) @binding(0) var ao: texture_2d<f32>;

@fragment
fn fs_main(@builtin(position) frag: vec4<f32>) -> @location(0) vec4<f32> {
    let size = textureDimensions(ao);
    let c = vec2<i32>(floor(frag.xy));
    var sum = 0.0;
    for (var dy = -1; dy <= 1; dy++) {
        for (var dx = -1; dx <= 1; dx++) {
            let w = f32((2 - abs(dx)) * (2 - abs(dy)));
            sum += w * textureLoad(ao, clamp_texel(c + vec2<i32>(dx, dy), size), 0).x;
        }
    }
    let v = sum / 16.0;
    return vec4<f32>(v, v, v, 1.0);
}
