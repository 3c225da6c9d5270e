//! Mouse camera control: left drag orbits around the target, right or middle drag pans, the wheel zooms.

use glam::Vec3;
use winit::event::MouseButton;

use crate::scene::Camera;

/// Radians per pixel of drag.
const ORBIT_SPEED: f32 = 0.008;
/// Zoom factor per wheel line.
const ZOOM_STEP: f32 = 0.9;

/// Drag state.
#[derive(Clone, Copy, Debug, Default)]
pub struct Orbit {
    orbiting: bool,
    panning: bool,
    last: Option<(f32, f32)>,
}

impl Orbit {
    /// A button went down or up.
    pub fn button(&mut self, button: MouseButton, pressed: bool) {
        match button {
            MouseButton::Left => self.orbiting = pressed,
            MouseButton::Right | MouseButton::Middle => self.panning = pressed,
            _ => {}
        }
    }

    /// The cursor moved to `position` (physical pixels); moves `camera` when dragging. Returns whether it did.
    pub fn moved(&mut self, position: (f32, f32), camera: &mut Camera) -> bool {
        let last = self.last.replace(position);
        let Some(last) = last else { return false };
        let (dx, dy) = (position.0 - last.0, position.1 - last.1);
        let offset = camera.eye - camera.target;
        let distance = offset.length();
        if distance <= f32::EPSILON {
            return false;
        }
        if self.orbiting {
            let up = camera.up.normalize_or_zero();
            let yaw = glam::Quat::from_axis_angle(up, -dx * ORBIT_SPEED);
            let right = offset.cross(up).normalize_or_zero();
            let pitched = glam::Quat::from_axis_angle(right, -dy * ORBIT_SPEED) * offset;
            // Stop short of the poles, where the view direction would become parallel to `up`.
            let next = if pitched.normalize_or_zero().dot(up).abs() < 0.995 { pitched } else { offset };
            camera.eye = camera.target + yaw * next;
            return true;
        }
        if self.panning {
            let forward = -offset / distance;
            let right = forward.cross(camera.up).normalize_or_zero();
            let up = right.cross(forward);
            let scale = distance * (camera.fov_y * 0.5).tan() * 2.0 / 720.0;
            let shift: Vec3 = (-right * dx + up * dy) * scale;
            camera.eye += shift;
            camera.target += shift;
            return true;
        }
        false
    }

    /// Zooms by `lines` wheel lines (positive: closer).
    pub fn zoom(lines: f32, camera: &mut Camera) {
        let offset = camera.eye - camera.target;
        let factor = ZOOM_STEP.powf(lines).clamp(0.2, 5.0);
        let next = offset * factor;
        if next.length() > camera.near * 2.0 {
            camera.eye = camera.target + next;
        }
    }
}
