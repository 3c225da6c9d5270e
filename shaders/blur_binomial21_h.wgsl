// blur_binomial21_h.wgsl: horizontal half of the separable 21-tap binomial blur (see binomial21.wgsl): reads `ao`,
// writes the AO target (same size). Followed by blur_binomial21_v.wgsl; together = 10x blur_gauss3x3.wgsl inside.

#include "binomial21.wgsl"

@fragment
fn fs_main(@builtin(position) frag: vec4<f32>) -> @location(0) vec4<f32> {
    let v = binomial21(frag.xy, vec2<i32>(1, 0));
    return vec4<f32>(v, v, v, 1.0);
}
