//! Error metrics against the ray-traced reference and FLIP on colour images.
//!
//! The headline figure is the error a user gets: the AO as the pipeline writes it, with no fit to the answer. Beside
//! it stand the "do nothing" baseline (a constant AO of 1 on the same pixels), the error over occluded pixels only
//! (where most geometry pixels are open, a near-constant AO otherwise scores well), and the skill score
//! `1 − MSE / MSE(no AO)`. The least-squares remap `reference ≈ a·ao + b` is kept as a labelled, secondary figure: it
//! says how far the AO is from the reference *up to scale and offset*, which no user gets.

use crate::reference::ReferenceImage;

/// Reference AO below this counts as occluded (the open-sky value is exactly 1; Monte-Carlo noise on a fully open
/// pixel is 0, so anything below 0.99 saw at least 1% of its rays blocked).
pub const OCCLUDED_BELOW: f32 = 0.99;

/// The error of one AO buffer against the reference, over geometry pixels (the reference's coverage) only. Every
/// figure is NaN when there is nothing to compute it over (no geometry pixels, no occluded pixels, or a reference
/// with no occlusion at all for the skill), so an empty mask can never pass as a perfect score.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct AoError {
    /// Geometry pixels compared (finite on both sides).
    pub pixels: usize,
    /// Geometry pixels where the AO was NaN or infinite (left out of every figure below, and reported).
    pub non_finite: usize,
    /// RMSE of the AO as it is (no fit): the headline.
    pub rmse: f64,
    /// Mean of `ao − reference`, no fit.
    pub bias: f64,
    /// Geometry pixels whose reference AO is below [`OCCLUDED_BELOW`].
    pub occluded_pixels: usize,
    /// RMSE of the AO as it is over the occluded pixels only.
    pub rmse_occluded: f64,
    /// RMSE of a constant AO of 1 ("no AO") over the same pixels as [`AoError::rmse`].
    pub rmse_no_ao: f64,
    /// RMSE of a constant AO of 1 over the occluded pixels.
    pub rmse_occluded_no_ao: f64,
    /// `1 − MSE / MSE(no AO)`: 1 is the reference, 0 is no better than doing nothing, below 0 is worse than nothing.
    pub skill: f64,
    /// Secondary: RMSE after the least-squares remap `reference ≈ a·ao + b` fitted against the reference itself.
    pub rmse_fitted: f64,
    /// `(a, b)` of that remap.
    pub remap: (f64, f64),
    /// The sums the fit is made from, so a fit over several images pooled is exactly one fit over all their pixels.
    pub fit_sums: FitSums,
}

/// Sums over the `(ao, reference)` pairs of one or more images: enough for the least-squares line and its residual,
/// and additive, so images pool exactly.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct FitSums {
    /// Pairs summed.
    pub n: f64,
    /// Σ ao.
    pub x: f64,
    /// Σ reference.
    pub y: f64,
    /// Σ ao².
    pub xx: f64,
    /// Σ ao · reference.
    pub xy: f64,
    /// Σ reference².
    pub yy: f64,
}

impl FitSums {
    fn of(pairs: &[(f64, f64)]) -> FitSums {
        pairs.iter().fold(FitSums::default(), |s, &(x, y)| FitSums {
            n: s.n + 1.0,
            x: s.x + x,
            y: s.y + y,
            xx: s.xx + x * x,
            xy: s.xy + x * y,
            yy: s.yy + y * y,
        })
    }

    fn add(self, o: FitSums) -> FitSums {
        FitSums {
            n: self.n + o.n,
            x: self.x + o.x,
            y: self.y + o.y,
            xx: self.xx + o.xx,
            xy: self.xy + o.xy,
            yy: self.yy + o.yy,
        }
    }

