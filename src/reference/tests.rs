//! Analytic checks of the reference AO renderer. Monte-Carlo assertions allow `SIGMAS` binomial standard errors of
//! the *true* value (an upper bound for the stratified estimator) plus, where stated, a geometric term.

use std::f64::consts::PI;
use std::time::Instant;

use glam::camera::rh::{proj::directx, proj::vulkan, view::look_at_mat4};
use glam::{Mat4, Quat, Vec3};

use super::*;

mod packets;

/// Allowed deviation in standard errors.
const SIGMAS: f64 = 4.0;

type Tri = [Vec3; 3];

/// Two triangles `a b c`, `a c d`, wound so the geometric normal points along `facing`.
fn quad(a: Vec3, b: Vec3, c: Vec3, d: Vec3, facing: Vec3) -> Vec<Tri> {
    if (b - a).cross(c - a).dot(facing) >= 0.0 { vec![[a, b, c], [a, c, d]] } else { vec![[a, c, b], [a, d, c]] }
}

/// Axis-aligned box with outward (counter-clockwise) faces.
fn cuboid(min: Vec3, max: Vec3) -> Vec<Tri> {
    let p = |x: bool, y: bool, z: bool| {
        Vec3::new(if x { max.x } else { min.x }, if y { max.y } else { min.y }, if z { max.z } else { min.z })
    };
    let (f, t) = (false, true);
    [
        (p(f, f, f), p(f, t, f), p(f, t, t), p(f, f, t), Vec3::NEG_X),
        (p(t, f, f), p(t, t, f), p(t, t, t), p(t, f, t), Vec3::X),
        (p(f, f, f), p(t, f, f), p(t, f, t), p(f, f, t), Vec3::NEG_Y),
        (p(f, t, f), p(t, t, f), p(t, t, t), p(f, t, t), Vec3::Y),
        (p(f, f, f), p(t, f, f), p(t, t, f), p(f, t, f), Vec3::NEG_Z),
        (p(f, f, t), p(t, f, t), p(t, t, t), p(f, t, t), Vec3::Z),
    ]
    .into_iter()
    .flat_map(|(a, b, c, d, n)| quad(a, b, c, d, n))
    .collect()
}

/// Floor y = 0 over x, z in [-w, w], facing +y.
fn floor(w: f32) -> Vec<Tri> {
    quad(Vec3::new(-w, 0.0, -w), Vec3::new(-w, 0.0, w), Vec3::new(w, 0.0, w), Vec3::new(w, 0.0, -w), Vec3::Y)
}

/// Wall x = 0, y in [0, h], z in [z0, z1], facing +x.
fn wall_x(h: f32, z0: f32, z1: f32) -> Vec<Tri> {
    let v = |y, z| Vec3::new(0.0, y, z);
    quad(v(0.0, z0), v(h, z0), v(h, z1), v(0.0, z1), Vec3::X)
}

/// Wall z = 0, y in [0, h], x in [x0, x1], facing +z.
fn wall_z(h: f32, x0: f32, x1: f32) -> Vec<Tri> {
    let v = |x, y| Vec3::new(x, y, 0.0);
    quad(v(x0, 0.0), v(x1, 0.0), v(x1, h), v(x0, h), Vec3::Z)
}

/// Floor plus the wall x = 0, both `size` wide and tall (`size` must exceed radius + distance for the wall to act
/// as infinite).
fn crease(size: f32) -> Vec<Tri> {
    [floor(size), wall_x(size, -size, size)].concat()
}

/// Floor plus walls x = 0 (z ≥ 0) and z = 0 (x ≥ 0) meeting at the origin: the inner corner of a box.
fn corner(size: f32) -> Vec<Tri> {
    [floor(size), wall_x(size, 0.0, size), wall_z(size, 0.0, size)].concat()
}

fn transformed(tris: &[Tri], scale: f32, offset: Vec3) -> Vec<Tri> {
    tris.iter().map(|t| t.map(|v| v * scale + offset)).collect()
}

/// Area of the unit-disk segment {x < -a}.
fn segment(a: f64) -> f64 {
    if a >= 1.0 { 0.0 } else { a.acos() - a * (1.0 - a * a).sqrt() }
}

