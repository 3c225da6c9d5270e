// octahedral.wgsl: a unit vector in two floats and back (octahedral mapping: Meyer et al. 2010, "On Floating-Point
// Normal Vectors"), include-only. At f32 the round trip is within ~1e-7; the zero vector encodes as +z.

fn oct_wrap(v: vec2<f32>) -> vec2<f32> {
    return (vec2<f32>(1.0) - abs(v.yx)) * select(vec2<f32>(-1.0), vec2<f32>(1.0), v >= vec2<f32>(0.0));
}

fn oct_encode(n: vec3<f32>) -> vec2<f32> {
    let s = abs(n.x) + abs(n.y) + abs(n.z);
    let p = n.xy / max(s, 1e-30);
    return select(oct_wrap(p), p, n.z >= 0.0 || s <= 1e-30);
}

fn oct_decode(e: vec2<f32>) -> vec3<f32> {
    let z = 1.0 - abs(e.x) - abs(e.y);
    let xy = select(oct_wrap(e), e, z >= 0.0);
    return safe_normalize(vec3<f32>(xy, z), vec3<f32>(0.0, 0.0, 1.0));
}
