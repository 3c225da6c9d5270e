//! Source files and diagnostics: every error that comes from a user's file carries a [`Span`] into a file of a
//! [`Sources`] registry and is rendered codespan-style, with the offending line shown.
//!
//! Lines and columns in rendered messages are 1-based; [`Span`] byte ranges are 0-based offsets into the file text.

use std::fmt;
use std::ops::Range;
use std::path::{Path, PathBuf};
use std::sync::{Arc, RwLock};

use codespan_reporting::diagnostic::{Diagnostic, Label};
use codespan_reporting::files::SimpleFiles;
use codespan_reporting::term::{self, termcolor};

/// Index of a file in a [`Sources`] registry.
pub type FileId = usize;

/// A byte range in one registered file.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Span {
    /// The file the range is in.
    pub file: FileId,
    /// 0-based byte offsets, end exclusive.
    pub range: Range<usize>,
}

impl Span {
    /// A span covering `range` in `file`.
    pub fn new(file: FileId, range: Range<usize>) -> Self {
        Self { file, range }
    }
}

/// Registry of every user file read while loading a pipeline (pipeline RON, scene RON, WGSL and their includes).
///
/// Cheap to clone; errors keep a handle to it so that they can render themselves long after loading.
#[derive(Clone, Default)]
pub struct Sources {
    files: Arc<RwLock<SimpleFiles<String, Arc<str>>>>,
    paths: Arc<RwLock<Vec<PathBuf>>>,
    /// Every path a read was attempted on, registered or not (a missing include, a scene file that went away).
    attempted: Arc<RwLock<Vec<PathBuf>>>,
}

impl fmt::Debug for Sources {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.debug_struct("Sources").field("paths", &self.paths.read().map(|p| p.clone()).unwrap_or_default()).finish()
    }
}

impl Sources {
    /// An empty registry.
    pub fn new() -> Self {
        Self::default()
    }

    /// Registers a file's text; returns its id. The path is shown as given (relative paths stay relative).
    pub fn add(&self, path: &Path, text: impl Into<Arc<str>>) -> FileId {
        let mut files = self.files.write().unwrap_or_else(|poisoned| poisoned.into_inner());
        let mut paths = self.paths.write().unwrap_or_else(|poisoned| poisoned.into_inner());
        paths.push(path.to_path_buf());
        files.add(display_path(path), text.into())
    }

    /// The text of a registered file.
    pub fn text(&self, file: FileId) -> Arc<str> {
        let files = self.files.read().unwrap_or_else(|poisoned| poisoned.into_inner());
        files.get(file).map(|f| f.source().clone()).unwrap_or_else(|_| Arc::from(""))
    }

    /// The path a file was registered under.
    pub fn path(&self, file: FileId) -> PathBuf {
        let paths = self.paths.read().unwrap_or_else(|poisoned| poisoned.into_inner());
        paths.get(file).cloned().unwrap_or_default()
    }

    /// Every registered path, in registration order (what live mode watches).
    pub fn paths(&self) -> Vec<PathBuf> {
        self.paths.read().unwrap_or_else(|poisoned| poisoned.into_inner()).clone()
    }

    /// Records that `path` is about to be read, before knowing whether it can be: live mode watches every file a
    /// load tried to read, so that creating a missing file is noticed.
    pub fn note_attempt(&self, path: &Path) {
        let mut attempted = self.attempted.write().unwrap_or_else(|poisoned| poisoned.into_inner());
        if !attempted.iter().any(|p| p == path) {
            attempted.push(path.to_path_buf());
        }
    }

    /// Every path read or tried: [`Sources::paths`] and [`Sources::note_attempt`] together, without repeats.
    pub fn read_paths(&self) -> Vec<PathBuf> {
        let mut out = self.paths();
        for path in self.attempted.read().unwrap_or_else(|poisoned| poisoned.into_inner()).iter() {
            if !out.contains(path) {
                out.push(path.clone());
            }
        }
        out
    }

    /// 1-based (line, column) of a byte offset; columns count characters.
    pub fn line_column(&self, file: FileId, offset: usize) -> (usize, usize) {
        let text = self.text(file);
        line_column(&text, offset)
    }

