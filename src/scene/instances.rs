//! Instanced objects: the placement of every copy (`instances: Grid(..)`), generated on the CPU, and the caps that
//! bound what one object may ask the GPU to draw.

use glam::Vec3;

use crate::spec::{Instances, ObjectSpec};

/// Most copies of one object.
pub const MAX_INSTANCES: u64 = 65_536;

/// Most triangles one instanced object may draw (copies × the triangles of its meshes): bounds the time of a draw.
pub const MAX_INSTANCED_TRIANGLES: u64 = 1 << 26;

/// Why an object's `instances` cannot be drawn.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum InstanceError {
    /// A count of 0, or more copies than [`MAX_INSTANCES`].
    #[error("a grid of {counts:?} copies is {total}; an object has 1..={max} copies")]
    Count {
        /// Copies along X, Y and Z.
        counts: [u32; 3],
        /// Their product.
        total: u64,
        /// [`MAX_INSTANCES`].
        max: u64,
    },
    /// A spacing that is not finite.
    #[error("grid spacing must be finite (got {spacing:?})")]
    Spacing {
        /// As written.
        spacing: [f32; 3],
    },
    /// More triangles than [`MAX_INSTANCED_TRIANGLES`].
    #[error("{copies} copies of {triangles} triangles are {total} triangles; an instanced object draws at most {max}")]
    Triangles {
        /// Copies.
        copies: u64,
        /// Triangles of one copy.
        triangles: u64,
        /// Their product.
        total: u64,
        /// [`MAX_INSTANCED_TRIANGLES`].
        max: u64,
    },
}

/// Each copy's `(offset x, y, z, scale)`, in index order (see [`Instances::Grid`]).
pub fn placements(instances: &Instances) -> Result<Vec<[f32; 4]>, InstanceError> {
    match instances {
        Instances::Grid { counts, spacing } => {
            let total = counts.iter().map(|&n| u64::from(n)).product::<u64>();
            if total == 0 || total > MAX_INSTANCES {
                return Err(InstanceError::Count { counts: *counts, total, max: MAX_INSTANCES });
            }
            if !spacing.iter().all(|s| s.is_finite()) {
                return Err(InstanceError::Spacing { spacing: *spacing });
            }
            let n = Vec3::new(counts[0] as f32, counts[1] as f32, counts[2] as f32);
            let centre = (n - Vec3::ONE) * 0.5;
            let spacing = Vec3::from(*spacing);
            let mut out = Vec::with_capacity(total as usize);
            for iz in 0..counts[2] {
                for iy in 0..counts[1] {
                    for ix in 0..counts[0] {
                        let offset = (Vec3::new(ix as f32, iy as f32, iz as f32) - centre) * spacing;
                        out.push([offset.x, offset.y, offset.z, 1.0]);
                    }
                }
            }
            Ok(out)
        }
    }
}

/// The placements of `object`'s copies (empty when it has no `instances`), whose meshes have `triangles` in all.
pub fn of_object(object: &ObjectSpec, triangles: u64) -> Result<Vec<[f32; 4]>, InstanceError> {
    let Some(instances) = &object.instances else { return Ok(Vec::new()) };
    let placements = placements(instances)?;
    check_triangles(placements.len() as u64, triangles)?;
    Ok(placements)
}

/// Checks that `copies` of a mesh of `triangles` stay under [`MAX_INSTANCED_TRIANGLES`].
pub fn check_triangles(copies: u64, triangles: u64) -> Result<(), InstanceError> {
    let total = copies.saturating_mul(triangles);
    if total > MAX_INSTANCED_TRIANGLES {
        return Err(InstanceError::Triangles { copies, triangles, total, max: MAX_INSTANCED_TRIANGLES });
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_grid_is_centred_and_ordered_x_first() {
        let grid = Instances::Grid { counts: [3, 1, 2], spacing: [2.0, 5.0, 1.0] };
        let got = placements(&grid).expect("grid");
        let expected: Vec<[f32; 4]> = [(-2.0, -0.5), (0.0, -0.5), (2.0, -0.5), (-2.0, 0.5), (0.0, 0.5), (2.0, 0.5)]
            .iter()
            .map(|&(x, z)| [x, 0.0, z, 1.0])
            .collect();
        assert_eq!(got, expected);
    }

    #[test]
    fn counts_and_triangles_are_capped() {
        let zero = Instances::Grid { counts: [4, 0, 4], spacing: [1.0; 3] };
        assert!(matches!(placements(&zero), Err(InstanceError::Count { total: 0, .. })));
        let many = Instances::Grid { counts: [257, 256, 1], spacing: [1.0; 3] };
        assert!(matches!(placements(&many), Err(InstanceError::Count { .. })));
        let most = Instances::Grid { counts: [256, 256, 1], spacing: [1.0; 3] };
        assert_eq!(placements(&most).map(|p| p.len()), Ok(65_536));
        assert!(check_triangles(65_536, 1024).is_ok());
        assert!(check_triangles(65_536, 1025).is_err());
    }
}
