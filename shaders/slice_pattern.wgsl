// slice_pattern.wgsl: the per-pixel sampling pattern shared by the slice-based AO bodies (gtao_body.wgsl, vbao.wgsl;
// include-only, no entry point): a slice rotation from a 4x4 ordered pattern and a step jitter from interleaved
// gradient noise, so a 4x4 block of pixels covers 16 rotations and the denoise averages them.

const PI: f32 = 3.14159265358979;
const HALF_PI: f32 = 1.57079632679490;

// A 4x4 ordered (Bayer) pattern in [0, 1): the slice rotation of a pixel, so every 4x4 block covers 16 rotations.
fn bayer4(p: vec2<u32>) -> f32 {
    let m = array<f32, 16>(0.0, 8.0, 2.0, 10.0, 12.0, 4.0, 14.0, 6.0, 3.0, 11.0, 1.0, 9.0, 15.0, 7.0, 13.0, 5.0);
    return (m[(p.y % 4u) * 4u + (p.x % 4u)] + 0.5) / 16.0;
}

// Interleaved gradient noise (Jimenez 2014) in [0, 1): the step jitter.
fn gradient_noise(p: vec2<f32>) -> f32 {
    return fract(52.9829189 * fract(dot(p, vec2<f32>(0.06711056, 0.00583715))));
}
