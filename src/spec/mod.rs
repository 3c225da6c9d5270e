//! Pipeline and scene files: RON schema types, loading with spans, path resolution.
//!
//! May use: `diag`. Knows nothing of shaders, graphs or GPUs.

pub mod channels;
pub mod edit;
pub mod image;
pub mod layered;
pub mod overrides;
mod raw_pass;
pub mod ron_tree;
pub mod sampler;
pub mod scene;
pub mod scene_set;
pub mod shadertoy;
mod shape;
pub mod types;
pub mod validate;

use std::path::{Path, PathBuf};

use codespan_reporting::diagnostic::Diagnostic;
pub use ron_tree::{Node, SpecPath};
pub use scene::*;
pub use types::*;

use crate::diag::{self, FileId, Report, Sources, Span};
use crate::fsio::{FileKind, TextError};

/// Errors from reading a pipeline or scene file.
#[derive(Debug, thiserror::Error)]
pub enum SpecError {
    /// The file could not be read.
    #[error("cannot read {path}: {reason}")]
    Io {
        /// The file.
        path: PathBuf,
        /// The OS error.
        reason: String,
        /// Where another file named it, if one did.
        named_at: Option<Span>,
    },
    /// The file is not valid UTF-8.
    #[error("{} is not valid UTF-8", path.display())]
    Utf8 {
        /// The file.
        path: PathBuf,
        /// The first invalid byte (in the registered text, where it is replaced by U+FFFD).
        at: Span,
    },
    /// The text is not valid RON for the schema (syntax, unknown field, wrong type).
    #[error("{message}")]
    Ron {
        /// What `ron` reported.
        message: String,
        /// Where.
        at: Span,
    },
}

impl SpecError {
    /// This error as a rendered-ready diagnostic.
    pub fn to_diagnostic(&self) -> Diagnostic<FileId> {
        match self {
            SpecError::Io { named_at, .. } => {
                let diagnostic = Diagnostic::error().with_message(self.to_string());
                match named_at {
                    Some(span) => diagnostic.with_labels(vec![diag::primary(span, "named here")]),
                    None => diagnostic,
                }
            }
            SpecError::Utf8 { at, .. } => Diagnostic::error()
                .with_message(self.to_string())
                .with_labels(vec![diag::primary(at, "the first invalid byte")])
                .with_notes(vec!["help: save the file as UTF-8".into()]),
            SpecError::Ron { message, at } => Diagnostic::error()
                .with_message(format!("invalid RON: {message}"))
                .with_labels(vec![diag::primary(at, short_ron_label(message))]),
        }
    }

    /// Wraps into a [`Report`] over `sources`.
    pub fn into_report(self, sources: &Sources) -> Report {
        Report::single(sources, self.to_diagnostic())
    }
}

fn short_ron_label(message: &str) -> String {
    if message.contains("Unexpected field") || message.contains("unknown field") {
        "unknown field".into()
    } else {
        "here".into()
    }
}

/// A RON document that was read: its typed value, its file and its span tree.
#[derive(Clone, Debug)]
pub struct Document<T> {
    /// The deserialized value.
    pub value: T,
    /// Its file in the [`Sources`] registry.
    pub file: FileId,
    /// The file's path as opened.
    pub path: PathBuf,
    /// Span tree for pointing at values after deserialization.
    pub tree: Node,
}

impl<T> Document<T> {
    /// The span of the value at `path` in this document.
    pub fn span(&self, path: &SpecPath) -> Span {
        Span::new(self.file, self.tree.locate(path))
    }

    /// The directory relative paths in this document resolve against.
    pub fn dir(&self) -> &Path {
        self.path.parent().unwrap_or(Path::new("."))
    }
}

/// Where the scene of a pipeline was written: its own file, or inline in the pipeline file.
#[derive(Clone, Debug)]
pub struct SceneSource {
    /// The scene.
    pub spec: SceneSpec,
    /// The file the scene text lives in.
    pub file: FileId,
    /// Directory the scene's relative paths (meshes) resolve against.
    pub dir: PathBuf,
    /// The span tree of that file, and the path of the scene value inside it.
    pub tree: Node,
    /// Path of the scene value in `tree` (root for a scene file, `scene` inside a pipeline file).
    pub base: SpecPath,
}

impl SceneSource {
    /// The span of a value under the scene.
    pub fn span(&self, path: &SpecPath) -> Span {
        let mut full = self.base.clone();
        full.0.extend(path.0.iter().cloned());
        Span::new(self.file, self.tree.locate(&full))
    }
}

