// debug_mosaic.wgsl: 2x2 mosaic of intermediate buffers, each quadrant showing the whole image at half size:
//   top-left: view depth / debug_depth_max (grey, background black) | top-right: view normals * 0.5 + 0.5
//   bottom-left: raw AO (`ao_raw`, before blurring)                  | bottom-right: blurred AO (`ao`)
// Inputs: `view_depth`, `normals`, `ao_raw`, `ao` (any sizes: read at the quadrant's uv). Output: colour target.
// debug_depth_max (view units) is the depth shown as white; its default suits a scene ~5 units away.

#include "common.wgsl"

struct Params {
    resolution: vec2<f32>,
    debug_depth_max: f32,
}

@group(0) @binding(0) var<uniform> u: Params;
@group(0) @binding(1) var view_depth: texture_2d<f32>;
@group(0) @binding(2) var normals: texture_2d<f32>;
@group(0) @binding(3) var ao_raw: texture_2d<f32>;
@group(0) @binding(4) var ao: texture_2d<f32>;

@fragment
fn fs_main(@builtin(position) frag: vec4<f32>) -> @location(0) vec4<f32> {
    let half_size = max(u.resolution * 0.5, vec2<f32>(1.0));
    let quadrant = vec2<i32>(frag.xy >= half_size);
    let uv = clamp((frag.xy - vec2<f32>(quadrant) * half_size) / half_size, vec2<f32>(0.0), vec2<f32>(1.0));
    let which = quadrant.x + 2 * quadrant.y;
    var rgb: vec3<f32>;
    if which == 0 {
        let z = textureLoad(view_depth, uv_texel(uv, textureDimensions(view_depth)), 0).x;
        rgb = vec3<f32>(clamp(z / max(u.debug_depth_max, 1e-6), 0.0, 1.0));
    } else if which == 1 {
        let n = textureLoad(normals, uv_texel(uv, textureDimensions(normals)), 0);
        rgb = select(vec3<f32>(0.0), n.xyz * 0.5 + 0.5, n.w > 0.5);
    } else if which == 2 {
        rgb = vec3<f32>(textureLoad(ao_raw, uv_texel(uv, textureDimensions(ao_raw)), 0).x);
    } else {
        rgb = vec3<f32>(textureLoad(ao, uv_texel(uv, textureDimensions(ao)), 0).x);
    }
    return vec4<f32>(rgb, 1.0);
}
