//! Texture bindings: each texture global of the shader binds the pipeline texture of its name (or the one `bind`
//! renames it to), which the pass must list in `reads` and whose format the declared sample type must be able to
//! read. Listed textures the shader never declares are a warning; `bind` entries must name a shader global.

use super::pass::PassAt;
use crate::graph::compiler::Compiler;
use crate::graph::error::{GraphError, Warning};
use crate::graph::plan::TextureId;
use crate::graph::resolve::Tables;
use crate::shader::{Shader, StorageTextureBinding, TextureBinding};
use crate::spec::SpecPath;

impl Compiler<'_> {
    /// Each texture binding of the shader with the texture it binds.
    pub(super) fn check_textures(
        &mut self,
        at: &PassAt,
        tables: &Tables,
        shader: &Shader,
        listed: &[TextureId],
        storage: &[(StorageTextureBinding, TextureId)],
    ) -> Vec<(TextureBinding, TextureId)> {
        let mut bound = Vec::new();
        for binding in &shader.interface.textures {
            if self.is_albedo_binding(at, shader, binding) {
                continue;
            }
            if let Some(t) = self.bind_texture(at, tables, shader, binding, listed) {
                bound.push((binding.clone(), t));
            }
        }
        for (i, read) in at.spec.common.reads.iter().enumerate() {
            if let Some(t) = tables.texture(read)
                && !bound.iter().any(|(_, b)| *b == t)
                && !storage.iter().any(|(_, s)| *s == t)
                && self.errors.len() == at.errors_before
            {
                self.warnings.push(Warning {
                    message: format!(
                        "pass `{}` lists `{read}` in `reads`, but its shader never declares it",
                        at.name()
                    ),
                    at: Some(self.span(&at.base.field("reads").index(i))),
                });
            }
        }
        for wgsl_name in at.spec.common.bind.keys() {
            let interface = &shader.interface;
            if !interface.textures.iter().any(|t| &t.name == wgsl_name)
                && !interface.storage_textures.iter().any(|t| &t.name == wgsl_name)
                && !interface.storage_buffers.iter().any(|b| &b.name == wgsl_name)
                && !interface.samplers.iter().any(|s| &s.name == wgsl_name)
            {
                self.errors.push(GraphError::Invalid {
                    message: format!(
                        "`bind` renames `{wgsl_name}`, but the shader declares no texture, buffer or sampler of that name"
                    ),
                    at: self.span(&at.base.field("bind").key_name(wgsl_name)),
                    label: "here".into(),
                    help: None,
                });
            }
        }
        bound
    }

    /// Whether `binding` is a scene pass's per-object albedo texture (`builtins::ALBEDO_TEXTURE`), bound by the
    /// runner; declared as anything but `texture_2d<f32>` it is an error.
    fn is_albedo_binding(&mut self, at: &PassAt, shader: &Shader, binding: &TextureBinding) -> bool {
        if binding.name != crate::graph::builtins::ALBEDO_TEXTURE
            || !matches!(at.spec.kind, crate::spec::PassKind::Scene { .. })
        {
            return false;
        }
        if binding.kind != crate::shader::TextureKind::Float {
            self.errors.push(GraphError::Mismatch {
                message: format!(
                    "`{}` is the per-object albedo texture of scene pass `{}`, and must be `texture_2d<f32>`",
                    binding.name,
                    at.name()
                ),
                ron: self.span(&at.base),
                ron_label: "this scene pass".into(),
                wgsl: shader.span(binding.span.clone()),
                wgsl_label: "declared here".into(),
                help: None,
            });
        }
        true
    }

    /// The texture one binding reads, or `None` (with an error) when it names none, is not listed or cannot be
    /// read as declared.
    fn bind_texture(
        &mut self,
        at: &PassAt,
        tables: &Tables,
        shader: &Shader,
        binding: &TextureBinding,
        listed: &[TextureId],
    ) -> Option<TextureId> {
        let wgsl = shader.span(binding.span.clone());
        let name = at.spec.common.bind.get(&binding.name).unwrap_or(&binding.name);
        let Some(t) = tables.texture(name) else {
            if let Some(hint) = bind_hint(&at.spec.common, &binding.name) {
                let message = format!("the shader's `{}` is no texture of the file", binding.name);
                self.invalid(wgsl, message, "declared here", Some(hint));
                return None;
            }
            let context = Some((self.span(&at.base.field("reads")), format!("pass `{}` reads these", at.name())));
            self.unknown("texture", name, wgsl, tables.texture_names(), context);
            return None;
        };
        if !listed.contains(&t) {
            self.errors.push(GraphError::Mismatch {
                message: format!("shader reads texture `{name}`, which pass `{}` does not list in `reads`", at.name()),
                ron: self.span(&at.base.field("reads")),
                ron_label: format!("add \"{name}\" here"),
                wgsl,
                wgsl_label: "declared here".into(),
                help: None,
            });
            return None;
        }
        let format = tables.textures[t.0].format;
        if !format.readable_as(binding.kind) {
            self.errors.push(GraphError::Mismatch {
                message: format!("texture `{name}` is {format:?}, which a `{}` cannot read", binding.wgsl()),
                ron: self.span(&SpecPath::root().field("textures").key(name).field("format")),
                ron_label: format!("{format:?}"),
                wgsl,
                wgsl_label: binding.wgsl(),
                help: Some(format!(
                    "declare it as `{}`",
                    TextureBinding { kind: format.natural_kind(), ..binding.clone() }.wgsl()
                )),
            });
            return None;
        }
        let dimension = tables.textures[t.0].dimension;
        if let Some((message, help)) = crate::graph::dimension::binding_problem(name, dimension, binding) {
            self.errors.push(GraphError::Mismatch {
                message,
                ron: self.span(&SpecPath::root().field("textures").key(name).field("dimension")),
                ron_label: crate::graph::dimension::written(dimension),
                wgsl: shader.span(binding.span.clone()),
                wgsl_label: binding.wgsl(),
                help: Some(help),
            });
            return None;
        }
        Some(t)
    }
}

/// For a shader global that names no texture while the pass reads one the shader has no global for under its own
/// name (`final_tex` for `final`, a WGSL reserved word): what to write in `bind`.
fn bind_hint(pass: &crate::spec::PassCommon, global: &str) -> Option<String> {
    if pass.bind.contains_key(global) {
        return None;
    }
    let unbound: Vec<&String> = pass.reads.iter().filter(|r| !pass.bind.values().any(|v| v == *r)).collect();
    let texture = unbound.iter().find(|r| global.starts_with(r.as_str()) || global.ends_with(r.as_str())).or(
        match unbound[..] {
            [only] => Some(&unbound[0]).filter(|_| !only.is_empty()),
            _ => None,
        },
    )?;
    // naga knows WGSL's reserved words: a global of that name does not parse.
    let declared = naga::front::wgsl::parse_str(&format!("var<private> {texture}: f32;"));
    let reserved = if declared.is_err_and(|e| e.message().contains("reserved")) {
        format!(" (`{texture}` is a reserved word in WGSL, so no shader global can have that name)")
    } else {
        String::new()
    };
    Some(format!(
        "to bind texture `{texture}` to it, write `bind: {{\"{global}\": \"{texture}\"}}` on pass `{}`{reserved}",
        pass.name
    ))
}
