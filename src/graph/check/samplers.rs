//! Samplers: each sampler global of the shader binds the pipeline sampler of its name (or the one `bind` names); a `sampler_comparison`
//! binds only a sampler with a `compare` function and a `sampler` only one without (both sides located). A filtering sampler that the shader samples a non-filterable float texture with (`R32Float` and
//! friends; naga's sampling pairs) is an error naming the texture's format in the file and the texture and sampler
//! in the shader: the device would refuse the pipeline with a vaguer message and no file.

use super::pass::PassAt;
use crate::graph::compiler::Compiler;
use crate::graph::error::GraphError;
use crate::graph::plan::{SamplerBindingPlan, SamplerId, TextureId};
use crate::graph::resolve::Tables;
use crate::shader::{SamplerBinding, Shader, TextureBinding, TextureKind};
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
            let wanted = at.spec.common.bind.get(&binding.name).unwrap_or(&binding.name);
            match tables.samplers.iter().position(|(n, _)| n == wanted) {
                Some(s) => {
                    let spec = tables.samplers[s].1;
                    if binding.comparison != spec.compare.is_some() {
                        self.comparison_mismatch(at, shader, binding, spec.compare.is_some());
                        continue;
                    }
                    plans.push(SamplerBindingPlan {
                        slot: binding.slot,
                        sampler: SamplerId(s),
                        filtering: spec.filter == Filter::Linear,
                        comparison: binding.comparison,
                    });
                }
                None => {
                    let names = tables.samplers.iter().map(|(n, _)| n.as_str());
                    self.unknown("sampler", wanted, wgsl, names, None);
                }
            }
        }
        self.check_filtering_pairs(at, tables, shader, bound);
        plans
    }

    /// A `sampler_comparison` bound to a sampler without `compare`, or a `sampler` to one with it.
    fn comparison_mismatch(&mut self, at: &PassAt, shader: &Shader, binding: &SamplerBinding, file_compares: bool) {
        let name = &binding.name;
        let declared = self.pipeline.doc.value.samplers.contains_key(name);
        let path = SpecPath::root().field("samplers").key(name);
        let (ron, ron_label) = match (declared, file_compares) {
            (true, true) => (self.span(&path.field("compare")), format!("`{name}` compares")),
            (true, false) => (self.span(&path), format!("`{name}` has no `compare`")),
            (false, _) => (at.shader_at.clone(), format!("pass `{}`: `{name}` is a default sampler", at.name())),
        };
        let (message, wgsl_label, help) = if binding.comparison {
            (
                format!(
                    "`{name}` is a `sampler_comparison` in the shader, but the file's sampler has no compare function"
                ),
                "declared `sampler_comparison` here",
                format!(
                    "declare it in `samplers` with a compare function: `\"{name}\": (filter: Linear, compare: GreaterEqual)`"
                ),
            )
        } else {
            (
                format!("`{name}` is a comparison sampler in the file, but the shader declares a plain `sampler`"),
                "declared `sampler` here",
                "declare it `sampler_comparison` and sample with `textureSampleCompare`, or drop `compare`".to_owned(),
            )
        };
        self.errors.push(GraphError::Mismatch {
            message,
            ron,
            ron_label,
            wgsl: shader.span(binding.span.clone()),
            wgsl_label: wgsl_label.into(),
            help: Some(help),
        });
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
