//! The directional light's camera for shadow maps: an orthographic projection looking along `-towards_light`,
//! fitted to the scene's objects, in the scene passes' depth convention (reversed-Z: nearest to the light is depth
//! 1, farthest 0), so a depth-only Scene pass drawn with `light_view_proj` in place of `view_proj` is a shadow map.

use glam::{Mat4, Vec3, Vec4};

/// Relative margin added on every side of the fitted volume (a fraction of its largest extent): keeps the bounds
/// off the clip planes, and gives a flat scene (a plane lit from straight above) a non-zero depth range.
pub const FIT_MARGIN: f32 = 0.01;

/// Smallest half-extent of the fitted volume along any axis, relative to the largest coordinate of its centre (a
/// point-sized scene): some f32 steps there, so x, y and depth stay finite. Relative, not in world units: a scene at
/// 1e-6 scale keeps its whole map (`tiny` in the hard cases).
pub const MIN_HALF_EXTENT_RELATIVE: f32 = 64.0 * f32::EPSILON;

/// Smallest half-extent when everything is at the origin (or there is nothing): any positive normal f32 works.
pub const MIN_HALF_EXTENT: f32 = 1e-30;

/// The light's view and orthographic projection.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LightCamera {
    /// World → light view (right-handed, looking down −Z along `-towards_light`).
    pub view: Mat4,
    /// Light view → clip: x and y of the fitted volume to [−1, 1], the nearest point (towards the light) to depth
    /// 1 and the farthest to 0.
    pub proj: Mat4,
}

impl LightCamera {
    /// Both matrices the identity (a pipeline without a scene).
    pub const IDENTITY: Self = Self { view: Mat4::IDENTITY, proj: Mat4::IDENTITY };

    /// World → light clip space.
    pub fn view_proj(&self) -> Mat4 {
        self.proj * self.view
    }

    /// The camera for a light shining along `-towards_light` (any length but zero) over the world-space points
    /// `points` (an object's bounding-box corners, say); with no points, a small volume around the origin.
    pub fn fit(towards_light: Vec3, points: impl IntoIterator<Item = Vec3>) -> Self {
        let d = towards_light.normalize_or(Vec3::Y);
        // Any up not parallel to the light direction; the choice only rotates the map about its axis.
        let up = if d.y.abs() > 0.99 { Vec3::Z } else { Vec3::Y };
        let points: Vec<Vec3> = points.into_iter().filter(|p| p.is_finite()).collect();
        let center = if points.is_empty() {
            Vec3::ZERO
        } else {
            let (lo, hi) = bounds(points.iter().copied());
            (lo + hi) * 0.5
        };
        let view = glam::camera::rh::view::look_at_mat4(center, center - d, up);
        let (mut lo, mut hi) = if points.is_empty() {
            (Vec3::ZERO, Vec3::ZERO)
        } else {
            bounds(points.iter().map(|p| view.transform_point3(*p)))
        };
        let margin = (hi - lo).max_element() * FIT_MARGIN;
        let mid = (lo + hi) * 0.5;
        let least = (mid.abs().max_element() * MIN_HALF_EXTENT_RELATIVE).max(MIN_HALF_EXTENT);
        let half = ((hi - lo) * 0.5 + Vec3::splat(margin)).max(Vec3::splat(least));
        lo = mid - half;
        hi = mid + half;
        // View space looks down −Z: the point nearest the light has the largest z, which maps to depth 1
        // (reversed-Z); x and y map linearly to [−1, 1].
        let size = hi - lo;
        let proj = Mat4::from_cols(
            Vec4::new(2.0 / size.x, 0.0, 0.0, 0.0),
            Vec4::new(0.0, 2.0 / size.y, 0.0, 0.0),
            Vec4::new(0.0, 0.0, 1.0 / size.z, 0.0),
            Vec4::new(-(hi.x + lo.x) / size.x, -(hi.y + lo.y) / size.y, -lo.z / size.z, 1.0),
        );
        Self { view, proj }
    }
}

/// Componentwise minimum and maximum of a non-empty set of points.
fn bounds(points: impl Iterator<Item = Vec3>) -> (Vec3, Vec3) {
    points.fold((Vec3::splat(f32::INFINITY), Vec3::splat(f32::NEG_INFINITY)), |(lo, hi), p| (lo.min(p), hi.max(p)))
}

/// The eight corners of the box `lo`..`hi`.
pub fn corners(lo: Vec3, hi: Vec3) -> [Vec3; 8] {
    std::array::from_fn(|i| {
        Vec3::new(
            if i & 1 == 0 { lo.x } else { hi.x },
            if i & 2 == 0 { lo.y } else { hi.y },
            if i & 4 == 0 { lo.z } else { hi.z },
        )
    })
}