/// A pipeline file with its scene, loaded but not yet checked against shaders.
#[derive(Clone, Debug)]
pub struct LoadedPipeline {
    /// The pipeline document.
    pub doc: Document<PipelineSpec>,
    /// The scene, when the pipeline names one.
    pub scene: Option<SceneSource>,
    /// Every file read so far.
    pub sources: Sources,
    /// The decoded image of every texture that starts with one (`init: Image(..)`), by texture name.
    pub images: std::collections::BTreeMap<String, std::sync::Arc<image::ImageTexels>>,
}

/// Reads a shader or `#include`d file and registers it (see [`read_source_as`]).
pub fn read_source(sources: &Sources, path: &Path, named_at: Option<Span>) -> Result<(FileId, String), SpecError> {
    read_source_as(sources, path, named_at, FileKind::Shader)
}

/// Reads a text file of `kind` and registers it: regular files only, at most the kind's cap, UTF-8 (text that is not
/// is registered with the bad bytes replaced, and the error points at the first of them).
pub fn read_source_as(
    sources: &Sources,
    path: &Path,
    named_at: Option<Span>,
    kind: FileKind,
) -> Result<(FileId, String), SpecError> {
    sources.note_attempt(path);
    match crate::fsio::read_text(path, kind) {
        Ok(text) => {
            let file = sources.add(path, text.as_str());
            Ok((file, text))
        }
        Err(TextError::Read(error)) => {
            let reason = error.reason();
            Err(SpecError::Io { path: path.to_path_buf(), reason, named_at })
        }
        Err(TextError::Utf8(bad)) => {
            let end = (bad.offset + '\u{fffd}'.len_utf8()).min(bad.lossy.len());
            let file = sources.add(path, bad.lossy);
            Err(SpecError::Utf8 { path: path.to_path_buf(), at: Span::new(file, bad.offset..end) })
        }
    }
}

fn ron_options() -> ron::Options {
    // `depth: "d"` reads as well as `depth: Some("d")`.
    ron::Options::default().with_default_extension(ron::extensions::Extensions::IMPLICIT_SOME)
}

/// The mesh forms a scene object may have, for the message serde gives a mesh that matches none of them.
pub const MESH_FORMS: &str = "`Obj(path: \"FILE.obj\")`, `Plane(size: (X, Z))`, `Cuboid(size: (X, Y, Z))`, \
`Sphere(radius: R, segments: N, rings: N)`, `Torus(major_radius: R, minor_radius: R, segments: N, sides: N)`, \
`Stairs(steps: N, size: (X, Y, Z))` or `ConcaveCorner(size: S)`, counts whole numbers";

/// serde's message, with what to write where serde names only a type (an untagged enum matches no variant).
fn explain_ron_message(message: String) -> String {
    if message.contains("untagged enum MeshSpec") {
        return format!(
            "this is not a mesh: a mesh is one of {MESH_FORMS} (a field's value of the wrong type, e.g. \
            `segments: oops`, fails every form)"
        );
    }
    message
}

/// Parses the RON text of a registered file into `T`, with spans.
pub fn parse_document<T: serde::de::DeserializeOwned>(
    file: FileId,
    path: &Path,
    text: &str,
) -> Result<Document<T>, SpecError> {
    let value: T = ron_options().from_str(text).map_err(|error| {
        let start = diag::offset_of(text, error.span.start.line, error.span.start.col);
        let mut end = diag::offset_of(text, error.span.end.line, error.span.end.col);
        if end <= start {
            end = (start + 1).min(text.len());
        }
        SpecError::Ron { message: explain_ron_message(error.code.to_string()), at: Span::new(file, start..end) }
    })?;
    // `ron` accepted the text, so the span parser does too; an empty tree only costs precise locations.
    let tree = Node::parse(text).unwrap_or_else(Node::empty);
    Ok(Document { value, file, path: path.to_path_buf(), tree })
}

/// A pipeline file's parse error as a report; a scene file's own fields (`camera`, `objects`) where a pipeline's
/// belong get a note saying what the file looks like and how to check it.
fn pipeline_parse_report(error: SpecError, sources: &Sources, path: &Path) -> Report {
    let scene_field = matches!(&error, SpecError::Ron { message, .. }
        if message.contains("field named `camera`") || message.contains("field named `objects`"));
    let mut report = error.into_report(sources);
    if scene_field && let Some(first) = report.diagnostics.first_mut() {
        first.notes.push(
            "this looks like a scene file (`camera`, `objects`), not a pipeline file: `check` and `render` take a \
             pipeline"
                .to_owned(),
        );
        let name = path.file_name().map_or_else(|| path.display().to_string(), |n| n.to_string_lossy().into_owned());
        first.notes.push(format!(
            "help: check a pipeline that names it (`scene: File(\"{name}\")`), or render a pipeline with it: \
             `pipewright render PIPELINE.ron --scene {name}`"
        ));
    }
    report
}

