//! File watching for hot reload (notify, debounced by notify-debouncer-full).
//!
//! Directories are watched, not files: editors save by writing a temporary file and renaming it into place, or by
//! deleting and re-creating, and a watch on the old inode would go silent. Events are filtered to the files the
//! pipeline actually read and delivered in debounced bursts, so several saves in a row cause one reload.

use std::collections::BTreeSet;
use std::path::{Path, PathBuf};
use std::sync::{Arc, Mutex};
use std::time::Duration;

use notify_debouncer_full::notify::{RecommendedWatcher, RecursiveMode};
use notify_debouncer_full::{DebounceEventResult, Debouncer, RecommendedCache, new_debouncer};

/// How long the debouncer waits for a burst of events to settle.
pub const DEBOUNCE: Duration = Duration::from_millis(120);

/// Watches a set of files; calls `on_change` with the ones that changed.
pub struct Watcher {
    debouncer: Debouncer<RecommendedWatcher, RecommendedCache>,
    files: Arc<Mutex<BTreeSet<PathBuf>>>,
    dirs: BTreeSet<PathBuf>,
}

fn canonical(path: &Path) -> PathBuf {
    // The file may be missing mid-save: canonicalise its directory and keep the name.
    match (path.parent(), path.file_name()) {
        (Some(dir), Some(name)) => {
            let dir = if dir.as_os_str().is_empty() { Path::new(".") } else { dir };
            std::fs::canonicalize(dir).map(|d| d.join(name)).unwrap_or_else(|_| path.to_path_buf())
        }
        _ => path.to_path_buf(),
    }
}

impl Watcher {
    /// Starts watching; `on_change` runs on the debouncer's thread.
    pub fn new(on_change: impl Fn(Vec<PathBuf>) + Send + 'static) -> Result<Self, String> {
        let files: Arc<Mutex<BTreeSet<PathBuf>>> = Arc::default();
        let filter = files.clone();
        let debouncer = new_debouncer(DEBOUNCE, None, move |result: DebounceEventResult| {
            let Ok(events) = result else { return };
            let Ok(watched) = filter.lock() else { return };
            let mut changed: BTreeSet<PathBuf> = BTreeSet::new();
            for event in events {
                if event.kind.is_access() {
                    continue;
                }
                for path in &event.paths {
                    let path = canonical(path);
                    if watched.contains(&path) {
                        changed.insert(path);
                    }
                }
            }
            drop(watched);
            if !changed.is_empty() {
                on_change(changed.into_iter().collect());
            }
        })
        .map_err(|e| format!("cannot start the file watcher: {e}"))?;
        Ok(Self { debouncer, files, dirs: BTreeSet::new() })
    }

    /// Replaces the watched set (after a reload the pipeline may read other files).
    pub fn set_files(&mut self, files: &[PathBuf]) {
        let canon: BTreeSet<PathBuf> = files.iter().map(|f| canonical(f)).collect();
        let dirs: BTreeSet<PathBuf> = canon.iter().filter_map(|f| f.parent().map(Path::to_path_buf)).collect();
        for dir in dirs.difference(&self.dirs.clone()) {
            if let Err(e) = self.debouncer.watch(dir, RecursiveMode::NonRecursive) {
                log::warn!("cannot watch {}: {e}", dir.display());
            }
        }
        for dir in self.dirs.difference(&dirs) {
            let _ = self.debouncer.unwatch(dir);
        }
        self.dirs = dirs;
        if let Ok(mut watched) = self.files.lock() {
            *watched = canon;
        }
    }
}
