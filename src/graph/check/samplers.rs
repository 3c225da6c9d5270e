//! Samplers: each sampler global of the shader binds the pipeline sampler of its name (or the one `bind` names);
//! comparison samplers are
//! refused. A filtering sampler that the shader samples a non-filterable float texture with (`R32Float` and
//! friends; naga's sampling pairs) is an error naming the texture's format in the file and the texture and sampler
//! in the shader: the device would refuse the pipeline with a vaguer message and no file.

use super::pass::PassAt;
use crate::graph::compiler::Compiler;
use crate::graph::error::GraphError;
use crate::graph::plan::{SamplerBindingPlan, SamplerId, TextureId};
use crate::graph::resolve::Tables;
use crate::shader::{Shader, TextureBinding, TextureKind};
use crate::spec::{Filter, SpecPath};

impl Compiler<'_> {
    /// The sampler bindings of the shader.
    pub(super) fn check_samplers(
        &mut self,
        at: &PassAt,
        tables: &Tables,
        shader: &Shader,
        bound: &[(TextureBinding, TextureId)],
    ) -> Vec<SamplerBindingPlan> {
        let mut plans = Vec::new();
        for binding in &shader.interface.samplers {
            let wgsl = shader.span(binding.span.clone());
            if binding.comparison {
                self.errors.push(GraphError::Mismatch {
                    message: format!("comparison sampler `{}` is not supported", binding.name),
                    ron: at.shader_at.clone(),
                    ron_label: format!("pass `{}`", at.name()),
                    wgsl,
                    wgsl_label: "declared here".into(),
                    help: Some("use `sampler` and compare in the shader".into()),
                });
                continue;
            }
            let wanted = at.spec.common.bind.get(&binding.name).unwrap_or(&binding.name);
            match tables.samplers.iter().position(|(n, _)| n == wanted) {
                Some(s) => plans.push(SamplerBindingPlan {
                    slot: binding.slot,
                    sampler: SamplerId(s),
                    filtering: tables.samplers[s].1.filter == Filter::Linear,
                }),
                None => {
                    let names = tables.samplers.iter().map(|(n, _)| n.as_str());
                    self.unknown("sampler", wanted, wgsl, names, None);
                }
            }
        }
        self.check_filtering_pairs(at, tables, shader, bound);
        plans
    }

    /// Every (texture, sampler) pair the shader samples together: a filtering sampler needs a filterable texture.
    fn check_filtering_pairs(
        &mut self,
        at: &PassAt,
        tables: &Tables,
        shader: &Shader,
        bound: &[(TextureBinding, TextureId)],
    ) {
        for (texture_global, sampler_global) in &shader.interface.sampled_with {
            let Some((binding, t)) = bound.iter().find(|(b, _)| &b.name == texture_global) else { continue };
            let sampler_global = at.spec.common.bind.get(sampler_global).unwrap_or(sampler_global);
            let filtering = tables.samplers.iter().any(|(n, s)| n == sampler_global && s.filter == Filter::Linear);
            let texture = &tables.textures[t.0];
            let format = texture.format;
            if !filtering || binding.kind != TextureKind::Float || format.is_filterable() {
                continue;
            }
            self.errors.push(GraphError::Mismatch {
                message: format!(
                    "pass `{}` samples `{}` ({format:?}, not filterable) with the filtering sampler `{sampler_global}`",
                    at.name(),
                    texture.name
                ),
                ron: self.span(&SpecPath::root().field("textures").key(&texture.name).field("format")),
                ron_label: format!("{format:?} cannot be filtered"),
                wgsl: shader.span(binding.span.clone()),
                wgsl_label: format!("sampled with `{sampler_global}`"),
                help: Some(
                    "read it with textureLoad, sample it with a Nearest sampler (`nearest_clamp`), or declare a \
                     filterable format such as Rgba16Float"
                        .into(),
                ),
            });
        }
    }
}
