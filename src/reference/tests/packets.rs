//! The packet traversal and the four-lane sampling are exact rewrites: ray for ray they give what obvhs' one-ray
//! any-hit traversal and the one-at-a-time direction formulas give, so images stay bit-identical.

use glam::{Quat, Vec3};

use super::super::occlusion::{LANES, RayBatch, Tiling};
use super::super::sampling::{PixelRng, direction, directions4, estimate_ao, offset_origin, strata_grid};
use super::*;

/// Floor, a box, a sphere standing on the floor and a thin slanted plate: flat (zero-thickness) boxes, boxes holding
/// the ray origins, contacts and creases.
fn cluttered() -> Vec<Tri> {
    let mut tris = [floor(6.0), cuboid(Vec3::new(-1.0, 0.0, -1.0), Vec3::new(0.5, 1.2, 0.3))].concat();
    let point = |u: f32, v: f32| {
        let (theta, phi) = (u * std::f32::consts::TAU, v * std::f32::consts::PI);
        Vec3::new(phi.sin() * theta.cos(), phi.cos(), phi.sin() * theta.sin()) * 0.7 + Vec3::new(1.3, 0.7, 0.4)
    };
    for i in 0..24 {
        for j in 0..12 {
            let (u0, u1, v0, v1) = (i as f32 / 24.0, (i + 1) as f32 / 24.0, j as f32 / 12.0, (j + 1) as f32 / 12.0);
            let (a, b, c, d) = (point(u0, v0), point(u1, v0), point(u1, v1), point(u0, v1));
            let out = (a + c) * 0.5 - Vec3::new(1.3, 0.7, 0.4);
            tris.extend(quad(a, b, c, d, out).into_iter().filter(|t| (t[1] - t[0]).cross(t[2] - t[0]) != Vec3::ZERO));
        }
    }
    let tilt = Quat::from_rotation_z(0.4);
    let plate = floor(0.8).iter().map(|t| t.map(|v| tilt * v + Vec3::new(-0.3, 0.25, 1.2))).collect::<Vec<_>>();
    [tris, plate].concat()
}

/// A small deterministic stream of unit vectors, with axis-aligned ones and ones with tiny components (obvhs'
/// `safe_inverse` replaces their inverses) mixed in.
fn directions(count: usize, salt: u64) -> Vec<Vec3> {
    let mut rng = PixelRng::new(salt, 0);
    let special = [Vec3::X, Vec3::NEG_Y, Vec3::Z, Vec3::new(1e-9, 1.0, 0.0), Vec3::new(-1e-8, 0.3, -2e-9)];
    (0..count)
        .map(|i| {
            let random = Vec3::new(rng.next_f32(), rng.next_f32(), rng.next_f32()) * 2.0 - Vec3::ONE;
            special.get(i % 40).copied().unwrap_or(random).normalize_or(Vec3::Y)
        })
        .collect()
}

/// Ray origins on and off the surfaces: offset off the floor and the box's top, inside the box, exactly on the
/// floor's plane, under the sphere, beside the plate and away from everything.
fn origins() -> Vec<(Vec3, Option<u32>)> {
    let on = |p: Vec3, n: Vec3| offset_origin(p, n, p.abs().max_element());
    vec![
        (on(Vec3::new(0.2, 0.0, 0.9), Vec3::Y), None),
        (on(Vec3::new(-0.4, 1.2, -0.2), Vec3::Y), None),
        (Vec3::new(-0.2, 0.6, -0.3), None),
        (Vec3::new(1.3, 0.0, 0.4), None),
        (Vec3::new(0.7, 0.05, 0.9), None),
        (Vec3::new(-0.2, 0.4, 1.25), None),
        (Vec3::new(3.0, 2.5, -3.0), None),
        (on(Vec3::new(0.51, 0.6, 0.0), Vec3::X), None),
    ]
}

