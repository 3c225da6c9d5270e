//! The naga front: WGSL with `#include`s is expanded, parsed, validated and reflected; naga's diagnostics are
//! mapped back to the file and line each piece came from.
//!
//! May use: `diag`, `spec` (to read files). Knows nothing of passes or GPUs.

mod locate;
pub mod nesting;
pub mod reflect;
pub mod source;
#[cfg(test)]
mod tests;

use std::path::{Path, PathBuf};

use codespan_reporting::diagnostic::{Diagnostic, Label};
pub use reflect::*;
pub use source::{ExpandedSource, IncludeError, expand};

use crate::diag::{self, FileId, Report, Sources, Span};

/// A shader that parsed and validated, with its interface.
#[derive(Clone, Debug)]
pub struct Shader {
    /// The file as named by the pipeline.
    pub path: PathBuf,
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
}

/// Errors of the naga front.
#[derive(Debug, thiserror::Error)]
pub enum ShaderError {
    /// Reading or `#include` expansion failed.
    #[error(transparent)]
    Include(#[from] IncludeError),
    /// WGSL syntax or type error.
    #[error("{message}")]
    Parse {
        /// naga's message.
        message: String,
        /// naga's labels, mapped to files.
        labels: Vec<(Span, String)>,
        /// naga's notes.
        notes: Vec<String>,
    },
    /// naga's validator rejected the module.
    #[error("{message}")]
    Validation {
        /// The error chain.
        message: String,
        /// naga's labels, mapped to files.
        labels: Vec<(Span, String)>,
        /// The causes beneath the message.
        notes: Vec<String>,
    },
}

impl ShaderError {
    /// This error as a rendered-ready diagnostic.
    pub fn to_diagnostic(&self) -> Diagnostic<FileId> {
        match self {
            ShaderError::Include(IncludeError::Read(read)) => read.to_diagnostic(),
            ShaderError::Include(error @ (IncludeError::Malformed { at } | IncludeError::Cycle { at, .. })) => {
                Diagnostic::error().with_message(error.to_string()).with_labels(vec![diag::primary(at, "here")])
            }
            ShaderError::Parse { message, labels, notes } => Diagnostic::error()
                .with_message(format!("WGSL parse error: {message}"))
                .with_labels(to_labels(labels))
                .with_notes(notes.clone()),
            ShaderError::Validation { message, labels, notes } => Diagnostic::error()
                .with_message(format!("WGSL validation error: {message}"))
                .with_labels(to_labels(labels))
                .with_notes(notes.clone()),
        }
    }

    /// Wraps into a [`Report`] over `sources`.
    pub fn into_report(self, sources: &Sources) -> Report {
        Report::single(sources, self.to_diagnostic())
    }
}

fn to_labels(labels: &[(Span, String)]) -> Vec<Label<FileId>> {
    labels
        .iter()
        .enumerate()
        .map(
            |(index, (span, message))| {
                if index == 0 { diag::primary(span, message.clone()) } else { diag::secondary(span, message.clone()) }
            },
        )
        .collect()
}

/// Stack of the thread naga parses and validates on: naga recurses once per nested expression, and the main
/// thread's 8 MiB (a test thread's 2 MiB) is not enough for long generated expressions. Only touched pages cost
/// memory.
pub const NAGA_STACK_BYTES: usize = 256 << 20;

/// Expands, parses, validates and reflects the WGSL file at `path`. `named_at` is where a pipeline named it.
///
/// naga runs on its own thread with a [`NAGA_STACK_BYTES`] stack, after a statement-complexity limit of our own
/// ([`nesting::MAX_STATEMENT_OPERATORS`]), so no input can overflow the stack; a panic inside naga becomes an
/// error. Every error has a location: naga's errors without a span point at the best place this module can find.
pub fn load_shader(sources: &Sources, path: &Path, named_at: Option<Span>) -> Result<Shader, ShaderError> {
    from_expanded(path, expand(sources, path, named_at)?)
}

/// Parses, validates and reflects an already expanded shader (the part [`crate::graph::ShaderCache`] reuses), on
/// naga's own big-stack thread after the statement-complexity limit, as [`load_shader`] says.
pub fn from_expanded(path: &Path, source: ExpandedSource) -> Result<Shader, ShaderError> {
    if let Some(found) = nesting::too_complex(&source.text, nesting::MAX_STATEMENT_OPERATORS) {
        return Err(ShaderError::Parse {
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
            .spawn_scoped(scope, || parse_and_validate(&source));
        match worker {
            Ok(handle) => handle.join().unwrap_or_else(|panic| Err(naga_panicked(&source, panic.as_ref()))),
            Err(error) => Err(ShaderError::Parse {
                message: format!("cannot start the shader compiler thread: {error}"),
                labels: vec![(Span::new(source.root, 0..0), "while compiling this shader".to_owned())],
                notes: Vec::new(),
            }),
        }
    })?;
    let (module, interface) = front;
    Ok(Shader { path: path.to_path_buf(), source, module, interface })
}

fn naga_panicked(source: &ExpandedSource, panic: &(dyn std::any::Any + Send)) -> ShaderError {
    let what = panic
        .downcast_ref::<&str>()
        .map(|s| (*s).to_owned())
        .or_else(|| panic.downcast_ref::<String>().cloned())
        .unwrap_or_else(|| "no message".to_owned());
    ShaderError::Parse {
        message: format!("naga panicked on this shader: {what}"),
        labels: vec![(Span::new(source.root, 0..0), "in this shader".to_owned())],
        notes: vec!["this is a naga bug; please report the shader".to_owned()],
    }
}

fn parse_and_validate(source: &ExpandedSource) -> Result<(naga::Module, Interface), ShaderError> {
    let module = naga::front::wgsl::parse_str(&source.text).map_err(|error| {
        let mut labels: Vec<(Span, String)> = error
            .labels()
            .map(|(span, label)| (source.map(span.to_range().unwrap_or(0..0)), label.to_owned()))
            .collect();
        let notes: Vec<String> = error.notes().map(str::to_owned).collect();
        if labels.is_empty() {
            labels.push(locate::unspanned(source, error.message(), &notes));
        }
        ShaderError::Parse { message: error.message().to_owned(), labels, notes }
    })?;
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
            labels.push(locate::unspanned_validation(source, error.as_inner()));
        }
        ShaderError::Validation { message: error.as_inner().to_string(), labels, notes }
    })?;
    let interface = reflect(&module, &info, &source.text);
    Ok((module, interface))
}

/// What shaders may use: what the device gives on every adapter the runner targets.
fn capabilities() -> naga::valid::Capabilities {
    naga::valid::Capabilities::empty()
}
