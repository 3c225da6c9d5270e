// gtao_chain.wgsl: the depth prefilter's part of the horizon march (include-only; gtao_prefiltered.wgsl's header
// derives it): `chain_candidate`, which gtao_body.wgsl's `march` calls for every sample. The including file declares
// `u` with gtao_mip_levels, gtao_mip_offset and gtao_mip_max_slant, and `gtao_depth_mips` (the chain of
// gtao_prefilter.wgsl and gtao_prefilter_down.wgsl: level m holds, per texel, the nearest view depth of its
// footprint in G-buffer level m + 1 and the G-buffer texel where it is), and includes gtao_body.wgsl.

// The G-buffer mip level a sample at `offset` pixels from p reads (XeGTAO's choice): floor(log2(offset) -
// gtao_mip_offset), clamped to [0, levels - 1], with levels = gtao_mip_levels capped by the chain (level m >= 1 is
// level m - 1 of `gtao_depth_mips`); 0 or 1 level: every sample reads the G-buffer itself.
fn sample_level(offset: f32) -> u32 {
    let levels = min(u.gtao_mip_levels, textureNumLevels(gtao_depth_mips) + 1u);
    if levels <= 1u {
        return 0u;
    }
    let m = floor(log2(max(offset, 1e-30)) - u.gtao_mip_offset);
    return u32(clamp(m, 0.0, f32(levels - 1u)));
}

// What the sample at screen position `q`, `offset` pixels from p, adds from the chain: the cos(theta) of the nearest
// surface point of the chain texel under it, if `candidate` lets it count (as a carried point), else -2. Samples
// nearer than the first chain level read the G-buffer only.
fn chain_candidate(q: vec2<f32>, offset: f32, p: vec3<f32>, n: vec3<f32>, v: vec3<f32>, axis: vec3<f32>, side: vec3<f32>, low: f32) -> f32 {
    let level = sample_level(offset);
    if level == 0u {
        return -2.0;
    }
    // Level `level` of the G-buffer is chain level level - 1; its size by shift (lavapipe: not
    // textureDimensions(t, level), docs/pipeline-format.md).
    let size = textureDimensions(view_depth);
    let k = level - 1u;
    let level_size = max(textureDimensions(gtao_depth_mips) >> vec2<u32>(k), vec2<u32>(1u));
    let ct = min(vec2<u32>(q * vec2<f32>(level_size) / vec2<f32>(size)), level_size - vec2<u32>(1u));
    let c = textureLoad(gtao_depth_mips, ct, i32(k));
    let z = select(0.0, c.x, c.w > 0.0);
    return candidate(vec2<i32>(c.yz), z, true, u.gtao_mip_max_slant, p, n, v, axis, side, low);
}