    /// Renders diagnostics as plain text (no colour), the form tests assert on.
    pub fn render(&self, diagnostics: &[Diagnostic<FileId>]) -> String {
        let mut writer = termcolor::NoColor::new(Vec::new());
        self.emit(&mut writer, diagnostics);
        String::from_utf8_lossy(&writer.into_inner()).into_owned()
    }

    /// Renders diagnostics to a terminal writer (colour when the writer supports it). At most
    /// [`MAX_RENDERED_DIAGNOSTICS`] are rendered, the rest counted in one line; a source line is shown once, later
    /// diagnostics on it name the place in a note instead of repeating the excerpt.
    pub fn emit(&self, writer: &mut dyn termcolor::WriteColor, diagnostics: &[Diagnostic<FileId>]) {
        let files = self.files.read().unwrap_or_else(|poisoned| poisoned.into_inner());
        let config = term::Config::default();
        let mut shown_lines = std::collections::HashSet::new();
        for diagnostic in diagnostics.iter().take(MAX_RENDERED_DIAGNOSTICS) {
            // A span past the end of its file would make codespan fail; clamp instead of losing the message.
            let clamped = clamp_labels(&files, diagnostic);
            let shown = once_per_line(&files, clamped, &mut shown_lines);
            if let Err(error) = term::emit_to_write_style(writer, &config, &*files, &shown) {
                let _ = std::io::Write::write_fmt(
                    writer,
                    format_args!("error: {} (source not shown: {error})\n", diagnostic.message),
                );
            }
        }
        if let Some(summary) = not_rendered_summary(diagnostics) {
            let _ = std::io::Write::write_fmt(writer, format_args!("{summary}\n"));
        }
    }
}

/// Most diagnostics [`Sources::emit`] renders in full; the rest are counted. (`check --json` lists every one.)
pub const MAX_RENDERED_DIAGNOSTICS: usize = 20;

/// "… and 1,994 more like these (1,990 errors, 4 warnings; `check --json` lists them all)" when some were cut.
fn not_rendered_summary(diagnostics: &[Diagnostic<FileId>]) -> Option<String> {
    let rest = diagnostics.get(MAX_RENDERED_DIAGNOSTICS..).filter(|r| !r.is_empty())?;
    let errors = rest.iter().filter(|d| d.severity >= codespan_reporting::diagnostic::Severity::Error).count();
    let others = rest.len() - errors;
    Some(format!(
        "… and {} more not shown ({} errors, {} warnings or notes; `check --json` lists them all)",
        thousands(rest.len()),
        thousands(errors),
        thousands(others)
    ))
}

/// `1994` → `1,994`.
pub fn thousands(n: usize) -> String {
    let digits = n.to_string();
    let mut out = String::new();
    for (i, c) in digits.chars().enumerate() {
        if i > 0 && (digits.len() - i).is_multiple_of(3) {
            out.push(',');
        }
        out.push(c);
    }
    out
}

/// `diagnostic` with its labels turned into a location note when every line they point at was already shown.
fn once_per_line(
    files: &SimpleFiles<String, Arc<str>>,
    mut diagnostic: Diagnostic<FileId>,
    shown: &mut std::collections::HashSet<(FileId, usize)>,
) -> Diagnostic<FileId> {
    use codespan_reporting::files::Files;
    let lines: Vec<(FileId, usize)> = diagnostic
        .labels
        .iter()
        .filter_map(|l| files.line_index(l.file_id, l.range.start).ok().map(|line| (l.file_id, line)))
        .collect();
    if lines.is_empty() || !lines.iter().all(|key| shown.contains(key)) {
        shown.extend(lines);
        return diagnostic;
    }
    let mut notes: Vec<String> = diagnostic
        .labels
        .iter()
        .filter_map(|label| {
            let location = files.location(label.file_id, label.range.start).ok()?;
            let name = files.name(label.file_id).ok()?;
            let what = if label.message.is_empty() { String::new() } else { format!(": {}", label.message) };
            Some(format!("at {name}:{}:{}{what} (line shown above)", location.line_number, location.column_number))
        })
        .collect();
    notes.append(&mut diagnostic.notes);
    diagnostic.labels.clear();
    diagnostic.notes = notes;
    diagnostic
}