/// Exact AO of a floor point at distance `a·R` from an infinite wall. With cosine sampling the tangent-plane
/// projection of ω is uniform on the unit disk, and the wall occludes exactly the disk segment ω_x < -a.
fn crease_ao(a: f64) -> f64 {
    1.0 - segment(a) / PI
}

/// Exact AO of a floor point at distance `a·R` from both walls of an inner corner: the disk minus two segments,
/// plus their overlap {x < -a, z < -a} counted twice.
fn corner_ao(a: f64) -> f64 {
    let overlap = if a * a * 2.0 >= 1.0 {
        0.0
    } else {
        let f = |u: f64| (u * (1.0 - u * u).sqrt() + u.asin()) / 2.0;
        let top = (1.0 - a * a).sqrt();
        f(top) - f(a) - a * (top - a)
    };
    (PI - 2.0 * segment(a) + overlap) / PI
}

/// Binomial standard error of a mean of `n` samples of a true value `p`.
fn sigma(p: f64, n: u32) -> f64 {
    (p * (1.0 - p) / f64::from(n)).sqrt()
}

fn assert_close(label: &str, estimate: f32, expected: f64, n: u32, geometric: f64) {
    let tolerance = SIGMAS * sigma(expected, n) + geometric;
    let error = (f64::from(estimate) - expected).abs();
    assert!(error <= tolerance, "{label}: estimate {estimate}, expected {expected}, |error| {error} > {tolerance}");
}

/// Reversed-Z perspective camera, 60° vertical field of view (`directx::perspective` is glam 0.34's home of
/// `Mat4::perspective_rh`; swapping near and far reverses Z).
fn camera(eye: Vec3, target: Vec3, up: Vec3, size: (u32, u32), near: f32, far: f32) -> ReferenceCamera {
    let aspect = size.0 as f32 / size.1 as f32;
    ReferenceCamera {
        view: look_at_mat4(eye, target, up),
        proj: directx::perspective(60f32.to_radians(), aspect, far, near),
        width: size.0,
        height: size.1,
        cull_back_faces: false,
    }
}

/// Camera at the origin looking down -Z, 64 × 48, near 0.1, far 100.
fn front_camera() -> ReferenceCamera {
    camera(Vec3::ZERO, Vec3::NEG_Z, Vec3::Y, (64, 48), 0.1, 100.0)
}

/// Fronto-parallel rectangle at view depth `depth` for [`front_camera`], facing the camera.
fn screen_rect(x0: f32, x1: f32, y0: f32, y1: f32, depth: f32) -> Vec<Tri> {
    let v = |x, y| Vec3::new(x, y, -depth);
    quad(v(x0, y0), v(x1, y0), v(x1, y1), v(x0, y1), Vec3::Z)
}

fn ndc_x(x: u32, width: u32) -> f32 {
    (x as f32 + 0.5) / width as f32 * 2.0 - 1.0
}

const FEW: AoParams = AoParams { samples_per_pixel: 4, radius: 1.0, seed: 7 };