/// Loads a pipeline file and its scene file (if any). Shaders are loaded by the graph compiler.
pub fn load_pipeline(path: &Path) -> Result<LoadedPipeline, Report> {
    let sources = Sources::new();
    load_pipeline_into(&sources, path)
}

/// [`load_pipeline`] into an existing registry.
/// A Shadertoy paste (`.glsl`) or project (`Shadertoy(...)`) is read as the pipeline it stands for
/// ([`shadertoy`]).
pub fn load_pipeline_into(sources: &Sources, path: &Path) -> Result<LoadedPipeline, Report> {
    let (file, text, path) = pipeline_text(sources, path)?;
    let path = path.as_path();
    let mut doc: Document<PipelineSpec> =
        parse_document(file, path, &text).map_err(|e| pipeline_parse_report(e, sources, path))?;
    add_unbound_channel(&mut doc.value);
    let scene = match &doc.value.scene {
        None => None,
        Some(SceneRef::Inline(spec)) => Some(SceneSource {
            spec: spec.clone(),
            file: doc.file,
            dir: doc.dir().to_path_buf(),
            tree: doc.tree.clone(),
            base: SpecPath::root().field("scene"),
        }),
        Some(SceneRef::File(relative)) => {
            let named_at = doc.span(&SpecPath::root().field("scene"));
            Some(load_scene_file(sources, &resolve(doc.dir(), relative), Some(named_at))?)
        }
    };
    let mut invalid = validate::pipeline_values(&doc);
    if let Some(scene) = scene.as_ref().filter(|_| matches!(doc.value.scene, Some(SceneRef::Inline(_)))) {
        invalid.extend(validate::scene_values(scene));
    }
    if !invalid.is_empty() {
        return Err(Report { diagnostics: invalid, sources: sources.clone() });
    }
    let images =
        image::load_images(&doc, sources).map_err(|diagnostics| Report { diagnostics, sources: sources.clone() })?;
    Ok(LoadedPipeline { doc, scene, sources: sources.clone(), images })
}

/// The pipeline text at `path`, its file and the path it is registered under: the file itself, or the pipeline a
/// Shadertoy paste or project stands for (registered beside it).
fn pipeline_text(sources: &Sources, path: &Path) -> Result<(FileId, String, PathBuf), Report> {
    if shadertoy::is_paste(path) {
        // Read here too, so a missing file is an error at the command line's path, not at the generated pass.
        read_source(sources, path, None).map_err(|e| e.into_report(sources))?;
        let text = shadertoy::paste_pipeline(path);
        let generated = shadertoy::generated_path(path);
        return Ok((sources.add(&generated, text.as_str()), text, generated));
    }
    let (file, text) = read_source_as(sources, path, None, FileKind::Pipeline).map_err(|e| e.into_report(sources))?;
    if !shadertoy::is_project(&text) {
        return Ok((file, text, path.to_path_buf()));
    }
    let project: Document<shadertoy::ProjectSpec> =
        parse_document(file, path, &text).map_err(|e| e.into_report(sources))?;
    let text = shadertoy::project_pipeline(&project)
        .map_err(|diagnostics| Report { diagnostics, sources: sources.clone() })?;
    let generated = shadertoy::generated_path(path);
    Ok((sources.add(&generated, text.as_str()), text, generated))
}

/// The 1×1 zero texture an empty Shadertoy channel reads, when a pass names it and the file does not.
fn add_unbound_channel(spec: &mut PipelineSpec) {
    let named = spec.passes.iter().any(|p| p.common.reads.iter().any(|r| r == shadertoy::UNBOUND_TEXTURE));
    if named && !spec.textures.contains_key(shadertoy::UNBOUND_TEXTURE) {
        let texture = TextureSpec {
            format: Format::Rgba8Unorm,
            size: Some(SizeSpec::Absolute(1, 1)),
            init: Some(TextureInit::Constant([0.0; 4])),
            persistent: false,
            mips: None,
            dimension: Dimension::default(),
        };
        spec.textures.insert(shadertoy::UNBOUND_TEXTURE.to_owned(), texture);
    }
}

