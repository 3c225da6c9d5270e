//! `#include` expansion with a source map, so that naga's spans in the expanded text point back into the file and
//! line they came from.

use std::collections::HashSet;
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
    /// Includes nested deeper than [`MAX_INCLUDE_DEPTH`].
    #[error("#include nested more than {limit} deep (from {root})")]
    TooDeep {
        /// [`MAX_INCLUDE_DEPTH`].
        limit: usize,
        /// The shader the chain starts at.
        root: String,
        /// The directive one level too deep.
        at: Span,
    },
    /// The expanded text would pass [`MAX_EXPANDED_BYTES`].
    #[error("#include expands the shader past {limit} bytes (this file would bring it to {total})")]
    TooLarge {
        /// [`MAX_EXPANDED_BYTES`].
        limit: usize,
        /// The size with this file pasted in.
        total: usize,
        /// The directive that names the file.
        at: Span,
    },
}

/// Deepest `#include` nesting a shader may have (the shader itself is level 0). Far past any hand-written shader,
/// and it bounds the expander's recursion.
pub const MAX_INCLUDE_DEPTH: usize = 128;

/// Most bytes a shader may have once its includes are pasted in: one shader file's own cap
/// ([`crate::fsio::FileKind::Shader`]), so that many small includes cost no more than one large file.
pub const MAX_EXPANDED_BYTES: usize = 16 << 20;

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

impl ExpandedSource {
    /// This text between `before` and `after`, both from the generated file `generated` (whose text is `before`
    /// followed by `after`; `after` should start on a new line): a wrapper around a shader (the Shadertoy prologue and `main`) that keeps every span of
    /// the shader's own text pointing into its own files.
    pub fn wrapped(self, generated: FileId, before: &str, after: &str) -> ExpandedSource {
        let mut out = ExpandedSource { text: String::new(), segments: Vec::new(), root: self.root, files: self.files };
        push(&mut out, generated, 0, before);
        let shift = out.text.len();
        out.text.push_str(&self.text);
        out.segments.extend(
            self.segments
                .into_iter()
                .map(|s| Segment { expanded: s.expanded.start + shift..s.expanded.end + shift, ..s }),
        );
        push(&mut out, generated, before.len(), after);
        out
    }
}

/// Reads `path` and pastes in its `#include "..."` files (each once; paths relative to the including file), at most
/// [`MAX_INCLUDE_DEPTH`] deep and [`MAX_EXPANDED_BYTES`] in all. Linear in the number of files and their size: each
/// file is read and canonicalized once, and the files seen and the chain being expanded are sets.
pub fn expand(sources: &Sources, path: &Path, named_at: Option<Span>) -> Result<ExpandedSource, IncludeError> {
    let mut out = ExpandedSource { text: String::new(), segments: Vec::new(), root: 0, files: Vec::new() };
    let mut walk = Walk::default();
    out.root = expand_into(sources, path, named_at, &mut out, &mut walk)?;
    Ok(out)
}

/// What the expander knows while it walks: every file pasted in (canonical), and the chain of files being expanded.
#[derive(Default)]
struct Walk {
    seen: HashSet<PathBuf>,
    stack: Vec<PathBuf>,
    on_stack: HashSet<PathBuf>,
}

fn canonical(path: &Path) -> PathBuf {
    std::fs::canonicalize(path).unwrap_or_else(|_| path.to_path_buf())
}

fn expand_into(
    sources: &Sources,
    path: &Path,
    named_at: Option<Span>,
    out: &mut ExpandedSource,
    walk: &mut Walk,
) -> Result<FileId, IncludeError> {
    let (file, text) = read_source(sources, path, named_at.clone())?;
    let total = out.text.len() + text.len();
    if total > MAX_EXPANDED_BYTES {
        let at = named_at.unwrap_or_else(|| Span::new(file, 0..0));
        return Err(IncludeError::TooLarge { limit: MAX_EXPANDED_BYTES, total, at });
    }
    let own = canonical(path);
    walk.seen.insert(own.clone());
    walk.on_stack.insert(own.clone());
    walk.stack.push(own.clone());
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
        let target_canonical = canonical(&target_path);
        if walk.on_stack.contains(&target_canonical) {
            let mut chain: Vec<String> = walk.stack.iter().map(|p| file_name(p)).collect();
            chain.push(file_name(&target_canonical));
            return Err(IncludeError::Cycle { chain: chain.join(" → "), at: directive });
        }
        if !walk.seen.contains(&target_canonical) {
            if walk.stack.len() > MAX_INCLUDE_DEPTH {
                let root = walk.stack.first().map(|p| file_name(p)).unwrap_or_default();
                return Err(IncludeError::TooDeep { limit: MAX_INCLUDE_DEPTH, root, at: directive });
            }
            expand_into(sources, &target_path, Some(directive), out, walk)?;
            if !out.text.ends_with('\n') {
                out.text.push('\n');
            }
        }
        // Keep a blank line in place of the directive: includes never shift the including file's own lines.
        if line.ends_with('\n') {
            push(out, file, line_start + line.len() - 1, "\n");
        }
    }
    walk.stack.pop();
    walk.on_stack.remove(&own);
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
