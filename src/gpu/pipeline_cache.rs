//! Pipelines reused across executor builds on one device.
//!
//! A live reload, a bench sweep or the hard-case suite builds many executors whose passes mostly run the same shader
//! with the same bindings and targets. Compiling a pipeline is most of an executor build on a CPU adapter (lavapipe
//! runs LLVM per pipeline), so a pass whose complete pipeline description was built before gets that pipeline and
//! its bind group layouts back instead of compiling again.
//!
//! The key is the whole description, written out: the shader's expanded text (what naga parsed), whether uniform
//! blocks are rewritten to storage, the entry points, the layout entries of every group, colour targets, vertex
//! buffers, primitive and depth state. Anything that changes the pipeline changes the key, so a hit is the pipeline
//! the build would have made. Pipelines are immutable and shared by reference counting, so two executors (the
//! running one and the one a reload builds) may hold the same one.
//!
//! The cache holds at most [`CAPACITY`] pipelines, dropping the least recently used: its memory is bounded however
//! long a session runs.

use std::collections::{BTreeMap, HashMap};
use std::sync::Mutex;

/// Most pipelines kept (a few plans' worth: the running plan, the one being built, recent edits to toggle between).
pub const CAPACITY: usize = 64;

/// A built pipeline and the bind group layouts its bind groups must be made with.
#[derive(Clone)]
pub(crate) struct CachedPipeline {
    /// The pipeline, by kind.
    pub pipeline: CachedKind,
    /// Layout of each group index the shader uses.
    pub layouts: BTreeMap<u32, wgpu::BindGroupLayout>,
}

/// The kinds of pipeline the cache holds.
#[derive(Clone)]
pub(crate) enum CachedKind {
    /// Scene and fullscreen passes.
    Render(wgpu::RenderPipeline),
    /// Compute passes.
    Compute(wgpu::ComputePipeline),
}

#[derive(Default)]
struct Inner {
    entries: HashMap<String, (CachedPipeline, u64)>,
    clock: u64,
}

/// The device's pipeline cache (see the module docs).
#[derive(Default)]
pub(crate) struct PipelineCache {
    inner: Mutex<Inner>,
}

impl PipelineCache {
    fn lock(&self) -> std::sync::MutexGuard<'_, Inner> {
        // A panic while the lock was held leaves a map that is still whole: keep using it.
        self.inner.lock().unwrap_or_else(std::sync::PoisonError::into_inner)
    }

    /// The pipeline built before under `key`, if any.
    pub fn get(&self, key: &str) -> Option<CachedPipeline> {
        let mut inner = self.lock();
        inner.clock += 1;
        let now = inner.clock;
        let (cached, used) = inner.entries.get_mut(key)?;
        *used = now;
        Some(cached.clone())
    }

    /// Keeps `cached` under `key`, dropping the least recently used entry past [`CAPACITY`].
    pub fn insert(&self, key: String, cached: CachedPipeline) {
        let mut inner = self.lock();
        inner.clock += 1;
        let now = inner.clock;
        inner.entries.insert(key, (cached, now));
        while inner.entries.len() > CAPACITY {
            let Some(oldest) = inner.entries.iter().min_by_key(|(_, (_, used))| *used).map(|(k, _)| k.clone()) else {
                break;
            };
            inner.entries.remove(&oldest);
        }
    }

    /// Drops every pipeline (tests that count the device's objects start from nothing held here).
    pub fn clear(&self) {
        self.lock().entries.clear();
    }
}
