//! OBJ and MTL text: decoding, tokens with their columns, numbers as tobj reads them, and the located error.

use std::path::Path;

use super::super::MeshError;
use super::warnings::Warnings;

/// The file as text: invalid UTF-8 is replaced (with a warning) so one bad byte in a comment or name does not
/// lose the mesh; a byte-order mark is dropped so the first statement is still recognised.
pub(super) fn decode(bytes: Vec<u8>, path: &Path, warnings: &mut Warnings) -> String {
    let text = match crate::fsio::read::decode(path, bytes) {
        Ok(text) => text,
        Err(bad) => {
            let message = format!("not valid UTF-8 from column {}; the invalid bytes were replaced", bad.column);
            warnings.push(path, bad.line, message);
            bad.lossy
        }
    };
    match text.strip_prefix('\u{feff}') {
        Some(rest) => rest.to_owned(),
        None => text,
    }
}

/// Whitespace-separated tokens of `line` with their byte offsets into it.
pub(super) fn tokens(line: &str) -> impl Iterator<Item = (usize, &str)> {
    line.split_whitespace().map(move |t| (t.as_ptr() as usize - line.as_ptr() as usize, t))
}

/// The text of `line` from its second token on, trimmed; empty when there is none.
pub(super) fn remainder<'a>(line: &'a str, rest: &[(usize, &str)]) -> &'a str {
    rest.first().map_or("", |&(start, _)| line[start..].trim())
}

/// 1-based character column of byte offset `offset` in `line`.
pub(super) fn column(line: &str, offset: usize) -> usize {
    line.get(..offset).map_or(1, |prefix| prefix.chars().count() + 1)
}

/// The part of a line before any `#` comment.
pub(super) fn strip_comment(line: &str) -> &str {
    line.split_once('#').map_or(line, |(before, _)| before)
}

/// `"1 vertex"` / `"6 vertices"`.
pub(super) fn count_of(n: usize, one: &str, many: &str) -> String {
    if n == 1 { format!("1 {one}") } else { format!("{n} {many}") }
}

pub(super) fn obj_error(path: &Path, line: usize, column: usize, message: String) -> MeshError {
    MeshError::Obj { path: path.to_owned(), line, column, message }
}

/// Parses an OBJ number the way tobj does (Rust's f32 grammar, which also accepts `nan` and `inf`).
pub(super) fn parse_number(word: &str) -> Option<f32> {
    word.parse().ok()
}

pub(super) fn not_a_number(word: &str) -> String {
    format!("cannot read '{word}' as a number")
}
