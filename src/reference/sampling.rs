//! Per-pixel random streams, stratified cosine-weighted hemisphere sampling, the AO estimator and the
//! self-intersection offset.

use std::f32::consts::FRAC_PI_4;

use glam::{Vec2, Vec3};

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
    fn next_f32(&mut self) -> f32 {
        (self.next_u64() >> 40) as f32 * UNIT_ROUNDOFF
    }
}

/// Splits `n` strata into `cols × rows = n` equal cells, as square as the divisors of `n` allow (a prime `n` gives
/// `1 × n` strips). Equal cells keep the allocation proportional, so the stratified estimator's variance never
/// exceeds the independent-sampling one.
fn strata_grid(n: u32) -> (u32, u32) {
    let mut cols = (n as f64).sqrt() as u32;
    while cols > 1 && !n.is_multiple_of(cols) {
        cols -= 1;
    }
    let cols = cols.max(1);
    (cols, n / cols)
}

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

/// Monte-Carlo AO at `origin` (already offset off the surface) over the hemisphere of the unit normal `n`:
/// `(mean visibility, standard error)`. `skip` is the triangle the point lies on, if known.
pub(super) fn estimate_ao(
    scene: &ReferenceScene,
    origin: Vec3,
    n: Vec3,
    params: &AoParams,
    pixel_index: u64,
    skip: Option<u32>,
) -> (f32, f32) {
    // NaN and non-positive radii see nothing: the integral is over an empty ball.
    if params.radius.is_nan() || params.radius <= 0.0 {
        return (1.0, 0.0);
    }
    let count = params.samples_per_pixel.max(1);
    let (cols, rows) = strata_grid(count);
    let (tangent, bitangent) = n.any_orthonormal_pair();
    let mut rng = PixelRng::new(params.seed, pixel_index);
    let mut visible = 0u32;
    for i in 0..count {
        let (cx, cy) = (i % cols, i / cols);
        let u = Vec2::new(
            ((cx as f32 + rng.next_f32()) / cols as f32).min(ONE_MINUS),
            ((cy as f32 + rng.next_f32()) / rows as f32).min(ONE_MINUS),
        );
        // Malley's method: a uniform disk point lifted to the hemisphere is cosine-distributed, so the
        // estimator of (1/π)∫V cosθ dω is the plain mean of the visibilities.
        let d = concentric_disk(u);
        let up = (1.0 - d.length_squared()).max(0.0).sqrt();
        let dir = (tangent * d.x + bitangent * d.y + n * up).normalize_or(n);
        if !scene.occluded(origin, dir, params.radius, skip) {
            visible += 1;
        }
    }
    let p = f64::from(visible) / f64::from(count);
    // Binomial standard error with the unbiased sample variance (n - 1); an upper bound for stratified sampling.
    // With one sample nothing can be estimated, so report the worst case, 0.5.
    let std_error = if count > 1 { (p * (1.0 - p) / f64::from(count - 1)).sqrt() } else { 0.5 };
    (p as f32, std_error as f32)
}
