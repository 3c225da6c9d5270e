//! Shadows with an analytic expectation: `pipelines/shadow_toon.ron` (and `shadow_pcf.ron`, the same through a
//! comparison sampler) on a scene built so the answer follows from the geometry alone. A unit box floats 1.5 to 2.5
//! units over a floor, lit from straight above (`towards_light` +Y), so its shadow on the floor is exactly the square
//! |x|, |z| ≤ 0.5 under it. The floor's normal is the light direction: n·l = 1, and the paper's intensity is
//! saturate(ao (diffuse + ambient1) + specular + ambient2) quantised to quarters. Lit: ≥ 1.2 ao + 0.1 ≥ 1 for any ao ≥
//! 0.75, so 1 → the floor colour. In shadow the diffuse and specular terms vanish (shadow_strength 1): 0.2 ao + 0.1, in
//! [0.25, 0.3] for ao in [0.75, 1] (the box is 1.5 units over the floor, three SSAO radii: the floor is open),
//! quantised to 0.25 → a quarter of the floor colour. Floor points are projected to pixels with the scene's own camera,
//! computed here with glam (not by the renderer).

mod support;

use glam::{Vec3, Vec4};
use pipewright::scene::Camera;

const SIZE: (u32, u32) = (256, 144);
const FLOOR: f32 = 0.8;
/// Rgba8Unorm stores the colour: 1.5 steps of rounding.
const TOLERANCE: f32 = 1.5 / 255.0;

const SCENE: &str = r#"scene: Inline((
        camera: (eye: (0.0, 9.0, 6.0), target: (0.0, 0.0, 0.0), fov_y_degrees: 50.0, near: 0.1, far: 100.0),
        light: (towards_light: (0.0, 1.0, 0.0), color: (1.0, 1.0, 1.0)),
        objects: [
            (name: Some("floor"), mesh: Plane(size: (12.0, 12.0)), color: Some((0.8, 0.8, 0.8))),
            (name: Some("box"), mesh: Cuboid(size: (1.0, 1.0, 1.0)), transform: (translation: (0.0, 2.0, 0.0)),
             color: Some((0.8, 0.2, 0.2))),
        ],
    )),"#;

/// The pixel (x, y) that the world point `p` lands on.
fn pixel(camera: &Camera, p: Vec3) -> (u32, u32) {
    let aspect = SIZE.0 as f32 / SIZE.1 as f32;
    let clip = camera.proj(aspect) * camera.view() * Vec4::new(p.x, p.y, p.z, 1.0);
    let ndc = clip.truncate() / clip.w;
    let x = (ndc.x * 0.5 + 0.5) * SIZE.0 as f32;
    let y = (0.5 - ndc.y * 0.5) * SIZE.1 as f32;
    (x as u32, y as u32)
}

#[test]
fn the_floor_under_a_box_lit_from_above_is_in_shadow_and_the_rest_is_not() {
    box_over_floor("shadow_toon.ron");
}

/// The same scene through `shadow_pcf.ron`, whose lighting compares through a comparison sampler (hardware PCF):
/// the same expectations, since every point checked is further from the shadow's edge than the filter reaches.
#[test]
fn a_comparison_sampler_shadows_the_same_floor() {
    box_over_floor("shadow_pcf.ron");
}

/// Renders `file` over the box-over-floor scene and checks the floor points in and out of the box's shadow.
fn box_over_floor(file: &str) {
    let original = support::pipelines_dir().join(file);
    let text = std::fs::read_to_string(&original).unwrap_or_else(|e| panic!("read {file}: {e}"));
    let start = text.find("scene: File(").expect("the pipeline names its scene file");
    let end = start + text[start..].find('\n').expect("line end");
    let edited = format!("{}{SCENE}{}", &text[..start], &text[end..]);
    let copy = support::TempPipeline::new(&original, "box-over-floor", &edited);
    let data =
        support::render(support::gpu(), &copy.path, SIZE, &support::Job::default()).unwrap_or_else(|e| panic!("{e}"));
    let camera = Camera {
        eye: Vec3::new(0.0, 9.0, 6.0),
        target: Vec3::ZERO,
        up: Vec3::Y,
        fov_y: 50f32.to_radians(),
        near: 0.1,
        far: 100.0,
    };
    // Floor points under the box (in its shadow, ≥ 0.1 inside the edge) and in the open (≥ 0.15 outside it).
    // None is hidden from the camera by the box: the ray from the eye (z = 6, y = 9) to a floor point at z crosses
    // y = 1.5..2.5 at z + (6 − z) · (1.5..2.5) / 9 ≥ 0.5 for z ≥ −0.1, and the box spans |z| ≤ 0.5.
    let shadowed =
        [Vec3::new(0.0, 0.0, 0.0), Vec3::new(0.4, 0.0, 0.2), Vec3::new(-0.4, 0.0, 0.4), Vec3::new(0.2, 0.0, -0.05)];
    let lit =
        [Vec3::new(0.65, 0.0, 0.0), Vec3::new(-0.65, 0.0, 0.2), Vec3::new(3.0, 0.0, 1.0), Vec3::new(-2.5, 0.0, 3.0)];
    let mut failures = Vec::new();
    for (points, expected, what) in [(&shadowed, FLOOR * 0.25, "in shadow"), (&lit, FLOOR, "lit")] {
        for p in points {
            let (x, y) = pixel(&camera, *p);
            let got = data.at(x, y);
            println!("{what}: world {p} → pixel ({x}, {y}): {got:?} (expected {expected:.4} in r, g, b)");
            if got[..3].iter().any(|c| (c - expected).abs() > TOLERANCE) {
                failures.push(format!("{what} at world {p} (pixel {x}, {y}): {got:?}, expected {expected:.4}"));
            }
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}
