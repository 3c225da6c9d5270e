//! Uniform-struct members: each binds a built-in the runner fills (per-object ones only in scene passes), the pass's
//! own value (`set`, which must name a non-built-in member), or the pipeline uniform of the same name, with the same
//! type; the offsets are naga's.

use super::pass::PassAt;
use crate::graph::builtins::Builtin;
use crate::graph::compiler::{Compiler, uniform_type};
use crate::graph::error::GraphError;
use crate::graph::plan::{FieldSource, UniformBlockPlan, UniformField, UniformId};
use crate::graph::resolve::Tables;
use crate::shader::{Shader, UniformBlock, UniformMember};
use crate::spec::{SpecPath, UniformSpec};

impl Compiler<'_> {
    /// The uniform buffers of the shader, and the pipeline uniforms they read.
    pub(super) fn check_uniforms(
        &mut self,
        at: &PassAt,
        tables: &Tables,
        shader: &Shader,
    ) -> (Vec<UniformBlockPlan>, Vec<UniformId>) {
        let mut blocks = Vec::new();
        let mut used = Vec::new();
        for block in &shader.interface.uniforms {
            blocks.push(self.check_block(at, tables, shader, block, &mut used));
        }
        self.check_set_names(at, shader);
        (blocks, used)
    }

    /// Every `set` entry names a member of the shader's uniform structs that is not a built-in.
    fn check_set_names(&mut self, at: &PassAt, shader: &Shader) {
        let members = || shader.interface.uniforms.iter().flat_map(|b| &b.members);
        for name in at.spec.common.set.keys() {
            let span = self.span(&at.base.field("set").key_name(name));
            if let Some(builtin) = Builtin::from_name(name) {
                self.invalid(
                    span,
                    format!("pass `{}` sets `{name}`, a built-in the runner fills", at.name()),
                    "a built-in",
                    Some(format!("`{}` is filled every frame; rename the shader's member", builtin.name())),
                );
            } else if !members().any(|m| &m.name == name) {
                let context = Some((at.shader_at.clone(), format!("pass `{}` uses this shader", at.name())));
                let candidates = members().map(|m| m.name.as_str()).filter(|n| Builtin::from_name(n).is_none());
                self.unknown("uniform member", name, span, candidates, context);
            }
        }
    }

    /// The pass's own value of `member`, when `set` gives one, with its type checked against the member's.
    fn set_member(&mut self, at: &PassAt, shader: &Shader, member: &UniformMember) -> Option<Option<UniformSpec>> {
        let value = at.spec.common.set.get(&member.name)?.to_uniform();
        let declared = uniform_type(&value);
        if declared == member.ty {
            return Some(Some(value));
        }
        self.errors.push(GraphError::Mismatch {
            message: format!(
                "pass `{}` sets `{}` to a {}, but the shader declares it {}",
                at.name(),
                member.name,
                declared.wgsl(),
                member.ty.wgsl()
            ),
            ron: self.span(&at.base.field("set").key(&member.name)),
            ron_label: format!("a {} here", declared.wgsl()),
            wgsl: shader.span(member.span.clone()),
            wgsl_label: format!("a {} here", member.ty.wgsl()),
            help: None,
        });
        Some(None)
    }

    fn check_block(
        &mut self,
        at: &PassAt,
        tables: &Tables,
        shader: &Shader,
        block: &UniformBlock,
        used: &mut Vec<UniformId>,
    ) -> UniformBlockPlan {
        let mut fields = Vec::new();
        let mut set = Vec::new();
        let mut per_object = false;
        for member in &block.members {
            if Builtin::from_name(&member.name).is_none()
                && let Some(value) = self.set_member(at, shader, member)
            {
                if let Some(value) = value {
                    fields.push(UniformField { offset: member.offset, source: FieldSource::Set(set.len()) });
                    set.push(value);
                }
                continue;
            }
            let source = match Builtin::from_name(&member.name) {
                Some(builtin) => self.builtin_member(at, shader, member, builtin).map(FieldSource::Builtin),
                None => self.uniform_member(tables, shader, member).map(FieldSource::Uniform),
            };
            let Some(source) = source else { continue };
            match source {
                FieldSource::Builtin(builtin) => per_object |= builtin.per_object(),
                FieldSource::Uniform(u) => used.push(u),
                FieldSource::Set(_) => {}
            }
            fields.push(UniformField { offset: member.offset, source });
        }
        UniformBlockPlan {
            name: block.name.clone(),
            slot: block.slot,
            size: block.size,
            fields,
            per_object: per_object && at.is_scene(),
            set,
        }
    }

    fn builtin_member(
        &mut self,
        at: &PassAt,
        shader: &Shader,
        member: &UniformMember,
        builtin: Builtin,
    ) -> Option<Builtin> {
        let wgsl = shader.span(member.span.clone());
        if builtin.per_object() && !at.is_scene() {
            self.errors.push(GraphError::Mismatch {
                message: format!("`{}` is a per-object built-in, only scene passes have it", member.name),
                ron: at.shader_at.clone(),
                ron_label: format!("`{}` is a {} pass", at.name(), at.spec.kind_name().to_lowercase()),
                wgsl,
                wgsl_label: "declared here".into(),
                help: None,
            });
            return None;
        }
        if builtin.ty() != member.ty {
            self.errors.push(GraphError::Mismatch {
                message: format!(
                    "built-in `{}` is a {}, the shader declares {}",
                    member.name,
                    builtin.ty().wgsl(),
                    member.ty.wgsl()
                ),
                ron: at.shader_at.clone(),
                ron_label: format!("pass `{}`", at.name()),
                wgsl,
                wgsl_label: format!("declare it `{}: {}`", member.name, builtin.ty().wgsl()),
                help: None,
            });
            return None;
        }
        Some(builtin)
    }

    fn uniform_member(&mut self, tables: &Tables, shader: &Shader, member: &UniformMember) -> Option<UniformId> {
        let wgsl = shader.span(member.span.clone());
        let uniforms = &tables.uniforms;
        let Some(u) = uniforms.iter().position(|u| u.name == member.name) else {
            let candidates = uniforms.iter().map(|u| u.name.as_str()).chain(Builtin::ALL.iter().map(|b| b.name()));
            let context = Some((self.span(&SpecPath::root().field("uniforms")), "declare it in `uniforms`".into()));
            self.unknown("uniform", &member.name, wgsl, candidates, context);
            return None;
        };
        let declared = uniform_type(&uniforms[u].spec);
        if declared != member.ty {
            self.errors.push(GraphError::Mismatch {
                message: format!(
                    "uniform `{}` is declared {} in the pipeline but {} in the shader",
                    member.name,
                    declared.wgsl(),
                    member.ty.wgsl()
                ),
                ron: self.span(&SpecPath::root().field("uniforms").key(&member.name)),
                ron_label: format!("a {} here", declared.wgsl()),
                wgsl,
                wgsl_label: format!("a {} here", member.ty.wgsl()),
                help: None,
            });
            return None;
        }
        Some(UniformId(u))
    }
}