#[test]
fn packets_agree_with_one_ray_queries() {
    let scene = ReferenceScene::new(cluttered());
    let (mut agreed, mut occluded) = (0, 0);
    let mut batch = RayBatch::default();
    for (o, (origin, skip)) in origins().into_iter().enumerate() {
        for (r, radius) in [0.05, 0.4, 1.5, f32::INFINITY].into_iter().enumerate() {
            let dirs = directions(3 * LANES, (o * 4 + r) as u64);
            batch.reset(origin, 3);
            // Slots 0.. one at a time, the rest four at a time, with gaps left empty.
            for (slot, dir) in dirs.iter().enumerate().take(LANES) {
                batch.set(slot, *dir);
            }
            for (chunk, four) in dirs[LANES..].chunks(4).enumerate().filter(|(c, _)| c % 5 != 3) {
                let slots: Vec<usize> = (0..four.len()).map(|i| LANES + chunk * 4 + i).collect();
                let lanes = |f: fn(Vec3) -> f32| glam::Vec4::from_array([0, 1, 2, 3].map(|i| f(four[i])));
                batch.set4(&slots, [lanes(|d| d.x), lanes(|d| d.y), lanes(|d| d.z)]);
            }
            let lanes = scene.occluded_lanes(&mut batch, radius, skip);
            for (slot, dir) in dirs.iter().enumerate() {
                let in_batch = slot < LANES || ((slot - LANES) / 4) % 5 != 3;
                let packet = lanes[slot / LANES] >> (slot % LANES) & 1 == 1;
                let one = in_batch && scene.occluded(origin, *dir, radius, skip);
                assert_eq!(packet, one, "origin {origin}, radius {radius}, direction {dir} (slot {slot})");
                agreed += 1;
                occluded += usize::from(one);
            }
        }
    }
    // Not vacuous: both outcomes occur often.
    assert!(occluded > agreed / 10 && occluded < agreed * 9 / 10, "{occluded} of {agreed} occluded");
}

#[test]
fn four_lane_sampling_gives_the_one_at_a_time_bits() {
    let normals =
        [Vec3::Y, Vec3::NEG_Z, Vec3::new(0.3, -0.5, 0.81).normalize(), Vec3::new(-1e-7, 1.0, 1e-6).normalize()];
    for count in [1, 2, 3, 7, 10, 64, 1000] {
        let (cols, rows) = strata_grid(count);
        for (k, n) in normals.into_iter().enumerate() {
            let (tangent, bitangent) = n.any_orthonormal_pair();
            let frame = [tangent, bitangent, n];
            let (mut one, mut four) = (PixelRng::new(5, k as u64), PixelRng::new(5, k as u64));
            for cy in 0..rows {
                for cx in (0..cols).step_by(4) {
                    let lanes = (cols - cx).min(4);
                    let [x, y, z] = directions4(&mut four, (cx, cy), lanes, (cols, rows), frame);
                    for lane in 0..lanes {
                        let expected = direction(&mut one, (cx + lane, cy), (cols, rows), frame);
                        let got = Vec3::new(x[lane as usize], y[lane as usize], z[lane as usize]);
                        let bits = |v: Vec3| v.to_array().map(f32::to_bits);
                        assert_eq!(
                            bits(got),
                            bits(expected),
                            "{count} strata, normal {n}, stratum ({}, {cy})",
                            cx + lane
                        );
                    }
                }
            }
        }
    }
}

/// Every stratum lands in its own slot, within the batch a row of tiles has.
#[test]
fn tiles_cover_each_band_once() {
    for cols in [1, 2, 3, 5, 8, 9, 64, 100] {
        let tiling = Tiling::new(cols);
        let mut seen = std::collections::HashSet::new();
        for cy in 0..tiling.band_rows() {
            for cx in 0..cols {
                let slot = tiling.slot(cx, cy);
                assert!(slot < tiling.packets() * LANES && seen.insert(slot), "cols {cols}: ({cx}, {cy}) → {slot}");
            }
        }
    }
}

/// The estimator over packets equals tracing its directions one by one with obvhs' traversal, to the bit.
#[test]
fn estimates_equal_one_ray_at_a_time() {
    let scene = ReferenceScene::new(cluttered());
    let mut batch = RayBatch::default();
    for (i, (origin, skip)) in origins().into_iter().enumerate() {
        for (spp, radius) in [(1, 0.4), (17, 1.5), (256, 0.4), (300, f32::INFINITY)] {
            let n = [Vec3::Y, Vec3::new(0.2, 0.9, -0.3).normalize()][i % 2];
            let params = AoParams { samples_per_pixel: spp, radius, seed: 9 };
            let got = estimate_ao(&scene, origin, n, &params, i as u64, skip, &mut batch);
            let (cols, rows) = strata_grid(spp);
            let (tangent, bitangent) = n.any_orthonormal_pair();
            let mut rng = PixelRng::new(params.seed, i as u64);
            let mut visible = 0;
            for cy in 0..rows {
                for cx in 0..cols {
                    let dir = direction(&mut rng, (cx, cy), (cols, rows), [tangent, bitangent, n]);
                    visible += u32::from(!scene.occluded(origin, dir, radius, skip));
                }
            }
            let p = f64::from(visible) / f64::from(spp);
            assert_eq!(got.0.to_bits(), (p as f32).to_bits(), "origin {origin}, {spp} spp, radius {radius}");
        }
    }
}
