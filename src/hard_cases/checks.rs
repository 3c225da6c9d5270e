//! The checks of the hard-case suite, their bounds (each a named constant saying where it comes from) and the
//! image measurements behind them.
//!
//! Every bound was measured on lavapipe (Mesa 22.3.6, LLVM 15, `llvmpipe (LLVM 15.0.6, 256 bits)`) at the suite's
//! default size, 160×90 (2× checks at 320×180), over every pipeline file × every hard scene; no real GPU was
//! available. The margins are stated per bound.

use std::fmt;

use crate::gpu::TextureData;

/// One check of the suite (named as in `assets/hard-cases.ron`'s known properties).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord, serde::Deserialize)]
pub enum Check {
    /// No NaN or ±Inf in any texel of any GPU texture of the plan (every ping-pong partner included).
    Finite,
    /// Every texel of every AO texture the contract names (`ao_range` in `assets/hard-cases.ron`) is within [0, 1].
    AoRange,
    /// Pixels of the open plane region (see `PlaneRegion`) whose AO reads occluded.
    PlaneAo,
    /// Pixels of the open plane region that an outline pass painted.
    PlaneOutline,
    /// Largest relative error of the G-buffer's view depth against the plane's analytic depth (banding, precision).
    PlaneDepth,
    /// Pixels of a uniformly lit plane on a toon band edge that are not in the plane's majority colour.
    BandEdge,
    /// FLIP mean of the render at twice the size, box-downsampled, against the render at the size.
    Resolution,
    /// FLIP mean of the scene scaled by 1e-3 (camera, objects, clip range, length uniforms) against the scene.
    ScaleDown,
    /// FLIP mean of the scene scaled by 1e3 against the scene.
    ScaleUp,
    /// FLIP mean of the scene translated (by 1e4 units; the far scenes back to the origin) against the scene.
    Translate,
    /// Pixels that differ between two independent runs (a fresh renderer each) of the same scene.
    Determinism,
}

impl Check {
    /// Every check, in table order.
    pub const ALL: [Check; 11] = [
        Check::Finite,
        Check::AoRange,
        Check::PlaneAo,
        Check::PlaneOutline,
        Check::PlaneDepth,
        Check::BandEdge,
        Check::Resolution,
        Check::ScaleDown,
        Check::ScaleUp,
        Check::Translate,
        Check::Determinism,
    ];

    /// Column header.
    pub fn header(&self) -> &'static str {
        match self {
            Check::Finite => "finite",
            Check::AoRange => "AO∈[0,1]",
            Check::PlaneAo => "plane AO",
            Check::PlaneOutline => "plane lines",
            Check::PlaneDepth => "plane depth",
            Check::BandEdge => "band edge",
            Check::Resolution => "2× res",
            Check::ScaleDown => "×1e-3",
            Check::ScaleUp => "×1e3",
            Check::Translate => "+1e4",
            Check::Determinism => "determinism",
        }
    }

    /// The bound a measured value must not exceed.
    pub fn bound(&self) -> f64 {
        match self {
            Check::Finite | Check::AoRange | Check::Determinism => 0.0,
            Check::PlaneAo => PLANE_AO_MAX_FRACTION,
            Check::PlaneOutline => PLANE_OUTLINE_MAX_FRACTION,
            Check::PlaneDepth => PLANE_DEPTH_MAX_RELATIVE_ERROR,
            Check::BandEdge => BAND_EDGE_MAX_FRACTION,
            Check::Resolution => RESOLUTION_FLIP_MEAN_MAX,
            Check::ScaleDown | Check::ScaleUp => SCALE_FLIP_MEAN_MAX,
            Check::Translate => TRANSLATE_FLIP_MEAN_MAX,
        }
    }

    /// What the measured value is, with its unit (the table's legend).
    pub fn measures(&self) -> &'static str {
        match self {
            Check::Finite => "non-finite texels over every texture of the plan",
            Check::AoRange => "AO texels outside [0, 1]",
            Check::PlaneAo => "fraction of plane pixels with AO < 1 − PLANE_AO_OPEN_EPSILON",
            Check::PlaneOutline => {
                "fraction of plane pixels the outline pass changed by more than PLANE_OUTLINE_MIN_CHANGE"
            }
            Check::PlaneDepth => "max |view_depth − analytic| / analytic over plane pixels",
            Check::BandEdge => "fraction of plane pixels not in the plane's most common output colour",
            Check::Resolution => "FLIP mean, 2× render box-downsampled vs 1× render",
            Check::ScaleDown => "FLIP mean, scene ×1e-3 vs scene",
            Check::ScaleUp => "FLIP mean, scene ×1e3 vs scene",
            Check::Translate => "FLIP mean, scene translated vs scene",
            Check::Determinism => "output pixels differing between two runs",
        }
    }
}

impl fmt::Display for Check {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.header())
    }
}

