//! Shadertoy in pipeline terms: the `Shadertoy` pass kind (a Fullscreen pass whose channels bind the wrapper's
//! `iChannelN` textures and samplers), and the two files that stand for a whole pipeline — a raw `.glsl` paste, and
//! a `Shadertoy(buffers: [...], image: (...))` project of Buffer A–D and an Image — each turned into the text of an
//! ordinary pipeline file (registered as `NAME (as a pipeline)` beside it), so that `check`, `render`, `plan` and
//! live mode read them through the one loader.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use codespan_reporting::diagnostic::Diagnostic;
use serde::Deserialize;

use super::{Document, SpecPath};
use crate::diag::{self, FileId};

pub use super::channels::*;

/// What a pipeline file's path is: a pipeline, a Shadertoy paste, or a Shadertoy project.
pub fn is_paste(path: &Path) -> bool {
    path.extension().and_then(|e| e.to_str()).is_some_and(|e| e.eq_ignore_ascii_case("glsl"))
}

/// Whether RON `text` is a Shadertoy project (its first token, past comments, is `Shadertoy`).
pub fn is_project(text: &str) -> bool {
    let mut rest = text;
    loop {
        rest = rest.trim_start();
        if let Some(after) = rest.strip_prefix("//") {
            rest = after.split_once('\n').map_or("", |(_, r)| r);
        } else if let Some(after) = rest.strip_prefix("/*") {
            rest = after.split_once("*/").map_or("", |(_, r)| r);
        } else {
            return rest.strip_prefix("Shadertoy").is_some_and(|r| r.trim_start().starts_with('('));
        }
    }
}

/// The path a generated pipeline is registered under (never a file on disk; relative paths resolve beside it).
pub fn generated_path(path: &Path) -> PathBuf {
    let mut name = path.file_name().map(|n| n.to_os_string()).unwrap_or_default();
    name.push(" (as a pipeline)");
    path.with_file_name(name)
}

/// The pipeline text a raw paste at `path` runs as: one Image pass writing an `Rgba8Unorm` output, no channels.
pub fn paste_pipeline(path: &Path) -> String {
    let shader = path.file_name().map_or_else(|| path.display().to_string(), |n| n.to_string_lossy().into_owned());
    let mut text = format!("// pipewright runs the Shadertoy paste {shader} as this pipeline.\n(\n    textures: {{\n");
    text.push_str("        \"image\": (format: Rgba8Unorm),\n");
    text.push_str("    },\n    passes: [\n");
    let _ = writeln!(text, "        Shadertoy(name: \"image\", shader: {}, writes: [\"image\"]),", quoted(&shader));
    text.push_str("    ],\n    output: \"image\",\n)\n");
    text
}

/// `value` as a RON string literal.
pub fn quoted(value: &str) -> String {
    let mut out = String::from("\"");
    for c in value.chars() {
        match c {
            '"' => out.push_str("\\\""),
            '\\' => out.push_str("\\\\"),
            '\n' => out.push_str("\\n"),
            c => out.push(c),
        }
    }
    out.push('"');
    out
}

/// A Shadertoy project: Buffer A–D (run in this order every frame) and the Image.
#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(rename = "Shadertoy", deny_unknown_fields)]
pub struct ProjectSpec {
    /// The buffers, in the order they run.
    #[serde(default)]
    pub buffers: Vec<BufferPassSpec>,
    /// The Image pass: what is shown or saved.
    pub image: ImagePassSpec,
}

/// A Buffer pass of a project: its name (`A` … `D`, or any), shader, channels and texel format.
#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct BufferPassSpec {
    /// The name channels use (`Buffer: "A"`).
    pub name: String,
    /// The shader (`mainImage`, as pasted), relative to the project file.
    pub shader: String,
    /// `iChannel0` … `iChannel3`.
    #[serde(default)]
    pub channels: Vec<Option<ProjectChannel>>,
    /// The buffer's texel format: `Rgba32Float` (default, as Shadertoy's) or `Rgba16Float` (filterable).
    #[serde(default = "float32")]
    pub format: super::Format,
}

fn float32() -> super::Format {
    super::Format::Rgba32Float
}

/// The Image pass of a project.
#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct ImagePassSpec {
    /// The shader, relative to the project file.
    pub shader: String,
    /// `iChannel0` … `iChannel3`.
    #[serde(default)]
    pub channels: Vec<Option<ProjectChannel>>,
}

/// A channel of a project pass: a buffer (`(buffer: "A")`) or an image file (`(image: "tex.png")`), and how it
/// is sampled (defaults: a buffer `Nearest` and `Clamp`, an image `Mipmap` and `Repeat`).
#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct ProjectChannel {
    /// A buffer of the project, by name.
    #[serde(default)]
    pub buffer: Option<String>,
    /// An image file (PNG, JPEG or HDR), relative to the project file.
    #[serde(default)]
    pub image: Option<String>,
    /// The filter.
    #[serde(default)]
    pub filter: Option<ChannelFilter>,
    /// The wrap.
    #[serde(default)]
    pub wrap: Option<ChannelWrap>,
}