#[test]
fn open_plane_is_exactly_unoccluded() {
    let params = AoParams { samples_per_pixel: 16, radius: 5.0, seed: 1 };
    let scene = ReferenceScene::new(floor(500.0));
    let cam = camera(Vec3::new(0.0, 10.0, 0.0), Vec3::ZERO, Vec3::NEG_Z, (32, 32), 0.1, 100.0);
    let image = trace_ao(&scene, &cam, &params, false);
    assert!(image.coverage.iter().all(|&c| c));
    assert!(image.ao.iter().all(|&a| a == 1.0), "min AO {:?}", image.ao.iter().copied().reduce(f32::min));
    assert!(image.std_error.iter().all(|&e| e == 0.0));
    // One primary ray per pixel, 16 occlusion rays per covered pixel (what `reference --stats` counts).
    assert_eq!(image.rays_traced(&params), 32 * 32 * 17);
    assert_eq!(image.rays_traced(&AoParams { radius: 0.0, ..params }), 32 * 32);
    for (i, p) in [Vec3::ZERO, Vec3::new(3.0, 0.0, -7.5), Vec3::new(-499.0, 0.0, 499.0)].into_iter().enumerate() {
        assert_eq!(ao_at_point(&scene, p, Vec3::Y, &params, i as u64), (1.0, 0.0), "point {p}");
    }

    // Tilted and far from the origin: the coplanar neighbour triangle must not self-occlude either.
    let rotation = Quat::from_axis_angle(Vec3::new(1.0, 2.0, 3.0).normalize(), 0.7);
    let centre = Vec3::new(1e4, -2e4, 3e4);
    let tris: Vec<Tri> = floor(500.0).iter().map(|t| t.map(|v| rotation * v + centre)).collect();
    let scene = ReferenceScene::new(tris);
    let normal = rotation * Vec3::Y;
    let cam = camera(centre + normal * 10.0, centre, rotation * Vec3::NEG_Z, (32, 32), 0.1, 100.0);
    let image = trace_ao(&scene, &cam, &params, false);
    assert!(image.coverage.iter().all(|&c| c));
    assert!(image.ao.iter().all(|&a| a == 1.0), "min AO {:?}", image.ao.iter().copied().reduce(f32::min));
    let p = centre + rotation * Vec3::new(123.0, 0.0, -321.0);
    assert_eq!(ao_at_point(&scene, p, normal, &params, 0), (1.0, 0.0));
}

#[test]
fn coincident_copies_are_traced_once() {
    // 1,000 copies of a crease trace as one: same AO, one copy in the BVH.
    let copies: Vec<Tri> = (0..1000).flat_map(|_| crease(4.0)).collect();
    let (single, many) = (ReferenceScene::new(crease(4.0)), ReferenceScene::new(copies));
    assert_eq!((many.triangle_count(), many.duplicate_triangle_count()), (4, 3996));
    let params = AoParams { samples_per_pixel: 1 << 10, radius: 1.0, seed: 3 };
    let point = Vec3::new(0.25, 0.0, 0.3);
    assert_eq!(ao_at_point(&many, point, Vec3::Y, &params, 0), ao_at_point(&single, point, Vec3::Y, &params, 0));
    // A rotated vertex order is the same triangle; the opposite winding is another front face and is kept.
    let mut tris = floor(4.0);
    tris.extend(floor(4.0).iter().map(|&[a, b, c]| [b, c, a]));
    tris.extend(floor(4.0).iter().map(|&[a, b, c]| [a, c, b]));
    let scene = ReferenceScene::new(tris);
    assert_eq!((scene.triangle_count(), scene.duplicate_triangle_count(), scene.dropped_triangle_count()), (4, 2, 0));
}

#[test]
fn crease_is_one_half() {
    let (a, n) = (1e-3f32, 1 << 16);
    let scene = ReferenceScene::new(crease(4.0));
    let params = AoParams { samples_per_pixel: n, radius: 1.0, seed: 3 };
    let (ao, se) = ao_at_point(&scene, Vec3::new(a, 0.0, 0.0), Vec3::Y, &params, 0);
    // Geometric term: a point at distance a·R sees slightly more than half, AO = 0.5 + (2/π)a + O(a³) < 0.5 + a.
    assert_close("crease", ao, 0.5, n, f64::from(a));
    assert_close("crease (exact)", ao, crease_ao(f64::from(a)), n, 0.0);
    assert!(se > 0.0 && f64::from(se) <= sigma(0.5, n - 1) * 1.001, "std error {se}");
}

#[test]
fn inner_corner_is_one_quarter() {
    let (a, n) = (1e-3f32, 1 << 16);
    let scene = ReferenceScene::new(corner(4.0));
    let params = AoParams { samples_per_pixel: n, radius: 1.0, seed: 4 };
    let (ao, _) = ao_at_point(&scene, Vec3::new(a, 0.0, a), Vec3::Y, &params, 0);
    // AO = 0.25 + (4/π)a + O(a²) < 0.25 + 2a.
    assert_close("corner", ao, 0.25, n, 2.0 * f64::from(a));
    assert_close("corner (exact)", ao, corner_ao(f64::from(a)), n, 0.0);
}

