//! Locations for naga errors that come without a span (an internal recursion limit, a failed type resolution such
//! as `Invalid image [1]`, a validation error of a whole function): the best place in the source this module can
//! find, labelled as a guess, so that every diagnostic names a file and a line.

use super::nesting::deepest_bracket;
use super::{ExpandedSource, Language};
use crate::diag::Span;

/// The first whole-word occurrence of `word` in `text` after `prefix` (e.g. `fn `), or of `word` alone.
fn find_word(text: &str, prefix: &str, word: &str) -> Option<std::ops::Range<usize>> {
    let is_ident = |c: char| c.is_alphanumeric() || c == '_';
    let bounded = |start: usize, len: usize| {
        text[..start].chars().next_back().is_none_or(|c| !is_ident(c))
            && text[start + len..].chars().next().is_none_or(|c| !is_ident(c))
    };
    let with_prefix = format!("{prefix}{word}");
    for needle in [with_prefix.as_str(), word] {
        if needle.is_empty() {
            continue;
        }
        let mut from = 0;
        while let Some(found) = text[from..].find(needle) {
            let start = from + found;
            if bounded(start, needle.len()) {
                let word_start = start + needle.len() - word.len();
                return Some(word_start..start + needle.len());
            }
            from = start + needle.len();
        }
    }
    None
}

/// The first call of a WGSL image builtin (`textureSample(`, `textureLoad(`, ...).
fn first_image_call(text: &str) -> Option<std::ops::Range<usize>> {
    let mut from = 0;
    while let Some(found) = text[from..].find("texture") {
        let start = from + found;
        let rest = &text[start + "texture".len()..];
        let name_len = rest.find(|c: char| !c.is_alphanumeric()).unwrap_or(rest.len());
        let after = rest[name_len..].trim_start();
        if name_len > 0 && rest.starts_with(|c: char| c.is_ascii_uppercase()) && after.starts_with('(') {
            return Some(start..start + "texture".len() + name_len);
        }
        from = start + "texture".len();
    }
    None
}

fn at_start(source: &ExpandedSource) -> (Span, String) {
    (Span::new(source.root, 0..0), "naga gives no position for this error".to_owned())
}

/// A location for a parse error that naga reported without labels.
pub(super) fn unspanned(source: &ExpandedSource, message: &str, notes: &[String]) -> (Span, String) {
    let said = |needle: &str| message.contains(needle) || notes.iter().any(|n| n.contains(needle));
    if said("recursion limit")
        && let Some((range, depth)) = deepest_bracket(&source.text)
    {
        return (source.map(range), format!("brackets nest {depth} deep here (naga gives no position)"));
    }
    if said("Invalid image")
        && let Some(range) = first_image_call(&source.text)
    {
        return (source.map(range), "naga gives no position; the first image operation is here".to_owned());
    }
    at_start(source)
}

/// A location for a validation error that naga reported without spans: the definition it names (in GLSL, where
/// definitions have no keyword of their own, the first whole-word use of its name).
pub(super) fn unspanned_validation(
    source: &ExpandedSource,
    language: Language,
    error: &naga::valid::ValidationError,
) -> (Span, String) {
    use naga::valid::ValidationError as E;
    let (prefix, name) = match error {
        E::Function { name, .. } | E::EntryPoint { name, .. } => ("fn ", name.as_str()),
        E::Type { name, .. } => ("struct ", name.as_str()),
        E::Constant { name, .. } => ("const ", name.as_str()),
        E::Override { name, .. } => ("override ", name.as_str()),
        E::GlobalVariable { name, .. } => ("", name.as_str()),
        _ => ("", ""),
    };
    let prefix = if language == Language::Wgsl { prefix } else { "" };
    match find_word(&source.text, prefix, name) {
        Some(range) => (source.map(range), "naga gives no finer position than this definition".to_owned()),
        None => at_start(source),
    }
}

/// The `@location(N)` attribute (GLSL: `location = N`) that declares `name`: the first with that number whose
/// declaration (up to the next `,`, `;`, brace, `->` or location) names `name`, else the first with that number.
pub(super) fn location_attribute(text: &str, location: u32, name: &str) -> Option<std::ops::Range<usize>> {
    let is_ident = |c: char| c.is_alphanumeric() || c == '_';
    let mut first = None;
    let mut from = 0;
    while let Some(found) = text[from..].find("location") {
        let start = from + found;
        from = start + "location".len();
        if text[..start].chars().next_back().is_some_and(is_ident) {
            continue;
        }
        let rest = text[from..].trim_start();
        let Some(open) = rest.strip_prefix('(').or_else(|| rest.strip_prefix('=')) else { continue };
        let digits = open.trim_start();
        let len = digits.find(|c: char| !c.is_ascii_digit()).unwrap_or(digits.len());
        if digits[..len].parse::<u32>().ok() != Some(location) {
            continue;
        }
        let end = text.len() - digits.len() + len;
        // WGSL's `@location(N)` with its parenthesis; GLSL's `location = N` inside `layout(..)`.
        let wgsl = text[..start].ends_with('@');
        let begin = if wgsl { start - 1 } else { start };
        let range = begin..end + usize::from(wgsl && text[end..].starts_with(')'));
        // The declaration it heads: up to the next separator or location.
        let after = &text[range.end..];
        let stops = [",", ";", "{", "}", "->", "location"];
        let cut = stops.iter().filter_map(|stop| after.find(stop)).min().unwrap_or(after.len());
        if !name.is_empty() && find_word(&after[..cut], "", name).is_some() {
            return Some(range);
        }
        first.get_or_insert(range);
    }
    first
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn finds_definitions_and_image_calls() {
        let text = "fn mainly() {}\nfn main() { textureSample(t, s, uv); }";
        assert_eq!(find_word(text, "fn ", "main"), Some(18..22));
        assert_eq!(&text[first_image_call(text).unwrap()], "textureSample");
        assert_eq!(find_word(text, "fn ", "absent"), None);
    }

    #[test]
    fn finds_the_location_attribute_of_a_name() {
        let text = "struct V { @location(3) a: f32, @location(3) b: f32 }\nlayout(location = 31) in vec2 uv;";
        assert_eq!(&text[location_attribute(text, 3, "b").unwrap()], "@location(3)");
        assert_eq!(location_attribute(text, 3, "b").unwrap().start, 32);
        assert_eq!(&text[location_attribute(text, 31, "uv").unwrap()], "location = 31");
        assert_eq!(location_attribute(text, 3, "zz").unwrap().start, 11);
        assert_eq!(location_attribute(text, 4, "a"), None);
    }
}