/// Reads and parses a scene file; `named_at` is where a pipeline file names it (for a missing-file error).
pub fn load_scene_file(sources: &Sources, path: &Path, named_at: Option<Span>) -> Result<SceneSource, Report> {
    let (scene_file, scene_text) =
        read_source_as(sources, path, named_at, FileKind::Scene).map_err(|e| e.into_report(sources))?;
    let scene_doc: Document<SceneSpec> =
        parse_document(scene_file, path, &scene_text).map_err(|e| e.into_report(sources))?;
    let scene = SceneSource {
        dir: scene_doc.dir().to_path_buf(),
        spec: scene_doc.value,
        file: scene_doc.file,
        tree: scene_doc.tree,
        base: SpecPath::root(),
    };
    let invalid = validate::scene_values(&scene);
    if !invalid.is_empty() {
        return Err(Report { diagnostics: invalid, sources: sources.clone() });
    }
    Ok(scene)
}

/// Joins `relative` onto `dir` and removes `.` and `..` steps lexically, so messages show
/// `shaders/ssao.wgsl` rather than `pipelines/../shaders/ssao.wgsl`. Absolute paths are kept as given.
pub fn resolve(dir: &Path, relative: &str) -> PathBuf {
    use std::path::Component;
    let joined = dir.join(relative);
    let mut out = PathBuf::new();
    for component in joined.components() {
        match component {
            Component::CurDir => {}
            Component::ParentDir => {
                // Only a normal component can be undone; a leading `..` has to stay.
                if matches!(out.components().next_back(), Some(Component::Normal(_))) {
                    out.pop();
                } else {
                    out.push("..");
                }
            }
            other => out.push(other.as_os_str()),
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The fields this round added, written as the docs write them, read back into exactly the values they name.
    #[test]
    fn the_new_fields_read_into_the_values_they_name() {
        let text = r#"(
    textures: {
        "chain": (format: Rgba16Float, size: Relative(0.5), mips: Full),
        "few": (format: Rg32Float, mips: Levels(3)),
    },
    buffers: { "hist": (element: U32, length: 16), "sums": (element: Vec4, length: 2, persistent: true) },
    passes: [
        Fullscreen(name: "down", shader: "d.wgsl", reads: ["chain"], writes: ["chain"], mip: Down),
        Fullscreen(name: "one", shader: "o.wgsl", writes: ["few"], mip: At(2)),
        Fullscreen(name: "acc", shader: "a.wgsl", writes: ["chain", "few"], blend: Additive, load: Load,
                   targets: {"few": (blend: Replace, load: Clear((0.0, 0.0, 0.0, 1.0)))}),
        Compute(name: "count", shader: "c.wgsl", writes: ["hist"], mip: Up, dispatch: Groups(1, 1, 1)),
    ],
    output: "chain",
)"#;
        let sources = diag::Sources::default();
        let file = sources.add(Path::new("p.ron"), text);
        let doc = parse_document::<PipelineSpec>(file, Path::new("p.ron"), text).unwrap_or_else(|e| panic!("{e:?}"));
        let spec = doc.value;
        assert_eq!(spec.textures["chain"].mips, Some(Mips::Full));
        assert_eq!(spec.textures["few"].mips, Some(Mips::Levels(3)));
        assert_eq!(spec.buffers["hist"], BufferSpec { element: Element::U32, length: 16, persistent: false });
        assert_eq!(spec.buffers["sums"], BufferSpec { element: Element::Vec4, length: 2, persistent: true });
        let mips: Vec<Mip> = spec.passes.iter().map(|p| p.common.mip).collect();
        assert_eq!(mips, [Mip::Down, Mip::At(2), Mip::Base, Mip::Up]);
        let acc = &spec.passes[2].common;
        assert_eq!((acc.blend, acc.load), (Blend::Additive, Some(Load::Load)));
        let few = TargetState { blend: Some(Blend::Replace), load: Some(Load::Clear([0.0, 0.0, 0.0, 1.0])) };
        assert_eq!(acc.targets.get("few"), Some(&few));
        assert_eq!(acc.targets.len(), 1);
    }

    #[test]
    fn resolve_removes_dot_steps() {
        assert_eq!(resolve(Path::new("pipelines"), "../shaders/a.wgsl"), PathBuf::from("shaders/a.wgsl"));
        assert_eq!(resolve(Path::new("."), "../x.ron"), PathBuf::from("../x.ron"));
        assert_eq!(resolve(Path::new("/a/b"), "./c/../d"), PathBuf::from("/a/b/d"));
    }
}
