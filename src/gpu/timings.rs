//! GPU time per pass. Timestamp queries go into a small ring of query sets; each frame resolves its set into a buffer
//! that is mapped with `map_async` right after the submit, and its figures are collected whenever the GPU has
//! finished that frame: the frame loop never waits for them ([`TimingMode::Async`]). Headless runs that need every
//! frame's figures wait for the one frame they just submitted ([`TimingMode::Wait`]), through the same ring.

use std::sync::Arc;
use std::sync::atomic::{AtomicU8, Ordering};

use super::context::{Gpu, GpuError};

/// Query sets in the ring: one frame being recorded, one running on the GPU, one being read back.
pub const RING_SLOTS: usize = 3;

/// How a frame is timed.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum TimingMode {
    /// Not timed.
    Off,
    /// Timestamps into the ring, collected by [`super::Executor::poll_timings`] when the GPU is done; never waits.
    /// A frame finds no free slot only when the ring is full of unread frames: it runs untimed (counted in
    /// [`TimingStats::dropped`]). Without timestamp queries, the frame is not timed.
    Async,
    /// Timestamps through the ring, then waits for this frame's figures. Without timestamp queries, the CPU fallback:
    /// each pass submitted alone and waited for.
    Wait,
}

/// GPU time of one pass in one frame.
#[derive(Clone, Debug)]
pub struct PassTiming {
    /// Pass name.
    pub name: String,
    /// Milliseconds (all iterations together).
    pub ms: f64,
}

/// Where timings came from.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum TimingSource {
    /// GPU timestamp queries.
    GpuTimestamps,
    /// Wall clock around a submit-and-wait per pass (adapters without timestamps); includes submission overhead.
    CpuFallback,
}

/// Timings of one frame.
#[derive(Clone, Debug)]
pub struct FrameTimings {
    /// The executor's frame counter of the frame they belong to (0 for the first frame it rendered).
    pub frame: u64,
    /// Per pass, in execution order.
    pub passes: Vec<PassTiming>,
    /// How they were measured.
    pub source: TimingSource,
    /// CPU time to write the uniforms, record the frame's commands and submit them, milliseconds (wall clock; the
    /// GPU's work is not in it). With the CPU fallback it includes the per-pass waits.
    pub cpu_encode_ms: f64,
}

impl FrameTimings {
    /// Per-pass median over several frames (same plan); `None` for no frames. `frame` is the last frame's.
    pub fn median(frames: &[FrameTimings]) -> Option<FrameTimings> {
        let first = frames.first()?;
        let passes = first
            .passes
            .iter()
            .enumerate()
            .map(|(index, pass)| {
                let values = frames.iter().filter_map(|f| f.passes.get(index).map(|p| p.ms)).collect();
                PassTiming { name: pass.name.clone(), ms: median(values) }
            })
            .collect();
        let cpu_encode_ms = median(frames.iter().map(|f| f.cpu_encode_ms).collect());
        let frame = frames.last().map_or(first.frame, |f| f.frame);
        Some(FrameTimings { frame, passes, source: first.source, cpu_encode_ms })
    }

    /// Sum over passes, milliseconds.
    pub fn total_ms(&self) -> f64 {
        self.passes.iter().map(|p| p.ms).sum()
    }
}

/// The median of `values` (0 for none; the mean of the middle two for an even count).
pub fn median(mut values: Vec<f64>) -> f64 {
    values.sort_by(f64::total_cmp);
    match values.len() {
        0 => 0.0,
        n if n % 2 == 1 => values[n / 2],
        n => (values[n / 2 - 1] + values[n / 2]) / 2.0,
    }
}

/// What the timing ring did since the executor was built.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct TimingStats {
    /// Frames whose timestamps went into the ring.
    pub timed: u64,
    /// Frames whose figures were read back.
    pub collected: u64,
    /// Frames asked to be timed asynchronously that found the ring full (nobody collected) and ran untimed.
    pub dropped: u64,
}

/// A frame waiting in the ring.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct Pending {
    /// The executor's frame counter.
    pub frame: u64,
    /// Its CPU encode time, milliseconds.
    pub cpu_encode_ms: f64,
}

/// The ring's bookkeeping without the GPU: which slot a new frame takes, which frames are in flight. Slots are taken
/// round-robin, so the frames in flight are always in submission order from `next` on, and a slot is taken again only
/// after its frame was collected.
#[derive(Clone, Debug)]
pub(crate) struct RingBook {
    slots: Vec<Option<Pending>>,
    next: usize,
}

impl RingBook {
    /// `slots` empty slots (at least one).
    pub fn new(slots: usize) -> Self {
        Self { slots: vec![None; slots.max(1)], next: 0 }
    }

