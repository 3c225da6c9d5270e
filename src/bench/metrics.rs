//! Error metrics against the ray-traced reference: masked float errors with the affine remap stated, and FLIP on
//! colour images.

use crate::reference::ReferenceImage;

/// The error of one AO buffer against the reference, over geometry pixels (the reference's coverage) only.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct AoError {
    /// Geometry pixels compared (finite on both sides).
    pub pixels: usize,
    /// Geometry pixels where the AO was NaN or infinite (left out of every figure below, and reported).
    pub non_finite: usize,
    /// RMSE after the least-squares remap `reference ≈ a·ao + b` (what the bench ranks by: the paper's occlusion
    /// scale is not cosine AO, so each method gets its best affine map, and the map is reported).
    pub rmse: f64,
    /// RMSE of the AO as it is, no remap.
    pub rmse_unfitted: f64,
    /// Mean of `ao − reference`, no remap (the remapped bias is 0 by construction of the fit).
    pub bias: f64,
    /// `(a, b)` of the remap.
    pub remap: (f64, f64),
}

/// Compares `ao` (row-major, the reference's size; one value a pixel) with `reference` over its geometry pixels.
pub fn ao_error(ao: &[f32], reference: &ReferenceImage) -> Result<AoError, String> {
    let expected = reference.ao.len();
    if ao.len() != expected {
        return Err(format!(
            "AO has {} pixels, the reference {}×{} has {expected}",
            ao.len(),
            reference.width,
            reference.height
        ));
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
    let n = pairs.len() as f64;
    if pairs.is_empty() {
        return Ok(AoError { pixels: 0, non_finite, rmse: 0.0, rmse_unfitted: 0.0, bias: 0.0, remap: (1.0, 0.0) });
    }
    let mean_x = pairs.iter().map(|p| p.0).sum::<f64>() / n;
    let mean_y = pairs.iter().map(|p| p.1).sum::<f64>() / n;
    let sxx: f64 = pairs.iter().map(|p| (p.0 - mean_x) * (p.0 - mean_x)).sum();
    let sxy: f64 = pairs.iter().map(|p| (p.0 - mean_x) * (p.1 - mean_y)).sum();
    // A constant AO (a disabled stage) carries no information: its best map is the reference's mean.
    let a = if sxx > 1e-12 * n { sxy / sxx } else { 0.0 };
    let b = mean_y - a * mean_x;
    let rms = |f: &dyn Fn(f64) -> f64| (pairs.iter().map(|p| (f(p.0) - p.1).powi(2)).sum::<f64>() / n).sqrt();
    Ok(AoError {
        pixels: pairs.len(),
        non_finite,
        rmse: rms(&|x| a * x + b),
        rmse_unfitted: rms(&|x| x),
        bias: pairs.iter().map(|p| p.0 - p.1).sum::<f64>() / n,
        remap: (a, b),
    })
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
) -> Result<(FlipStats, nv_flip::FlipImageFloat), String> {
    let expected = width as usize * height as usize * 3;
    if reference.len() != expected || actual.len() != expected {
        return Err(format!(
            "FLIP needs two {width}×{height} RGB8 images ({expected} bytes), got {} and {}",
            reference.len(),
            actual.len()
        ));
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
    fn an_affine_copy_of_the_reference_fits_exactly_and_reports_its_map() {
        let truth = vec![0.2, 0.5, 0.9, 1.0, 0.7];
        let ao: Vec<f32> = truth.iter().map(|t| (t - 0.1) / 2.0).collect();
        let e = ao_error(&ao, &reference(truth, vec![true; 5])).unwrap();
        assert!(e.rmse < 1e-6, "{e:?}");
        assert!((e.remap.0 - 2.0).abs() < 1e-5 && (e.remap.1 - 0.1).abs() < 1e-5, "{e:?}");
        assert!(e.rmse_unfitted > 0.2 && e.bias < -0.2, "{e:?}");
    }

    #[test]
    fn sky_pixels_and_non_finite_values_are_left_out_and_counted() {
        let e = ao_error(&[0.5, f32::NAN, 0.0], &reference(vec![0.5, 0.5, 1.0], vec![true, true, false])).unwrap();
        assert_eq!((e.pixels, e.non_finite), (1, 1));
        assert_eq!(e.rmse_unfitted, 0.0);
    }

    #[test]
    fn a_constant_ao_gets_the_reference_mean() {
        let e = ao_error(&[1.0, 1.0], &reference(vec![0.4, 0.6], vec![true, true])).unwrap();
        assert_eq!(e.remap.0, 0.0);
        assert!((e.remap.1 - 0.5).abs() < 1e-6 && (e.rmse - 0.1).abs() < 1e-6, "{e:?}");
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
