//! Per-pixel random streams, stratified cosine-weighted hemisphere sampling, the AO estimator and the
//! self-intersection offset.

use std::f32::consts::FRAC_PI_4;

#[cfg(test)]
use glam::Vec2;
use glam::{Vec3, Vec4};

use super::occlusion::{RayBatch, Tiling};
use super::{AoParams, scene::ReferenceScene};

/// Unit roundoff of f32 (2^-24): the relative error of one rounded operation.
const UNIT_ROUNDOFF: f32 = 1.0 / 16_777_216.0;

/// Occlusion rays start `OFFSET_ROUNDOFFS * 2^-24 * magnitude` off the surface (about 8 ulps of `magnitude`):
/// comfortably above the few-ulp error of an interpolated hit point and of the watertight test's sign decision.
const OFFSET_ROUNDOFFS: f32 = 16.0;

/// Largest f32 below 1, so jittered strata never reach 1.0.
const ONE_MINUS: f32 = 1.0 - UNIT_ROUNDOFF;

/// Moves `p` off the surface along the unit normal `n` by [`OFFSET_ROUNDOFFS`] roundoffs of `magnitude`, then one
/// more float step per component along `n`, so the origin leaves the surface even where `magnitude` is 0.
pub(super) fn offset_origin(p: Vec3, n: Vec3, magnitude: f32) -> Vec3 {
    let o = p + n * (OFFSET_ROUNDOFFS * UNIT_ROUNDOFF * magnitude);
    let nudge = |v: f32, d: f32| {
        if d > 0.0 {
            v.next_up()
        } else if d < 0.0 {
            v.next_down()
        } else {
            v
        }
    };
    Vec3::new(nudge(o.x, n.x), nudge(o.y, n.y), nudge(o.z, n.z))
}

/// SplitMix64 finaliser: a bijective 64-bit mix, used both to seed streams and to step them.
fn mix64(mut z: u64) -> u64 {
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

const GOLDEN_GAMMA: u64 = 0x9E37_79B9_7F4A_7C15;

/// SplitMix64 stream seeded from `(seed, pixel_index)` only, so results never depend on scheduling.
pub(super) struct PixelRng(u64);

impl PixelRng {
    pub(super) fn new(seed: u64, pixel_index: u64) -> Self {
        // Mixing the index before combining keeps neighbouring pixels' streams unrelated.
        Self(mix64(seed.wrapping_add(GOLDEN_GAMMA) ^ mix64(pixel_index.wrapping_mul(GOLDEN_GAMMA).wrapping_add(1))))
    }

    fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(GOLDEN_GAMMA);
        mix64(self.0)
    }

    /// Uniform in [0, 1) with 24 bits.
    pub(super) fn next_f32(&mut self) -> f32 {
        (self.next_u64() >> 40) as f32 * UNIT_ROUNDOFF
    }
}

/// Splits `n` strata into `cols × rows = n` equal cells, as square as the divisors of `n` allow (a prime `n` gives
/// `1 × n` strips). Equal cells keep the allocation proportional, so the stratified estimator's variance never
/// exceeds the independent-sampling one.
pub(super) fn strata_grid(n: u32) -> (u32, u32) {
    let mut cols = (n as f64).sqrt() as u32;
    while cols > 1 && !n.is_multiple_of(cols) {
        cols -= 1;
    }
    let cols = cols.max(1);
    (cols, n / cols)
}

#[cfg(test)]
/// Shirley–Chiu concentric map of the unit square onto the unit disk (area-preserving, low distortion).
fn concentric_disk(u: Vec2) -> Vec2 {
    let o = u * 2.0 - Vec2::ONE;
    if o == Vec2::ZERO {
        return Vec2::ZERO;
    }
    let (r, theta) = if o.x.abs() > o.y.abs() {
        (o.x, FRAC_PI_4 * (o.y / o.x))
    } else {
        (o.y, 2.0 * FRAC_PI_4 - FRAC_PI_4 * (o.x / o.y))
    };
    let (s, c) = theta.sin_cos();
    Vec2::new(r * c, r * s)
}

/// The direction of stratum `(cx, cy)` of a `cols × rows` grid around the unit normal `frame[2]` (with its tangent
/// and bitangent), jittered by the next two numbers of `rng`: the stratum's point of the unit square, mapped to the
/// disk (Shirley–Chiu) and lifted to the hemisphere. Malley's method: a uniform disk point lifted to the hemisphere
/// is cosine-distributed, so the estimator of (1/π)∫V cosθ dω is the plain mean of the visibilities. The tracer
/// uses [`directions4`], which must give these bits; this is its reference.
#[cfg(test)]
pub(super) fn direction(rng: &mut PixelRng, (cx, cy): (u32, u32), (cols, rows): (u32, u32), frame: [Vec3; 3]) -> Vec3 {
    let [tangent, bitangent, n] = frame;
    let u = Vec2::new(
        ((cx as f32 + rng.next_f32()) / cols as f32).min(ONE_MINUS),
        ((cy as f32 + rng.next_f32()) / rows as f32).min(ONE_MINUS),
    );
    let d = concentric_disk(u);
    let up = (1.0 - d.length_squared()).max(0.0).sqrt();
    (tangent * d.x + bitangent * d.y + n * up).normalize_or(n)
}

