// hiz_show.wgsl: a view of the depth pyramid: the left half shows level `show_level`'s min, the right half its max
// (each output pixel reads the texel of that level above it, `textureLoad` through the view of every level),
// mapped to grey by `display_depth` (view depth of white; nearer is darker). The thin bar between them marks the
// split. Reads `hiz`; writes the output.

struct Params {
    resolution: vec2<f32>,
    show_level: u32,
    display_depth: f32,
}

@group(0) @binding(0) var<uniform> u: Params;
@group(0) @binding(1) var hiz: texture_2d<f32>;

@fragment
fn fs_main(@builtin(position) frag: vec4<f32>) -> @location(0) vec4<f32> {
    let levels = textureNumLevels(hiz);
    let level = min(u.show_level, levels - 1u);
    // The level's size from level 0's: lavapipe (Mesa 22.3) answers `textureDimensions(hiz, level)` for level > 0
    // wrongly on the pixels along the screen's diagonal (386 of 640×360 read 0), a driver bug.
    let size = max(textureDimensions(hiz) >> vec2<u32>(level), vec2<u32>(1u));
    let half_width = u.resolution.x * 0.5;
    let right = frag.x >= half_width;
    let x = select(frag.x, frag.x - half_width, right) / half_width;
    let uv = vec2<f32>(x, frag.y / u.resolution.y);
    let texel = min(vec2<u32>(uv * vec2<f32>(size)), size - vec2<u32>(1u));
    let bounds = textureLoad(hiz, texel, level).rg;
    let z = select(bounds.x, bounds.y, right);
    let grey = clamp(z / max(u.display_depth, 1e-6), 0.0, 1.0);
    let bar = abs(frag.x - half_width) < 1.0;
    return select(vec4<f32>(grey, grey, grey, 1.0), vec4<f32>(1.0, 0.4, 0.1, 1.0), bar);
}
