//! What a caller asks to read back from a frame: textures (`NAME`, `NAME#LEVEL`, `NAME/LAYER`, `NAME@PASS`) and storage
//! buffers (`NAME`), checked against the pipeline file before anything renders. A name that is the other kind (a
//! buffer given to `--texture`, a texture to `--buffer`), an unknown name, pass or level is an error that points at
//! the word on the command line, not at the file.
//!
//! May use: `diag`, `spec`, `graph` (a compiled plan's levels and passes).

use codespan_reporting::diagnostic::Diagnostic;

use crate::diag::{self, Report, Sources, Span};
use crate::spec::PipelineSpec;

/// One texture to read: its name, mip level, layer and the pass it is taken after (`None`: the end of the frame).
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct TextureRequest {
    /// As written (`ao#2@blur`).
    pub text: String,
    /// The texture's name.
    pub name: String,
    /// The mip level (0 unless `#LEVEL`).
    pub level: u32,
    /// Whether `#LEVEL` was written.
    pub level_given: bool,
    /// The layer (array layer, cube face or 3D slice; 0 unless `/LAYER`).
    pub layer: u32,
    /// Whether `/LAYER` was written.
    pub layer_given: bool,
    /// `@PASS`.
    pub pass: Option<String>,
}

impl TextureRequest {
    /// Parses `NAME[#LEVEL][/LAYER][@PASS]` (`#` or `/` not followed by a number stays part of the name, as
    /// [`crate::graph::CompileOptions::showing`] reads it).
    pub fn parse(text: &str) -> Self {
        let (name, pass) = match text.split_once('@') {
            Some((name, pass)) => (name, Some(pass.to_owned())),
            None => (text, None),
        };
        let (name, layer) = match name.rsplit_once('/').map(|(n, l)| (n, l.parse::<u32>())) {
            Some((n, Ok(layer))) => (n, Some(layer)),
            _ => (name, None),
        };
        let (name, level) = match name.rsplit_once('#').map(|(n, l)| (n, l.parse::<u32>())) {
            Some((n, Ok(level))) => (n, Some(level)),
            _ => (name, None),
        };
        Self {
            text: text.to_owned(),
            name: name.to_owned(),
            level: level.unwrap_or(0),
            level_given: level.is_some(),
            layer: layer.unwrap_or(0),
            layer_given: layer.is_some(),
            pass,
        }
    }

    /// The file name `render --out-dir` gives it, with `extension`.
    pub fn file_name(&self, extension: &str) -> String {
        let level = if self.level_given { format!("-level{}", self.level) } else { String::new() };
        let layer = if self.layer_given { format!("-layer{}", self.layer) } else { String::new() };
        let pass = self.pass.as_ref().map(|p| format!("-after-{p}")).unwrap_or_default();
        format!("{}{level}{layer}{pass}.{extension}", self.name)
    }
}

/// The command line as a source file, so a diagnostic can point at one argument.
#[derive(Clone, Debug)]
pub struct CommandLine {
    sources: Sources,
    file: diag::FileId,
    /// Byte range of each argument in the joined text.
    ranges: Vec<std::ops::Range<usize>>,
    args: Vec<String>,
}

impl CommandLine {
    /// `args` (the program name first) joined by spaces.
    pub fn new(args: &[String]) -> Self {
        let mut text = String::new();
        let mut ranges = Vec::with_capacity(args.len());
        for arg in args {
            if !text.is_empty() {
                text.push(' ');
            }
            ranges.push(text.len()..text.len() + arg.len());
            text.push_str(arg);
        }
        let sources = Sources::new();
        let file = sources.add(std::path::Path::new("command line"), text);
        Self { sources, file, ranges, args: args.to_vec() }
    }

    /// Where `value` of option `flag` is (`--flag value` or `--flag=value`), or the whole line when it is not found.
    pub fn span(&self, flag: &str, value: &str) -> Span {
        for (i, arg) in self.args.iter().enumerate() {
            let range = &self.ranges[i];
            if arg == value && i > 0 && self.args[i - 1] == flag {
                return Span::new(self.file, range.clone());
            }
            if arg.strip_prefix(flag).and_then(|rest| rest.strip_prefix('=')) == Some(value) {
                return Span::new(self.file, range.end - value.len()..range.end);
            }
        }
        Span::new(self.file, 0..self.ranges.last().map_or(0, |r| r.end))
    }

    /// An error at `value` of `flag`, with a label and an optional help line.
    pub fn error(&self, (flag, value): (&str, &str), message: String, label: &str, help: Option<String>) -> Report {
        let span = self.span(flag, value);
        let mut diagnostic = Diagnostic::error().with_message(message).with_labels(vec![diag::primary(&span, label)]);
        if let Some(help) = help {
            diagnostic = diagnostic.with_notes(vec![format!("help: {help}")]);
        }
        Report::single(&self.sources, diagnostic)
    }
}

