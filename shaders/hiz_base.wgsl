// hiz_base.wgsl: level 0 of the depth pyramid: (min, max) of positive linear view depth per pixel, both the pixel's
// own value. The background (view depth 0 in the G-buffer) is taken as the `far` plane, so a min over a block that
// holds sky is the nearest surface and a max is the far plane. Reads `view_depth`; writes `hiz` (Rg32Float).

struct Params {
    far: f32,
}

@group(0) @binding(0) var<uniform> u: Params;
@group(0) @binding(1) var view_depth: texture_2d<f32>;

@fragment
fn fs_main(@builtin(position) frag: vec4<f32>) -> @location(0) vec4<f32> {
    let d = textureLoad(view_depth, vec2<u32>(frag.xy), 0).r;
    let z = select(d, u.far, d <= 0.0);
    return vec4<f32>(z, z, 0.0, 1.0);
}