#[test]
fn radius_bounds_occlusion() {
    let scene = ReferenceScene::new(crease(8.0));
    let n = 1 << 14;
    for radius in [1.0f32, 0.5, 0.1] {
        let params = AoParams { samples_per_pixel: n, radius, seed: 5 };
        for distance in [1.01 * radius, 1.5 * radius, 3.0 * radius] {
            let point = Vec3::new(distance, 0.0, 0.0);
            assert_eq!(ao_at_point(&scene, point, Vec3::Y, &params, 9), (1.0, 0.0), "R {radius}, d {distance}");
        }
        // Inside the radius the exact finite-R formula holds, not just the ε → 0 limit.
        let (ao, _) = ao_at_point(&scene, Vec3::new(0.5 * radius, 0.0, 0.0), Vec3::Y, &params, 9);
        assert_close("half radius", ao, crease_ao(0.5), n, 0.0);
    }
    for radius in [0.0, -1.0, f32::NAN] {
        let params = AoParams { samples_per_pixel: 16, radius, seed: 5 };
        assert_eq!(ao_at_point(&scene, Vec3::new(0.01, 0.0, 0.0), Vec3::Y, &params, 0), (1.0, 0.0));
    }
    // Unbounded radius: the wall is always within reach.
    let params = AoParams { samples_per_pixel: n, radius: f32::INFINITY, seed: 5 };
    let (ao, _) = ao_at_point(&ReferenceScene::new(crease(1e6)), Vec3::new(1.0, 0.0, 0.0), Vec3::Y, &params, 0);
    assert_close("infinite radius", ao, 0.5, n, 2e-6);
}

fn box_scene() -> (ReferenceScene, ReferenceCamera) {
    let tris = [floor(10.0), cuboid(Vec3::new(-1.0, 0.0, -1.0), Vec3::new(1.0, 1.5, 1.0))].concat();
    let cam = camera(Vec3::new(3.0, 3.0, 4.0), Vec3::new(0.0, 0.5, 0.0), Vec3::Y, (48, 32), 0.1, 50.0);
    (ReferenceScene::new(tris), cam)
}

#[test]
fn deterministic_for_a_seed_and_any_thread_count() {
    let (scene, cam) = box_scene();
    let params = AoParams { samples_per_pixel: 16, radius: 1.0, seed: 11 };
    let bits = |image: &ReferenceImage| image.ao.iter().map(|a| a.to_bits()).collect::<Vec<_>>();
    let first = trace_ao(&scene, &cam, &params, false);
    let second = trace_ao(&scene, &cam, &params, false);
    assert_eq!(bits(&first), bits(&second));
    assert_eq!(first, second);
    assert!(first.ao.iter().any(|&a| a < 0.9), "the scene should have occlusion");

    let other = trace_ao(&scene, &cam, &AoParams { seed: 12, ..params }, false);
    assert_ne!(bits(&first), bits(&other));
    assert_eq!(first.coverage, other.coverage);

    let pool = rayon::ThreadPoolBuilder::new().num_threads(1).build().expect("one-thread pool");
    let single = pool.install(|| trace_ao(&scene, &cam, &params, false));
    assert_eq!(bits(&first), bits(&single));
}