/// The pipeline text of a project, or its errors (each located in the project file).
pub fn project_pipeline(doc: &Document<ProjectSpec>) -> Result<String, Vec<Diagnostic<FileId>>> {
    let project = &doc.value;
    let mut errors = Vec::new();
    let root = SpecPath::root();
    let names: Vec<&str> = project.buffers.iter().map(|b| b.name.as_str()).collect();
    for (i, buffer) in project.buffers.iter().enumerate() {
        let at = root.field("buffers").index(i);
        if names[..i].contains(&buffer.name.as_str()) || buffer.name == "image" || buffer.name == UNBOUND_TEXTURE {
            errors.push(error(doc, &at.field("name"), format!("buffer name `{}` is taken", buffer.name), None));
        }
        if !matches!(buffer.format, super::Format::Rgba32Float | super::Format::Rgba16Float) {
            let message = format!("a buffer is `Rgba32Float` or `Rgba16Float`, not `{:?}`", buffer.format);
            errors.push(error(doc, &at.field("format"), message, None));
        }
    }
    let mut images: Vec<String> = Vec::new();
    let mut passes = String::new();
    for (i, buffer) in project.buffers.iter().enumerate() {
        let at = root.field("buffers").index(i);
        let channels = resolve_channels(doc, &at, &buffer.channels, &names, &mut images, &mut errors);
        passes.push_str(&pass_text(&buffer.name, &buffer.shader, &buffer.name, &channels, true));
    }
    let at = root.field("image");
    let channels = resolve_channels(doc, &at, &project.image.channels, &names, &mut images, &mut errors);
    passes.push_str(&pass_text("image", &project.image.shader, "image", &channels, false));
    if !errors.is_empty() {
        return Err(errors);
    }
    let mut text = String::from("// pipewright runs this Shadertoy project as this pipeline.\n(\n    textures: {\n");
    for buffer in &project.buffers {
        let _ = writeln!(text, "        {}: (format: {:?}, persistent: true),", quoted(&buffer.name), buffer.format);
    }
    for image in &images {
        let _ = writeln!(
            text,
            "        {}: (format: Rgba8Unorm, init: Image(path: {}), mips: Full),",
            quoted(image),
            quoted(image)
        );
    }
    text.push_str("        \"image\": (format: Rgba8Unorm),\n");
    let _ = write!(text, "    }},\n    passes: [\n{passes}    ],\n    output: \"image\",\n)\n");
    Ok(text)
}

fn pass_text(name: &str, shader: &str, writes: &str, channels: &[Option<ChannelSpec>], buffer: bool) -> String {
    let channels: Vec<String> = channels
        .iter()
        .map(|c| match c {
            Some(c) => format!("(texture: {}, filter: {:?}, wrap: {:?})", quoted(&c.texture), c.filter, c.wrap),
            None => "None".to_owned(),
        })
        .collect();
    format!(
        "        Shadertoy(name: {}, shader: {}, writes: [{}], buffer: {buffer}, channels: [{}]),\n",
        quoted(name),
        quoted(shader),
        quoted(writes),
        channels.join(", ")
    )
}

fn resolve_channels(
    doc: &Document<ProjectSpec>,
    at: &SpecPath,
    channels: &[Option<ProjectChannel>],
    buffers: &[&str],
    images: &mut Vec<String>,
    errors: &mut Vec<Diagnostic<FileId>>,
) -> Vec<Option<ChannelSpec>> {
    if channels.len() > CHANNELS {
        let message = format!("a pass has {CHANNELS} channels (iChannel0 … iChannel3), not {}", channels.len());
        errors.push(error(doc, &at.field("channels"), message, None));
    }
    let mut out = Vec::new();
    for (n, channel) in channels.iter().enumerate().take(CHANNELS) {
        let Some(channel) = channel else {
            out.push(None);
            continue;
        };
        let here = at.field("channels").index(n);
        let spec = match (&channel.buffer, &channel.image) {
            (Some(name), None) => {
                if !buffers.contains(&name.as_str()) {
                    let help =
                        diag::did_you_mean(name, buffers.iter().copied()).map(|m| format!("did you mean `{m}`?"));
                    errors.push(error(doc, &here.field("buffer"), format!("no buffer `{name}` in this project"), help));
                }
                let filter = channel.filter.unwrap_or(ChannelFilter::Nearest);
                ChannelSpec { texture: name.clone(), filter, wrap: channel.wrap.unwrap_or(ChannelWrap::Clamp) }
            }
            (None, Some(path)) => {
                if !images.contains(path) {
                    images.push(path.clone());
                }
                let (filter, wrap) = (channel.filter.unwrap_or_default(), channel.wrap.unwrap_or_default());
                ChannelSpec { texture: path.clone(), filter, wrap }
            }
            _ => {
                let message = "a channel names one input: `(buffer: \"A\")` or `(image: \"file.png\")`".to_owned();
                errors.push(error(doc, &here, message, None));
                continue;
            }
        };
        out.push(Some(spec));
    }
    out
}

