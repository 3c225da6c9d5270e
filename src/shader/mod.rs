//! The naga front: WGSL with `#include`s is expanded, parsed, validated and reflected; naga's diagnostics are
//! mapped back to the file and line each piece came from.
//!
//! May use: `diag`, `spec` (to read files). Knows nothing of passes or GPUs.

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
    /// The validated module, handed to wgpu as is (no second parse).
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

/// Expands, parses, validates and reflects the WGSL file at `path`. `named_at` is where a pipeline named it.
pub fn load_shader(sources: &Sources, path: &Path, named_at: Option<Span>) -> Result<Shader, ShaderError> {
    from_expanded(path, expand(sources, path, named_at)?)
}

/// Parses, validates and reflects an already expanded shader (the part [`crate::graph::ShaderCache`] reuses).
pub fn from_expanded(path: &Path, source: ExpandedSource) -> Result<Shader, ShaderError> {
    let module = naga::front::wgsl::parse_str(&source.text).map_err(|error| ShaderError::Parse {
        message: error.message().to_owned(),
        labels: error
            .labels()
            .map(|(span, label)| (source.map(span.to_range().unwrap_or(0..0)), label.to_owned()))
            .collect(),
        notes: error.notes().map(str::to_owned).collect(),
    })?;
    let mut validator = naga::valid::Validator::new(naga::valid::ValidationFlags::all(), capabilities());
    validator.validate(&module).map_err(|error| {
        let mut notes = Vec::new();
        let mut cause: Option<&dyn std::error::Error> = std::error::Error::source(error.as_inner());
        while let Some(next) = cause {
            notes.push(next.to_string());
            cause = next.source();
        }
        ShaderError::Validation {
            message: error.as_inner().to_string(),
            labels: error
                .spans()
                .map(|(span, label)| (source.map(span.to_range().unwrap_or(0..0)), label.clone()))
                .collect(),
            notes,
        }
    })?;
    let interface = reflect(&module, &source.text);
    Ok(Shader { path: path.to_path_buf(), source, module, interface })
}

/// What shaders may use: what wgpu's device gives on every adapter the runner targets.
fn capabilities() -> naga::valid::Capabilities {
    naga::valid::Capabilities::empty()
}