fn clamp_labels(files: &SimpleFiles<String, Arc<str>>, diagnostic: &Diagnostic<FileId>) -> Diagnostic<FileId> {
    let mut out = diagnostic.clone();
    for label in &mut out.labels {
        let len = files.get(label.file_id).map(|f| f.source().len()).unwrap_or(0);
        let start = label.range.start.min(len);
        let end = label.range.end.clamp(start, len);
        label.range = start..end;
    }
    out
}

/// 1-based (line, column) of a byte offset in `text`; columns count characters.
pub fn line_column(text: &str, offset: usize) -> (usize, usize) {
    let offset = offset.min(text.len());
    let before = &text[..floor_char_boundary(text, offset)];
    let line = before.matches('\n').count() + 1;
    let line_start = before.rfind('\n').map_or(0, |i| i + 1);
    let column = before[line_start..].chars().count() + 1;
    (line, column)
}

/// Byte offset of a 1-based (line, column) in `text` (columns count characters); clamps past the end.
pub fn offset_of(text: &str, line: usize, column: usize) -> usize {
    let mut offset = 0;
    for (index, segment) in text.split_inclusive('\n').enumerate() {
        if index + 1 == line {
            let in_line: usize = segment.chars().take(column.saturating_sub(1)).map(char::len_utf8).sum();
            return offset + in_line;
        }
        offset += segment.len();
    }
    text.len()
}

fn floor_char_boundary(text: &str, mut offset: usize) -> usize {
    while offset > 0 && !text.is_char_boundary(offset) {
        offset -= 1;
    }
    offset
}

fn display_path(path: &Path) -> String {
    // Paths under the working directory are shown relative to it: shorter, and what the user typed.
    let shown = std::env::current_dir()
        .ok()
        .and_then(|cwd| path.strip_prefix(&cwd).ok().map(Path::to_path_buf))
        .unwrap_or_else(|| path.to_path_buf());
    shown.display().to_string()
}

/// A primary label at `span`.
pub fn primary(span: &Span, message: impl Into<String>) -> Label<FileId> {
    Label::primary(span.file, span.range.clone()).with_message(message.into())
}

/// A secondary label at `span`.
pub fn secondary(span: &Span, message: impl Into<String>) -> Label<FileId> {
    Label::secondary(span.file, span.range.clone()).with_message(message.into())
}

/// Closest candidate to `name` by edit distance, for "did you mean" hints; `None` when nothing is close.
pub fn did_you_mean<'a>(name: &str, candidates: impl IntoIterator<Item = &'a str>) -> Option<&'a str> {
    let limit = (name.chars().count() / 3).max(1);
    candidates
        .into_iter()
        .map(|candidate| (edit_distance(name, candidate), candidate))
        .filter(|(distance, _)| *distance <= limit)
        .min_by_key(|(distance, _)| *distance)
        .map(|(_, candidate)| candidate)
}

fn edit_distance(a: &str, b: &str) -> usize {
    let b: Vec<char> = b.chars().collect();
    let mut row: Vec<usize> = (0..=b.len()).collect();
    for (i, ca) in a.chars().enumerate() {
        let mut previous = row[0];
        row[0] = i + 1;
        for (j, cb) in b.iter().enumerate() {
            let substitution = previous + usize::from(ca != *cb);
            previous = row[j + 1];
            row[j + 1] = substitution.min(row[j] + 1).min(row[j + 1] + 1);
        }
    }
    row[b.len()]
}

/// When diagnostics on stderr are coloured (`--color`).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ColorMode {
    /// When stderr is a terminal, `NO_COLOR` is unset or empty and `TERM` is not `dumb`.
    Auto,
    /// Always (overrides `NO_COLOR`).
    Always,
    /// Never.
    Never,
}

static COLOR_MODE: std::sync::atomic::AtomicU8 = std::sync::atomic::AtomicU8::new(0);

