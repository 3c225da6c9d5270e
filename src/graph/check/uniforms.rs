//! Uniform-struct members: each binds a built-in the runner fills (per-object ones only in scene passes) or the
//! pipeline uniform of the same name, with the same type; the offsets are naga's.

use super::PassAt;
use crate::graph::builtins::Builtin;
use crate::graph::compile::{Compiler, uniform_type};
use crate::graph::error::GraphError;
use crate::graph::plan::{FieldSource, UniformBlockPlan, UniformField, UniformId};
use crate::graph::resolve::Tables;
use crate::shader::{Shader, UniformBlock, UniformMember};
use crate::spec::SpecPath;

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
        (blocks, used)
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
        let mut per_object = false;
        for member in &block.members {
            let source = match Builtin::from_name(&member.name) {
                Some(builtin) => self.builtin_member(at, shader, member, builtin).map(FieldSource::Builtin),
                None => self.uniform_member(tables, shader, member).map(FieldSource::Uniform),
            };
            let Some(source) = source else { continue };
            match source {
                FieldSource::Builtin(builtin) => per_object |= builtin.per_object(),
                FieldSource::Uniform(u) => used.push(u),
            }
            fields.push(UniformField { offset: member.offset, source });
        }
        UniformBlockPlan {
            name: block.name.clone(),
            slot: block.slot,
            size: block.size,
            fields,
            per_object: per_object && at.is_scene(),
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
