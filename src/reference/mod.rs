//! Ground-truth ambient occlusion, ray traced on the CPU, to judge the GPU AO passes against.
//!
//! `AO(p) = (1/π) ∫_Ω V_R(p, ω) (n·ω) dω`: the cosine-weighted fraction of the hemisphere around the normal `n`
//! from which a ray of length `R` escapes. 1 means unoccluded; every pixel that shows sky is 1.
//!
//! Conventions (they match the WebGPU/Vulkan rasteriser):
//! - World space is right-handed; the view matrix maps it to a right-handed view space where the camera looks down
//!   -Z (glam 0.34's `camera::rh::view::look_at_mat4`). Triangles are counter-clockwise front faces, as `FrontFace::Ccw`.
//! - Pixel `(x, y)` is sampled at its centre: NDC x = (x + 0.5) / w · 2 − 1, NDC y = 1 − (y + 0.5) / h · 2, so
//!   row 0 is the top. Images are row-major.
//! - Depth is WebGPU's [0, 1] clip range. Near and far come from the projection itself (see [`ReferenceCamera`]), so
//!   reversed-Z (`glam::camera::rh::proj::directx::perspective(fov_y, aspect, far, near)`, the glam 0.34 form of
//!   `Mat4::perspective_rh(fov_y, aspect, far, near)`), infinite reversed-Z, standard-Z and orthographic all work.
//!   Use glam's `directx` projections (Y-up NDC, as WebGPU); its `vulkan` ones flip Y, here as on the GPU.
//! - Occlusion rays are blocked by both faces of every triangle; back-face culling only applies to primary rays.
//!
//! Sampling is stratified (one jittered sample per cell of an `a × b = N` grid) and cosine-weighted, seeded per
//! pixel from `(seed, pixel index)`, so images are deterministic whatever the thread count.

mod from_scene;
mod occlusion;
mod params;
mod sampling;
mod scene;
mod watertight;

#[cfg(test)]
mod tests;

use glam::{Mat3, Mat4, Vec3, Vec4};

use crate::output::FloatBuffer;
use indicatif::{ProgressBar, ProgressStyle};
use rayon::prelude::*;

pub use from_scene::{
    MAX_REFERENCE_TRIANGLES, REFERENCE_BYTES_PER_TRIANGLE, ReferenceError, check_reference_size, reference_camera,
    reference_scene, scene_triangles,
};
pub use params::{AoParams, ReferenceCamera};
pub use scene::ReferenceScene;

use occlusion::RayBatch;
use sampling::{estimate_ao, offset_origin};

/// A traced image. All buffers are `width * height` long, row-major, row 0 at the top.
#[derive(Clone, Debug, PartialEq)]
pub struct ReferenceImage {
    /// Image width in pixels.
    pub width: u32,
    /// Image height in pixels.
    pub height: u32,
    /// AO estimate in [0, 1] (1 = unoccluded); 1.0 on sky pixels.
    pub ao: Vec<f32>,
    /// Positive distance along the camera's -Z (view-space depth, world units when `view` is rigid) to the
    /// primary hit; 0.0 on sky.
    pub view_depth: Vec<f32>,
    /// True where the primary ray hit geometry with view depth in [near, far].
    pub coverage: Vec<bool>,
    /// Standard error of each pixel's AO estimate: the binomial `sqrt(p̂(1 − p̂) / (N − 1))`, a conservative
    /// bound for stratified sampling (0 when all samples agree; 0.5 when `N` = 1; 0 on sky).
    pub std_error: Vec<f32>,
}

/// The reference's channels, in file order.
pub const REFERENCE_CHANNELS: [&str; 4] = ["ao", "depth", "coverage", "std_error"];

impl ReferenceImage {
    /// Index of pixel `(x, y)` in the buffers (`y * width + x`); also the `pixel_index` that seeds its samples.
    pub fn index(&self, x: u32, y: u32) -> usize {
        y as usize * self.width as usize + x as usize
    }

    /// The image as a 4-channel float file: per pixel (AO, view depth, coverage 0 or 1, standard error).
    pub fn to_float_buffer(&self) -> FloatBuffer {
        let values = (0..self.ao.len())
            .flat_map(|i| [self.ao[i], self.view_depth[i], f32::from(u8::from(self.coverage[i])), self.std_error[i]])
            .collect();
        FloatBuffer { width: self.width, height: self.height, channels: 4, values }
    }

    /// The four channels as a float32 array of shape H × W × 4, named `ao`, `depth`, `coverage` (1 or 0) and
    /// `std_error`, in that order: what `reference -o X.exr|X.npy` writes (EXR sorts channels by name; NPY keeps this
    /// order on its last axis).
    pub fn to_array(&self) -> crate::output::array::Array {
        crate::output::array::Array {
            shape: vec![self.height as usize, self.width as usize, 4],
            channels: REFERENCE_CHANNELS.to_vec(),
            samples: crate::output::array::Samples::F32(self.to_float_buffer().values),
            source: "the reference".into(),
        }
    }

