//! Errors and warnings of the graph compiler, each pointing at the RON value (and the WGSL line) involved.

use codespan_reporting::diagnostic::Diagnostic;

use crate::diag::{self, FileId, Span};
use crate::shader::ShaderError;

/// A reason the file cannot be planned.
#[derive(Debug, thiserror::Error)]
pub enum GraphError {
    /// A name that does not exist.
    #[error("unknown {what} `{name}`")]
    Unknown {
        /// "texture", "uniform", "sampler", "pass"...
        what: &'static str,
        /// The name as written.
        name: String,
        /// Where it was written (RON or WGSL).
        at: Span,
        /// The closest existing name.
        suggestion: Option<String>,
        /// Where the name is used on the other side (e.g. the pass naming the shader).
        context: Option<(Span, String)>,
    },
    /// The pass and its shader disagree; points at both.
    #[error("{message}")]
    Mismatch {
        /// What disagrees.
        message: String,
        /// The RON side.
        ron: Span,
        /// What the RON side says.
        ron_label: String,
        /// The WGSL side.
        wgsl: Span,
        /// What the WGSL side says.
        wgsl_label: String,
        /// A hint.
        help: Option<String>,
    },
    /// Something the file asks for that cannot work.
    #[error("{message}")]
    Invalid {
        /// What is wrong.
        message: String,
        /// Where.
        at: Span,
        /// Label at the span.
        label: String,
        /// A hint.
        help: Option<String>,
    },
    /// A shader failed to load, parse or validate.
    #[error(transparent)]
    Shader(#[from] ShaderError),
}

impl GraphError {
    /// This error as a rendered-ready diagnostic.
    pub fn to_diagnostic(&self) -> Diagnostic<FileId> {
        match self {
            GraphError::Unknown { what, at, suggestion, context, .. } => {
                let mut labels = vec![diag::primary(at, format!("no {what} of this name"))];
                if let Some((span, label)) = context {
                    labels.push(diag::secondary(span, label.clone()));
                }
                let notes = match suggestion {
                    Some(s) => vec![format!("help: did you mean `{s}`?")],
                    None => Vec::new(),
                };
                Diagnostic::error().with_message(self.to_string()).with_labels(labels).with_notes(notes)
            }
            GraphError::Mismatch { ron, ron_label, wgsl, wgsl_label, help, .. } => Diagnostic::error()
                .with_message(self.to_string())
                .with_labels(vec![diag::primary(ron, ron_label.clone()), diag::secondary(wgsl, wgsl_label.clone())])
                .with_notes(help.iter().map(|h| format!("help: {h}")).collect()),
            GraphError::Invalid { at, label, help, .. } => Diagnostic::error()
                .with_message(self.to_string())
                .with_labels(vec![diag::primary(at, label.clone())])
                .with_notes(help.iter().map(|h| format!("help: {h}")).collect()),
            GraphError::Shader(error) => error.to_diagnostic(),
        }
    }
}

/// Something legal but probably unintended (unused textures, culled passes...).
#[derive(Clone, Debug)]
pub struct Warning {
    /// What.
    pub message: String,
    /// Where, when it has a place.
    pub at: Option<Span>,
}

impl Warning {
    /// This warning as a rendered-ready diagnostic.
    pub fn to_diagnostic(&self) -> Diagnostic<FileId> {
        let diagnostic = Diagnostic::warning().with_message(self.message.clone());
        match &self.at {
            Some(span) => diagnostic.with_labels(vec![diag::primary(span, "")]),
            None => diagnostic,
        }
    }
}

/// Why a texture cannot be read back after a frame ([`crate::graph::Plan::readable`]).
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
pub enum ReadError {
    /// No surviving pass uses it, so it has no GPU texture.
    #[error("texture `{texture}` is not allocated by this plan")]
    NotAllocated {
        /// Its name.
        texture: String,
    },
    /// Its memory was shared with a texture written after its last use: what it held is gone.
    #[error(
        "texture `{texture}` shares its memory with `{by}`, which a later pass writes: its content is gone after the \
         frame; name it in `CompileOptions::retained` to read it back"
    )]
    Overwritten {
        /// The texture asked for.
        texture: String,
        /// The texture that overwrote it.
        by: String,
    },
}