#[test]
fn camera_conventions_match_the_rasteriser() {
    let cam = front_camera();
    let (w, h) = (cam.width, cam.height);
    let half_width = 60f32.to_radians() / 2.0;
    let world_x = |ndc: f32, depth: f32| ndc * half_width.tan() * (w as f32 / h as f32) * depth;

    // Left half of the view.
    let image = trace_ao(&ReferenceScene::new(screen_rect(-1e3, 0.0, -1e3, 1e3, 5.0)), &cam, &FEW, false);
    for y in 0..h {
        for x in 0..w {
            assert_eq!(image.coverage[image.index(x, y)], x < w / 2, "pixel ({x}, {y})");
        }
    }
    // Top-left quadrant: row 0 is the top.
    let image = trace_ao(&ReferenceScene::new(screen_rect(-1e3, 0.0, 0.0, 1e3, 5.0)), &cam, &FEW, false);
    for y in 0..h {
        for x in 0..w {
            assert_eq!(image.coverage[image.index(x, y)], x < w / 2 && y < h / 2, "pixel ({x}, {y})");
        }
    }
    // An edge at NDC x = 0.3, a tenth of a pixel from the nearest centre: coverage follows pixel centres.
    let edge = world_x(0.3, 5.0);
    let image = trace_ao(&ReferenceScene::new(screen_rect(-1e3, edge, -1e3, 1e3, 5.0)), &cam, &FEW, false);
    for y in 0..h {
        for x in 0..w {
            assert_eq!(image.coverage[image.index(x, y)], ndc_x(x, w) < 0.3, "pixel ({x}, {y})");
        }
    }

    // View depth of a fronto-parallel quad at 5 (its diagonal crosses pixel centres: watertight).
    let image = trace_ao(&ReferenceScene::new(screen_rect(-1e3, 1e3, -1e3, 1e3, 5.0)), &cam, &FEW, false);
    assert!(image.coverage.iter().all(|&c| c));
    for (i, &d) in image.view_depth.iter().enumerate() {
        assert!((d - 5.0).abs() <= 1e-4, "pixel {i}: depth {d}");
    }

    // Beyond far (100): sky. Just inside far: covered.
    let image = trace_ao(&ReferenceScene::new(screen_rect(-1e4, 1e4, -1e4, 1e4, 150.0)), &cam, &FEW, false);
    assert!(image.coverage.iter().all(|&c| !c));
    assert!(image.ao.iter().all(|&a| a == 1.0) && image.view_depth.iter().all(|&d| d == 0.0));
    let image = trace_ao(&ReferenceScene::new(screen_rect(-1e4, 1e4, -1e4, 1e4, 99.9)), &cam, &FEW, false);
    assert!(image.coverage.iter().all(|&c| c));

    // In front of near (0.1): clipped, so the quad behind shows.
    let tris = [screen_rect(-1.0, 1.0, -1.0, 1.0, 0.05), screen_rect(-1e3, 1e3, -1e3, 1e3, 5.0)].concat();
    let image = trace_ao(&ReferenceScene::new(tris), &cam, &FEW, false);
    assert!(image.view_depth.iter().all(|&d| (d - 5.0).abs() <= 1e-4));

    // Infinite reversed-Z has no far plane.
    let infinite = ReferenceCamera {
        proj: directx::perspective_infinite_reverse(60f32.to_radians(), w as f32 / h as f32, 0.1),
        ..cam
    };
    let image = trace_ao(&ReferenceScene::new(screen_rect(-1e8, 1e8, -1e8, 1e8, 1e6)), &infinite, &FEW, false);
    assert!(image.coverage.iter().all(|&c| c));
    assert!(image.view_depth.iter().all(|&d| (d - 1e6).abs() <= 1.0));

    // Standard Z (near → 0) works the same.
    let standard =
        ReferenceCamera { proj: directx::perspective(60f32.to_radians(), w as f32 / h as f32, 0.1, 100.0), ..cam };
    let image = trace_ao(&ReferenceScene::new(screen_rect(-1e3, 1e3, -1e3, 1e3, 5.0)), &standard, &FEW, false);
    assert!(image.view_depth.iter().all(|&d| (d - 5.0).abs() <= 1e-4));

    // glam's `vulkan` projections flip Y, so on WebGPU (Y-up NDC) they render upside down; so does the reference.
    let flipped =
        ReferenceCamera { proj: vulkan::perspective(60f32.to_radians(), w as f32 / h as f32, 100.0, 0.1), ..cam };
    let image = trace_ao(&ReferenceScene::new(screen_rect(-1e3, 0.0, 0.0, 1e3, 5.0)), &flipped, &FEW, false);
    for y in 0..h {
        for x in 0..w {
            assert_eq!(image.coverage[image.index(x, y)], x < w / 2 && y >= h / 2, "pixel ({x}, {y})");
        }
    }

    // Orthographic: parallel rays, view depth still the distance along -Z.
    let ortho = ReferenceCamera { proj: directx::orthographic(-4.0, 4.0, -3.0, 3.0, 0.5, 20.0), ..cam };
    let image = trace_ao(&ReferenceScene::new(screen_rect(-1.0, 1.0, -1e3, 1e3, 5.0)), &ortho, &FEW, false);
    for y in 0..h {
        for x in 0..w {
            let i = image.index(x, y);
            assert_eq!(image.coverage[i], ndc_x(x, w).abs() * 4.0 < 1.0, "pixel ({x}, {y})");
            assert!(!image.coverage[i] || (image.view_depth[i] - 5.0).abs() <= 1e-4);
        }
    }
}

