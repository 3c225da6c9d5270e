//! Pass state of the raster kinds, per colour target: each target's blend and load are its entry in `targets` over
//! the pass's `blend` and `load`. A blending target needs a format that can blend (not the 32-bit float or integer
//! ones); a loading target (`Load`) is read by the pass — so the pass cannot also sample it (there is one version to
//! load and write), unless it runs once per mip level and samples another level; a Scene pass clears to its own
//! `clear` colour, not `load: Clear(..)`; every key of `targets` is one of the pass's colour targets.

use super::pass::PassAt;
use crate::graph::compiler::Compiler;
use crate::graph::error::GraphError;
use crate::graph::plan::TextureId;
use crate::graph::resolve::Tables;
use crate::spec::{Blend, Load, Mip, SpecPath};

/// One colour target's resolved blend and load (`None`: cleared).
pub(in crate::graph) type TargetState = (Blend, Option<Load>);

impl Compiler<'_> {
    /// The blend and load of each colour target in `writes` (the pass's resolved colour targets), after checking
    /// them against its formats and the textures it lists in `reads`.
    pub(super) fn check_pass_state(&mut self, at: &PassAt, tables: &Tables, writes: &[TextureId]) -> Vec<TargetState> {
        let common = &at.spec.common;
        for name in common.targets.keys() {
            if !writes.iter().any(|t| &tables.textures[t.0].name == name) {
                self.invalid(
                    self.span(&at.base.field("targets").key_name(name)),
                    format!("pass `{}` has no colour target `{name}`", at.name()),
                    "not in `writes`",
                    Some("`targets` sets the blend and load of textures the pass lists in `writes`".into()),
                );
            }
        }
        let mut states = Vec::with_capacity(writes.len());
        for t in writes {
            let name = &tables.textures[t.0].name;
            let own = common.targets.get(name).copied().unwrap_or_default();
            let (blend, load) = (own.blend.unwrap_or(common.blend), own.load.or(common.load));
            // Where the value came from, to point at it.
            let field = |has_own: bool, field: &str| {
                if has_own { at.base.field("targets").key(name).field(field) } else { at.base.field(field) }
            };
            if at.is_scene() && matches!(load, Some(Load::Clear(_))) {
                self.invalid(
                    self.span(&field(own.load.is_some(), "load")),
                    "a Scene pass clears to its `clear` colour",
                    "here",
                    Some("write `clear: (r, g, b, a)`, or `load: Load` to keep what the targets hold".into()),
                );
            }
            if blend != Blend::Replace {
                self.check_blendable(at, tables, *t, blend, field(own.blend.is_some(), "blend"));
            }
            if load == Some(Load::Load) {
                self.check_not_sampled(at, tables, *t);
            }
            states.push((blend, load));
        }
        states
    }

    fn check_blendable(&mut self, at: &PassAt, tables: &Tables, t: TextureId, blend: Blend, path: SpecPath) {
        let texture = &tables.textures[t.0];
        if texture.format.is_blendable() {
            return;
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
            wgsl: self.span(&path),
            wgsl_label: format!("blend: {blend:?}"),
            help: Some("blend into a filterable format such as Rgba16Float, or drop `blend`".into()),
        });
    }

    /// A loaded target is written in place: the pass cannot also sample it (but a per-level pass samples another
    /// level of it).
    fn check_not_sampled(&mut self, at: &PassAt, tables: &Tables, t: TextureId) {
        let common = &at.spec.common;
        if matches!(common.mip, Mip::Down | Mip::Up) {
            return;
        }
        let name = &tables.textures[t.0].name;
        if let Some(i) = common.reads.iter().position(|r| r == name) {
            self.errors.push(GraphError::Invalid {
                message: format!("pass `{}` loads `{name}` and also samples it", at.name()),
                at: self.span(&at.base.field("reads").index(i)),
                label: "sampled here".into(),
                help: Some(
                    "a loaded target has one version, written in place: sample a copy written by an earlier pass"
                        .into(),
                ),
            });
        }
    }
}