    /// The least-squares `(a, b)` of `reference ≈ a·ao + b` and the RMSE after it; NaN for no pairs. A constant `ao`
    /// (a disabled stage) carries no information, so its best map is the mean of the reference.
    pub fn fit(&self) -> ((f64, f64), f64) {
        if self.n == 0.0 {
            return ((f64::NAN, f64::NAN), f64::NAN);
        }
        let (mean_x, mean_y) = (self.x / self.n, self.y / self.n);
        // Centred second moments (sums of squared deviations).
        let sxx = (self.xx - self.n * mean_x * mean_x).max(0.0);
        let sxy = self.xy - self.n * mean_x * mean_y;
        let syy = (self.yy - self.n * mean_y * mean_y).max(0.0);
        let a = if sxx > 1e-12 * self.n { sxy / sxx } else { 0.0 };
        // Residual sum of squares of the centred line: syy − 2a·sxy + a²·sxx.
        let residual = (syy - 2.0 * a * sxy + a * a * sxx).max(0.0);
        ((a, mean_y - a * mean_x), (residual / self.n).sqrt())
    }
}

/// Root mean square of `f(ao) − reference` over `pairs`; NaN for none.
fn rms(pairs: &[(f64, f64)], f: impl Fn(f64) -> f64) -> f64 {
    if pairs.is_empty() {
        return f64::NAN;
    }
    (pairs.iter().map(|&(x, y)| (f(x) - y).powi(2)).sum::<f64>() / pairs.len() as f64).sqrt()
}

/// Why two images could not be compared: their sizes differ.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum MetricError {
    /// The AO has another pixel count than the reference.
    #[error("AO has {got} pixels, the reference {width}×{height} has {expected}")]
    AoPixels {
        /// Pixels of the AO.
        got: usize,
        /// Reference width.
        width: u32,
        /// Reference height.
        height: u32,
        /// Pixels of the reference.
        expected: usize,
    },
    /// An RGB8 image of another size than `width × height`.
    #[error("FLIP needs two {width}×{height} RGB8 images ({expected} bytes), got {reference} and {actual}")]
    FlipBytes {
        /// Width asked for.
        width: u32,
        /// Height asked for.
        height: u32,
        /// Bytes that size needs.
        expected: usize,
        /// Bytes of the reference.
        reference: usize,
        /// Bytes of the other image.
        actual: usize,
    },
}

/// Compares `ao` (row-major, the reference's size; one value a pixel) with `reference` over its geometry pixels.
pub fn ao_error(ao: &[f32], reference: &ReferenceImage) -> Result<AoError, MetricError> {
    let expected = reference.ao.len();
    if ao.len() != expected {
        return Err(MetricError::AoPixels {
            got: ao.len(),
            width: reference.width,
            height: reference.height,
            expected,
        });
    }
    let mut pairs = Vec::with_capacity(expected);
    let mut non_finite = 0;
    for (i, (&value, &truth)) in ao.iter().zip(&reference.ao).enumerate() {
        if !reference.coverage[i] {
            continue;
        }
        if !value.is_finite() {
            non_finite += 1;
            continue;
        }
        pairs.push((f64::from(value), f64::from(truth)));
    }
    let occluded: Vec<(f64, f64)> = pairs.iter().copied().filter(|&(_, y)| y < f64::from(OCCLUDED_BELOW)).collect();
    let rmse = rms(&pairs, |x| x);
    let rmse_no_ao = rms(&pairs, |_| 1.0);
    // A reference with no occlusion at all makes "no AO" perfect: the skill is then undefined, not 1 or 0.
    let skill = if rmse_no_ao > 0.0 { 1.0 - (rmse * rmse) / (rmse_no_ao * rmse_no_ao) } else { f64::NAN };
    let fit_sums = FitSums::of(&pairs);
    let (remap, rmse_fitted) = fit_sums.fit();
    let bias =
        if pairs.is_empty() { f64::NAN } else { pairs.iter().map(|p| p.0 - p.1).sum::<f64>() / pairs.len() as f64 };
    Ok(AoError {
        pixels: pairs.len(),
        non_finite,
        rmse,
        bias,
        occluded_pixels: occluded.len(),
        rmse_occluded: rms(&occluded, |x| x),
        rmse_no_ao,
        rmse_occluded_no_ao: rms(&occluded, |_| 1.0),
        skill,
        rmse_fitted,
        remap,
        fit_sums,
    })
}

