//! The warnings of one load: every one kept in the order found, except that repeats of one kind past the first
//! [`WARNINGS_PER_KIND`] are only counted, and summarised in one warning at the end.

use std::path::{Path, PathBuf};

use super::super::MeshWarning;

/// Repeats of one warning kind kept before the rest are only counted.
const WARNINGS_PER_KIND: usize = 20;

/// Collects warnings, keeping the first [`WARNINGS_PER_KIND`] of each repeatable kind.
#[derive(Default)]
pub(super) struct Warnings {
    list: Vec<MeshWarning>,
    /// (kind, file, how many were counted) per repeatable kind, in first-seen order.
    counts: Vec<(&'static str, PathBuf, usize)>,
}

impl Warnings {
    pub(super) fn push(&mut self, path: &Path, line: usize, message: String) {
        self.list.push(MeshWarning { path: path.to_owned(), line, message });
    }

    /// Like `push`, but only the first [`WARNINGS_PER_KIND`] of `kind` are kept; the rest are summarised.
    pub(super) fn push_capped(&mut self, kind: &'static str, path: &Path, line: usize, message: String) {
        let count = match self.counts.iter_mut().find(|(k, p, _)| *k == kind && p == path) {
            Some((_, _, count)) => count,
            None => {
                self.counts.push((kind, path.to_owned(), 0));
                let last = self.counts.len() - 1;
                &mut self.counts[last].2
            }
        };
        *count += 1;
        if *count <= WARNINGS_PER_KIND {
            self.push(path, line, message);
        }
    }

    pub(super) fn finish(mut self) -> Vec<MeshWarning> {
        for (kind, path, count) in std::mem::take(&mut self.counts) {
            if count > WARNINGS_PER_KIND {
                let message = format!("{} more {kind} warnings not shown", count - WARNINGS_PER_KIND);
                self.push(&path, 0, message);
            }
        }
        self.list
    }
}
