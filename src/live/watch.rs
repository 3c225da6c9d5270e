//! File watching for hot reload: notify's raw events, settled by a small timer of our own.
//!
//! Directories are watched, not files: editors save by writing a temporary file and renaming it into place, or by
//! deleting and re-creating, and a watch on the old inode would go silent. Events are filtered to the files the
//! pipeline read (or tried to read) and delivered once a burst of them has been quiet for [`SETTLE`], so several
//! saves in a row cause one reload and a single save reloads [`SETTLE`] after it, not after a fixed long debounce.
//! A file written without pause still reloads every [`MAX_DELAY`].

use std::collections::BTreeSet;
use std::path::{Path, PathBuf};
use std::sync::mpsc::{self, RecvTimeoutError};
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

use notify_debouncer_full::notify::{self, EventKind, RecommendedWatcher, RecursiveMode, Watcher as _};

/// How long a burst of events must be quiet before it is delivered.
pub const SETTLE: Duration = Duration::from_millis(25);
/// The longest a burst is held back while events keep coming.
pub const MAX_DELAY: Duration = Duration::from_millis(250);

/// Files that changed in one settled burst of events.
#[derive(Clone, Debug)]
pub struct Burst {
    /// The watched files the events named.
    pub files: Vec<PathBuf>,
    /// When the first event came.
    pub first: Instant,
    /// When the last event came.
    pub last: Instant,
}

/// Watches a set of files; calls `on_change` with each settled burst of changes to them.
pub struct Watcher {
    watcher: RecommendedWatcher,
    files: Arc<Mutex<BTreeSet<PathBuf>>>,
    dirs: BTreeSet<PathBuf>,
}

/// `path` with its directory canonicalised (the file itself may be missing mid-save, or not created yet).
pub fn canonical(path: &Path) -> PathBuf {
    match (path.parent(), path.file_name()) {
        (Some(dir), Some(name)) => {
            let dir = if dir.as_os_str().is_empty() { Path::new(".") } else { dir };
            std::fs::canonicalize(dir).map(|d| d.join(name)).unwrap_or_else(|_| path.to_path_buf())
        }
        _ => path.to_path_buf(),
    }
}

/// Whether two paths name the same file (canonically, when both exist).
pub fn same_file(a: &Path, b: &Path) -> bool {
    let canon = |p: &Path| std::fs::canonicalize(p).unwrap_or_else(|_| p.to_path_buf());
    a == b || canon(a) == canon(b)
}

/// Whether an event can change a file's content: reads and opens cannot; closing after a write can.
fn changes_content(kind: &EventKind) -> bool {
    match kind {
        EventKind::Access(notify::event::AccessKind::Close(notify::event::AccessMode::Write)) => true,
        EventKind::Access(_) => false,
        _ => true,
    }
}

impl Watcher {
    /// Starts watching; `on_change` runs on the watcher's settle thread.
    pub fn new(on_change: impl Fn(Burst) + Send + 'static) -> Result<Self, crate::Error> {
        let files: Arc<Mutex<BTreeSet<PathBuf>>> = Arc::default();
        let filter = files.clone();
        let (sender, receiver) = mpsc::channel::<(Vec<PathBuf>, Instant)>();
        let watcher = notify::recommended_watcher(move |result: notify::Result<notify::Event>| {
            let Ok(event) = result else { return };
            if !changes_content(&event.kind) {
                return;
            }
            let Ok(watched) = filter.lock() else { return };
            let hits: Vec<PathBuf> = event.paths.iter().map(|p| canonical(p)).filter(|p| watched.contains(p)).collect();
            drop(watched);
            if !hits.is_empty() {
                let _ = sender.send((hits, Instant::now()));
            }
        })
        .map_err(|e| crate::Error::Window { what: "cannot start the file watcher", reason: e.to_string() })?;
        std::thread::Builder::new()
            .name("pipewright watch".into())
            .spawn(move || settle(&receiver, &on_change))
            .map_err(|e| crate::Error::Window {
                what: "cannot start the file watcher's thread",
                reason: e.to_string(),
            })?;
        Ok(Self { watcher, files, dirs: BTreeSet::new() })
    }

    /// Replaces the watched set (after a reload the pipeline may read other files). Files that do not exist yet
    /// are watched too: their directory is, and their creation is a change.
    pub fn set_files(&mut self, files: &[PathBuf]) {
        let canon: BTreeSet<PathBuf> = files.iter().map(|f| canonical(f)).collect();
        let dirs: BTreeSet<PathBuf> =
            canon.iter().filter_map(|f| f.parent().map(Path::to_path_buf)).filter(|d| d.is_dir()).collect();
        for dir in dirs.difference(&self.dirs) {
            if let Err(e) = self.watcher.watch(dir, RecursiveMode::NonRecursive) {
                log::warn!("cannot watch {}: {e}", dir.display());
            }
        }
        for dir in self.dirs.difference(&dirs) {
            let _ = self.watcher.unwatch(dir);
        }
        self.dirs = dirs;
        if let Ok(mut watched) = self.files.lock() {
            *watched = canon;
        }
    }

    /// The watched files (canonical paths).
    pub fn files(&self) -> BTreeSet<PathBuf> {
        self.files.lock().map(|f| f.clone()).unwrap_or_default()
    }
}

/// Collects events into bursts: a burst ends after [`SETTLE`] without events, or [`MAX_DELAY`] after it began.
/// Ends when the watcher (the sending side) is dropped.
fn settle(receiver: &mpsc::Receiver<(Vec<PathBuf>, Instant)>, on_change: &dyn Fn(Burst)) {
    while let Ok((paths, first)) = receiver.recv() {
        let mut changed: BTreeSet<PathBuf> = paths.into_iter().collect();
        let mut last = first;
        loop {
            let left = MAX_DELAY.saturating_sub(first.elapsed());
            if left.is_zero() {
                break;
            }
            match receiver.recv_timeout(SETTLE.min(left)) {
                Ok((paths, at)) => {
                    changed.extend(paths);
                    last = at;
                }
                Err(RecvTimeoutError::Timeout) => break,
                Err(RecvTimeoutError::Disconnected) => return,
            }
        }
        on_change(Burst { files: changed.into_iter().collect(), first, last });
    }
}
