//! Starting a reload the moment a burst of saves settles, on the watcher's thread: the frame thread keeps a
//! [`ReloadJob`] ready (the session's state as of the last swap, edit or resize), the watcher hands it the changed
//! files and runs it on a worker, and the frame thread only swaps the result in at the start of its next frame. A
//! burst that comes while a job runs waits for the next ready job, which then starts at once.

use std::path::PathBuf;
use std::sync::Mutex;

use super::reload::ReloadJob;
use super::watch::Burst;

/// Runs a job (on a worker thread).
pub type Run = dyn Fn(ReloadJob) + Send + Sync;

/// The ready job, or the bursts waiting for one.
#[derive(Default)]
pub struct Starter {
    state: Mutex<State>,
}

#[derive(Default)]
struct State {
    ready: Option<ReloadJob>,
    queued: Option<Burst>,
}

fn start(mut job: ReloadJob, burst: Burst, run: &Run) {
    job.add_changes(&burst.files, burst.first);
    run(job);
}

impl Starter {
    /// A burst settled: runs the ready job with it, or queues it while a job runs.
    pub fn burst(&self, burst: Burst, run: &Run) {
        let mut state = self.state.lock().unwrap_or_else(|poisoned| poisoned.into_inner());
        match state.ready.take() {
            Some(job) => {
                drop(state);
                start(job, burst, run);
            }
            None => match &mut state.queued {
                Some(queued) => {
                    let mut files: Vec<PathBuf> = std::mem::take(&mut queued.files);
                    files.extend(burst.files);
                    files.sort();
                    files.dedup();
                    queued.files = files;
                    queued.last = queued.last.max(burst.last);
                }
                None => state.queued = Some(burst),
            },
        }
    }

    /// The frame thread's fresh job; a queued burst starts it at once.
    pub fn ready(&self, job: ReloadJob, run: &Run) {
        let mut state = self.state.lock().unwrap_or_else(|poisoned| poisoned.into_inner());
        match state.queued.take() {
            Some(burst) => {
                drop(state);
                start(job, burst, run);
            }
            None => state.ready = Some(job),
        }
    }

    /// Takes the ready job back (an edit or a resize changes what it would build); `None` while a job runs.
    pub fn take(&self) -> Option<ReloadJob> {
        self.state.lock().unwrap_or_else(|poisoned| poisoned.into_inner()).ready.take()
    }

    /// Whether a job is running (none is ready).
    pub fn running(&self) -> bool {
        self.state.lock().unwrap_or_else(|poisoned| poisoned.into_inner()).ready.is_none()
    }
}
