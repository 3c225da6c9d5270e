//! The naga front: WGSL or GLSL with `#include`s is expanded, parsed (WGSL by naga's WGSL front end, GLSL by its
//! GLSL front end with the stage the extension or the pass names: `language`, `glsl`), validated and reflected;
//! naga's diagnostics are mapped back to the file and line each piece came from. A Shadertoy paste (`mainImage`,
//! no `main`) is read inside a generated wrapper (`shadertoy`).
//!
//! May use: `diag`, `spec` (to read files). Knows nothing of passes or GPUs.

mod backend;
pub mod dimension;
mod error;
mod glsl;
#[cfg(test)]
mod glsl_tests;
pub mod language;
mod locate;
pub mod memory;
pub mod nesting;
pub mod reflect;
pub mod shadertoy;
pub mod source;
#[cfg(test)]
mod tests;
pub mod usage;

use std::path::{Path, PathBuf};

pub use dimension::ViewDimension;
pub use error::ShaderError;
pub use language::{Language, PassStages};
pub use reflect::*;
pub use source::{ExpandedSource, IncludeError, expand};

use crate::diag::{Sources, Span};

/// A shader that parsed and validated, with its interface.
#[derive(Clone, Debug)]
pub struct Shader {
    /// The file as named by the pipeline.
    pub path: PathBuf,
    /// The front end that read it (WGSL, or GLSL of one stage).
    pub language: Language,
    /// Expanded text and source map.
    pub source: ExpandedSource,
    /// The validated module, handed to the GPU layer as is (no second parse).
    pub module: naga::Module,
    /// What it declares.
    pub interface: Interface,
}

impl Shader {
    /// A file span for a byte range of the expanded text.
    pub fn span(&self, range: std::ops::Range<usize>) -> Span {
        self.source.map(range)
    }

    /// The file span of the `@location(location)` attribute that declares input or output `name` of `entry` (the
    /// entry point's `fn` when it cannot be found).
    pub fn location_span(&self, entry: &EntryPoint, location: u32, name: &str) -> Span {
        let range = locate::location_attribute(&self.source.text, location, name).unwrap_or(entry.span.clone());
        self.source.map(range)
    }
}

/// Stack of the thread naga parses and validates on: naga recurses once per nested expression, and the main
/// thread's 8 MiB (a test thread's 2 MiB) is not enough for long generated expressions. Only touched pages cost
/// memory.
pub const NAGA_STACK_BYTES: usize = 256 << 20;

/// Expands, parses, validates and reflects the shader at `path` as a Fullscreen pass would run it (a `.glsl` file
/// as a fragment shader); see [`load_shader_for`]. `named_at` is where a pipeline named it.
pub fn load_shader(sources: &Sources, path: &Path, named_at: Option<Span>) -> Result<Shader, ShaderError> {
    load_shader_for(sources, path, named_at, PassStages::Fragment)
}

/// Expands, parses, validates and reflects the shader at `path` for a pass that runs `stages`: WGSL, or GLSL by
/// its extension (`.frag`, `.comp`, `.vert`; `.glsl` takes the stage from `stages`). `named_at` is where a
/// pipeline named it.
///
/// naga runs on its own thread with a [`NAGA_STACK_BYTES`] stack, after a statement-complexity limit of our own
/// ([`nesting::MAX_STATEMENT_OPERATORS`]), so no input can overflow the stack; a panic inside naga becomes an
/// error. Every error has a location: naga's errors without a span point at the best place this module can find.
pub fn load_shader_for(
    sources: &Sources,
    path: &Path,
    named_at: Option<Span>,
    stages: PassStages,
) -> Result<Shader, ShaderError> {
    let source = expand(sources, path, named_at.clone())?;
    let language = language::language(path, stages, named_at.as_ref(), &Span::new(source.root, 0..0))?;
    from_expanded(path, wrap_shadertoy(sources, path, source, language), language)
}

/// A GLSL fragment shader that is a Shadertoy paste ([`shadertoy::is_raw`]) inside its wrapper; any other as it is.
pub fn wrap_shadertoy(sources: &Sources, path: &Path, source: ExpandedSource, language: Language) -> ExpandedSource {
    match language == Language::Glsl(naga::ShaderStage::Fragment) && shadertoy::is_raw(&source.text) {
        true => shadertoy::wrap(sources, path, source),
        false => source,
    }
}