/// Sets how [`Report::eprint`] colours (the CLI's `--color`); process-wide.
pub fn set_color_mode(mode: ColorMode) {
    let code = match mode {
        ColorMode::Auto => 0,
        ColorMode::Always => 1,
        ColorMode::Never => 2,
    };
    COLOR_MODE.store(code, std::sync::atomic::Ordering::Relaxed);
}

/// termcolor's choice for stderr under the current [`ColorMode`]. termcolor's own `Auto` honours `NO_COLOR` and
/// `TERM` but not whether the stream is a terminal, so a pipe is checked here.
pub fn stderr_color_choice() -> termcolor::ColorChoice {
    match COLOR_MODE.load(std::sync::atomic::Ordering::Relaxed) {
        1 => termcolor::ColorChoice::Always,
        2 => termcolor::ColorChoice::Never,
        _ if std::io::IsTerminal::is_terminal(&std::io::stderr()) => termcolor::ColorChoice::Auto,
        _ => termcolor::ColorChoice::Never,
    }
}

/// An error made of rendered-ready diagnostics plus the sources they point into.
///
/// This is what every fallible step from a user's files returns: the typed cause is kept in each module's own error
/// enum, which converts into a `Report` for display.
#[derive(Clone)]
pub struct Report {
    /// The diagnostics, errors first.
    pub diagnostics: Vec<Diagnostic<FileId>>,
    /// The files they point into.
    pub sources: Sources,
}

impl Report {
    /// A report of one diagnostic.
    pub fn single(sources: &Sources, diagnostic: Diagnostic<FileId>) -> Self {
        Self { diagnostics: vec![diagnostic], sources: sources.clone() }
    }

    /// A report with no file to point at (e.g. a missing adapter): rendered as `error: message`.
    pub fn message(message: impl Into<String>) -> Self {
        Self { diagnostics: vec![Diagnostic::error().with_message(message.into())], sources: Sources::new() }
    }

    /// Plain-text rendering (no colour).
    pub fn render(&self) -> String {
        self.sources.render(&self.diagnostics)
    }

    /// Renders to stderr, in colour as [`set_color_mode`] says (by default: only when stderr is a terminal and
    /// `NO_COLOR` is unset or empty).
    pub fn eprint(&self) {
        let mut stderr = termcolor::StandardStream::stderr(stderr_color_choice());
        self.sources.emit(&mut stderr, &self.diagnostics);
    }

    /// The first diagnostic's message, without the source excerpt.
    pub fn headline(&self) -> &str {
        self.diagnostics.first().map_or("", |d| d.message.as_str())
    }
}

impl fmt::Debug for Report {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.render())
    }
}

impl fmt::Display for Report {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.render().trim_end())
    }
}

impl std::error::Error for Report {}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn line_column_is_one_based_and_counts_chars() {
        let text = "ab\ncé d\n";
        assert_eq!(line_column(text, 0), (1, 1));
        assert_eq!(line_column(text, 3), (2, 1));
        assert_eq!(line_column(text, 6), (2, 3));
        assert_eq!(offset_of(text, 2, 3), 6);
        assert_eq!(offset_of(text, 9, 1), text.len());
    }

    #[test]
    fn did_you_mean_picks_close_names_only() {
        assert_eq!(did_you_mean("normls", ["normals", "depth"]), Some("normals"));
        assert_eq!(did_you_mean("xyz", ["normals", "depth"]), None);
    }
}

#[cfg(test)]
mod render_tests {
    use super::*;

    #[test]
    fn renders_labels_with_the_source_line() {
        let sources = Sources::new();
        let file = sources.add(Path::new("x.ron"), "line one\nline two\n");
        let text = sources.render(&[Diagnostic::error()
            .with_message("boom")
            .with_labels(vec![primary(&Span::new(file, 9..13), "here")])
            .with_notes(vec!["help: a note".into()])]);
        assert!(text.contains("x.ron:2:1"), "{text}");
        assert!(text.contains("line two"), "{text}");
        assert!(text.contains("help: a note"), "{text}");
    }
}
