//! GLSL through naga's GLSL front end: one stage per module, the entry point `main`. naga's error spans are byte
//! ranges of the expanded text, so they map back through the `#include` source map like WGSL's. Combined image
//! samplers (`uniform sampler2D t;`), which naga does not read, are refused with a help line.

use std::ops::Range;

use naga::ShaderStage;

use super::error::ShaderError;
use super::source::ExpandedSource;
use crate::diag::Span;

/// Parses `source` as GLSL of `stage`.
pub(super) fn parse(source: &ExpandedSource, stage: ShaderStage) -> Result<naga::Module, ShaderError> {
    if let Some(found) = combined_sampler(&source.text) {
        return Err(combined_sampler_error(source, found));
    }
    let mut frontend = naga::front::glsl::Frontend::default();
    frontend.parse(&naga::front::glsl::Options::from(stage), &source.text).map_err(|errors| {
        let mut labels: Vec<(Span, String)> = errors
            .errors
            .iter()
            .map(|error| (source.map(error.meta.to_range().unwrap_or(0..0)), message(error, &source.text)))
            .collect();
        let message = labels.first().map_or_else(|| "naga gave no error".to_owned(), |(_, m)| m.clone());
        if labels.is_empty() {
            labels.push((Span::new(source.root, 0..0), "naga gives no position for this error".to_owned()));
        }
        let more = labels.len() - 1;
        let mut notes =
            if more > 0 { vec![format!("{more} more error(s) labelled below the first")] } else { Vec::new() };
        let ranges: Vec<Range<usize>> = errors.errors.iter().filter_map(|e| e.meta.to_range()).collect();
        add_rewrite_hints(source, &ranges, &mut labels, &mut notes);
        ShaderError::Parse { language: "GLSL", message, labels, notes }
    })
}

/// Help for each construct naga's GLSL front end cannot read ([`super::shadertoy::text_hints`]) on a line an error
/// points at (`ranges`, of the expanded text): the construct becomes the first (primary) label, so the message's
/// location is the line to rewrite, and the rewrite is a note.
pub(super) fn add_rewrite_hints(
    source: &ExpandedSource,
    ranges: &[Range<usize>],
    labels: &mut Vec<(Span, String)>,
    notes: &mut Vec<String>,
) {
    let line_of = |offset: usize| source.text.get(..offset).map_or(0, |t| t.matches('\n').count());
    let lines: Vec<usize> = ranges.iter().map(|r| line_of(r.start)).collect();
    for (range, help) in super::shadertoy::text_hints(&source.text) {
        if lines.contains(&line_of(range.start)) {
            labels.insert(0, (source.map(range), "naga's GLSL front end cannot read this".to_owned()));
            notes.push(format!("help: {help}"));
        }
    }
}

/// naga's message, with the token an `InvalidToken` found quoted from the source (naga prints its internal form,
/// such as `TypeName(Type { .. })`).
fn message(error: &naga::front::glsl::Error, text: &str) -> String {
    let naga::front::glsl::ErrorKind::InvalidToken(_, expected) = &error.kind else { return error.kind.to_string() };
    let mut expected: Vec<String> = expected.iter().map(ToString::to_string).collect();
    let list = match expected.pop() {
        Some(last) if expected.is_empty() => last,
        Some(last) => format!("{} or {last}", expected.join(", ")),
        None => "something else".to_owned(),
    };
    match error.meta.to_range().and_then(|range| text.get(range)).filter(|found| !found.trim().is_empty()) {
        Some(found) => format!("expected {list}, found `{found}`"),
        None => format!("expected {list}"),
    }
}

/// The combined-sampler types GLSL has and naga's front end does not read as globals.
const COMBINED_SAMPLERS: [&str; 9] = [
    "sampler2D",
    "isampler2D",
    "usampler2D",
    "sampler2DShadow",
    "sampler2DArray",
    "sampler2DMS",
    "sampler3D",
    "samplerCube",
    "sampler1D",
];

/// The first global declared with a combined-sampler type (`uniform sampler2D t;`, outside comments): the type
/// word's range and the type. Constructor calls (`sampler2D(t, s)`) are not declarations.
fn combined_sampler(text: &str) -> Option<(Range<usize>, &'static str)> {
    let code = without_comments(text);
    COMBINED_SAMPLERS
        .iter()
        .filter_map(|ty| {
            let declared = |start: usize, rest: &str| {
                let statement_start = code[..start].rfind([';', '{', '}']).map_or(0, |i| i + 1);
                let declares_uniform =
                    code[statement_start..start].split(|c: char| !is_ident(c)).any(|w| w == "uniform");
                declares_uniform && rest.starts_with(|c: char| c.is_ascii_alphabetic() || c == '_')
            };
            find_word_then(&code, ty, |start, rest| declared(start, rest)).map(|range| (range, *ty))
        })
        .min_by_key(|(range, _)| range.start)
}