fn error(doc: &Document<ProjectSpec>, at: &SpecPath, message: String, help: Option<String>) -> Diagnostic<FileId> {
    Diagnostic::error()
        .with_message(message)
        .with_labels(vec![diag::primary(&doc.span(at), "here")])
        .with_notes(help.into_iter().map(|h| format!("help: {h}")).collect())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::spec::PassValue;

    fn project(text: &str) -> (crate::diag::Sources, Result<String, Vec<Diagnostic<FileId>>>) {
        let sources = crate::diag::Sources::new();
        let file = sources.add(Path::new("toy.ron"), text);
        let doc = super::super::parse_document::<ProjectSpec>(file, Path::new("toy.ron"), text)
            .unwrap_or_else(|e| panic!("{e}"));
        let pipeline = project_pipeline(&doc);
        (sources, pipeline)
    }

    #[test]
    fn a_project_is_told_from_a_pipeline_by_its_first_token() {
        assert!(is_project("// a comment\n/* and another */ Shadertoy (image: (shader: \"i.glsl\"))"));
        assert!(!is_project("(passes: [], output: \"x\") // Shadertoy("));
        assert!(!is_project("// Shadertoy(\n(passes: [])"));
        assert!(is_paste(Path::new("a/b.GLSL")) && !is_paste(Path::new("b.frag")));
        assert_eq!(quoted("a\"b\\c"), "\"a\\\"b\\\\c\"");
    }

    /// The generated text is an ordinary pipeline: buffers persistent, images with mips, the Image last.
    #[test]
    fn a_project_becomes_a_pipeline_of_shadertoy_passes() {
        let text = "Shadertoy(buffers: [(name: \"A\", shader: \"a.glsl\", channels: [(buffer: \"A\"), None, \
                    (image: \"t.png\", wrap: Clamp)])], image: (shader: \"i.glsl\", channels: [(buffer: \"A\")]))";
        let (_sources, pipeline) = project(text);
        let pipeline = pipeline.unwrap_or_else(|e| panic!("{e:?}"));
        let sources = crate::diag::Sources::new();
        let file = sources.add(Path::new("generated"), pipeline.as_str());
        let doc = super::super::parse_document::<super::super::PipelineSpec>(file, Path::new("g"), &pipeline);
        let spec = doc.unwrap_or_else(|e| panic!("{e}\n{pipeline}")).value;
        assert!(spec.textures["A"].persistent && spec.textures["A"].format == super::super::Format::Rgba32Float);
        assert_eq!(spec.textures["t.png"].mips, Some(super::super::Mips::Full));
        let names: Vec<&str> = spec.passes.iter().map(|p| p.common.name.as_str()).collect();
        assert_eq!(names, ["A", "image"]);
        let a = &spec.passes[0].common;
        assert_eq!(a.reads, ["A", UNBOUND_TEXTURE, "t.png"]);
        assert_eq!(a.bind["iChannel0_sampler"], "nearest_clamp", "a buffer: Nearest, Clamp");
        assert_eq!(a.bind["iChannel2_sampler"], "linear_clamp", "an image: Mipmap, wrap as asked");
        assert_eq!(a.bind["iChannel3_texture"], UNBOUND_TEXTURE);
        assert_eq!(a.set[BUFFER_MEMBER], PassValue::Bool(true));
        assert_eq!(spec.passes[1].common.set[BUFFER_MEMBER], PassValue::Bool(false));
        assert_eq!(spec.output, "image");
    }

    #[test]
    fn an_unknown_buffer_is_located_in_the_project_with_a_suggestion() {
        let text = "Shadertoy(\n    buffers: [(name: \"A\", shader: \"a.glsl\")],\n    image: (shader: \"i.glsl\", channels: [(buffer: \"a\")]),\n)";
        let (sources, pipeline) = project(text);
        let diagnostics = pipeline.expect_err("no buffer `a`");
        let rendered = sources.render(&diagnostics);
        assert!(rendered.contains("no buffer `a` in this project"), "{rendered}");
        assert!(rendered.contains("toy.ron:3:51"), "at the name: {rendered}");
        assert!(rendered.contains("did you mean `A`?"), "{rendered}");
    }
}
