//! Pass state of the raster kinds: `blend` needs targets whose format can blend (not the 32-bit float or integer
//! ones), and `load: Load` makes the pass read what its targets hold — so it cannot also sample one of them (there is
//! one version to load and write) — while a Scene pass clears to its own `clear` colour, not `load: Clear(..)`.

use super::PassAt;
use crate::graph::compile::Compiler;
use crate::graph::error::GraphError;
use crate::graph::plan::TextureId;
use crate::graph::resolve::Tables;
use crate::spec::{Blend, Load, Mip, SpecPath};

impl Compiler<'_> {
    /// Checks `blend` and `load` against the pass's colour targets `writes` and the textures it lists in `reads`;
    /// returns whether the pass loads its targets.
    pub(super) fn check_pass_state(&mut self, at: &PassAt, tables: &Tables, writes: &[TextureId]) -> bool {
        let common = &at.spec.common;
        if at.is_scene() && matches!(common.load, Some(Load::Clear(_))) {
            self.invalid(
                self.span(&at.base.field("load")),
                "a Scene pass clears to its `clear` colour",
                "here",
                Some("write `clear: (r, g, b, a)`, or `load: Load` to keep what the targets hold".into()),
            );
        }
        if common.blend != Blend::Replace {
            for t in writes {
                let texture = &tables.textures[t.0];
                if texture.format.is_blendable() {
                    continue;
                }
                self.errors.push(GraphError::Mismatch {
                    message: format!(
                        "pass `{}` blends into `{}`, whose format {:?} cannot be blended",
                        at.name(),
                        texture.name,
                        texture.format
                    ),
                    ron: self.span(&SpecPath::root().field("textures").key(&texture.name).field("format")),
                    ron_label: format!("{:?}", texture.format),
                    wgsl: self.span(&at.base.field("blend")),
                    wgsl_label: format!("blend: {:?}", common.blend),
                    help: Some("blend into a filterable format such as Rgba16Float, or drop `blend`".into()),
                });
            }
        }
        let loads = common.load == Some(Load::Load);
        // A per-level pass samples the neighbouring level of what it loads and writes.
        let per_level = matches!(common.mip, Mip::Down | Mip::Up);
        if loads
            && !per_level
            && let Some(i) = common.reads.iter().position(|r| tables.texture(r).is_some_and(|t| writes.contains(&t)))
        {
            self.invalid(
                self.span(&at.base.field("reads").index(i)),
                format!("pass `{}` loads `{}` and also samples it", at.name(), common.reads[i]),
                "sampled here",
                Some(
                    "a loaded target has one version, written in place: sample a copy written by an earlier pass"
                        .into(),
                ),
            );
        }
        loads
    }
}
