//! The traced scene: triangles in BVH order plus an obvhs BVH2; primary rays through obvhs' closest-hit traversal.

use std::time::Duration;

use glam::{Vec3, Vec3A};
use obvhs::{
    BvhBuildParams,
    bvh2::{Bvh2, builder::build_bvh2_from_tris},
    ray::{Ray, RayHit},
    triangle::Triangle,
};

use super::watertight::{Shear, Tri, relative};

/// A closest hit: distance parameter along the ray and the hit triangle.
#[derive(Clone, Copy, Debug)]
pub(super) struct Hit {
    pub t: f32,
    pub point: Vec3,
    pub tri: Tri,
}

/// World-space triangles, counter-clockwise front faces (the geometric normal `(v1 - v0) × (v2 - v0)` points
/// out of the front face), ready for ray queries.
///
/// Triangles with a non-finite vertex or zero area are dropped at construction (they cannot be hit and would
/// poison the BVH); [`ReferenceScene::triangle_count`] counts the kept ones.
///
/// Exact duplicates (the same three vertices, bit for bit, in the same cyclic order, so the same front face) are
/// kept once: a BVH cannot separate coincident primitives, so n copies would make every ray through them test all n
/// (3,000 copies of one sphere cost quadratic time), and an occlusion ray leaving one copy would hit the next at
/// distance 0. A duplicate with the opposite winding is a different front face and is kept. Geometry that merely
/// overlaps (coplanar, or offset by rounding) is traced as it is.
pub struct ReferenceScene {
    /// `None` when no triangle survived: every ray misses.
    bvh: Option<Bvh2>,
    /// Kept triangles in BVH leaf order (`tris[slot]` for a leaf slot).
    tris: Vec<Tri>,
    kept: usize,
    dropped: usize,
    duplicates: usize,
}

/// The vertices' bits from the smallest vertex on, keeping the cyclic order (and so the winding); -0 reads as +0.
fn duplicate_key(v: [Vec3A; 3]) -> [u32; 9] {
    let bits = v.map(|p| (p + Vec3A::ZERO).to_array().map(f32::to_bits));
    let first = (0..3).min_by_key(|&i| bits[i]).unwrap_or(0);
    let mut key = [0; 9];
    for k in 0..3 {
        key[3 * k..3 * k + 3].copy_from_slice(&bits[(first + k) % 3]);
    }
    key
}

/// The triangles worth tracing, in input order (finite, non-zero area, the first of each exact duplicate), and how
/// many duplicates were merged. Only the vertices are kept: [`Tri::new`] derives the rest after the BVH build, so
/// the build's peak holds 48 bytes a triangle of ours, not the 80 of a [`Tri`] and the duplicate set's.
fn keep_unique(triangles: Vec<[Vec3; 3]>) -> (Vec<Triangle>, usize) {
    let mut kept = Vec::with_capacity(triangles.len());
    let mut seen = std::collections::HashSet::with_capacity(triangles.len());
    let mut duplicates = 0;
    for [a, b, c] in triangles {
        let (v0, v1, v2) = (Vec3A::from(a), Vec3A::from(b), Vec3A::from(c));
        if !(v0.is_finite() && v1.is_finite() && v2.is_finite()) || unit_normal(v0, v1, v2) == Vec3A::ZERO {
            continue;
        }
        if !seen.insert(duplicate_key([v0, v1, v2])) {
            duplicates += 1;
            continue;
        }
        kept.push(Triangle { v0, v1, v2 });
    }
    (kept, duplicates)
}

/// `(v1 - v0) × (v2 - v0)` normalised; zero for a zero-area (or overflowing) triangle.
fn unit_normal(v0: Vec3A, v1: Vec3A, v2: Vec3A) -> Vec3A {
    (v1 - v0).cross(v2 - v0).normalize_or_zero()
}

impl Tri {
    /// Kept triangle `id` with its normal and extent.
    fn new(t: &Triangle, id: u32) -> Self {
        let (v0, v1, v2) = (t.v0, t.v1, t.v2);
        let extent = (v1 - v0).abs().max((v2 - v0).abs()).max((v2 - v1).abs()).max_element();
        Self { v0, v1, v2, normal: unit_normal(v0, v1, v2), extent, id }
    }
}

impl std::fmt::Debug for ReferenceScene {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("ReferenceScene")
            .field("triangles", &self.kept)
            .field("dropped", &self.dropped)
            .field("duplicates", &self.duplicates)
            .finish()
    }
}