    /// Writes the reference to `path`: `.bin` as the `PWF32` float file, `.exr` and `.npy` through
    /// [`ReferenceImage::to_array`]. Returns what it wrote.
    pub fn save(&self, path: &std::path::Path) -> Result<String, crate::output::OutputError> {
        crate::fsio::check_output(path, crate::fsio::write::REFERENCE_FILE, &[])?;
        let is_bin = path.extension().is_some_and(|e| e.eq_ignore_ascii_case("bin"));
        if is_bin {
            self.to_float_buffer().save(path)?;
            return Ok("PWF32 float file: ao, depth, coverage, std_error".into());
        }
        crate::output::save_array(&self.to_array(), path)
    }

    /// Reads back what [`ReferenceImage::to_float_buffer`] wrote.
    pub fn from_float_buffer(buffer: &FloatBuffer) -> Result<Self, ReferenceError> {
        if buffer.channels != 4 {
            return Err(ReferenceError::Channels { channels: buffer.channels });
        }
        let channel = |c: usize| buffer.values.chunks_exact(4).map(|t| t[c]).collect::<Vec<f32>>();
        Ok(Self {
            width: buffer.width,
            height: buffer.height,
            ao: channel(0),
            view_depth: channel(1),
            coverage: channel(2).iter().map(|c| *c > 0.5).collect(),
            std_error: channel(3),
        })
    }

    /// Rays [`trace_ao`] traced for this image with `params`: one primary ray per pixel and, on each covered pixel,
    /// `samples_per_pixel` occlusion rays (at least 1; none when the radius is zero, negative or NaN).
    pub fn rays_traced(&self, params: &AoParams) -> u64 {
        let primary = u64::from(self.width) * u64::from(self.height);
        if params.radius.is_nan() || params.radius <= 0.0 {
            return primary;
        }
        let covered = self.coverage.iter().filter(|c| **c).count() as u64;
        primary + covered * u64::from(params.samples_per_pixel.max(1))
    }

    /// The AO as read-back-like data (grey in rgb), for previews and for feeding a pipeline's AO texture.
    pub fn ao_texels(&self) -> Vec<[f32; 4]> {
        self.ao.iter().map(|a| [*a, *a, *a, 1.0]).collect()
    }
}

/// One pixel's result while tracing.
#[derive(Clone, Copy)]
struct Pixel {
    ao: f32,
    depth: f32,
    covered: bool,
    std_error: f32,
}

const SKY: Pixel = Pixel { ao: 1.0, depth: 0.0, covered: false, std_error: 0.0 };

/// Everything per-camera that primary rays need.
struct RayGen {
    inv_view: Mat4,
    inv_proj: Mat4,
    near: f32,
    far: f32,
    ndc_near: f32,
    ndc_mid: f32,
    /// +1 when counter-clockwise-in-world (geometric normal towards the eye) is counter-clockwise on screen.
    winding: f32,
}

impl RayGen {
    fn new(camera: &ReferenceCamera) -> Option<Self> {
        let inv_view = camera.view.inverse();
        let inv_proj = camera.proj.inverse();
        if !inv_view.is_finite() || !inv_proj.is_finite() {
            return None;
        }
        let depth_at = |z: f32| {
            let p = inv_proj * Vec4::new(0.0, 0.0, z, 1.0);
            let d = -p.z / p.w;
            if d.is_nan() { None } else { Some(d) }
        };
        let (d0, d1) = (depth_at(0.0)?, depth_at(1.0)?);
        let (near, far, ndc_near) = match (d0.is_finite(), d1.is_finite()) {
            (true, true) if d0 <= d1 => (d0, d1, 0.0),
            (true, true) => (d1, d0, 1.0),
            (false, true) => (d1, f32::INFINITY, 1.0),
            (true, false) => (d0, f32::INFINITY, 0.0),
            (false, false) => return None,
        };
        if !near.is_finite() || near >= far {
            return None;
        }
        // Clip-space winding is the view-space one times the signs of the x and y scales (w = -z for a right-handed
        // perspective, constant for orthographic, neither flips it); the view matrix may add a reflection.
        let proj_flip = (camera.proj.x_axis.x * camera.proj.y_axis.y).signum();
        let winding = Mat3::from_mat4(camera.view).determinant().signum() * proj_flip;
        Some(Self { inv_view, inv_proj, near, far, ndc_near, ndc_mid: 0.5, winding })
    }

    /// World-space primary ray through NDC `(x, y)`: origin on the view plane z = 0 and a direction whose
    /// view-space z is -1, so the ray parameter *is* the view depth.
    fn ray(&self, ndc_x: f32, ndc_y: f32) -> Option<(Vec3, Vec3)> {
        let a = self.inv_proj.project_point3(Vec3::new(ndc_x, ndc_y, self.ndc_near));
        let b = self.inv_proj.project_point3(Vec3::new(ndc_x, ndc_y, self.ndc_mid));
        let dir = b - a;
        if dir.z.is_nan() || dir.z >= 0.0 || !a.is_finite() || !dir.is_finite() {
            return None;
        }
        let dir = dir / -dir.z;
        let origin = a + dir * a.z;
        Some((self.inv_view.transform_point3(origin), self.inv_view.transform_vector3(dir)))
    }
}