/// Parses (in `language`), validates and reflects an already expanded shader (the part
/// [`crate::graph::ShaderCache`] reuses), on naga's own big-stack thread after the statement-complexity limit, as
/// [`load_shader_for`] says.
pub fn from_expanded(path: &Path, source: ExpandedSource, language: Language) -> Result<Shader, ShaderError> {
    if let Some(found) = nesting::too_complex(&source.text, nesting::MAX_STATEMENT_OPERATORS) {
        return Err(ShaderError::Parse {
            language: language.name(),
            message: format!(
                "statement too complex: more than {} operators (naga would overflow its stack)",
                nesting::MAX_STATEMENT_OPERATORS
            ),
            labels: vec![(source.map(found.range), "this statement".to_owned())],
            notes: vec!["help: split the expression into several `let`s".to_owned()],
        });
    }
    let front = std::thread::scope(|scope| {
        let worker = std::thread::Builder::new()
            .name("naga".into())
            .stack_size(NAGA_STACK_BYTES)
            .spawn_scoped(scope, || crate::process::catch_panic(|| parse_and_validate(&source, language)));
        match worker {
            Ok(handle) => match handle.join() {
                Ok(Ok(front)) => front,
                Ok(Err(panic)) => Err(naga_panicked(&source, language, panic)),
                Err(panic) => Err(naga_panicked(&source, language, crate::process::panic_message(panic.as_ref()))),
            },
            Err(error) => Err(ShaderError::Parse {
                language: language.name(),
                message: format!("cannot start the shader compiler thread: {error}"),
                labels: vec![(Span::new(source.root, 0..0), "while compiling this shader".to_owned())],
                notes: Vec::new(),
            }),
        }
    })?;
    let (module, interface) = front;
    Ok(Shader { path: path.to_path_buf(), language, source, module, interface })
}

fn naga_panicked(source: &ExpandedSource, language: Language, what: String) -> ShaderError {
    ShaderError::Parse {
        language: language.name(),
        message: format!("naga panicked on this shader: {what}"),
        labels: vec![(Span::new(source.root, 0..0), "in this shader".to_owned())],
        notes: vec!["this is a naga bug; please report the shader".to_owned()],
    }
}

fn parse_and_validate(source: &ExpandedSource, language: Language) -> Result<(naga::Module, Interface), ShaderError> {
    let module = match language {
        Language::Wgsl => parse_wgsl(source)?,
        Language::Glsl(stage) => glsl::parse(source, stage)?,
    };
    let mut validator = naga::valid::Validator::new(naga::valid::ValidationFlags::all(), capabilities());
    let info = validator.validate(&module).map_err(|error| {
        let mut notes = Vec::new();
        let mut cause: Option<&dyn std::error::Error> = std::error::Error::source(error.as_inner());
        while let Some(next) = cause {
            notes.push(next.to_string());
            cause = next.source();
        }
        let mut labels: Vec<(Span, String)> =
            error.spans().map(|(span, label)| (source.map(span.to_range().unwrap_or(0..0)), label.clone())).collect();
        if labels.is_empty() {
            labels.push(locate::unspanned_validation(source, language, error.as_inner()));
        }
        if language != Language::Wgsl {
            let ranges: Vec<_> = error.spans().filter_map(|(span, _)| span.to_range()).collect();
            glsl::add_rewrite_hints(source, &ranges, &mut labels, &mut notes);
        }
        ShaderError::Validation { language: language.name(), message: error.as_inner().to_string(), labels, notes }
    })?;
    memory::check_invocation_memory(source, &module)?;
    backend::check_spirv(source, language, &module, &info)?;
    let interface = reflect(&module, &info, &source.text, language);
    Ok((module, interface))
}

fn parse_wgsl(source: &ExpandedSource) -> Result<naga::Module, ShaderError> {
    naga::front::wgsl::parse_str(&source.text).map_err(|error| {
        let mut labels: Vec<(Span, String)> = error
            .labels()
            .map(|(span, label)| (source.map(span.to_range().unwrap_or(0..0)), label.to_owned()))
            .collect();
        let notes: Vec<String> = error.notes().map(str::to_owned).collect();
        if labels.is_empty() {
            labels.push(locate::unspanned(source, error.message(), &notes));
        }
        ShaderError::Parse { language: "WGSL", message: error.message().to_owned(), labels, notes }
    })
}

/// What shaders may use: what the device gives on every adapter the runner targets.
fn capabilities() -> naga::valid::Capabilities {
    naga::valid::Capabilities::empty()
}
