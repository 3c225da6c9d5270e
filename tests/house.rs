//! The house rule, checked against the code: no function in `src/` is longer than [`MAX_FN_LINES`] lines and no
//! `.rs` file in `src/` longer than [`MAX_FILE_LINES`] lines, apart from the few named in [`ALLOWED`].
//!
//! A function's length is counted from the line of its `fn` keyword to the line of its closing brace, both included.
//! The scanner is a plain brace matcher, not a parser. It blanks out comments (`//`, nested `/* */`), string literals
//! (`"…"` with escapes, raw `r#"…"#`, byte strings) and char literals (`'x'`, `'\n'`, `'\u{…}'`; a `'` that does not
//! close within one character is taken for a lifetime), then finds each `fn` keyword that is followed by a name (so a
//! `fn(u32)` pointer type is not a function) and matches braces from the first `{` after it at bracket depth 0; a
//! `;` first means a declaration without a body (a trait method), which is not counted. Its limits: a `fn` written by
//! a macro (`macro_rules!` bodies are scanned as text, generated code is not seen), or a brace in a macro's token
//! soup that is not balanced, would be miscounted; nothing in `src/` does either today.

use std::path::{Path, PathBuf};

/// The longest a function may be, in lines.
const MAX_FN_LINES: usize = 100;

/// The longest a `.rs` file may be, in lines.
const MAX_FILE_LINES: usize = 600;

/// What may stay over a limit for now: (file relative to the repository, function name, or `None` for the file
/// itself). Each entry must still be over its limit: one that is no longer fails the test, so the list only shrinks.
const ALLOWED: &[(&str, Option<&str>)] = &[
    // The lead splits these after merging the helpers that are changing the files now (issue 26).
    ("src/shader/reflect.rs", None),
    ("src/shader/reflect.rs", Some("reflect")),
    ("src/scene/mod.rs", Some("build_scene_within")),
];

/// One function found by the scanner.
#[derive(Debug)]
struct Function {
    name: String,
    /// 1-based line of the `fn` keyword.
    line: usize,
    /// Lines from the `fn` line to the closing brace, both included.
    lines: usize,
}

/// `text` with every comment, string and char literal replaced by spaces (newlines kept, so lines still count).
fn code_only(text: &str) -> Vec<char> {
    let chars: Vec<char> = text.chars().collect();
    let mut out = chars.clone();
    let blank = |out: &mut Vec<char>, from: usize, to: usize| {
        for c in &mut out[from..to.min(chars.len())] {
            if *c != '\n' {
                *c = ' ';
            }
        }
    };
    let is_ident = |c: char| c.is_alphanumeric() || c == '_';
    let mut i = 0;
    while i < chars.len() {
        let c = chars[i];
        let next = chars.get(i + 1).copied();
        let before_ident = i > 0 && is_ident(chars[i - 1]);
        if c == '/' && next == Some('/') {
            let end = chars[i..].iter().position(|&c| c == '\n').map_or(chars.len(), |p| i + p);
            blank(&mut out, i, end);
            i = end;
        } else if c == '/' && next == Some('*') {
            let (mut depth, mut j) = (1, i + 2);
            while j < chars.len() && depth > 0 {
                if chars[j] == '/' && chars.get(j + 1) == Some(&'*') {
                    depth += 1;
                    j += 2;
                } else if chars[j] == '*' && chars.get(j + 1) == Some(&'/') {
                    depth -= 1;
                    j += 2;
                } else {
                    j += 1;
                }
            }
            blank(&mut out, i, j);
            i = j;
        } else if !before_ident && (c == 'r' || (c == 'b' && next == Some('r'))) && raw_string_start(&chars, i) {
            let start = if c == 'b' { i + 2 } else { i + 1 };
            let hashes = chars[start..].iter().take_while(|&&c| c == '#').count();
            let mut j = start + hashes + 1;
            loop {
                if j >= chars.len() {
                    break;
                }
                if chars[j] == '"' && chars[j + 1..].iter().take(hashes).filter(|&&c| c == '#').count() == hashes {
                    j += 1 + hashes;
                    break;
                }
                j += 1;
            }
            blank(&mut out, i, j);
            i = j;
        } else if c == '"' {
            let mut j = i + 1;
            while j < chars.len() && chars[j] != '"' {
                j += if chars[j] == '\\' { 2 } else { 1 };
            }
            blank(&mut out, i, j + 1);
            i = j + 1;
        } else if c == '\'' {
            if next == Some('\\') {
                let end = chars[i + 2..].iter().position(|&c| c == '\'').map_or(chars.len(), |p| i + 2 + p);
                blank(&mut out, i, end + 1);
                i = end + 1;
            } else if chars.get(i + 2) == Some(&'\'') {
                blank(&mut out, i, i + 3);
                i += 3;
            } else {
                // A lifetime or a loop label.
                i += 1;
            }
        } else {
            i += 1;
        }
    }
    out
}

/// Whether a raw string (`r"`, `r#"`, `br"`, `br#"`) starts at `i`.
fn raw_string_start(chars: &[char], i: usize) -> bool {
    let start = if chars[i] == 'b' { i + 2 } else { i + 1 };
    let hashes = chars.get(start..).map_or(0, |rest| rest.iter().take_while(|&&c| c == '#').count());
    chars.get(start + hashes) == Some(&'"')
}

