//! The executor's side of timing: which ring slot a frame records into, waiting for a frame's figures, and
//! collecting those of finished frames without waiting (the ring itself is `gpu::timings`).

use super::super::context::{Gpu, GpuError};
use super::super::timings::{FrameTimings, PassTiming, TimestampRing, TimingMode, TimingSource, TimingStats};
use super::objects::Executor;

impl Executor {
    /// Figures of frames the GPU has finished since the last call: the newest is returned and older ones are dropped
    /// (the live panel shows the latest). Never waits. `None` when no timed frame finished.
    pub fn poll_timings(&mut self, gpu: &Gpu) -> Result<Option<FrameTimings>, GpuError> {
        if let Some(timer) = &mut self.timer {
            timer.collect(gpu, &mut self.collected)?;
        }
        let newest = self.collected.pop();
        self.collected.clear();
        Ok(newest)
    }

    /// What the timing ring did since this executor was built (all zero without timestamp queries).
    pub fn timing_stats(&self) -> TimingStats {
        self.timer.as_ref().map(TimestampRing::stats).unwrap_or_default()
    }

    /// The ring slot this frame records its timestamps into. `Wait` makes room by collecting frames left by `Async`
    /// (waiting for the oldest when the ring is full); `Async` takes a slot only when one is free.
    pub(super) fn timing_slot(&mut self, gpu: &Gpu, mode: TimingMode) -> Result<Option<usize>, GpuError> {
        let Some(timer) = &mut self.timer else { return Ok(None) };
        match mode {
            TimingMode::Off => Ok(None),
            TimingMode::Async => {
                if timer.free_slot().is_none() {
                    timer.collect(gpu, &mut self.collected)?;
                }
                let slot = timer.free_slot();
                if slot.is_none() {
                    timer.note_dropped();
                }
                Ok(slot)
            }
            TimingMode::Wait => {
                while timer.free_slot().is_none() {
                    match timer.wait_oldest(gpu)? {
                        Some(t) => self.collected.push(t),
                        None => break,
                    }
                }
                Ok(timer.free_slot())
            }
        }
    }

    /// Waits for `frame`'s figures (it must be in the ring); earlier frames' figures are kept for `poll_timings`.
    pub(super) fn wait_for(&mut self, gpu: &Gpu, frame: u64) -> Result<FrameTimings, GpuError> {
        let timer = self.timer.as_mut().ok_or_else(|| GpuError::Unsupported("no timestamp queries".into()))?;
        loop {
            match timer.wait_oldest(gpu)? {
                Some(t) if t.frame == frame => return Ok(t),
                Some(t) => self.collected.push(t),
                None => {
                    return Err(GpuError::Readback {
                        texture: "timestamps".into(),
                        reason: format!("frame {frame} is not in the timing ring"),
                    });
                }
            }
        }
    }

    /// The CPU fallback's figures: wall clock per pass around its own submit and wait.
    pub(super) fn cpu_fallback_timings(&self, frame: u64, cpu_times: Vec<f64>, cpu_encode_ms: f64) -> FrameTimings {
        let passes = self
            .plan
            .passes
            .iter()
            .zip(cpu_times)
            .map(|(pass, ms)| PassTiming { name: pass.name.clone(), ms })
            .collect();
        FrameTimings { frame, passes, source: TimingSource::CpuFallback, cpu_encode_ms }
    }
}
