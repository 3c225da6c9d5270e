//! Mid-frame copies: a texture's version right after a pass ([`crate::graph::CapturePoint`]) copied into a buffer of
//! its own as the frame runs, so one frame gives several intermediates (`render --out-dir` with `NAME@PASS`). Each
//! frame overwrites the copy; it is read after the last.

use super::objects::{Capture, CaptureId, Executor};
use crate::gpu::context::{Gpu, GpuError};
use crate::gpu::readback::{Staging, TexelBytes};
use crate::graph::CapturePoint;

impl Executor {
    /// Copies `point`'s texture level out after its pass in every following frame; read it with
    /// [`Executor::read_capture`] once the frames are rendered.
    pub fn add_capture(&mut self, gpu: &Gpu, point: CapturePoint) -> Result<CaptureId, GpuError> {
        let physical = self
            .plan
            .physical
            .get(point.physical.0)
            .ok_or_else(|| GpuError::Unsupported(format!("no GPU texture #{}", point.physical.0)))?;
        if point.level >= physical.mip_levels.max(1) || point.after >= self.plan.passes.len() {
            return Err(GpuError::Unsupported(format!("`{}` has no level {} to copy", physical.label, point.level)));
        }
        let label = format!("{} after {}", physical.label, self.plan.passes[point.after].name);
        let size = crate::graph::level_size(physical.size, point.level);
        let staging = Staging::new(gpu, physical.format, (point.level, size), &label)?;
        self.captures.push(Capture { point, staging, label });
        Ok(CaptureId(self.captures.len() - 1))
    }

    /// The bytes `capture` copied in the last frame rendered. Blocks until the GPU is done.
    pub fn read_capture(&self, gpu: &Gpu, capture: CaptureId) -> Result<TexelBytes, GpuError> {
        let capture = self.captures.get(capture.0).ok_or_else(|| GpuError::Unsupported("no such capture".into()))?;
        if self.stats.frames == 0 {
            return Err(GpuError::Unsupported(format!("`{}`: render a frame before reading it", capture.label)));
        }
        capture.staging.read(gpu, &capture.label)
    }

    /// Records the copies planned after pass `position` (in [`crate::graph::Plan::passes`]).
    pub(super) fn record_captures(&self, encoder: &mut wgpu::CommandEncoder, position: usize) {
        for capture in self.captures.iter().filter(|c| c.point.after == position) {
            capture.staging.record_copy(encoder, &self.textures[capture.point.physical.0]);
        }
    }
}
