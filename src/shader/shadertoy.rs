//! Shadertoy as pasted: a GLSL file that defines `mainImage` and no `main` (and no `#version`) is read inside a
//! generated wrapper — `#version 450`, `HW_PERFORMANCE`, a uniform block of the built-ins Shadertoy's inputs are
//! made of, a texture and a sampler for each of `iChannel0` … `iChannel3`, and a `main` that calls `mainImage` and writes
//! alpha 1 (an Image pass) or the colour as is (a Buffer pass). The wrapper is a file of its own in the registry
//! (`NAME.glsl (Shadertoy wrapper)`), so every span of the shader's own text still points at its own line.

use std::fmt::Write as _;
use std::ops::Range;
use std::path::{Path, PathBuf};

use super::glsl::{entry_span, find_word_then, without_comments};
use super::source::ExpandedSource;
use crate::diag::Sources;

pub use crate::spec::channels::{BUFFER_MEMBER, CHANNELS, channel_sampler, channel_texture};

/// Whether `text` is a Shadertoy shader as pasted: it defines `mainImage` and neither `main` nor `#version`.
pub fn is_raw(text: &str) -> bool {
    let code = without_comments(text);
    let defines_main_image = find_word_then(&code, "mainImage", |_, rest| rest.starts_with('(')).is_some();
    let has_version = code.lines().any(|line| line.trim_start().starts_with("#version"));
    defines_main_image && entry_span(text) == (0..0) && !has_version
}

/// The path the wrapper of the shader at `path` is registered under (never a file on disk).
pub fn wrapper_path(path: &Path) -> PathBuf {
    let mut name = path.file_name().map(|n| n.to_os_string()).unwrap_or_default();
    name.push(" (Shadertoy wrapper)");
    path.with_file_name(name)
}

/// `source` (a raw Shadertoy shader at `path`) inside its wrapper, which is registered in `sources`.
pub fn wrap(sources: &Sources, path: &Path, source: ExpandedSource) -> ExpandedSource {
    let (before, after) = (prologue(), epilogue());
    let generated = sources.add(&wrapper_path(path), format!("{before}{after}"));
    source.wrapped(generated, &before, &after)
}

const PROLOGUE: &str = "#version 450
// pipewright's Shadertoy wrapper: what Shadertoy puts before a shader (docs/pipeline-format.md#shadertoy).
#define HW_PERFORMANCE 1
layout(set = 0, binding = 0) uniform Shadertoy {
    vec2 resolution;
    float time;
    float time_delta;
    uint frame;
    uint shadertoy_buffer;
    vec4 mouse;
    vec4 date;
};
layout(location = 0) out vec4 shadertoy_colour;
vec3 iChannelResolution[4];
float iChannelTime[4];
#define iResolution vec3(resolution, 1.0)
#define iTime time
#define iGlobalTime time
#define iTimeDelta time_delta
#define iFrameRate (time_delta > 0.0 ? 1.0 / time_delta : 60.0)
#define iFrame int(frame)
#define iDate date
#define iSampleRate 44100.0
#define iMouse shadertoy_mouse()
vec4 shadertoy_mouse() {
    // `mouse` counts rows from the top; Shadertoy's iMouse from the bottom (zero stays zero).
    if (mouse == vec4(0.0)) {
        return vec4(0.0);
    }
    float h = resolution.y;
    return vec4(mouse.x, h - mouse.y, mouse.z, sign(mouse.w) * (h - abs(mouse.w)));
}
";

fn prologue() -> String {
    let mut text = PROLOGUE.to_owned();
    for n in 0..CHANNELS {
        let (texture, sampler) = (channel_texture(n), channel_sampler(n));
        let _ = writeln!(text, "layout(set = 0, binding = {}) uniform texture2D {texture};", 1 + 2 * n);
        let _ = writeln!(text, "layout(set = 0, binding = {}) uniform sampler {sampler};", 2 + 2 * n);
        let _ = writeln!(text, "#define iChannel{n} sampler2D({texture}, {sampler})");
    }
    text.push_str("// The shader as pasted:\n");
    text
}