impl AoError {
    /// One error over the pixels of several images together (a scene set): every RMSE is the root of the
    /// pixel-weighted mean of the parts' squared errors, the bias the pixel-weighted mean, the skill recomputed from
    /// the pooled errors. The secondary fit is one least-squares line over every pixel of every part (from the
    /// summed [`FitSums`]), exactly as if the parts were one image: the one remap a user could apply to the set.
    pub fn pooled(parts: &[AoError]) -> AoError {
        if let [one] = parts {
            return *one;
        }
        let weighted = |value: fn(&AoError) -> f64, weight: fn(&AoError) -> usize, square: bool| {
            let total: usize = parts.iter().map(weight).sum();
            if total == 0 {
                return f64::NAN;
            }
            let sum: f64 = parts
                .iter()
                .filter(|p| weight(p) > 0)
                .map(|p| weight(p) as f64 * if square { value(p).powi(2) } else { value(p) })
                .sum();
            let mean = sum / total as f64;
            if square { mean.sqrt() } else { mean }
        };
        let all = |p: &AoError| p.pixels;
        let occluded = |p: &AoError| p.occluded_pixels;
        let rmse = weighted(|p| p.rmse, all, true);
        let rmse_no_ao = weighted(|p| p.rmse_no_ao, all, true);
        let fit_sums = parts.iter().fold(FitSums::default(), |sum, p| sum.add(p.fit_sums));
        let (remap, rmse_fitted) = fit_sums.fit();
        AoError {
            pixels: parts.iter().map(all).sum(),
            non_finite: parts.iter().map(|p| p.non_finite).sum(),
            rmse,
            bias: weighted(|p| p.bias, all, false),
            occluded_pixels: parts.iter().map(occluded).sum(),
            rmse_occluded: weighted(|p| p.rmse_occluded, occluded, true),
            rmse_no_ao,
            rmse_occluded_no_ao: weighted(|p| p.rmse_occluded_no_ao, occluded, true),
            skill: if rmse_no_ao > 0.0 { 1.0 - (rmse * rmse) / (rmse_no_ao * rmse_no_ao) } else { f64::NAN },
            rmse_fitted,
            remap,
            fit_sums,
        }
    }
}

/// FLIP figures of a colour comparison.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FlipStats {
    /// Mean FLIP error, 0..1.
    pub mean: f32,
    /// 99th percentile.
    pub p99: f32,
    /// Largest.
    pub max: f32,
}