/// AO below `1 − this` counts as occluded on the open plane. An f16 AO of 1.0 blurred over open pixels stays 1.0
/// exactly; 1/64 leaves room for f16 rounding in the blur (4.9e-4 per pass) and is far below any visible occlusion
/// (one toon band is 1/4 of intensity).
pub const PLANE_AO_OPEN_EPSILON: f32 = 1.0 / 64.0;

/// Occluded plane pixels allowed, as a fraction of the plane region. Measured: 0 for the hemisphere SSAO on every
/// plane scene; the paper's sphere SSAO reads 2–100 % occluded there (its documented property). 0.5 % tolerates a
/// handful of pixels (4 at 160×90 on a half-screen plane) flipping at the region's margin on another build.
pub const PLANE_AO_MAX_FRACTION: f64 = 0.005;

/// Output pixels whose largest channel changed by at least this (of 1) through the outline pass count as outlined.
/// Eight 8-bit steps: below it the anti-aliased outline is invisible at toon contrast.
pub const PLANE_OUTLINE_MIN_CHANGE: f32 = 8.0 / 255.0;

/// Outlined plane pixels allowed, as a fraction of the plane region. Measured 0 for the relative outline on every
/// plane scene; the paper's fixed threshold paints whole bands of a grazing or distant plane. Same margin as
/// [`PLANE_AO_MAX_FRACTION`].
pub const PLANE_OUTLINE_MAX_FRACTION: f64 = 0.005;

/// Pixels closer than this (at the suite's base size, scaled with it) to a pixel outside the plane region are not
/// part of it: silhouettes draw lines there by design, and AO legitimately darkens the floor next to an object over
/// the blur's reach (10 px for 10 × 3×3) plus the SSAO radius's footprint.
pub const PLANE_MARGIN_PX: u32 = 12;

/// The margin next to background (sky) pixels: only the silhouette line (outline width 1 px, anti-aliasing 1 px)
/// reaches into the plane there; background AO is 1, so nothing bleeds.
pub const PLANE_SKY_MARGIN_PX: u32 = 2;

/// Largest relative view-depth error on the plane. Measured ≤ 5e-5 on the grazing planes and 1.1e-3 on
/// `near_far_horizon`'s floor (two triangles 2e5 units wide: f32 perspective interpolation of the view position,
/// worst at the horizon). Bound 2e-3 catches the banding of a quantised depth read back as distance (forward-Z
/// unorm24 with near 1e-3 steps by whole units at 100 m, 10 %+) but not f16 storage (4.9e-4 relative); the formats
/// table in docs/pipeline-format.md keeps view depth R32Float for that.
pub const PLANE_DEPTH_MAX_RELATIVE_ERROR: f64 = 2.0e-3;

/// Plane pixels allowed outside the majority toon colour. Measured: 0 with the band-edge guard, ~50 % without it
/// (last-bit noise around exactly 3/4). A handful of pixels on another build: 0.5 %.
pub const BAND_EDGE_MAX_FRACTION: f64 = 0.005;

/// FLIP mean between the downsampled 2× render and the 1× render. What differs legitimately: 1-px outlines become
/// half-coverage lines, toon band edges and silhouettes move by half a pixel, and the blurs and outline widths are in
/// pixels (half the world-space reach at 2×). Measured: ≤ 0.066 without outlines (phong, toon_ao, debug_views on
/// every scene), ≤ 0.11 with the anti-aliased relative outline (`edge_cut`, where the ring's silhouette runs along
/// the whole image); the paper's aliased 1-px outline measures 0.15–0.34 (a known property) and band speckle 0.25+.
/// Bound 0.12: the worst passing figure plus a tenth, below every figure of a real resolution dependence.
pub const RESOLUTION_FLIP_MEAN_MAX: f64 = 0.12;

/// FLIP mean between a scene scaled by 1e-3 or 1e3 and the scene. With view-space maths and relative thresholds the
/// image is the same up to f32 rounding: measured below 1e-3 (a few pixels flipping at band and silhouette edges),
/// while one absolute epsilon left in a shader changes whole regions (0.05+). Bound 0.005: five times the worst
/// measured, a tenth of a real change.
pub const SCALE_FLIP_MEAN_MAX: f64 = 0.005;

/// FLIP mean between a scene translated by 1e4 and the scene (the same as [`SCALE_FLIP_MEAN_MAX`]; with the
/// camera-relative model-view product measured below 1e-3).
pub const TRANSLATE_FLIP_MEAN_MAX: f64 = 0.005;

pub use crate::output::Rgb8;

/// FLIP mean of `actual` against `reference` (FLIP's default pixels-per-degree), or `None`
/// when the sizes differ.
pub fn flip_mean(reference: &Rgb8, actual: &Rgb8) -> Option<f32> {
    if (reference.width, reference.height) != (actual.width, actual.height) {
        return None;
    }
    crate::bench::metrics::flip_rgb8(&reference.pixels, &actual.pixels, reference.width, reference.height)
        .ok()
        .map(|(stats, _)| stats.mean)
}

/// Texels with a NaN or infinite channel (over the channels the format stores).
pub fn non_finite(data: &TextureData) -> usize {
    let channels = data.format.channels().clamp(1, 4) as usize;
    data.texels.iter().filter(|t| t[..channels].iter().any(|c| !c.is_finite())).count()
}