#[test]
fn back_face_culling_follows_the_screen_winding() {
    let cam = ReferenceCamera { cull_back_faces: true, ..front_camera() };
    let front = screen_rect(-1e3, 1e3, -1e3, 1e3, 5.0);
    let back: Vec<Tri> = front.iter().map(|&[a, b, c]| [a, c, b]).collect();
    let covered = |tris: &[Tri], cam: &ReferenceCamera| {
        let image = trace_ao(&ReferenceScene::new(tris.to_vec()), cam, &FEW, false);
        image.coverage.iter().filter(|&&c| c).count()
    };
    let all = (cam.width * cam.height) as usize;
    assert_eq!(covered(&front, &cam), all);
    assert_eq!(covered(&back, &cam), 0);
    assert_eq!(covered(&back, &ReferenceCamera { cull_back_faces: false, ..cam }), all);
    // A culled front quad reveals the one behind it.
    let behind = screen_rect(-1e3, 1e3, -1e3, 1e3, 8.0);
    let image = trace_ao(&ReferenceScene::new([back.clone(), behind].concat()), &cam, &FEW, false);
    assert!(image.view_depth.iter().all(|&d| (d - 8.0).abs() <= 1e-4));
    // A mirrored view flips the screen winding, as it does on the GPU.
    let mirrored = ReferenceCamera { view: Mat4::from_scale(Vec3::new(-1.0, 1.0, 1.0)) * cam.view, ..cam };
    assert_eq!(covered(&front, &mirrored), 0);
    assert_eq!(covered(&back, &mirrored), all);
}

#[test]
fn estimate_is_scale_and_translation_invariant() {
    // Unit scene: R = 100, wall at d = 1 (a = 0.01), 400 wide and tall.
    let (radius, distance, size, n) = (100.0f32, 1.0f32, 400.0f32, 1 << 14);
    let base_tris = crease(size);
    let run = |scale: f32, offset: f32| {
        let t = Vec3::splat(offset);
        let scene = ReferenceScene::new(transformed(&base_tris, scale, t));
        let point = Vec3::new(distance * scale, 0.0, 0.0) + t;
        let params = AoParams { samples_per_pixel: n, radius: radius * scale, seed: 21 };
        let (ao, se) = ao_at_point(&scene, point, Vec3::Y, &params, 5);
        // The wall sits at x = offset exactly; the point's distance is what f32 could represent.
        let a = (f64::from(point.x) - f64::from(offset)) / f64::from(params.radius);
        (ao, se, a)
    };
    let (base, base_se, base_a) = run(1.0, 0.0);
    assert_close("unit crease", base, crease_ao(base_a), n, 0.0);
    for (scale, offset) in [(1e-3, 0.0), (1e-3, 1e4), (1.0, 1e4), (1.0, 1e5)] {
        let (ao, se, a) = run(scale, offset);
        let label = format!("scale {scale}, offset {offset}, a {a}");
        assert_close(&label, ao, crease_ao(a), n, 0.0);
        let tolerance = SIGMAS * f64::from(base_se).hypot(f64::from(se)) + (crease_ao(a) - crease_ao(base_a)).abs();
        assert!(f64::from((ao - base).abs()) <= tolerance + 1e-6, "{label}: {ao} vs unit-scale {base}");
    }
}

