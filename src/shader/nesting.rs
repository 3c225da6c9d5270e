//! Limits of our own before naga sees a shader: naga lowers expressions recursively, so a statement of tens of
//! thousands of operators (`a + a + a + ...`) overflows the stack and aborts the process. Counting operators per
//! statement is linear and needs no parse; the count bounds naga's recursion depth.
//!
//! Also: where the brackets nest deepest, to locate naga's own "recursion limit" error, which has no span.

use std::ops::Range;

/// Most operator and punctuation characters one statement may hold (between `;`, `{` and `}`). naga needs a few
/// hundred bytes of stack per nested expression; with [`super::NAGA_STACK_BYTES`] this leaves a wide margin, and no
/// hand-written shader comes near it.
pub const MAX_STATEMENT_OPERATORS: usize = 50_000;

/// A statement with too many operators: its byte range in the expanded text and the count.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct TooComplex {
    /// The statement's first byte.
    pub range: Range<usize>,
    /// Operators counted up to that point.
    pub operators: usize,
}

/// Calls `visit(offset, byte)` for every byte of `text` outside comments (`//` to end of line, nested `/* */`).
fn code_bytes(text: &str, mut visit: impl FnMut(usize, u8) -> bool) {
    let bytes = text.as_bytes();
    let mut i = 0;
    let mut block_depth = 0usize;
    while i < bytes.len() {
        let pair = (bytes[i], bytes.get(i + 1).copied().unwrap_or(0));
        if block_depth > 0 {
            match pair {
                (b'*', b'/') => {
                    block_depth -= 1;
                    i += 2;
                }
                (b'/', b'*') => {
                    block_depth += 1;
                    i += 2;
                }
                _ => i += 1,
            }
            continue;
        }
        match pair {
            (b'/', b'/') => {
                while i < bytes.len() && bytes[i] != b'\n' {
                    i += 1;
                }
            }
            (b'/', b'*') => {
                block_depth = 1;
                i += 2;
            }
            _ => {
                if !visit(i, bytes[i]) {
                    return;
                }
                i += 1;
            }
        }
    }
}

/// The first statement of `text` with more than `limit` operators, if any.
pub fn too_complex(text: &str, limit: usize) -> Option<TooComplex> {
    let mut start = None;
    let mut operators = 0;
    let mut found = None;
    code_bytes(text, |offset, byte| {
        if start.is_none() && !byte.is_ascii_whitespace() {
            start = Some(offset);
        }
        match byte {
            b';' | b'{' | b'}' => {
                start = None;
                operators = 0;
            }
            b'+' | b'-' | b'*' | b'/' | b'%' | b'&' | b'|' | b'^' | b'<' | b'>' | b'!' | b'~' | b'=' | b'(' | b'['
            | b'.' | b',' => {
                operators += 1;
                if operators > limit {
                    // The statement's first character: naming its line is enough, and the span stays short.
                    let first = start.unwrap_or(offset);
                    found = Some(TooComplex { range: first..first + 1, operators });
                    return false;
                }
            }
            _ => {}
        }
        true
    });
    found
}

/// The byte range of the first bracket (`(`, `[` or `{`) at the deepest nesting of `text`, and that depth.
pub fn deepest_bracket(text: &str) -> Option<(Range<usize>, usize)> {
    let mut depth = 0usize;
    let mut best: Option<(Range<usize>, usize)> = None;
    code_bytes(text, |offset, byte| {
        match byte {
            b'(' | b'[' | b'{' => {
                depth += 1;
                if best.as_ref().is_none_or(|(_, d)| depth > *d) {
                    best = Some((offset..offset + 1, depth));
                }
            }
            b')' | b']' | b'}' => depth = depth.saturating_sub(1),
            _ => {}
        }
        true
    });
    best
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn counts_operators_per_statement_outside_comments() {
        let text = "let a = 1 + 2 + 3; // + + + + +\n/* + + + + */ let b = a + a;";
        assert_eq!(too_complex(text, 4), None);
        let found = too_complex(text, 2).expect("the first statement has 3 operators");
        assert_eq!((found.operators, found.range), (3, 0..1));
        let found = too_complex("fn f() {\n    return a + b + c; }", 1).expect("2 operators");
        assert_eq!(found.range, 13..14, "the `return`, not the brace before it");
    }

    #[test]
    fn finds_the_deepest_bracket() {
        let text = "fn f() { let x = ((1)); }";
        let (range, depth) = deepest_bracket(text).unwrap();
        assert_eq!((range.start, depth), (18, 3));
    }
}