/// [`direction`] for strata `(cx + i, cy)`, `i < lanes` (at most 4), four lanes at a time: the same operations in
/// the same order on the same values, lane by lane (the sine and cosine stay one call per lane), so the same bits.
/// Returns x, y and z per lane; lanes from `lanes` on are meaningless and take no random numbers.
pub(super) fn directions4(
    rng: &mut PixelRng,
    (cx, cy): (u32, u32),
    lanes: u32,
    (cols, rows): (u32, u32),
    frame: [Vec3; 3],
) -> [Vec4; 3] {
    let (mut jitter_u, mut jitter_v) = ([0.0f32; 4], [0.0f32; 4]);
    for lane in 0..lanes.min(4) as usize {
        jitter_u[lane] = rng.next_f32();
        jitter_v[lane] = rng.next_f32();
    }
    let column = Vec4::new(cx as f32, (cx + 1) as f32, (cx + 2) as f32, (cx + 3) as f32);
    let one_minus = Vec4::splat(ONE_MINUS);
    let u = ((column + Vec4::from(jitter_u)) / Vec4::splat(cols as f32)).min(one_minus);
    let v = ((Vec4::splat(cy as f32) + Vec4::from(jitter_v)) / Vec4::splat(rows as f32)).min(one_minus);
    // concentric_disk, lane by lane.
    let (ox, oy) = (u * 2.0 - Vec4::ONE, v * 2.0 - Vec4::ONE);
    let centre = ox.cmpeq(Vec4::ZERO) & oy.cmpeq(Vec4::ZERO);
    let wide = ox.abs().cmpgt(oy.abs());
    let r = Vec4::select(wide, ox, oy);
    let ratio = Vec4::select(wide, oy, ox) / r;
    let quarter = Vec4::splat(FRAC_PI_4);
    let theta = Vec4::select(wide, quarter * ratio, Vec4::splat(2.0 * FRAC_PI_4) - quarter * ratio);
    let (mut sin, mut cos) = ([0.0f32; 4], [0.0f32; 4]);
    for lane in 0..lanes.min(4) as usize {
        (sin[lane], cos[lane]) = theta[lane].sin_cos();
    }
    let dx = Vec4::select(centre, Vec4::ZERO, r * Vec4::from(cos));
    let dy = Vec4::select(centre, Vec4::ZERO, r * Vec4::from(sin));
    let up = (Vec4::ONE - (dx * dx + dy * dy)).max(Vec4::ZERO).sqrt();
    let [tangent, bitangent, n] = frame;
    let axis = |t: f32, b: f32, n: f32| Vec4::splat(t) * dx + Vec4::splat(b) * dy + Vec4::splat(n) * up;
    let (x, y, z) =
        (axis(tangent.x, bitangent.x, n.x), axis(tangent.y, bitangent.y, n.y), axis(tangent.z, bitangent.z, n.z));
    // normalize_or(n), lane by lane.
    let rcp = Vec4::ONE / (x * x + y * y + z * z).sqrt();
    let ok = rcp.is_finite_mask() & rcp.cmpgt(Vec4::ZERO);
    [
        Vec4::select(ok, x * rcp, Vec4::splat(n.x)),
        Vec4::select(ok, y * rcp, Vec4::splat(n.y)),
        Vec4::select(ok, z * rcp, Vec4::splat(n.z)),
    ]
}

/// Monte-Carlo AO at `origin` (already offset off the surface) over the hemisphere of the unit normal `n`:
/// `(mean visibility, standard error)`: one [`direction`] per stratum, in row-major stratum order from the pixel's
/// stream. `skip` is the triangle the point lies on, if known. The rays are traced one row of packets at a time in
/// `batch` (see `occlusion`): the directions, their order in the random stream and so the estimate are those of
/// tracing them one by one.
pub(super) fn estimate_ao(
    scene: &ReferenceScene,
    origin: Vec3,
    n: Vec3,
    params: &AoParams,
    pixel_index: u64,
    skip: Option<u32>,
    batch: &mut RayBatch,
) -> (f32, f32) {
    // NaN and non-positive radii see nothing: the integral is over an empty ball.
    if params.radius.is_nan() || params.radius <= 0.0 {
        return (1.0, 0.0);
    }
    let count = params.samples_per_pixel.max(1);
    let (cols, rows) = strata_grid(count);
    let (tangent, bitangent) = n.any_orthonormal_pair();
    let mut rng = PixelRng::new(params.seed, pixel_index);
    let tiling = Tiling::new(cols);
    let frame = [tangent, bitangent, n];
    let mut occluded = 0u32;
    for band in (0..rows).step_by(tiling.band_rows() as usize) {
        batch.reset(origin, tiling.packets());
        for cy in band..(band + tiling.band_rows()).min(rows) {
            for cx in (0..cols).step_by(4) {
                let lanes = (cols - cx).min(4);
                let dirs = directions4(&mut rng, (cx, cy), lanes, (cols, rows), frame);
                let slots = [0, 1, 2, 3].map(|lane| tiling.slot(cx + lane, cy - band));
                batch.set4(&slots[..lanes as usize], dirs);
            }
        }
        occluded += scene.count_occluded(batch, params.radius, skip);
    }
    let visible = count - occluded;
    let p = f64::from(visible) / f64::from(count);
    // Binomial standard error with the unbiased sample variance (n - 1); an upper bound for stratified sampling.
    // With one sample nothing can be estimated, so report the worst case, 0.5.
    let std_error = if count > 1 { (p * (1.0 - p) / f64::from(count - 1)).sqrt() } else { 0.5 };
    (p as f32, std_error as f32)
}