/// Object-space bounding box of `positions` (`None` when empty).
pub fn mesh_bounds(positions: &[[f32; 3]]) -> Option<(Vec3, Vec3)> {
    (!positions.is_empty()).then(|| bounds(positions.iter().map(|p| Vec3::from(*p))))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn clip(m: Mat4, p: Vec3) -> Vec3 {
        let c = m * Vec4::new(p.x, p.y, p.z, 1.0);
        c.truncate() / c.w
    }

    #[test]
    fn every_corner_lands_inside_the_clip_volume() {
        let lo = Vec3::new(-6.0, -0.5, -6.0);
        let hi = Vec3::new(6.0, 2.0, 4.0);
        for towards in [Vec3::Y, Vec3::new(0.5, 1.0, 0.35), Vec3::new(-1.0, 0.2, 0.0), Vec3::NEG_Y, Vec3::X] {
            let m = LightCamera::fit(towards, corners(lo, hi)).view_proj();
            for p in corners(lo, hi) {
                let c = clip(m, p);
                assert!(c.x.abs() < 1.0 && c.y.abs() < 1.0, "{towards:?}: {p:?} → {c:?}");
                assert!(c.z > 0.0 && c.z < 1.0, "{towards:?}: {p:?} → depth {}", c.z);
            }
        }
    }

    #[test]
    fn the_light_looks_down_minus_z_and_nearer_the_light_is_deeper() {
        let towards = Vec3::new(0.5, 1.0, 0.35);
        let camera = LightCamera::fit(towards, corners(Vec3::splat(-1.0), Vec3::splat(1.0)));
        let d = camera.view.transform_vector3(-towards.normalize());
        assert!((d - Vec3::NEG_Z).length() < 1e-5, "the light direction in light view is {d:?}");
        // Two points on one light ray: the one towards the light is nearer, so (reversed-Z) has the larger depth.
        let m = camera.view_proj();
        let (a, b) = (clip(m, Vec3::ZERO + towards * 0.5), clip(m, Vec3::ZERO - towards * 0.5));
        assert!((a.truncate() - b.truncate()).length() < 1e-5, "same ray, same texel: {a:?} {b:?}");
        assert!(a.z > b.z, "nearer the light must be deeper: {} vs {}", a.z, b.z);
    }

    #[test]
    fn a_unit_box_lit_from_above_fills_the_map() {
        // By hand: light straight down, up = +Z, so light-view x = world x, light-view y = −world z... (look_at_rh
        // from the centre: forward −Y, right = forward × up = (−Y) × Z = −X; glam's view x is `right`), depth along
        // world y. The box [−1, 1]³ spans 2 units in each axis; with the 1% margin of 2 units (0.02) the half-extent
        // is 1.02, so the corner (1, 1, 1) lands at |x| = |y| = 1 / 1.02 and, being on the top face (nearest the
        // light), at depth (1.02 + 1) / 2.04 over the 2.04-unit depth range: 0.990196.
        let m = LightCamera::fit(Vec3::Y, corners(Vec3::splat(-1.0), Vec3::splat(1.0))).view_proj();
        let c = clip(m, Vec3::ONE);
        assert!((c.x.abs() - 1.0 / 1.02).abs() < 1e-5 && (c.y.abs() - 1.0 / 1.02).abs() < 1e-5, "{c:?}");
        assert!((c.z - 2.02 / 2.04).abs() < 1e-5, "top corner depth {}", c.z);
        let bottom = clip(m, Vec3::new(1.0, -1.0, 1.0));
        assert!((bottom.z - 0.02 / 2.04).abs() < 1e-5, "bottom corner depth {}", bottom.z);
    }

    #[test]
    fn a_micrometre_scene_fills_the_map_as_a_metre_scene_does() {
        // No absolute epsilon: the same box at 1e-6 scale lands on the same clip coordinates.
        let at = |scale: f32| {
            let m = LightCamera::fit(Vec3::new(0.5, 1.0, 0.35), corners(Vec3::splat(-scale), Vec3::splat(scale)));
            clip(m.view_proj(), Vec3::splat(scale))
        };
        let (metre, micro) = (at(1.0), at(1e-6));
        assert!((metre - micro).length() < 1e-4, "{metre:?} vs {micro:?}");
    }

    #[test]
    fn a_flat_floor_gets_a_depth_range() {
        let m = LightCamera::fit(Vec3::Y, corners(Vec3::new(-6.0, 0.0, -6.0), Vec3::new(6.0, 0.0, 6.0))).view_proj();
        let c = clip(m, Vec3::new(3.0, 0.0, 3.0));
        assert!(c.is_finite() && c.z > 0.0 && c.z < 1.0, "{c:?}");
    }
}