fn combined_sampler_error(source: &ExpandedSource, (range, ty): (Range<usize>, &'static str)) -> ShaderError {
    // `sampler2DShadow` is a depth texture and a comparison sampler; the others a texture of their own name.
    let (texture, sampler) = match ty.strip_suffix("Shadow") {
        Some(base) => (base.replace("sampler", "texture"), "samplerShadow"),
        None => (ty.replace("sampler", "texture"), "sampler"),
    };
    ShaderError::Parse {
        language: "GLSL",
        message: format!("combined image sampler `{ty}` is not supported (naga's GLSL front end reads none)"),
        labels: vec![(source.map(range), format!("a `{ty}` global"))],
        notes: vec![format!(
            "help: declare the texture and the sampler apart, `layout(set = 0, binding = N) uniform {texture} NAME;` \
             and `layout(set = 0, binding = M) uniform {sampler} SAMPLER;`, and sample with \
             `texture({ty}(NAME, SAMPLER), ...)`"
        )],
    }
}

/// `text` with every `//` and `/* */` comment blanked to spaces, newlines and byte offsets kept.
pub(super) fn without_comments(text: &str) -> String {
    let bytes = text.as_bytes();
    let mut out = Vec::with_capacity(bytes.len());
    let mut i = 0;
    while i < bytes.len() {
        let end = match (bytes[i], bytes.get(i + 1)) {
            (b'/', Some(b'/')) => text[i..].find('\n').map_or(bytes.len(), |e| i + e),
            (b'/', Some(b'*')) => text[i + 2..].find("*/").map_or(bytes.len(), |e| i + 2 + e + 2),
            (byte, _) => {
                out.push(byte);
                i += 1;
                continue;
            }
        };
        out.extend(bytes[i..end].iter().map(|b| if *b == b'\n' { b'\n' } else { b' ' }));
        i = end;
    }
    // Comments start and end at ASCII bytes, so what is kept is whole characters.
    String::from_utf8(out).unwrap_or_else(|_| text.to_owned())
}

fn is_ident(c: char) -> bool {
    c.is_ascii_alphanumeric() || c == '_'
}

/// Whether the `len` bytes at `start` of `text` are a whole word.
fn word_at(text: &str, start: usize, len: usize) -> bool {
    text[..start].chars().next_back().is_none_or(|c| !is_ident(c))
        && text[start + len..].chars().next().is_none_or(|c| !is_ident(c))
}

/// The first whole-word `word` in `code` for which `after` holds of its start and of the text that follows it
/// (leading white space trimmed).
pub(super) fn find_word_then(code: &str, word: &str, after: impl Fn(usize, &str) -> bool) -> Option<Range<usize>> {
    let mut from = 0;
    while let Some(found) = code[from..].find(word) {
        let start = from + found;
        from = start + word.len();
        if word_at(code, start, word.len()) && after(start, code[from..].trim_start()) {
            return Some(start..from);
        }
    }
    None
}

/// `void main` (followed by its parameter list) in `text`, or `0..0`.
pub(super) fn entry_span(text: &str) -> Range<usize> {
    let code = without_comments(text);
    find_word_then(&code, "main", |start, rest| rest.starts_with('(') && code[..start].trim_end().ends_with("void"))
        .map(|main| {
            let before = code[..main.start].trim_end();
            before.len() - "void".len()..main.end
        })
        .unwrap_or(0..0)
}

/// The `layout(local_size_x = ...) in;` declaration of a compute shader, or `None`.
pub(super) fn workgroup_span(text: &str) -> Option<Range<usize>> {
    let code = without_comments(text);
    let at = ["local_size_x", "local_size_y", "local_size_z"]
        .iter()
        .find_map(|word| find_word_then(&code, word, |_, _| true))?;
    let start = code[..at.start].rfind("layout").unwrap_or(at.start);
    let end = code[at.end..].find(')').map_or(at.end, |close| at.end + close + 1);
    Some(start..end)
}

/// A uniform-block member's name inside the block that starts at `block_start` (`float radius;`), or `None`.
pub(super) fn member_span(text: &str, block_start: usize, name: &str) -> Option<Range<usize>> {
    let open = block_start + text.get(block_start..)?.find('{')?;
    let close = open + text[open..].find('}')?;
    let body = without_comments(&text[open..close]);
    find_word_then(&body, name, |_, rest| rest.starts_with([';', '[', ','])).map(|r| open + r.start..open + r.end)
}