impl ReferenceScene {
    /// Builds the BVH over `triangles` (world space, any units; counter-clockwise front faces). Single-threaded;
    /// about a second per million triangles. Memory: at most [`super::REFERENCE_BYTES_PER_TRIANGLE`] bytes per input
    /// triangle at the peak, the input included (the BVH build's); `tests/reference_memory.rs` checks it.
    pub fn new(triangles: Vec<[Vec3; 3]>) -> Self {
        let input = triangles.len();
        let (kept, duplicates) = keep_unique(triangles);
        let count = kept.len();
        if kept.is_empty() {
            return Self { bvh: None, tris: Vec::new(), kept: 0, dropped: input, duplicates: 0 };
        }
        let bvh = build_bvh2_from_tris(&kept, BvhBuildParams::medium_build(), &mut Duration::default());
        // Reorder into leaf order; an index the BVH does not know (never expected) maps to the first triangle
        // rather than panicking, which at worst duplicates a primitive.
        let tris = bvh
            .primitive_indices
            .iter()
            .map(|&i| match kept.get(i as usize) {
                Some(t) => Tri::new(t, i),
                None => Tri::new(&kept[0], 0),
            })
            .collect();
        Self { bvh: Some(bvh), tris, kept: count, dropped: input - count - duplicates, duplicates }
    }

    /// Number of triangles the scene traces: the input count minus [`ReferenceScene::dropped_triangle_count`] and
    /// [`ReferenceScene::duplicate_triangle_count`].
    pub fn triangle_count(&self) -> usize {
        self.kept
    }

    /// Number of input triangles that exactly repeated a kept one (same vertices and winding) and were merged.
    pub fn duplicate_triangle_count(&self) -> usize {
        self.duplicates
    }

    /// Number of input triangles dropped because a vertex was non-finite or the area was zero.
    pub fn dropped_triangle_count(&self) -> usize {
        self.dropped
    }

    /// Closest hit with `t` in `[tmin, tmax]` along `origin + t * dir` (`dir` need not be unit length; `t` is in
    /// units of `dir`). `cull` returns true for triangles to ignore.
    pub(super) fn closest_hit(
        &self,
        origin: Vec3,
        dir: Vec3,
        tmin: f32,
        tmax: f32,
        cull: impl Fn(&Tri) -> bool,
    ) -> Option<Hit> {
        let bvh = self.bvh.as_ref()?;
        if !origin.is_finite() {
            return None;
        }
        let shear = Shear::new(dir)?;
        let org = Vec3A::from(origin);
        // obvhs only accepts t < ray.tmax; nudge it so a hit exactly at tmax (the far plane) counts.
        let obvhs_ray = Ray::new(org, Vec3A::from(dir), tmin, tmax.next_up());
        let mut hit = RayHit::none();
        let found = bvh.ray_traverse(obvhs_ray, &mut hit, |r, slot| {
            let tri = &self.tris[slot];
            if cull(tri) {
                return f32::INFINITY;
            }
            shear.intersect(&relative(tri, org), r.tmin, tmax).map_or(f32::INFINITY, |(t, _)| t)
        });
        if !found {
            return None;
        }
        let tri = *self.tris.get(hit.primitive_id as usize)?;
        let (t, [b0, b1, b2]) = shear.intersect(&relative(&tri, org), tmin, tmax)?;
        // Interpolating the vertices keeps the point's error relative to the triangle, not to the camera distance.
        let point = Vec3::from(tri.v0 * b0 + tri.v1 * b1 + tri.v2 * b2);
        Some(Hit { t, point, tri })
    }

    /// True when `origin + t * dir` hits a triangle (either side) with `0 < t < tmax`, ignoring triangle `skip`:
    /// one ray through obvhs' own traversal, stopping at the first hit. The tracer uses the packet traversal of
    /// `occlusion`, which must agree with this ray for ray (its tests check that).
    #[cfg(test)]
    pub(super) fn occluded(&self, origin: Vec3, dir: Vec3, tmax: f32, skip: Option<u32>) -> bool {
        let Some(bvh) = self.bvh.as_ref() else { return false };
        let Some(shear) = Shear::new(dir).filter(|_| origin.is_finite()) else { return false };
        let org = Vec3A::from(origin);
        let obvhs_ray = Ray::new(org, Vec3A::from(dir), 0.0, tmax);
        !bvh.ray_traverse_miss(obvhs_ray, |r, slot| {
            let tri = &self.tris[slot];
            if Some(tri.id) == skip || !shear.blocks(&relative(tri, org), r.tmax) { f32::INFINITY } else { 0.0 }
        })
    }

    /// The BVH (`None` when no triangle was kept) and the triangles in its leaf order, for the packet traversal.
    pub(super) fn parts(&self) -> Option<(&Bvh2, &[Tri])> {
        Some((self.bvh.as_ref()?, &self.tris))
    }
}
