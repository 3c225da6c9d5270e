//! The watertight ray/triangle test (Woop, Benthin, Wald: "Watertight Ray/Triangle Intersection", JCGT 2013).
//! Watertight matters here: a pixel centre on a quad's diagonal must hit one of its two triangles.
//!
//! The test is split into its per-direction part ([`Shear`]: the major axis and the shear that maps the ray onto
//! +Z) and the triangle's vertices relative to the ray origin ([`relative`]), so rays sharing an origin (a pixel's
//! occlusion rays) compute the latter once per triangle. The arithmetic, and so every result, is the same either way.

use glam::{Vec3, Vec3A};

/// One traced triangle, stored in BVH leaf order so traversal needs no index indirection.
#[derive(Clone, Copy, Debug)]
pub(super) struct Tri {
    pub v0: Vec3A,
    pub v1: Vec3A,
    pub v2: Vec3A,
    /// Unit geometric normal, `(v1 - v0) × (v2 - v0)` normalised (the counter-clockwise front side).
    pub normal: Vec3A,
    /// Largest edge extent (max-norm): the self-intersection offset grows with it (see `trace_pixel`).
    pub extent: f32,
    /// Index among the kept triangles, so an occlusion ray can skip the triangle it leaves.
    pub id: u32,
}

/// A triangle's vertices minus the ray origin, padded to four lanes so the sheared axes index without bounds checks.
pub(super) type Relative = [[f32; 4]; 3];

/// `tri`'s vertices relative to `origin`.
#[inline]
pub(super) fn relative(tri: &Tri, origin: Vec3A) -> Relative {
    [
        (tri.v0 - origin).extend(0.0).to_array(),
        (tri.v1 - origin).extend(0.0).to_array(),
        (tri.v2 - origin).extend(0.0).to_array(),
    ]
}

/// The per-direction precomputation of the watertight test.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub(super) struct Shear {
    /// `kx`, `ky`, `kz`: the permuted axes (`kz` the direction's largest component).
    k: [u8; 3],
    /// `sx`, `sy`, `sz`: `dir[kx] / dir[kz]`, `dir[ky] / dir[kz]`, `1 / dir[kz]`.
    s: [f32; 3],
}

impl Shear {
    /// `None` for a zero or non-finite direction.
    pub(super) fn new(dir: Vec3) -> Option<Self> {
        if !dir.is_finite() || dir == Vec3::ZERO {
            return None;
        }
        let a = dir.abs();
        let kz = if a.x >= a.y && a.x >= a.z {
            0
        } else if a.y >= a.z {
            1
        } else {
            2
        };
        let mut kx = (kz + 1) % 3;
        let mut ky = (kx + 1) % 3;
        // Keep the winding of the sheared space independent of the major axis' sign.
        if dir[kz] < 0.0 {
            std::mem::swap(&mut kx, &mut ky);
        }
        Some(Self { k: [kx as u8, ky as u8, kz as u8], s: [dir[kx] / dir[kz], dir[ky] / dir[kz], 1.0 / dir[kz]] })
    }

    /// A shear from its axes `[kx, ky, kz]` and factors `[sx, sy, sz]`, computed elsewhere as [`Shear::new`] does.
    pub(super) fn from_parts(k: [u8; 3], s: [f32; 3]) -> Self {
        Self { k, s }
    }

    /// `(t, barycentrics of v0, v1, v2)` for a hit with `tmin <= t <= tmax`, either face, of the triangle whose
    /// vertices relative to the ray origin are `rel`.
    #[inline]
    pub(super) fn intersect(&self, rel: &Relative, tmin: f32, tmax: f32) -> Option<(f32, [f32; 3])> {
        let [a, b, c] = rel;
        let (kx, ky, kz) = (usize::from(self.k[0]) & 3, usize::from(self.k[1]) & 3, usize::from(self.k[2]) & 3);
        let [sx, sy, sz] = self.s;
        let (ax, ay) = (a[kx] - sx * a[kz], a[ky] - sy * a[kz]);
        let (bx, by) = (b[kx] - sx * b[kz], b[ky] - sy * b[kz]);
        let (cx, cy) = (c[kx] - sx * c[kz], c[ky] - sy * c[kz]);
        let mut u = cx * by - cy * bx;
        let mut v = ax * cy - ay * cx;
        let mut w = bx * ay - by * ax;
        if u == 0.0 || v == 0.0 || w == 0.0 {
            // On an edge in f32: redo the 2D cross products in f64 so shared edges resolve consistently.
            let f = |p: f32, q: f32, r: f32, s: f32| (f64::from(p) * f64::from(q) - f64::from(r) * f64::from(s)) as f32;
            u = f(cx, by, cy, bx);
            v = f(ax, cy, ay, cx);
            w = f(bx, ay, by, ax);
        }
        if (u < 0.0 || v < 0.0 || w < 0.0) && (u > 0.0 || v > 0.0 || w > 0.0) {
            return None;
        }
        let det = u + v + w;
        if det == 0.0 {
            return None;
        }
        let t_scaled = (u * a[kz] + v * b[kz] + w * c[kz]) * sz;
        let t = t_scaled / det;
        if !(t >= tmin && t <= tmax) {
            return None;
        }
        let inv = 1.0 / det;
        Some((t, [u * inv, v * inv, w * inv]))
    }

    /// True when the ray hits the triangle strictly between 0 and `tmax` (what blocks an occlusion ray).
    #[inline]
    pub(super) fn blocks(&self, rel: &Relative, tmax: f32) -> bool {
        matches!(self.intersect(rel, 0.0, tmax), Some((t, _)) if t > 0.0 && t < tmax)
    }
}