    /// The slot the next frame would take, if it is free.
    pub fn free_slot(&self) -> Option<usize> {
        self.slots[self.next].is_none().then_some(self.next)
    }

    /// Marks the free slot taken by `pending` and returns it; `None` when the ring is full.
    pub fn take(&mut self, pending: Pending) -> Option<usize> {
        let slot = self.free_slot()?;
        self.slots[slot] = Some(pending);
        self.next = (self.next + 1) % self.slots.len();
        Some(slot)
    }

    /// The frame in `slot`, if any.
    #[cfg(test)]
    pub fn pending(&self, slot: usize) -> Option<Pending> {
        self.slots.get(slot).copied().flatten()
    }

    /// Frees `slot`, returning what it held.
    pub fn release(&mut self, slot: usize) -> Option<Pending> {
        self.slots.get_mut(slot).and_then(Option::take)
    }

    /// Occupied slots, oldest frame first.
    pub fn in_flight(&self) -> impl Iterator<Item = usize> + '_ {
        let n = self.slots.len();
        (0..n).map(move |i| (self.next + i) % n).filter(|&s| self.slots[s].is_some())
    }

    /// The slot of the oldest frame in flight.
    pub fn oldest(&self) -> Option<usize> {
        self.in_flight().next()
    }
}

/// Map state of a slot's readback buffer, set by wgpu's callback.
const MAP_PENDING: u8 = 0;
const MAP_DONE: u8 = 1;
const MAP_FAILED: u8 = 2;
/// How long a finished frame's map callback may take to run on another thread's `poll` before it counts as lost.
const MAP_CALLBACK_GRACE: std::time::Duration = std::time::Duration::from_secs(10);

struct Slot {
    queries: wgpu::QuerySet,
    resolve: wgpu::Buffer,
    readback: wgpu::Buffer,
    map_state: Arc<AtomicU8>,
    submission: Option<wgpu::SubmissionIndex>,
}

/// Query sets, resolve and readback buffers of [`RING_SLOTS`] frames, and what is in flight.
pub(crate) struct TimestampRing {
    slots: Vec<Slot>,
    book: RingBook,
    names: Vec<String>,
    period_ns: f64,
    stats: TimingStats,
}

fn readback_error(reason: impl std::fmt::Display) -> GpuError {
    GpuError::Readback { texture: "timestamps".into(), reason: reason.to_string() }
}

impl TimestampRing {
    /// A ring for a plan whose passes are `names` (two queries per pass: its first iteration's start, its last's
    /// end). Every object is made in an error scope and labelled.
    pub fn new(gpu: &Gpu, names: Vec<String>) -> Result<Self, GpuError> {
        let count = 2 * names.len() as u32;
        let bytes = u64::from(count) * 8;
        let mut slots = Vec::with_capacity(RING_SLOTS);
        for index in 0..RING_SLOTS {
            let label = format!("pass timestamps {index}");
            let (queries, resolve, readback) = gpu.scoped(&label, |d| {
                let queries = d.create_query_set(&wgpu::QuerySetDescriptor {
                    label: Some(&label),
                    ty: wgpu::QueryType::Timestamp,
                    count,
                });
                let resolve = d.create_buffer(&wgpu::BufferDescriptor {
                    label: Some(&format!("{label} resolve")),
                    size: bytes,
                    usage: wgpu::BufferUsages::QUERY_RESOLVE | wgpu::BufferUsages::COPY_SRC,
                    mapped_at_creation: false,
                });
                let readback = d.create_buffer(&wgpu::BufferDescriptor {
                    label: Some(&format!("{label} readback")),
                    size: bytes,
                    usage: wgpu::BufferUsages::COPY_DST | wgpu::BufferUsages::MAP_READ,
                    mapped_at_creation: false,
                });
                (queries, resolve, readback)
            })?;
            slots.push(Slot {
                queries,
                resolve,
                readback,
                map_state: Arc::new(AtomicU8::new(MAP_PENDING)),
                submission: None,
            });
        }
        Ok(Self {
            slots,
            book: RingBook::new(RING_SLOTS),
            names,
            period_ns: f64::from(gpu.queue.get_timestamp_period()),
            stats: TimingStats::default(),
        })
    }

    /// What the ring did so far.
    pub fn stats(&self) -> TimingStats {
        self.stats
    }

    /// Frames whose figures are not collected yet.
    pub fn in_flight(&self) -> usize {
        self.book.in_flight().count()
    }

    /// The slot the next frame records into, without taking it; `None` when the ring is full.
    pub fn free_slot(&self) -> Option<usize> {
        self.book.free_slot()
    }

    /// Counts a frame that wanted timing but found the ring full.
    pub fn note_dropped(&mut self) {
        self.stats.dropped += 1;
    }

