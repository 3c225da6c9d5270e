//! What the naga front reports ([`ShaderError`]): include failures, parse and validation errors with naga's labels
//! mapped to files, and shaders refused where a pass puts them; each as a diagnostic.

use codespan_reporting::diagnostic::{Diagnostic, Label};

use super::source::IncludeError;
use crate::diag::{self, FileId, Report, Sources, Span};

/// Errors of the naga front.
#[derive(Debug, thiserror::Error)]
pub enum ShaderError {
    /// Reading or `#include` expansion failed.
    #[error(transparent)]
    Include(#[from] IncludeError),
    /// A syntax or type error (WGSL or GLSL).
    #[error("{message}")]
    Parse {
        /// `WGSL` or `GLSL`.
        language: &'static str,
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
        /// `WGSL` or `GLSL`.
        language: &'static str,
        /// The error chain.
        message: String,
        /// naga's labels, mapped to files.
        labels: Vec<(Span, String)>,
        /// The causes beneath the message.
        notes: Vec<String>,
    },
    /// naga's SPIR-V backend (what `render` runs on Vulkan) failed or panicked on a module that validated.
    #[error("{message}")]
    Backend {
        /// `WGSL` or `GLSL`.
        language: &'static str,
        /// What failed, with the backend's own message.
        message: String,
        /// Where (the expression the backend names, else the shader).
        labels: Vec<(Span, String)>,
        /// Why `check` says so, and what to do.
        notes: Vec<String>,
    },
    /// A shader the runner cannot run where the pipeline puts it (a GLSL shader in a Scene pass).
    #[error("{message}")]
    Unsupported {
        /// What is refused and why.
        message: String,
        /// Where (the pipeline's `shader` field).
        at: Span,
        /// The label there.
        label: String,
        /// What to do instead.
        help: Option<String>,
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
            ShaderError::Include(error @ IncludeError::TooDeep { at, .. }) => Diagnostic::error()
                .with_message(error.to_string())
                .with_labels(vec![diag::primary(at, "one level too deep")])
                .with_notes(vec!["help: include the files from one common file instead of from each other".into()]),
            ShaderError::Include(error @ IncludeError::TooLarge { at, .. }) => Diagnostic::error()
                .with_message(error.to_string())
                .with_labels(vec![diag::primary(at, "this include passes the limit")]),
            ShaderError::Parse { language, message, labels, notes } => Diagnostic::error()
                .with_message(format!("{language} parse error: {message}"))
                .with_labels(to_labels(labels))
                .with_notes(notes.clone()),
            ShaderError::Validation { language, message, labels, notes } => Diagnostic::error()
                .with_message(format!("{language} validation error: {message}"))
                .with_labels(to_labels(labels))
                .with_notes(notes.clone()),
            ShaderError::Backend { language, message, labels, notes } => Diagnostic::error()
                .with_message(format!("{language} backend error: {message}"))
                .with_labels(to_labels(labels))
                .with_notes(notes.clone()),
            ShaderError::Unsupported { message, at, label, help } => Diagnostic::error()
                .with_message(message.clone())
                .with_labels(vec![diag::primary(at, label.clone())])
                .with_notes(help.iter().map(|h| format!("help: {h}")).collect()),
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
