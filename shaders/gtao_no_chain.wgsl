// gtao_no_chain.wgsl: the `chain_candidate` of gtao_body.wgsl for an entry shader without a depth prefilter chain
// (gtao.wgsl, gtao_temporal.wgsl; include-only): a far sample adds nothing beyond the G-buffer's. gtao_chain.wgsl is
// the one with a chain (gtao_prefiltered.wgsl).

fn chain_candidate(q: vec2<f32>, offset: f32, p: vec3<f32>, n: vec3<f32>, v: vec3<f32>, axis: vec3<f32>, side: vec3<f32>, low: f32) -> f32 {
    return -2.0;
}
