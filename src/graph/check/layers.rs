//! A pass's `layer` against what it writes (the rule is `graph::dimension::pass_layers`): the layer each iteration
//! writes, or an error at the pass's `layer` (or at the layered texture a pass without `layer` writes).

use super::pass::PassAt;
use crate::graph::compiler::Compiler;
use crate::graph::dimension::{Writer, pass_layers};
use crate::graph::plan::TextureId;
use crate::graph::resolve::Tables;
use crate::spec::SpecPath;

impl Compiler<'_> {
    /// The layer each iteration writes (`[0]` for a pass without `layer`); `None` with an error.
    pub(super) fn check_layers(
        &mut self,
        at: &PassAt,
        tables: &Tables,
        written: &[TextureId],
        listed: &[TextureId],
    ) -> Option<Vec<u32>> {
        let common = &at.spec.common;
        let writer = Writer {
            pass: at.name(),
            layer: common.layer,
            written: written
                .iter()
                .map(|t| (tables.textures[t.0].name.as_str(), tables.textures[t.0].dimension))
                .collect(),
            reads_written: listed.iter().any(|t| written.contains(t)),
            raster: !at.is_compute(),
            repeat: common.repeat,
            mip: common.mip,
        };
        match pass_layers(&writer) {
            Ok(layers) => Some(layers),
            Err(problem) => {
                let (span, label, help) = match &problem.texture {
                    Some(name) => (
                        self.span(&SpecPath::root().field("textures").key(name).field("dimension")),
                        "this texture",
                        Some("give the pass `layer: At(n)` (one layer) or `layer: Each` (once per layer)".into()),
                    ),
                    None => (self.span(&at.base.field("layer")), "here", None),
                };
                self.invalid(span, problem.message, label, help);
                None
            }
        }
    }
}
