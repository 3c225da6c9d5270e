//! Invariant checks on [`MeshData`] and the geometric predicates the loader uses to drop bad triangles.

use super::{MeshData, MeshError};

/// How far a normal's length may be from 1 and still count as unit length.
pub(crate) const UNIT_TOLERANCE: f32 = 1e-3;

/// A triangle is degenerate when its area is below this times the mesh's bounding-box diagonal squared.
pub(crate) const DEGENERATE_RELATIVE_AREA: f64 = 1e-12;

impl MeshData {
    /// Checks the invariants documented on [`MeshData`]: finite positions; normals empty or one unit-length
    /// normal per position; UVs (when present) one finite pair per position; a whole number of triangles; every
    /// index in bounds; a finite material colour.
    ///
    /// Returns the first broken invariant as [`MeshError::Invalid`], naming the 0-based vertex or index.
    pub fn validate(&self) -> Result<(), MeshError> {
        let fail = |reason: String| Err(MeshError::Invalid { mesh: self.name.clone(), reason });
        let n = self.positions.len();
        if let Some(i) = self.positions.iter().position(|p| !all_finite(p)) {
            return fail(format!("position {i} is not finite: {:?}", self.positions[i]));
        }
        if !self.normals.is_empty() {
            if self.normals.len() != n {
                return fail(format!("{} normals for {n} positions", self.normals.len()));
            }
            if let Some(i) = self.normals.iter().position(|v| !is_unit(v)) {
                return fail(format!("normal {i} is not unit length: {:?}", self.normals[i]));
            }
        }
        if let Some(uvs) = &self.uvs {
            if uvs.len() != n {
                return fail(format!("{} UVs for {n} positions", uvs.len()));
            }
            if let Some(i) = uvs.iter().position(|uv| !all_finite(uv)) {
                return fail(format!("UV {i} is not finite: {:?}", uvs[i]));
            }
        }
        if !self.indices.len().is_multiple_of(3) {
            return fail(format!("{} indices is not a whole number of triangles", self.indices.len()));
        }
        if let Some(i) = self.indices.iter().position(|&ix| ix as usize >= n) {
            return fail(format!("index {i} is {} but there are {n} vertices", self.indices[i]));
        }
        if let Some(color) = self.material_color
            && !all_finite(&color)
        {
            return fail(format!("material colour is not finite: {color:?}"));
        }
        Ok(())
    }
}

/// True when every component is finite.
pub(crate) fn all_finite<const N: usize>(v: &[f32; N]) -> bool {
    v.iter().all(|c| c.is_finite())
}

/// True when `v` is finite and of length 1 within [`UNIT_TOLERANCE`].
pub(crate) fn is_unit(v: &[f32; 3]) -> bool {
    all_finite(v) && (glam::Vec3::from_array(*v).length() - 1.0).abs() <= UNIT_TOLERANCE
}

/// Squared length of the bounding-box diagonal of the vertices `indices` refers to, in f64 so huge or tiny
/// meshes neither overflow nor underflow. Out-of-range indices are skipped; 0 for no vertices.
pub(crate) fn bounding_diagonal_squared(positions: &[[f32; 3]], indices: &[u32]) -> f64 {
    let mut lo = [f64::INFINITY; 3];
    let mut hi = [f64::NEG_INFINITY; 3];
    for p in indices.iter().filter_map(|&i| positions.get(i as usize)) {
        for axis in 0..3 {
            lo[axis] = lo[axis].min(f64::from(p[axis]));
            hi[axis] = hi[axis].max(f64::from(p[axis]));
        }
    }
    if lo[0] > hi[0] {
        return 0.0;
    }
    (0..3).map(|axis| (hi[axis] - lo[axis]).powi(2)).sum()
}

/// Twice the triangle's area, squared, in f64 (cheaper than the area and enough to compare against a threshold).
pub(crate) fn double_area_squared(a: [f32; 3], b: [f32; 3], c: [f32; 3]) -> f64 {
    let d = |p: [f32; 3], q: [f32; 3]| {
        glam::DVec3::from_array(p.map(f64::from)) - glam::DVec3::from_array(q.map(f64::from))
    };
    d(b, a).cross(d(c, a)).length_squared()
}

/// True when the triangle repeats a vertex index or its area is below [`DEGENERATE_RELATIVE_AREA`] times
/// `diagonal_squared`. Out-of-range indices count as degenerate.
pub(crate) fn is_degenerate(positions: &[[f32; 3]], tri: [u32; 3], diagonal_squared: f64) -> bool {
    let [i, j, k] = tri;
    if i == j || j == k || i == k {
        return true;
    }
    let (Some(&a), Some(&b), Some(&c)) =
        (positions.get(i as usize), positions.get(j as usize), positions.get(k as usize))
    else {
        return true;
    };
    // (2A)^2 < (2 * eps * d^2)^2, i.e. A < eps * d^2, without a square root.
    let limit = 2.0 * DEGENERATE_RELATIVE_AREA * diagonal_squared;
    let doubled = double_area_squared(a, b, c);
    !(doubled.is_finite() && doubled > 0.0 && doubled >= limit * limit)
}
