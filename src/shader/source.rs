//! `#include` expansion with a source map, so that naga's spans in the expanded text point back into the file and
//! line they came from.

use std::ops::Range;
use std::path::{Path, PathBuf};

use crate::diag::{FileId, Sources, Span};
use crate::spec::{SpecError, read_source};

/// The text naga sees (WGSL or GLSL), and where each piece of it came from.
#[derive(Clone, Debug)]
pub struct ExpandedSource {
    /// The concatenated text.
    pub text: String,
    /// Pieces of `text`, in order, each copied verbatim from one file.
    segments: Vec<Segment>,
    /// The shader's own file (the root of the includes).
    pub root: FileId,
    /// Every file pasted in, root first (what hot reload watches).
    pub files: Vec<PathBuf>,
}

#[derive(Clone, Debug)]
struct Segment {
    expanded: Range<usize>,
    file: FileId,
    file_start: usize,
}

/// Errors of include expansion.
#[derive(Debug, thiserror::Error)]
pub enum IncludeError {
    /// A file (the shader or an include) could not be read.
    #[error(transparent)]
    Read(#[from] SpecError),
    /// `#include` without a quoted path.
    #[error("malformed #include: expected `#include \"path\"`")]
    Malformed {
        /// The directive.
        at: Span,
    },
    /// A file includes itself, directly or through others.
    #[error("#include cycle: {chain}")]
    Cycle {
        /// The files in the cycle, joined by arrows.
        chain: String,
        /// The directive that closes the cycle.
        at: Span,
    },
}

impl ExpandedSource {
    /// Maps a byte range of the expanded text back to a file span. A range that straddles pieces is cut to the piece
    /// its start lies in.
    pub fn map(&self, range: Range<usize>) -> Span {
        let segment = self
            .segments
            .iter()
            .find(|s| s.expanded.start <= range.start && range.start < s.expanded.end)
            .or_else(|| self.segments.last());
        match segment {
            Some(segment) => {
                let start = segment.file_start + (range.start - segment.expanded.start.min(range.start));
                let end_in = range.end.min(segment.expanded.end).max(range.start);
                let end = segment.file_start + (end_in - segment.expanded.start.min(end_in));
                Span::new(segment.file, start..end.max(start))
            }
            None => Span::new(self.root, 0..0),
        }
    }
}

/// Reads `path` and pastes in its `#include "..."` files (each once; paths relative to the including file).
pub fn expand(sources: &Sources, path: &Path, named_at: Option<Span>) -> Result<ExpandedSource, IncludeError> {
    let mut out = ExpandedSource { text: String::new(), segments: Vec::new(), root: 0, files: Vec::new() };
    let mut stack = Vec::new();
    out.root = expand_into(sources, path, named_at, &mut out, &mut stack)?;
    Ok(out)
}

fn expand_into(
    sources: &Sources,
    path: &Path,
    named_at: Option<Span>,
    out: &mut ExpandedSource,
    stack: &mut Vec<PathBuf>,
) -> Result<FileId, IncludeError> {
    let (file, text) = read_source(sources, path, named_at)?;
    let canonical = std::fs::canonicalize(path).unwrap_or_else(|_| path.to_path_buf());
    stack.push(canonical);
    out.files.push(path.to_path_buf());
    let dir = path.parent().unwrap_or(Path::new("."));
    let mut offset = 0;
    for line in text.split_inclusive('\n') {
        let line_start = offset;
        offset += line.len();
        let trimmed = line.trim_start();
        let Some(rest) = trimmed.strip_prefix("#include") else {
            push(out, file, line_start, line);
            continue;
        };
        let directive_start = line_start + (line.len() - trimmed.len());
        let directive = Span::new(file, directive_start..line_start + line.trim_end().len());
        let target = parse_quoted(rest).ok_or(IncludeError::Malformed { at: directive.clone() })?;
        let target_path = crate::spec::resolve(dir, target);
        let canonical = std::fs::canonicalize(&target_path).unwrap_or_else(|_| target_path.clone());
        if stack.contains(&canonical) {
            let mut chain: Vec<String> = stack.iter().map(|p| file_name(p)).collect();
            chain.push(file_name(&canonical));
            stack.pop();
            return Err(IncludeError::Cycle { chain: chain.join(" → "), at: directive });
        }
        let already = out.files.iter().any(|f| std::fs::canonicalize(f).unwrap_or_else(|_| f.clone()) == canonical);
        if !already {
            expand_into(sources, &target_path, Some(directive), out, stack)?;
            if !out.text.ends_with('\n') {
                out.text.push('\n');
            }
        }
        // Keep a blank line in place of the directive: includes never shift the including file's own lines.
        if line.ends_with('\n') {
            push(out, file, line_start + line.len() - 1, "\n");
        }
    }
    stack.pop();
    Ok(file)
}

fn push(out: &mut ExpandedSource, file: FileId, file_start: usize, piece: &str) {
    let start = out.text.len();
    out.text.push_str(piece);
    let end = out.text.len();
    if let Some(last) = out.segments.last_mut()
        && last.file == file
        && last.expanded.end == start
        && last.file_start + (last.expanded.end - last.expanded.start) == file_start
    {
        last.expanded.end = end;
        return;
    }
    out.segments.push(Segment { expanded: start..end, file, file_start });
}

fn parse_quoted(rest: &str) -> Option<&str> {
    let rest = rest.trim();
    let inner = rest.strip_prefix('"')?;
    let end = inner.find('"')?;
    let after = inner[end + 1..].trim();
    (after.is_empty() || after.starts_with("//")).then_some(&inner[..end])
}

fn file_name(path: &Path) -> String {
    path.file_name().map_or_else(|| path.display().to_string(), |n| n.to_string_lossy().into_owned())
}