fn epilogue() -> String {
    let mut text = String::from("\n// pipewright's Shadertoy wrapper: the entry point.\nvoid main() {\n");
    for n in 0..CHANNELS {
        let _ = writeln!(text, "    iChannelResolution[{n}] = vec3(vec2(textureSize(iChannel{n}, 0)), 1.0);");
        let _ = writeln!(text, "    iChannelTime[{n}] = time;");
    }
    text.push_str(
        "    // A Buffer is stored with Shadertoy's bottom row first, so that its reads need no flip; the Image is
    // shown top row first.
    vec2 coord = shadertoy_buffer != 0u ? gl_FragCoord.xy : vec2(gl_FragCoord.x, resolution.y - gl_FragCoord.y);
    vec4 colour = vec4(0.0, 0.0, 0.0, 1.0);
    mainImage(colour, coord);
    shadertoy_colour = shadertoy_buffer != 0u ? colour : vec4(colour.rgb, 1.0);
}
",
    );
    text
}

/// Help for a GLSL construct naga's GLSL front end cannot read, found at the start of `code` (the text an error
/// points at, or the statement around it): the rewrite that it reads.
pub fn rewrite_hint(code: &str) -> Option<String> {
    if let Some(argument) = single_argument(code, "mat2") {
        return Some(format!(
            "naga's GLSL front end cannot build a mat2 from one vec4: if `{argument}` is a vec4, write \
             `mat2({a}.x, {a}.y, {a}.z, {a}.w)` (or `mat2({a}.xy, {a}.zw)`)",
            a = parenthesised(argument)
        ));
    }
    None
}

/// Help for the whole shader text: each construct naga's GLSL front end cannot read, where it is (a byte range of
/// `text`) and the rewrite it reads; at most one of each kind.
pub fn text_hints(text: &str) -> Vec<(Range<usize>, String)> {
    let code = without_comments(text);
    let mut hints = Vec::new();
    if let Some(at) = find_word_then(&code, "const", |_, rest| rest.starts_with("in ") || rest.starts_with("in\t")) {
        let help = "naga's GLSL front end does not read `const in` parameters: write `in` alone".to_owned();
        hints.push((at, help));
    }
    let mut from = 0;
    while let Some(found) = code[from..].find("mat2") {
        let start = from + found;
        from = start + 4;
        if let Some(hint) = rewrite_hint(&code[start..]).filter(|_| is_word_start(&code, start)) {
            hints.push((start..start + 4, hint));
            break;
        }
    }
    hints
}

fn is_word_start(code: &str, start: usize) -> bool {
    code[..start].chars().next_back().is_none_or(|c| !(c.is_ascii_alphanumeric() || c == '_'))
}

/// The one argument of a call `name( ... )` at the start of `code` (no top-level comma), or `None`.
fn single_argument<'a>(code: &'a str, name: &str) -> Option<&'a str> {
    let rest = code.strip_prefix(name)?.trim_start();
    let inner = rest.strip_prefix('(')?;
    let mut depth = 0usize;
    for (i, c) in inner.char_indices() {
        match c {
            '(' | '[' => depth += 1,
            ')' | ']' if depth > 0 => depth -= 1,
            ')' => {
                let argument = inner[..i].trim();
                return (!argument.is_empty() && !looks_scalar(argument)).then_some(argument);
            }
            ',' if depth == 0 => return None,
            '\n' | ';' | '{' | '}' => return None,
            _ => {}
        }
    }
    None
}

/// A literal number (`mat2(1.0)` is a diagonal matrix, which naga reads).
fn looks_scalar(argument: &str) -> bool {
    argument.parse::<f64>().is_ok() || argument.trim_end_matches(['f', 'F']).parse::<f64>().is_ok()
}

fn parenthesised(argument: &str) -> String {
    match argument.chars().all(|c| c.is_ascii_alphanumeric() || c == '_' || c == '.') {
        true => argument.to_owned(),
        false => format!("({argument})"),
    }
}
