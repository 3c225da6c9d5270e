// common.glsl: the GLSL counterparts of common.wgsl's texel helpers (include-only, no entry point), with the same
// arithmetic, so a GLSL pass that uses them computes what the WGSL pass does. Sizes are `ivec2` (what GLSL's
// `textureSize` returns) where WGSL's are `vec2<u32>`. Conventions as in common.wgsl: `gl_FragCoord` is the pixel
// centre with the origin top-left.

// Clamp an integer texel coordinate to the texture (clamp-to-edge reads).
ivec2 clamp_texel(ivec2 p, ivec2 size) {
    return clamp(p, ivec2(0), size - ivec2(1));
}

// The texel of a texture of `src_size` under the pixel centre `frag` of a target of `dst_size` pixels (the two may
// differ, e.g. AO at half resolution: coordinates are mapped by the ratio of the sizes).
ivec2 map_texel(vec2 frag, vec2 dst_size, ivec2 src_size) {
    vec2 t = floor(frag * vec2(src_size) / max(dst_size, vec2(1.0)));
    return clamp_texel(ivec2(t), src_size);
}
