// common.wgsl: helpers shared by the fullscreen shaders (include-only, no entry point).
// Conventions (docs/pipeline-format.md): view space is right-handed, the camera looks down -Z; `view_depth` stores
// the positive linear depth -z_view with 0 meaning background; `proj` is reversed-Z (near -> NDC z 1); fragment
// `@builtin(position)` is the pixel centre with the origin top-left. No NaN: every normalize, division and pow is
// guarded. The epsilons below are numerical guards only, not tunable parameters.

// normalize(v), or `fallback` when v is (nearly) zero. Both select arms are finite, so no NaN can leak through.
fn safe_normalize(v: vec3<f32>, fallback: vec3<f32>) -> vec3<f32> {
    let d = dot(v, v);
    return select(fallback, v * inverseSqrt(max(d, 1e-30)), d > 1e-12);
}

// pow(x, e) for x >= 0, e >= 0 without the NaN of pow(0, 0) (= exp2(0 * -inf)); tends to the right limits.
fn safe_pow(x: f32, e: f32) -> f32 {
    return pow(max(x, 1e-20), max(e, 0.0));
}

// Clamp an integer texel coordinate to the texture (clamp-to-edge reads).
fn clamp_texel(p: vec2<i32>, size: vec2<u32>) -> vec2<i32> {
    return clamp(p, vec2<i32>(0), vec2<i32>(size) - vec2<i32>(1));
}

// The texel of a texture of `src_size` under the pixel centre `frag` of a target of `dst_size` pixels (the two may
// differ, e.g. AO at half resolution: coordinates are mapped by the ratio of the sizes).
fn map_texel(frag: vec2<f32>, dst_size: vec2<f32>, src_size: vec2<u32>) -> vec2<i32> {
    let t = floor(frag * vec2<f32>(src_size) / max(dst_size, vec2<f32>(1.0)));
    return clamp_texel(vec2<i32>(t), src_size);
}

// The texels [start, end) of a side of `big` texels that texel `x` of a side of `small` texels covers, one mip level
// down (docs/pipeline-format.md): floor(x * big / small) to ceil((x + 1) * big / small), so an odd side gives three
// texels and every texel of the larger level is covered; at least one texel.
fn footprint_span(x: u32, big: u32, small: u32) -> vec2<u32> {
    let start = x * big / small;
    let end = max(min(((x + 1u) * big + small - 1u) / small, big), start + 1u);
    return vec2<u32>(start, end);
}

// Normalised texture coordinate (0,0 top-left .. 1,1 bottom-right) of the centre of texel `p` of a `size` texture.
fn texel_uv(p: vec2<i32>, size: vec2<u32>) -> vec2<f32> {
    return (vec2<f32>(p) + 0.5) / vec2<f32>(size);
}

// View-space direction through `uv`, scaled so that its linear depth (-z) is 1. Uses the near plane point
// (reversed-Z: NDC z = 1), which stays finite with an infinite far plane. Multiply by the linear depth to get the
// view-space position.
fn view_ray(uv: vec2<f32>, inv_proj: mat4x4<f32>) -> vec3<f32> {
    let ndc = vec2<f32>(uv.x * 2.0 - 1.0, 1.0 - uv.y * 2.0);
    let h = inv_proj * vec4<f32>(ndc, 1.0, 1.0);
    return h.xyz / max(-h.z, 1e-20); // (h.xyz / h.w) / (-h.z / h.w): the w cancels
}

fn view_position(uv: vec2<f32>, linear_depth: f32, inv_proj: mat4x4<f32>) -> vec3<f32> {
    return view_ray(uv, inv_proj) * linear_depth;
}

// Projection of a view-space point onto the screen: uv (top-left origin) and whether it is in front of the camera.
struct Projected {
    uv: vec2<f32>,
    in_front: bool,
}

fn project_to_uv(p: vec3<f32>, proj: mat4x4<f32>) -> Projected {
    let c = proj * vec4<f32>(p, 1.0);
    let ok = c.w > 1e-30; // a relative-free guard: any positive w is in front, at every scene scale
    let ndc = c.xy / select(1.0, c.w, ok);
    return Projected(vec2<f32>(ndc.x * 0.5 + 0.5, 0.5 - ndc.y * 0.5), ok);
}

fn uv_on_screen(uv: vec2<f32>) -> bool {
    return all(uv >= vec2<f32>(0.0)) && all(uv <= vec2<f32>(1.0));
}

// Integer texel of `size` containing `uv` (uv assumed in [0, 1]).
fn uv_texel(uv: vec2<f32>, size: vec2<u32>) -> vec2<i32> {
    return clamp_texel(vec2<i32>(floor(uv * vec2<f32>(size))), size);
}

// Per-pixel random unit vector from a small noise texture tiled over the screen (texel = pixel mod size).
fn tiled_noise(noise_tex: texture_2d<f32>, frag: vec2<f32>) -> vec3<f32> {
    let size = textureDimensions(noise_tex);
    let p = vec2<u32>(max(frag, vec2<f32>(0.0))) % max(size, vec2<u32>(1u));
    return safe_normalize(textureLoad(noise_tex, p, 0).xyz, vec3<f32>(0.0, 0.0, 1.0));
}

// Bilinear read with clamp-to-edge done with textureLoad (works for unfilterable formats too). At equal sizes and
// pixel-centre uv it returns the texel exactly.
fn load_bilinear(tex: texture_2d<f32>, uv: vec2<f32>) -> vec4<f32> {
    let size = textureDimensions(tex);
    let x = uv * vec2<f32>(size) - 0.5;
    let i = vec2<i32>(floor(x));
    let f = x - floor(x);
    let a = textureLoad(tex, clamp_texel(i, size), 0);
    let b = textureLoad(tex, clamp_texel(i + vec2<i32>(1, 0), size), 0);
    let c = textureLoad(tex, clamp_texel(i + vec2<i32>(0, 1), size), 0);
    let d = textureLoad(tex, clamp_texel(i + vec2<i32>(1, 1), size), 0);
    return mix(mix(a, b, f.x), mix(c, d, f.x), f.y);
}