/// FLIP (nv-flip, default 67 pixels per degree) of `actual` against `reference`, both RGB8, `width × height`,
/// row-major. Returns the figures and the per-pixel error map.
pub fn flip_rgb8(
    reference: &[u8],
    actual: &[u8],
    width: u32,
    height: u32,
) -> Result<(FlipStats, nv_flip::FlipImageFloat), MetricError> {
    let expected = width as usize * height as usize * 3;
    if reference.len() != expected || actual.len() != expected {
        return Err(MetricError::FlipBytes {
            width,
            height,
            expected,
            reference: reference.len(),
            actual: actual.len(),
        });
    }
    let r = nv_flip::FlipImageRgb8::with_data(width, height, reference);
    let a = nv_flip::FlipImageRgb8::with_data(width, height, actual);
    let error_map = nv_flip::flip(r, a, nv_flip::DEFAULT_PIXELS_PER_DEGREE);
    let mut pool = nv_flip::FlipPool::from_image(&error_map);
    let stats = FlipStats { mean: pool.mean(), p99: pool.get_percentile(0.99, false), max: pool.max_value() };
    Ok((stats, error_map))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn reference(ao: Vec<f32>, coverage: Vec<bool>) -> ReferenceImage {
        let n = ao.len();
        ReferenceImage { width: n as u32, height: 1, ao, view_depth: vec![1.0; n], coverage, std_error: vec![0.0; n] }
    }

    #[test]
    fn an_affine_copy_of_the_reference_fits_exactly_but_the_headline_is_unfitted() {
        let truth = vec![0.2, 0.5, 0.9, 1.0, 0.7];
        let ao: Vec<f32> = truth.iter().map(|t| (t - 0.1) / 2.0).collect();
        let e = ao_error(&ao, &reference(truth.clone(), vec![true; 5])).unwrap();
        assert!(e.rmse_fitted < 1e-6, "{e:?}");
        assert!((e.remap.0 - 2.0).abs() < 1e-5 && (e.remap.1 - 0.1).abs() < 1e-5, "{e:?}");
        // ao − truth = −(truth + 0.1)/2: −0.15, −0.30, −0.50, −0.55, −0.40.
        let diffs = [0.15f64, 0.30, 0.50, 0.55, 0.40];
        let rmse = (diffs.iter().map(|d| d * d).sum::<f64>() / 5.0).sqrt();
        assert!((e.rmse - rmse).abs() < 1e-6, "{e:?} vs {rmse}");
        assert!((e.bias + diffs.iter().sum::<f64>() / 5.0).abs() < 1e-6, "{e:?}");
    }

    #[test]
    fn the_fit_and_its_residual_by_hand() {
        // ao 0, 0.5, 1 against 0, 1, 0.5: means 0.5 and 0.5, Sxx 0.5, Sxy 0.25, so a = 0.5 and b = 0.25; the line
        // gives 0.25, 0.5, 0.75, residuals −0.25, 0.5, −0.25, mean square 0.375 / 3.
        let e = ao_error(&[0.0, 0.5, 1.0], &reference(vec![0.0, 1.0, 0.5], vec![true; 3])).unwrap();
        assert!((e.remap.0 - 0.5).abs() < 1e-12 && (e.remap.1 - 0.25).abs() < 1e-12, "{e:?}");
        assert!((e.rmse_fitted - 0.125f64.sqrt()).abs() < 1e-12, "{e:?}");
    }

    #[test]
    fn occluded_pixels_no_ao_baseline_and_skill_by_hand() {
        // Two open pixels (reference 1) and two occluded ones (0.5 and 0.8); the AO is 0.9, 1.0, 0.6, 0.8.
        let e = ao_error(&[0.9, 1.0, 0.6, 0.8], &reference(vec![1.0, 1.0, 0.5, 0.8], vec![true; 4])).unwrap();
        assert_eq!((e.pixels, e.occluded_pixels), (4, 2));
        // Squared errors 0.01, 0, 0.01, 0 → MSE 0.005; over the occluded pair 0.01, 0 → 0.005 too.
        assert!((e.rmse - 0.005f64.sqrt()).abs() < 1e-6, "{e:?}");
        assert!((e.rmse_occluded - 0.005f64.sqrt()).abs() < 1e-6, "{e:?}");
        // No AO: squared errors 0, 0, 0.25, 0.04 → MSE 0.0725 over all, 0.145 over the occluded.
        assert!((e.rmse_no_ao - 0.0725f64.sqrt()).abs() < 1e-6, "{e:?}");
        assert!((e.rmse_occluded_no_ao - 0.145f64.sqrt()).abs() < 1e-6, "{e:?}");
        assert!((e.skill - (1.0 - 0.005 / 0.0725)).abs() < 1e-6, "{e:?}");
        // Doing nothing scores a skill of exactly 0; the reference itself 1; worse than nothing goes negative.
        let truth = vec![1.0, 0.5, 0.25];
        assert_eq!(ao_error(&[1.0; 3], &reference(truth.clone(), vec![true; 3])).unwrap().skill, 0.0);
        assert_eq!(ao_error(&[1.0, 0.5, 0.25], &reference(truth.clone(), vec![true; 3])).unwrap().skill, 1.0);
        assert!(ao_error(&[0.0; 3], &reference(truth, vec![true; 3])).unwrap().skill < 0.0);
    }

    #[test]
    fn empty_masks_are_nan_never_a_perfect_score() {
        // No geometry pixel at all.
        let e = ao_error(&[0.5, 0.5], &reference(vec![1.0, 0.3], vec![false, false])).unwrap();
        assert_eq!(e.pixels, 0);
        assert!(e.rmse.is_nan() && e.bias.is_nan() && e.skill.is_nan() && e.rmse_fitted.is_nan(), "{e:?}");
        // Geometry, but nothing occluded: the occluded figures and the skill are undefined.
        let e = ao_error(&[0.9, 1.0], &reference(vec![1.0, 1.0], vec![true, true])).unwrap();
        assert_eq!(e.occluded_pixels, 0);
        assert!(e.rmse.is_finite() && e.rmse_occluded.is_nan() && e.skill.is_nan(), "{e:?}");
    }

    #[test]
    fn sky_pixels_and_non_finite_values_are_left_out_and_counted() {
        let e = ao_error(&[0.5, f32::NAN, 0.0], &reference(vec![0.5, 0.5, 1.0], vec![true, true, false])).unwrap();
        assert_eq!((e.pixels, e.non_finite), (1, 1));
        assert_eq!(e.rmse, 0.0);
    }

    #[test]
    fn a_constant_ao_gets_the_reference_mean_as_its_fit() {
        let e = ao_error(&[1.0, 1.0], &reference(vec![0.4, 0.6], vec![true, true])).unwrap();
        assert_eq!(e.remap.0, 0.0);
        assert!((e.remap.1 - 0.5).abs() < 1e-6 && (e.rmse_fitted - 0.1).abs() < 1e-6, "{e:?}");
        assert!((e.rmse - 0.26f64.sqrt()).abs() < 1e-6, "{e:?}");
    }

    #[test]
    fn pooling_two_images_equals_judging_their_pixels_together() {
        let (truth_a, ao_a) = (vec![1.0, 0.5, 0.8], vec![0.9, 0.6, 0.8]);
        let (truth_b, ao_b) = (vec![0.3, 1.0], vec![0.5, 1.0]);
        let a = ao_error(&ao_a, &reference(truth_a.clone(), vec![true; 3])).unwrap();
        let b = ao_error(&ao_b, &reference(truth_b.clone(), vec![true; 2])).unwrap();
        let together =
            ao_error(&[ao_a, ao_b].concat(), &reference([truth_a, truth_b].concat(), vec![true; 5])).unwrap();
        let pooled = AoError::pooled(&[a, b]);
        assert_eq!((pooled.pixels, pooled.occluded_pixels), (5, 3));
        for (name, x, y) in [
            ("rmse", pooled.rmse, together.rmse),
            ("bias", pooled.bias, together.bias),
            ("occluded", pooled.rmse_occluded, together.rmse_occluded),
            ("no AO", pooled.rmse_no_ao, together.rmse_no_ao),
            ("occluded no AO", pooled.rmse_occluded_no_ao, together.rmse_occluded_no_ao),
            ("skill", pooled.skill, together.skill),
            ("fitted", pooled.rmse_fitted, together.rmse_fitted),
            ("a", pooled.remap.0, together.remap.0),
            ("b", pooled.remap.1, together.remap.1),
        ] {
            assert!((x - y).abs() < 1e-12, "{name}: pooled {x} vs together {y}");
        }
        assert_eq!(AoError::pooled(&[a]), a);
    }

    #[test]
    fn sizes_must_match() {
        assert!(ao_error(&[1.0], &reference(vec![0.4, 0.6], vec![true, true])).is_err());
        assert!(flip_rgb8(&[0; 3], &[0; 6], 1, 1).is_err());
    }

    #[test]
    fn flip_is_zero_for_equal_images_and_grows_with_a_change() {
        let a = vec![128u8; 16 * 16 * 3];
        let mut b = a.clone();
        assert_eq!(flip_rgb8(&a, &b, 16, 16).unwrap().0.mean, 0.0);
        b[..16 * 3].fill(255);
        let (stats, _) = flip_rgb8(&a, &b, 16, 16).unwrap();
        assert!(stats.mean > 0.01 && stats.max > 0.3, "{stats:?}");
    }
}
