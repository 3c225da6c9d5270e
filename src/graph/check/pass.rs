//! The pass a checker looks at ([`PassAt`]): its place in the file, its shader field, the errors before it. Every
//! checker of `check/` takes one; `check/mod` makes it.

use crate::diag::Span;
use crate::shader;
use crate::spec::{PassKind, PassSpec, SpecPath};

/// The pass being checked: its place in the file and its shader's.
pub(in crate::graph) struct PassAt<'p> {
    /// The pass as written.
    pub(in crate::graph) spec: &'p PassSpec,
    /// `passes[index]`.
    pub(in crate::graph) base: SpecPath,
    /// Its `shader` field.
    pub(in crate::graph) shader_at: Span,
    /// Errors recorded before this pass (some checks only run when this pass has none yet).
    pub(in crate::graph) errors_before: usize,
}

impl PassAt<'_> {
    /// The pass's name.
    pub(in crate::graph) fn name(&self) -> &str {
        &self.spec.common.name
    }

    /// Whether it draws the scene.
    pub(in crate::graph) fn is_scene(&self) -> bool {
        matches!(self.spec.kind, PassKind::Scene { .. })
    }

    /// Whether it is a compute pass.
    pub(in crate::graph) fn is_compute(&self) -> bool {
        matches!(self.spec.kind, PassKind::Compute { .. })
    }

    /// The stages it runs from its shader (a `.glsl` file's stage).
    pub(in crate::graph) fn stages(&self) -> shader::PassStages {
        match self.spec.kind {
            PassKind::Scene { .. } => shader::PassStages::VertexFragment,
            PassKind::Fullscreen => shader::PassStages::Fragment,
            PassKind::Compute { .. } => shader::PassStages::Compute,
        }
    }
}
