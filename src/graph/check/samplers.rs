//! Samplers: each sampler global of the shader binds the pipeline sampler of its name; comparison samplers are
//! refused. A filtering sampler next to a non-filterable float texture is a warning naming both (pipeline creation
//! on the GPU would fail with a vaguer message).

use super::PassAt;
use crate::graph::compile::Compiler;
use crate::graph::error::{GraphError, Warning};
use crate::graph::plan::{SamplerBindingPlan, SamplerId, TextureId};
use crate::graph::resolve::Tables;
use crate::shader::{Shader, TextureBinding, TextureKind};
use crate::spec::Filter;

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
            match tables.samplers.iter().position(|(n, _)| n == &binding.name) {
                Some(s) => plans.push(SamplerBindingPlan {
                    slot: binding.slot,
                    sampler: SamplerId(s),
                    filtering: tables.samplers[s].1.filter == Filter::Linear,
                }),
                None => {
                    let names = tables.samplers.iter().map(|(n, _)| n.as_str());
                    self.unknown("sampler", &binding.name, wgsl, names, None);
                }
            }
        }
        if plans.iter().any(|s| s.filtering) {
            self.warn_unfilterable(at, tables, shader, bound);
        }
        plans
    }

    fn warn_unfilterable(
        &mut self,
        at: &PassAt,
        tables: &Tables,
        shader: &Shader,
        bound: &[(TextureBinding, TextureId)],
    ) {
        for (binding, t) in bound {
            let format = tables.textures[t.0].format;
            if binding.kind == TextureKind::Float && !format.is_filterable() {
                self.warnings.push(Warning {
                    message: format!(
                        "pass `{}` has a filtering sampler and reads `{}` ({format:?}, not filterable): sample it with textureLoad or a nearest sampler",
                        at.name(),
                        tables.textures[t.0].name
                    ),
                    at: Some(shader.span(binding.span.clone())),
                });
            }
        }
    }
}