    /// The timestamp writes of pass `pass` recorded into `slot`: its first iteration writes the start, its last the
    /// end (wgpu refuses a timestamp write with neither index, so middle iterations get none).
    pub fn writes(
        &self,
        slot: usize,
        pass: usize,
        first: bool,
        last: bool,
    ) -> Option<wgpu::RenderPassTimestampWrites<'_>> {
        (first || last).then(|| wgpu::RenderPassTimestampWrites {
            query_set: &self.slots[slot].queries,
            beginning_of_pass_write_index: first.then_some(2 * pass as u32),
            end_of_pass_write_index: last.then_some(2 * pass as u32 + 1),
        })
    }

    /// The timestamp writes of compute pass `pass` (all its iterations record into one compute pass).
    pub fn compute_writes(&self, slot: usize, pass: usize) -> wgpu::ComputePassTimestampWrites<'_> {
        wgpu::ComputePassTimestampWrites {
            query_set: &self.slots[slot].queries,
            beginning_of_pass_write_index: Some(2 * pass as u32),
            end_of_pass_write_index: Some(2 * pass as u32 + 1),
        }
    }

    /// Records the resolve of `slot`'s queries and the copy to its mappable buffer at the end of a frame.
    pub fn resolve(&self, slot: usize, encoder: &mut wgpu::CommandEncoder) {
        let s = &self.slots[slot];
        let count = 2 * self.names.len() as u32;
        encoder.resolve_query_set(&s.queries, 0..count, &s.resolve, 0);
        encoder.copy_buffer_to_buffer(&s.resolve, 0, &s.readback, 0, u64::from(count) * 8);
    }

    /// After the submit that resolved `slot`: asks for its buffer to be mapped (wgpu maps it once that submission
    /// is done; nothing waits here).
    pub fn submitted(&mut self, slot: usize, pending: Pending, submission: wgpu::SubmissionIndex) {
        let taken = self.book.take(pending);
        debug_assert_eq!(taken, Some(slot), "the frame recorded into the slot free_slot gave");
        let s = &mut self.slots[slot];
        s.submission = Some(submission);
        s.map_state.store(MAP_PENDING, Ordering::Release);
        let state = s.map_state.clone();
        s.readback.map_async(wgpu::MapMode::Read, .., move |result| {
            state.store(if result.is_ok() { MAP_DONE } else { MAP_FAILED }, Ordering::Release);
        });
        self.stats.timed += 1;
    }

    /// Collects every frame the GPU has finished, oldest first, without waiting (wgpu runs map callbacks in
    /// `poll` and `submit`; this polls once).
    pub fn collect(&mut self, gpu: &Gpu, out: &mut Vec<FrameTimings>) -> Result<(), GpuError> {
        if self.in_flight() == 0 {
            return Ok(());
        }
        gpu.device.poll(wgpu::PollType::Poll).map_err(readback_error)?;
        while let Some(slot) = self.book.oldest() {
            match self.slots[slot].map_state.load(Ordering::Acquire) {
                MAP_PENDING => break,
                state => out.push(self.read_slot(slot, state)?),
            }
        }
        Ok(())
    }

    /// Waits until the oldest frame in flight is done and returns its figures; `None` when nothing is in flight.
    pub fn wait_oldest(&mut self, gpu: &Gpu) -> Result<Option<FrameTimings>, GpuError> {
        let Some(slot) = self.book.oldest() else { return Ok(None) };
        if self.slots[slot].map_state.load(Ordering::Acquire) == MAP_PENDING {
            let submission_index = self.slots[slot].submission.clone();
            gpu.device.poll(wgpu::PollType::Wait { submission_index, timeout: None }).map_err(readback_error)?;
        }
        // wgpu runs a map callback in whichever `poll` collects it: when another thread shares the device (tests do),
        // its poll may be running this buffer's callback while ours has already returned. The submission is done,
        // so the callback is due: poll again and yield until it has run, for a bounded time.
        let deadline = std::time::Instant::now() + MAP_CALLBACK_GRACE;
        let mut state = self.slots[slot].map_state.load(Ordering::Acquire);
        while state == MAP_PENDING {
            if std::time::Instant::now() > deadline {
                return Err(readback_error("the frame finished but its timestamp buffer was not mapped"));
            }
            gpu.device.poll(wgpu::PollType::Poll).map_err(readback_error)?;
            std::thread::yield_now();
            state = self.slots[slot].map_state.load(Ordering::Acquire);
        }
        self.read_slot(slot, state).map(Some)
    }

    fn read_slot(&mut self, slot: usize, state: u8) -> Result<FrameTimings, GpuError> {
        let pending = self.book.release(slot).ok_or_else(|| readback_error("empty ring slot"))?;
        let s = &mut self.slots[slot];
        s.submission = None;
        if state == MAP_FAILED {
            return Err(readback_error(format!("mapping frame {}'s timestamps failed", pending.frame)));
        }
        let ticks: Vec<u64> = {
            let mapped = s.readback.get_mapped_range(..).map_err(readback_error)?;
            mapped
                .chunks_exact(8)
                .map(|c| u64::from_le_bytes([c[0], c[1], c[2], c[3], c[4], c[5], c[6], c[7]]))
                .collect()
        };
        s.readback.unmap();
        self.stats.collected += 1;
        Ok(frame_timings(&self.names, &ticks, self.period_ns, pending))
    }
}