#[test]
fn degenerate_inputs_do_not_panic() {
    let empty = ReferenceScene::new(Vec::new());
    assert_eq!(empty.triangle_count(), 0);
    let image = trace_ao(&empty, &front_camera(), &FEW, false);
    assert!(image.coverage.iter().all(|&c| !c) && image.ao.iter().all(|&a| a == 1.0));

    let junk =
        vec![[Vec3::ZERO, Vec3::X, Vec3::X * 2.0], [Vec3::NAN, Vec3::X, Vec3::Y], [Vec3::ZERO, Vec3::X, Vec3::Y]];
    let scene = ReferenceScene::new(junk);
    assert_eq!((scene.triangle_count(), scene.dropped_triangle_count()), (1, 2));

    let zero = ReferenceCamera { width: 0, height: 0, ..front_camera() };
    assert!(trace_ao(&scene, &zero, &FEW, false).ao.is_empty());
    let singular = ReferenceCamera { proj: Mat4::ZERO, ..front_camera() };
    assert!(trace_ao(&scene, &singular, &FEW, false).coverage.iter().all(|&c| !c));
    assert!(ao_at_point(&scene, Vec3::ZERO, Vec3::ZERO, &FEW, 0).0.is_nan());
    let one = AoParams { samples_per_pixel: 0, ..FEW };
    assert_eq!(ao_at_point(&scene, Vec3::new(5.0, 5.0, 5.0), Vec3::Y, &one, 0), (1.0, 0.5));
}

/// Prints throughput; asserts nothing about time. `cargo test --release -- --nocapture throughput`.
#[test]
fn throughput() {
    let mut tris = floor(20.0);
    for i in 0..10 {
        for j in 0..10 {
            let c = Vec3::new(i as f32 * 3.0 - 13.5, 0.0, j as f32 * 3.0 - 13.5);
            tris.extend(cuboid(c - Vec3::new(0.6, 0.0, 0.6), c + Vec3::new(0.6, 1.0 + (i + j) as f32 * 0.1, 0.6)));
        }
    }
    // UV sphere, 64 × 32 quads.
    let point = |u: f32, v: f32| {
        let (theta, phi) = (u * std::f32::consts::TAU, v * std::f32::consts::PI);
        Vec3::new(phi.sin() * theta.cos(), phi.cos(), phi.sin() * theta.sin()) * 3.0 + Vec3::new(0.0, 3.0, 0.0)
    };
    for i in 0..64 {
        for j in 0..32 {
            let (u0, u1, v0, v1) = (i as f32 / 64.0, (i + 1) as f32 / 64.0, j as f32 / 32.0, (j + 1) as f32 / 32.0);
            let (a, b, c, d) = (point(u0, v0), point(u1, v0), point(u1, v1), point(u0, v1));
            let out = (a + c) * 0.5 - Vec3::new(0.0, 3.0, 0.0);
            tris.extend(quad(a, b, c, d, out).into_iter().filter(|t| (t[1] - t[0]).cross(t[2] - t[0]) != Vec3::ZERO));
        }
    }
    let start = Instant::now();
    let scene = ReferenceScene::new(tris);
    let build = start.elapsed();
    let cam = camera(Vec3::new(12.0, 9.0, 14.0), Vec3::new(0.0, 1.0, 0.0), Vec3::Y, (320, 240), 0.1, 200.0);
    let params = AoParams { samples_per_pixel: 64, radius: 2.0, seed: 0 };
    let start = Instant::now();
    let image = trace_ao(&scene, &cam, &params, false);
    let elapsed = start.elapsed().as_secs_f64();
    let covered = image.coverage.iter().filter(|&&c| c).count() as u64;
    let rays = u64::from(cam.width * cam.height) + covered * u64::from(params.samples_per_pixel);
    println!(
        "throughput: {} triangles (BVH {:.1} ms), {}x{} @ {} spp, {} rays in {:.3} s on {} threads: {:.2} Mrays/s",
        scene.triangle_count(),
        build.as_secs_f64() * 1e3,
        cam.width,
        cam.height,
        params.samples_per_pixel,
        rays,
        elapsed,
        rayon::current_num_threads(),
        rays as f64 / elapsed / 1e6
    );
    assert!(covered > 0);
}