fn listing<'a>(names: impl Iterator<Item = &'a String>) -> String {
    let names: Vec<&str> = names.map(String::as_str).collect();
    if names.is_empty() { "none".into() } else { names.join(", ") }
}

/// Checks each `--texture` value against the file's textures (and buffers, and passes): the requests, or an error
/// at the first bad one.
pub fn textures(spec: &PipelineSpec, values: &[String], line: &CommandLine) -> Result<Vec<TextureRequest>, Report> {
    let mut requests = Vec::with_capacity(values.len());
    for value in values {
        let request = TextureRequest::parse(value);
        let at = ("--texture", value.as_str());
        if let Some(buffer) = spec.buffers.get(&request.name).filter(|_| !spec.textures.contains_key(&request.name)) {
            return Err(line.error(
                at,
                format!(
                    "`{}` is a storage buffer ({:?} × {}), not a texture",
                    request.name, buffer.element, buffer.length
                ),
                "a buffer",
                Some(format!("save it with `--buffer {} -o {}.npy` (or .json, .csv)", request.name, request.name)),
            ));
        }
        if !spec.textures.contains_key(&request.name) {
            let suggestion = diag::did_you_mean(&request.name, spec.textures.keys().map(String::as_str));
            let help = match suggestion {
                Some(name) => format!("did you mean `{name}`? the textures are: {}", listing(spec.textures.keys())),
                None => format!("the textures are: {}", listing(spec.textures.keys())),
            };
            return Err(line.error(
                at,
                format!("the pipeline has no texture `{}`", request.name),
                "unknown texture",
                Some(help),
            ));
        }
        if let Some(pass) = &request.pass
            && !spec.passes.iter().any(|p| &p.common.name == pass)
        {
            let names: Vec<String> = spec.passes.iter().map(|p| p.common.name.clone()).collect();
            let help = match diag::did_you_mean(pass, names.iter().map(String::as_str)) {
                Some(name) => format!("did you mean `{name}`? the passes are: {}", listing(names.iter())),
                None => format!("the passes are: {}", listing(names.iter())),
            };
            return Err(line.error(at, format!("the pipeline has no pass `{pass}`"), "unknown pass", Some(help)));
        }
        requests.push(request);
    }
    Ok(requests)
}

/// Checks each `--buffer` value against the file's buffers (and textures).
pub fn buffers(spec: &PipelineSpec, values: &[String], line: &CommandLine) -> Result<Vec<String>, Report> {
    for value in values {
        let at = ("--buffer", value.as_str());
        if spec.buffers.contains_key(value) {
            continue;
        }
        if let Some(texture) = spec.textures.get(value) {
            return Err(line.error(
                at,
                format!("`{value}` is a texture ({:?}), not a storage buffer", texture.format),
                "a texture",
                Some(format!("save it with `--texture {value} -o {value}.exr` (or .npy, .png)")),
            ));
        }
        let help = match diag::did_you_mean(value, spec.buffers.keys().map(String::as_str)) {
            Some(name) => format!("did you mean `{name}`? the buffers are: {}", listing(spec.buffers.keys())),
            None => format!("the buffers are: {}", listing(spec.buffers.keys())),
        };
        return Err(line.error(
            at,
            format!("the pipeline has no storage buffer `{value}`"),
            "unknown buffer",
            Some(help),
        ));
    }
    Ok(values.to_vec())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn requests_parse_level_and_pass() {
        let r = TextureRequest::parse("pyramid#3@reduce");
        assert_eq!((r.name.as_str(), r.level, r.level_given, r.pass.as_deref()), ("pyramid", 3, true, Some("reduce")));
        assert_eq!(r.file_name("exr"), "pyramid-level3-after-reduce.exr");
        let plain = TextureRequest::parse("a#b");
        assert_eq!(
            (plain.name.as_str(), plain.level_given),
            ("a#b", false),
            "`#` without a number is part of the name"
        );
        assert_eq!(TextureRequest::parse("ao").file_name("npy"), "ao.npy");
        let face = TextureRequest::parse("sky#1/4");
        assert_eq!((face.name.as_str(), face.level, face.layer, face.layer_given), ("sky", 1, 4, true));
        assert_eq!(face.file_name("exr"), "sky-level1-layer4.exr");
        assert_eq!(TextureRequest::parse("a/b").name, "a/b", "`/` without a number is part of the name");
    }

    #[test]
    fn errors_point_at_the_argument() {
        let args: Vec<String> =
            ["pipewright", "render", "p.ron", "--texture", "hist", "--buffer=img"].map(String::from).to_vec();
        let line = CommandLine::new(&args);
        // "pipewright render p.ron --texture " is 34 bytes.
        assert_eq!(line.span("--texture", "hist").range, 34..38);
        assert_eq!(line.span("--buffer", "img").range, 48..51);
        let rendered = line.error(("--texture", "hist"), "boom".into(), "here", None).render();
        assert!(rendered.contains("command line:1:35"), "{rendered}");
    }
}
