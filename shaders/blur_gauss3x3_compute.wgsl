// blur_gauss3x3_compute.wgsl: the paper's AO blur (blur_gauss3x3.wgsl) as a compute shader: the same 3x3 binomial
// kernel [1 2 1]^T [1 2 1] / 16, the same clamp-to-edge texel reads and the same order of additions, one invocation
// per texel, run with `repeat: 10`. Reads the previous version of the AO texture as `ao` and stores the new one
// through `ao_out` (the pass binds `ao_out` to the same pipeline texture; the runner ping-pongs two GPU textures).
// The storage format must be the texture's declared format: R32Float (R16Float is not a WebGPU storage format).

#include "common.wgsl"

@group(0) @binding(0) var ao: texture_2d<f32>;
@group(0) @binding(1) var ao_out: texture_storage_2d<r32float, write>;

@compute @workgroup_size(8, 8, 1)
fn cs_main(@builtin(global_invocation_id) id: vec3<u32>) {
    let size = textureDimensions(ao);
    if (id.x >= size.x || id.y >= size.y) {
        return;
    }
    let c = vec2<i32>(id.xy);
    var sum = 0.0;
    for (var dy = -1; dy <= 1; dy++) {
        for (var dx = -1; dx <= 1; dx++) {
            let w = f32((2 - abs(dx)) * (2 - abs(dy)));
            sum += w * textureLoad(ao, clamp_texel(c + vec2<i32>(dx, dy), size), 0).x;
        }
    }
    let v = sum / 16.0;
    textureStore(ao_out, c, vec4<f32>(v, v, v, 1.0));
}