/// Every function with a body in `text`, with its length.
fn functions(text: &str) -> Vec<Function> {
    let code = code_only(text);
    let is_ident = |c: char| c.is_alphanumeric() || c == '_';
    // 1-based line of each char, computed once.
    let mut line_of = Vec::with_capacity(code.len());
    let mut line = 1;
    for &c in &code {
        line_of.push(line);
        if c == '\n' {
            line += 1;
        }
    }
    let line_at = |index: usize| line_of[index];
    let mut found = Vec::new();
    for i in 0..code.len().saturating_sub(2) {
        let keyword = code[i] == 'f' && code[i + 1] == 'n' && !is_ident(code[i + 2]);
        if !keyword || (i > 0 && is_ident(code[i - 1])) {
            continue;
        }
        let name_start = i + 2 + code[i + 2..].iter().take_while(|c| c.is_whitespace()).count();
        let name: String = code[name_start..].iter().take_while(|&&c| is_ident(c)).collect();
        if name.is_empty() {
            // `fn(…)`: a function pointer type.
            continue;
        }
        let mut depth = 0i32;
        let mut open = None;
        for (j, &c) in code.iter().enumerate().skip(name_start) {
            match c {
                '(' | '[' => depth += 1,
                ')' | ']' => depth -= 1,
                ';' if depth == 0 => break,
                '{' if depth == 0 => {
                    open = Some(j);
                    break;
                }
                _ => {}
            }
        }
        let Some(open) = open else { continue };
        let mut braces = 0i32;
        let close = code.iter().enumerate().skip(open).find_map(|(j, &c)| {
            match c {
                '{' => braces += 1,
                '}' => braces -= 1,
                _ => {}
            }
            (braces == 0).then_some(j)
        });
        let close = close.unwrap_or_else(|| panic!("unbalanced braces after `fn {name}` on line {}", line_at(i)));
        let line = line_at(i);
        found.push(Function { name, line, lines: line_at(close) - line + 1 });
    }
    found
}

/// Every `.rs` file under `dir`, sorted.
fn rust_files(dir: &Path) -> Vec<PathBuf> {
    let mut files = Vec::new();
    let mut stack = vec![dir.to_owned()];
    while let Some(dir) = stack.pop() {
        let entries = std::fs::read_dir(&dir).unwrap_or_else(|e| panic!("cannot list {}: {e}", dir.display()));
        for entry in entries {
            let path = entry.unwrap_or_else(|e| panic!("cannot list {}: {e}", dir.display())).path();
            if path.is_dir() {
                stack.push(path);
            } else if path.extension().is_some_and(|e| e == "rs") {
                files.push(path);
            }
        }
    }
    files.sort();
    files
}

/// Every function over [`MAX_FN_LINES`] and every file over [`MAX_FILE_LINES`] in `src/`, as (file, function or
/// `None`, `file:line: what` to print).
fn offenders(root: &Path) -> Vec<(String, Option<String>, String)> {
    let mut found = Vec::new();
    for path in rust_files(&root.join("src")) {
        let text = std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("cannot read {}: {e}", path.display()));
        let file = path.strip_prefix(root).unwrap_or(&path).to_string_lossy().replace('\\', "/");
        let lines = text.lines().count();
        if lines > MAX_FILE_LINES {
            found.push((file.clone(), None, format!("{file}:1: the file has {lines} lines (limit {MAX_FILE_LINES})")));
        }
        for f in functions(&text) {
            if f.lines > MAX_FN_LINES {
                let what = format!("{file}:{}: fn {} has {} lines (limit {MAX_FN_LINES})", f.line, f.name, f.lines);
                found.push((file.clone(), Some(f.name), what));
            }
        }
    }
    found
}

#[test]
fn functions_and_files_stay_under_the_house_limits() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let found = offenders(root);
    let allowed = |file: &str, name: Option<&str>| ALLOWED.iter().any(|&(f, n)| f == file && n == name);
    let over: Vec<&str> = found
        .iter()
        .filter(|(file, name, _)| !allowed(file, name.as_deref()))
        .map(|(_, _, what)| what.as_str())
        .collect();
    let stale: Vec<String> = ALLOWED
        .iter()
        .filter(|&&(f, n)| !found.iter().any(|(file, name, _)| file == f && name.as_deref() == n))
        .map(|&(f, n)| format!("{f}{}", n.map_or(String::new(), |n| format!(": fn {n}"))))
        .collect();
    assert!(over.is_empty(), "over the house limits (split them by concept):\n{}", over.join("\n"));
    assert!(
        stale.is_empty(),
        "allowed in ALLOWED but no longer over a limit (remove the entry):\n{}",
        stale.join("\n")
    );
}

/// The scanner itself, on text whose answer is known by construction.
#[test]
fn the_scanner_counts_lines_from_fn_to_its_closing_brace() {
    let text = "fn one() {}\n\
                /* fn hidden() { */\n\
                fn two(a: [u8; 4], f: fn(u32) -> u32) -> &'static str {\n\
                    let _ = \"}\";\n\
                    let _ = r#\"{ \"# ;\n\
                    let _ = '}';\n\
                    let _ = '\\'';\n\
                    // }\n\
                    'outer: loop { break 'outer; }\n\
                    \"\"\n\
                }\n\
                trait T { fn declared(&self); }\n";
    let found: Vec<(String, usize, usize)> = functions(text).into_iter().map(|f| (f.name, f.line, f.lines)).collect();
    assert_eq!(found, [("one".to_owned(), 1, 1), ("two".to_owned(), 3, 9)]);
}
