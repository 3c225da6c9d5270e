//! Per-pixel error maps as float files: an AO beside the reference it was judged against, unscaled, so a user can
//! look at the error where the figure's PNG only shows it clamped to [`super::figure::ERROR_SCALE`]
//! (`ao-figure --error-maps DIR`, `bench --error-maps`).

use std::path::{Path, PathBuf};

use crate::output::array::{Array, Samples};
use crate::reference::ReferenceImage;

/// The channels of an error map, in order: the AO judged, the reference AO, `ao − reference` (signed; 0 on sky,
/// where the metrics leave pixels out) and the reference's own standard error (its noise floor).
pub const ERROR_MAP_CHANNELS: [&str; 4] = ["ao", "reference", "error", "std_error"];

/// The error map of `ao` (one value a pixel, row-major, the reference's size) as a float32 H × W × 4 array.
pub fn error_map_array(ao: &[f32], reference: &ReferenceImage, label: &str) -> Array {
    let mut values = Vec::with_capacity(ao.len() * 4);
    for (i, &value) in ao.iter().enumerate() {
        let truth = reference.ao.get(i).copied().unwrap_or(f32::NAN);
        let covered = reference.coverage.get(i).copied().unwrap_or(false);
        let error = if covered { value - truth } else { 0.0 };
        values.extend([value, truth, error, reference.std_error.get(i).copied().unwrap_or(0.0)]);
    }
    Array {
        shape: vec![reference.height as usize, reference.width as usize, 4],
        channels: ERROR_MAP_CHANNELS.to_vec(),
        samples: Samples::F32(values),
        source: format!("the error map of {label}"),
    }
}

/// Writes the error map of `ao` to `dir/NAME-error.exr` (`NAME` the label with anything but letters, digits, `-`,
/// `_` and `.` replaced by `_`) and returns the path.
pub fn save_error_map(
    dir: &Path,
    label: &str,
    ao: &[f32],
    reference: &ReferenceImage,
) -> Result<PathBuf, crate::Error> {
    let name: String =
        label.chars().map(|c| if c.is_ascii_alphanumeric() || "-_.".contains(c) { c } else { '_' }).collect();
    let path = dir.join(format!("{name}-error.exr"));
    crate::output::save_array(&error_map_array(ao, reference, label), &path)?;
    Ok(path)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_error_is_signed_and_zero_on_sky() {
        let reference = ReferenceImage {
            width: 2,
            height: 1,
            ao: vec![0.5, 1.0],
            view_depth: vec![1.0, 0.0],
            coverage: vec![true, false],
            std_error: vec![0.01, 0.0],
        };
        let array = error_map_array(&[0.25, 0.0], &reference, "x");
        assert_eq!(array.shape, [1, 2, 4]);
        let Samples::F32(values) = array.samples else { panic!("f32") };
        // Pixel 0: 0.25 − 0.5 = −0.25; pixel 1 is sky: its error is 0 whatever the AO says.
        assert_eq!(values, [0.25, 0.5, -0.25, 0.01, 0.0, 1.0, 0.0, 0.0]);
    }
}