/// Texels whose first channel lies outside [0, 1] (NaN included).
pub fn outside_unit(data: &TextureData) -> usize {
    data.texels.iter().filter(|t| !(0.0..=1.0).contains(&t[0])).count()
}

/// The plane region's pixels after removing a `margin`-pixel band next to anything outside it: `depths` is the
/// analytic depth per pixel (`None` off the region), `stored` the G-buffer's view depth. A pixel whose stored depth
/// is well in front of the analytic one (an object in front) is outside the region too.
pub fn region_mask(depths: &[Option<f64>], stored: &TextureData, margin: u32, sky_margin: u32) -> Vec<bool> {
    let (w, h) = (stored.width, stored.height);
    let inside: Vec<bool> =
        depths.iter().zip(&stored.texels).map(|(d, t)| d.is_some_and(|d| f64::from(t[0]) > 0.5 * d)).collect();
    let m = margin as i64;
    let mut mask = vec![false; inside.len()];
    for y in 0..h as i64 {
        for x in 0..w as i64 {
            let mut ok = inside[(y * w as i64 + x) as usize];
            'scan: for dy in -m..=m {
                for dx in -m..=m {
                    if !ok {
                        break 'scan;
                    }
                    let (qx, qy) = (x + dx, y + dy);
                    // Off-screen neighbours do not disqualify: the region may run into the image border.
                    if qx >= 0 && qy >= 0 && qx < w as i64 && qy < h as i64 {
                        let q = (qy * w as i64 + qx) as usize;
                        let sky = stored.texels[q][0] <= 0.0;
                        let reach = if sky { sky_margin as i64 } else { m };
                        ok = inside[q] || dx.abs() > reach || dy.abs() > reach;
                    }
                }
            }
            mask[(y * w as i64 + x) as usize] = ok;
        }
    }
    mask
}

/// Largest relative error of `stored` view depth against the analytic depth over the mask; `None` when no masked
/// pixel has an analytic depth (nothing was measured).
pub fn depth_error(depths: &[Option<f64>], stored: &TextureData, mask: &[bool]) -> Option<f64> {
    depths
        .iter()
        .zip(&stored.texels)
        .zip(mask)
        .filter(|(_, m)| **m)
        .filter_map(|((d, t), _)| d.map(|d| ((f64::from(t[0]) - d) / d).abs()))
        .reduce(f64::max)
}

/// Fraction of masked pixels whose AO reads occluded (`None` for an empty mask).
pub fn occluded_fraction(ao: &TextureData, mask: &[bool]) -> Option<f64> {
    fraction(mask, |i| ao.texels[i][0] < 1.0 - PLANE_AO_OPEN_EPSILON)
}

/// Fraction of masked pixels that the outline pass changed (`lit` before it, `output` after; `None` for an empty
/// mask).
pub fn outlined_fraction(lit: &TextureData, output: &TextureData, mask: &[bool]) -> Option<f64> {
    fraction(mask, |i| (0..3).any(|c| (lit.texels[i][c] - output.texels[i][c]).abs() >= PLANE_OUTLINE_MIN_CHANGE))
}

/// A pixel of the band-edge plane counts as flipped when a channel differs from the plane's most common colour by
/// more than this: one band is 1/4 of intensity (~48 levels on the 0.75 albedo), while an unquantised pipeline's AO
/// or rounding noise moves a few levels.
pub const BAND_FLIP_MIN_CHANGE: u8 = 16;

/// Fraction of masked pixels whose RGB8 colour differs from the most common one among them by more than
/// [`BAND_FLIP_MIN_CHANGE`] in some channel (a toon band flip); `None` for an empty mask.
pub fn flipped_fraction(image: &Rgb8, mask: &[bool]) -> Option<f64> {
    let mut counts: std::collections::HashMap<[u8; 3], usize> = std::collections::HashMap::new();
    for (i, _) in mask.iter().enumerate().filter(|(_, m)| **m) {
        let p = &image.pixels[3 * i..3 * i + 3];
        *counts.entry([p[0], p[1], p[2]]).or_default() += 1;
    }
    let mode = counts.iter().max_by_key(|(_, n)| **n).map(|(c, _)| *c)?;
    fraction(mask, |i| (0..3).any(|c| image.pixels[3 * i + c].abs_diff(mode[c]) > BAND_FLIP_MIN_CHANGE))
}

/// Pixels of the mask (what the plane checks measure over).
pub fn mask_count(mask: &[bool]) -> usize {
    mask.iter().filter(|m| **m).count()
}

/// Hits over masked pixels; `None` for an empty mask, which measured nothing (never a pass by default).
fn fraction(mask: &[bool], hit: impl Fn(usize) -> bool) -> Option<f64> {
    let total = mask_count(mask);
    if total == 0 {
        return None;
    }
    let hits = mask.iter().enumerate().filter(|(i, m)| **m && hit(*i)).count();
    Some(hits as f64 / total as f64)
}
