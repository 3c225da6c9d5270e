// binomial21.wgsl: one axis of the 21-tap binomial filter (include-only, no entry point).
// Ten passes of the paper's 3x3 [1 2 1]/4 x [1 2 1]/4 blur equal, away from the borders, one pass per axis of the
// binomial kernel C(20, k) / 2^20, k = 0..20 (offsets -10..10; sigma = sqrt(20)/2 ~ 2.24 px), because
// [1 2 1]/4 = ([1 1]/2)^2 and so ([1 2 1]/4)^10 = ([1 1]/2)^20. Reads clamp to the edge like blur_gauss3x3.wgsl
// (near the borders the two differ, since repeated clamping is not one clamp). Weights are exact integers in f32.

#include "common.wgsl"

@group(0) @binding(0) var ao: texture_2d<f32>;

// C(20, k) for k = 0..10; the kernel is symmetric. Sum of all 21 weights = 2^20 = 1048576.
const BINOMIAL20 = array<f32, 11>(
    1.0, 20.0, 190.0, 1140.0, 4845.0, 15504.0, 38760.0, 77520.0, 125970.0, 167960.0, 184756.0,
);

fn binomial21(frag: vec2<f32>, axis: vec2<i32>) -> f32 {
    let size = textureDimensions(ao);
    let c = vec2<i32>(floor(frag));
    var sum = 0.0;
    for (var k = -10; k <= 10; k++) {
        let w = BINOMIAL20[10 - abs(k)];
        sum += w * textureLoad(ao, clamp_texel(c + axis * k, size), 0).x;
    }
    return sum / 1048576.0;
}
