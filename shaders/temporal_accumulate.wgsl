// temporal_accumulate.wgsl: accumulation of AO over frames into a persistent history, for a static camera and scene
// (no reprojection and no rejection: a moving camera or object leaves a trail, so this is for stills and for
// measuring how far more directions take an estimator). The history `ao` holds the AO in .r and the count k of
// frames it holds in .g (0 before the first frame: a persistent texture starts at zero; counted here, on the GPU, so
// that no uniform changes per frame). Frame k blends the history towards this frame's AO by
// alpha = max(1 / (k + 1), temporal_min_blend): the exact running mean of frames 0..k while 1 / (k + 1) is above the
// floor, then an exponential average over about 1 / temporal_min_blend frames. Frame 0 takes the current AO alone, so a
// one-frame render equals the pipeline without accumulation. The count stops at MAX_COUNT, which Rg16Float holds
// exactly. Reads `ao_frame` (this frame's AO) and `ao` (persistent: the previous frame's history); writes `ao`.

struct Params {
    temporal_min_blend: f32,
}

const MAX_COUNT: f32 = 2048.0; // the largest integer up to which every integer is exact in f16

@group(0) @binding(0) var<uniform> u: Params;
@group(0) @binding(1) var ao_frame: texture_2d<f32>;
@group(0) @binding(2) var ao: texture_2d<f32>;

@fragment
fn fs_main(@builtin(position) frag: vec4<f32>) -> @location(0) vec4<f32> {
    let p = vec2<i32>(floor(frag.xy));
    let current = textureLoad(ao_frame, p, 0).x;
    let history = textureLoad(ao, p, 0);
    let count = clamp(history.g, 0.0, MAX_COUNT);
    let alpha = clamp(max(1.0 / (count + 1.0), u.temporal_min_blend), 0.0, 1.0);
    let v = mix(history.r, current, alpha);
    return vec4<f32>(v, min(count + 1.0, MAX_COUNT), 0.0, 1.0);
}