/// Traces the AO image seen by `camera`. Rows run in parallel on the current rayon pool; with `progress`, a bar
/// over rows is drawn to stderr (hidden when stderr is not a terminal).
///
/// Per pixel: the primary ray through the pixel centre takes the nearest hit with view depth in [near, far]
/// (skipping back faces when `cull_back_faces`); its geometric normal, flipped to face the ray, is the
/// hemisphere's axis. Occlusion rays start off the surface by `16 · 2^-24 · max(‖p‖∞, largest edge of the hit
/// triangle)` along that normal, plus one float step per component: about 8 ulps of the coordinates involved, so
/// the rule holds at any scale or translation (occluders nearer than the offset, ~1e-2 at 1e4 and ~0.1 at 1e5, are
/// missed, so keep `radius` well above it). They skip the triangle they leave. Pixel `(x, y)` uses `pixel_index = y * width + x`.
pub fn trace_ao(scene: &ReferenceScene, camera: &ReferenceCamera, params: &AoParams, progress: bool) -> ReferenceImage {
    let (width, height) = (camera.width, camera.height);
    let mut pixels = vec![SKY; width as usize * height as usize];
    let raygen = RayGen::new(camera);
    if let (Some(raygen), false) = (raygen, pixels.is_empty()) {
        let bar = if progress { ProgressBar::new(u64::from(height)) } else { ProgressBar::hidden() };
        if let Ok(style) = ProgressStyle::with_template("reference AO {bar:40} {pos}/{len} rows, eta {eta}") {
            bar.set_style(style);
        }
        pixels.par_chunks_mut(width as usize).enumerate().for_each(|(y, row)| {
            let mut batch = RayBatch::default();
            for (x, pixel) in row.iter_mut().enumerate() {
                let index = y as u64 * u64::from(width) + x as u64;
                *pixel = trace_pixel(scene, camera, &raygen, params, (x as u32, y as u32, index), &mut batch);
            }
            bar.inc(1);
        });
        bar.finish_and_clear();
    }
    ReferenceImage {
        width,
        height,
        ao: pixels.iter().map(|p| p.ao).collect(),
        view_depth: pixels.iter().map(|p| p.depth).collect(),
        coverage: pixels.iter().map(|p| p.covered).collect(),
        std_error: pixels.iter().map(|p| p.std_error).collect(),
    }
}

fn trace_pixel(
    scene: &ReferenceScene,
    camera: &ReferenceCamera,
    raygen: &RayGen,
    params: &AoParams,
    (x, y, index): (u32, u32, u64),
    batch: &mut RayBatch,
) -> Pixel {
    let ndc_x = (x as f32 + 0.5) / camera.width as f32 * 2.0 - 1.0;
    let ndc_y = 1.0 - (y as f32 + 0.5) / camera.height as f32 * 2.0;
    let Some((origin, dir)) = raygen.ray(ndc_x, ndc_y) else { return SKY };
    let cull =
        |tri: &watertight::Tri| camera.cull_back_faces && raygen.winding * Vec3::from(tri.normal).dot(dir) >= 0.0;
    let Some(hit) = scene.closest_hit(origin, dir, raygen.near, raygen.far, cull) else { return SKY };
    let mut n = Vec3::from(hit.tri.normal);
    if n.dot(dir) > 0.0 {
        n = -n;
    }
    let magnitude = hit.point.abs().max_element().max(hit.tri.extent);
    let start = offset_origin(hit.point, n, magnitude);
    let (ao, std_error) = estimate_ao(scene, start, n, params, index, Some(hit.tri.id), batch);
    Pixel { ao, depth: hit.t, covered: true, std_error }
}

/// AO at one surface point with normal `normal` (for tests and probes): `(estimate, standard error)`, with the
/// same estimator and error as [`trace_ao`]. `normal` need not be unit length; it picks the hemisphere.
///
/// The rays start `16 · 2^-24 · ‖point‖∞` along the normal (plus one float step), since no triangle is known.
/// `pixel_index` seeds the sample stream exactly as pixel `pixel_index` of [`trace_ao`] does. A non-finite
/// point or a zero or non-finite normal gives `(NaN, NaN)`.
pub fn ao_at_point(
    scene: &ReferenceScene,
    point: Vec3,
    normal: Vec3,
    params: &AoParams,
    pixel_index: u64,
) -> (f32, f32) {
    let Some(n) = normal.try_normalize() else { return (f32::NAN, f32::NAN) };
    if !point.is_finite() {
        return (f32::NAN, f32::NAN);
    }
    let start = offset_origin(point, n, point.abs().max_element());
    estimate_ao(scene, start, n, params, pixel_index, None, &mut RayBatch::default())
}
