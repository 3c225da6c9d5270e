//! What a trace takes: the camera of the pixels to match ([`ReferenceCamera`]) and the Monte-Carlo settings
//! ([`AoParams`]).

use glam::Mat4;

/// A camera as the rasteriser sees it.
///
/// `view` maps world space to right-handed view space (camera at the origin looking down -Z), `proj` maps view
/// space to clip space with depth in [0, 1]. Near and far are recovered from `proj` by unprojecting NDC depth 0
/// and 1 at the screen centre: whichever is closer is near; a depth that unprojects to infinity (infinite
/// reversed-Z) gives an infinite far. Perspective and orthographic projections both work. A camera whose matrices
/// are not invertible, or whose near/far cannot be recovered, renders as all sky.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ReferenceCamera {
    /// World → view transform (right-handed, camera looks down -Z). May include a reflection: front faces are
    /// decided as the rasteriser would, from the winding after both matrices.
    pub view: Mat4,
    /// View → clip transform, WebGPU depth range [0, 1]; typically reversed-Z
    /// `glam::camera::rh::proj::directx::perspective(fov_y, aspect, far, near)`.
    pub proj: Mat4,
    /// Image width in pixels.
    pub width: u32,
    /// Image height in pixels.
    pub height: u32,
    /// Ignore primary hits on back faces (as `cull_mode: Some(Face::Back)` with `FrontFace::Ccw`).
    pub cull_back_faces: bool,
}

/// Monte-Carlo settings.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct AoParams {
    /// Occlusion rays per pixel, `N`. 0 is treated as 1. Perfect squares give the squarest strata; any `N` works
    /// (a prime `N` is stratified in strips).
    pub samples_per_pixel: u32,
    /// Occlusion radius `R` in world units: geometry farther than `R` along a ray does not occlude.
    /// `f32::INFINITY` is classic unbounded AO; zero, negative or NaN radii give AO 1 everywhere.
    pub radius: f32,
    /// Seed of every pixel's sample stream.
    pub seed: u64,
}

impl Default for AoParams {
    /// 64 samples, radius 1, seed 0.
    fn default() -> Self {
        Self { samples_per_pixel: 64, radius: 1.0, seed: 0 }
    }
}