/// Per-pass milliseconds from resolved ticks (start, end per pass); a pass whose end is before its start gets 0.
pub(crate) fn frame_timings(names: &[String], ticks: &[u64], period_ns: f64, pending: Pending) -> FrameTimings {
    let passes = names
        .iter()
        .enumerate()
        .map(|(p, name)| {
            let start = ticks.get(2 * p).copied().unwrap_or(0);
            let end = ticks.get(2 * p + 1).copied().unwrap_or(0);
            PassTiming { name: name.clone(), ms: end.saturating_sub(start) as f64 * period_ns / 1e6 }
        })
        .collect();
    FrameTimings {
        frame: pending.frame,
        passes,
        source: TimingSource::GpuTimestamps,
        cpu_encode_ms: pending.cpu_encode_ms,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn pending(frame: u64) -> Pending {
        Pending { frame, cpu_encode_ms: frame as f64 }
    }

    #[test]
    fn slots_are_taken_round_robin_and_never_while_in_flight() {
        let mut book = RingBook::new(3);
        assert_eq!(book.take(pending(0)), Some(0));
        assert_eq!(book.take(pending(1)), Some(1));
        assert_eq!(book.take(pending(2)), Some(2));
        // Full: the fourth frame gets no slot, and nothing was overwritten.
        assert_eq!(book.free_slot(), None);
        assert_eq!(book.take(pending(3)), None);
        assert_eq!(book.in_flight().collect::<Vec<_>>(), vec![0, 1, 2]);
        assert_eq!(book.pending(0), Some(pending(0)));
        // Freeing the oldest makes exactly that slot the next one.
        assert_eq!(book.release(0), Some(pending(0)));
        assert_eq!(book.free_slot(), Some(0));
        assert_eq!(book.take(pending(3)), Some(0));
        // Oldest first, across the wrap.
        assert_eq!(book.in_flight().collect::<Vec<_>>(), vec![1, 2, 0]);
        let frames: Vec<u64> = book.in_flight().filter_map(|s| book.pending(s)).map(|p| p.frame).collect();
        assert_eq!(frames, vec![1, 2, 3]);
    }

    #[test]
    fn a_slot_freed_out_of_order_is_not_taken_before_the_next_one() {
        // Round-robin keeps frames in submission order: a free slot behind `next` waits its turn.
        let mut book = RingBook::new(3);
        for frame in 0..3 {
            book.take(pending(frame));
        }
        book.release(1);
        assert_eq!(book.free_slot(), None, "slot 0 (frame 0) is next and still in flight");
        assert_eq!(book.oldest(), Some(0));
        book.release(0);
        assert_eq!(book.take(pending(3)), Some(0));
        assert_eq!(book.oldest(), Some(2));
        assert_eq!(book.release(2), Some(pending(2)));
        assert_eq!(book.release(2), None, "a slot is released once");
    }

    #[test]
    fn ticks_become_milliseconds_per_pass() {
        let names = vec!["a".to_owned(), "b".to_owned()];
        // Period 2 ns per tick: pass a 1e6 ticks = 2 ms; pass b ends before it starts (counter reset) = 0.
        let t = frame_timings(&names, &[10, 1_000_010, 500, 400], 2.0, pending(7));
        assert_eq!(t.frame, 7);
        assert_eq!(t.passes.len(), 2);
        assert_eq!((t.passes[0].name.as_str(), t.passes[0].ms), ("a", 2.0));
        assert_eq!(t.passes[1].ms, 0.0);
        assert_eq!(t.cpu_encode_ms, 7.0);
        assert_eq!(t.total_ms(), 2.0);
    }

    #[test]
    fn median_of_frames_is_per_pass() {
        let names = vec!["a".to_owned()];
        let frames: Vec<FrameTimings> =
            [3u64, 1, 2].iter().map(|&ms| frame_timings(&names, &[0, ms * 1_000_000], 1.0, pending(ms))).collect();
        let m = FrameTimings::median(&frames).expect("three frames");
        assert_eq!(m.passes[0].ms, 2.0);
        assert_eq!(m.frame, 2, "the last frame's counter");
        assert!(FrameTimings::median(&[]).is_none());
        assert_eq!(median(vec![4.0, 1.0, 3.0, 2.0]), 2.5);
    }
}
