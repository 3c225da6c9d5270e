#version 450
// blur_gauss3x3.frag: blur_gauss3x3.wgsl in GLSL (pipelines/ssao_toon_glsl.ron runs it): the paper's AO blur, a 3x3
// Gaussian with the binomial kernel [1 2 1]^T [1 2 1] / 16, run with `repeat: 10`. The same reads in the same order
// of additions as the WGSL pass, so both write the same values. Every pixel is blurred, background included. Reads
// `ao`, writes the AO target (same size); texel reads clamp to the edge. No tunable constants: the kernel is the
// paper's.
//
// What a GLSL pass declares: the texture by name with an explicit set and binding (`uniform texture2D`, no combined
// `sampler2D`), and one `out` per target at its location. The runner's vertex stage is the same as for WGSL.

#include "common.glsl"

layout(set = 0, binding = 0) uniform texture2D ao;

layout(location = 0) out vec4 blurred;

void main() {
    ivec2 size = textureSize(ao, 0);
    ivec2 c = ivec2(floor(gl_FragCoord.xy));
    float sum = 0.0;
    for (int dy = -1; dy <= 1; dy++) {
        for (int dx = -1; dx <= 1; dx++) {
            float w = float((2 - abs(dx)) * (2 - abs(dy)));
            sum += w * texelFetch(ao, clamp_texel(c + ivec2(dx, dy), size), 0).x;
        }
    }
    float v = sum / 16.0;
    blurred = vec4(v, v, v, 1.0);
}
