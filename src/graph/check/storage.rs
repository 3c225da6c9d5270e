//! Storage textures (`texture_storage_2d<FORMAT, ACCESS>`): each global binds the pipeline texture of its name (or
//! the one `bind` renames it to). A `write` or `read_write` one must be in the pass's `writes`, a `read` one in its
//! `reads`; the WGSL format must be the texture's declared format, which WebGPU must allow as storage, and
//! `read_write` only where WebGPU allows it (single-channel 32-bit formats). A `read_write` texture is modified in
//! place, so it is not also in `reads`. Every texture a compute pass writes has a storage global that writes it; only
//! compute passes bind storage textures.

use super::pass::PassAt;
use crate::graph::compiler::Compiler;
use crate::graph::error::GraphError;
use crate::graph::plan::TextureId;
use crate::graph::resolve::Tables;
use crate::shader::{Shader, StorageAccess, StorageTextureBinding};
use crate::spec::{Format, SpecPath};

impl Compiler<'_> {
    /// A compute pass's `writes`, resolved: names exist, are listed once and are not depth textures.
    pub(super) fn check_storage_targets(&mut self, at: &PassAt, tables: &Tables) -> Vec<TextureId> {
        let mut writes = Vec::new();
        for (i, write) in at.spec.common.writes.iter().enumerate() {
            let span = self.span(&at.base.field("writes").index(i));
            if tables.buffer(write).is_some() {
                continue; // a storage buffer (`check/buffers`)
            }
            let Some(t) = tables.texture(write) else {
                self.unknown("texture", write, span, tables.texture_names(), None);
                continue;
            };
            if writes.contains(&t) {
                self.invalid(span, format!("pass `{}` writes `{write}` twice", at.name()), "second time", None);
            } else {
                writes.push(t);
            }
        }
        if writes.is_empty() && at.spec.common.writes.is_empty() {
            self.invalid(
                self.span(&at.base),
                format!("pass `{}` writes nothing", at.name()),
                "this pass",
                Some("list the textures its storage globals write in `writes`".into()),
            );
        }
        writes
    }

    /// Each storage global of the shader with the texture it binds; then every written texture must have one.
    pub(super) fn check_storage_textures(
        &mut self,
        at: &PassAt,
        tables: &Tables,
        shader: &Shader,
        reads: &[TextureId],
        writes: &[TextureId],
    ) -> Vec<(StorageTextureBinding, TextureId)> {
        let mut bound: Vec<(StorageTextureBinding, TextureId)> = Vec::new();
        for binding in &shader.interface.storage_textures {
            if let Some(t) = self.bind_storage(at, tables, shader, binding, reads, writes) {
                let wgsl = shader.span(binding.span.clone());
                let name = &tables.textures[t.0].name;
                if binding.access.writes() && bound.iter().any(|(b, s)| *s == t && b.access.writes()) {
                    self.errors.push(GraphError::Mismatch {
                        message: format!("two storage globals write texture `{name}`"),
                        ron: self.span(&at.base.field("writes")),
                        ron_label: format!("pass `{}` writes it", at.name()),
                        wgsl,
                        wgsl_label: "second one".into(),
                        help: None,
                    });
                    continue;
                }
                bound.push((binding.clone(), t));
            }
        }
        if at.is_compute() && self.errors.len() == at.errors_before {
            for (i, t) in writes.iter().enumerate() {
                if !bound.iter().any(|(b, s)| s == t && b.access.writes()) {
                    let name = &tables.textures[t.0].name;
                    self.errors.push(GraphError::Mismatch {
                        message: format!(
                            "pass `{}` lists `{name}` in `writes`, but its shader has no storage texture that writes it",
                            at.name()
                        ),
                        ron: self.span(&at.base.field("writes").index(i)),
                        ron_label: "written here".into(),
                        wgsl: shader.span(0..0),
                        wgsl_label: "in this shader".into(),
                        help: Some(format!(
                            "declare `var {name}: texture_storage_2d<{}, write>` (or `bind` another global to it)",
                            tables.textures[t.0].format.wgsl()
                        )),
                    });
                }
            }
        }
        bound
    }

    /// The texture one storage global binds, or `None` with an error.
    fn bind_storage(
        &mut self,
        at: &PassAt,
        tables: &Tables,
        shader: &Shader,
        binding: &StorageTextureBinding,
        reads: &[TextureId],
        writes: &[TextureId],
    ) -> Option<TextureId> {
        let wgsl = shader.span(binding.span.clone());
        if !at.is_compute() {
            self.errors.push(GraphError::Mismatch {
                message: format!("storage texture `{}` in a {} pass", binding.name, at.spec.kind_name()),
                ron: at.shader_at.clone(),
                ron_label: format!("pass `{}` uses this shader", at.name()),
                wgsl,
                wgsl_label: binding.wgsl(),
                help: Some("storage textures are bound in Compute passes only".into()),
            });
            return None;
        }
        let name = at.spec.common.bind.get(&binding.name).unwrap_or(&binding.name);
        let list = if binding.access.writes() { "writes" } else { "reads" };
        let Some(t) = tables.texture(name) else {
            let context = Some((self.span(&at.base.field(list)), format!("pass `{}` {list} these", at.name())));
            self.unknown("texture", name, wgsl, tables.texture_names(), context);
            return None;
        };
        let listed = if binding.access.writes() { writes } else { reads };
        if !listed.contains(&t) {
            let verb = if binding.access.writes() { "writes" } else { "reads" };
            self.errors.push(GraphError::Mismatch {
                message: format!(
                    "shader {verb} texture `{name}`, which pass `{}` does not list in `{list}`",
                    at.name()
                ),
                ron: self.span(&at.base.field(list)),
                ron_label: format!("add \"{name}\" here"),
                wgsl,
                wgsl_label: binding.wgsl(),
                help: None,
            });
            return None;
        }
        if binding.access == StorageAccess::ReadWrite
            && let Some(i) = reads.iter().position(|r| *r == t)
        {
            self.errors.push(GraphError::Mismatch {
                message: format!("texture `{name}` is `read_write` storage, modified in place, and also in `reads`"),
                ron: self.span(&at.base.field("reads").index(i)),
                ron_label: "read here".into(),
                wgsl,
                wgsl_label: binding.wgsl(),
                help: Some(
                    "drop it from `reads` (the shader loads its current content), or read it as a sampled texture \
                     and write it with `write` access (the runner then ping-pongs two textures)"
                        .into(),
                ),
            });
            return None;
        }
        let (format, dimension) = (tables.textures[t.0].format, tables.textures[t.0].dimension);
        if let Some(message) = crate::graph::dimension::storage_problem(name, dimension) {
            let ron = self.span(&SpecPath::root().field("textures").key(name).field("dimension"));
            let ron_label = crate::graph::dimension::written(dimension);
            let wgsl_label = binding.wgsl();
            self.errors.push(GraphError::Mismatch { message, ron, ron_label, wgsl, wgsl_label, help: None });
            return None;
        }
        self.check_storage_format(name, format, binding, wgsl).then_some(t)
    }

    /// The declared format is a WebGPU storage format, supports the access, and is the one the shader declares.
    fn check_storage_format(
        &mut self,
        name: &str,
        format: Format,
        binding: &StorageTextureBinding,
        wgsl: crate::diag::Span,
    ) -> bool {
        let ron = self.span(&SpecPath::root().field("textures").key(name).field("format"));
        let problem = if !format.is_storage() {
            Some((
                format!("texture `{name}` is {format:?}, which WebGPU cannot bind as a storage texture"),
                format!("storage formats: {}", Format::storage_formats_wgsl()),
            ))
        } else if binding.access == StorageAccess::ReadWrite && !format.is_storage_read_write() {
            Some((
                format!("texture `{name}` is {format:?}, which WebGPU cannot bind with `read_write` access"),
                "`read_write` needs R32Float or R32Uint; or read one texture and write another".into(),
            ))
        } else if binding.format != Some(format) {
            Some((
                format!("texture `{name}` is {format:?}, but the shader declares it `{}`", binding.wgsl()),
                format!("declare it as `texture_storage_2d<{}, {}>`", format.wgsl(), binding.access.wgsl()),
            ))
        } else {
            None
        };
        let Some((message, help)) = problem else { return true };
        self.errors.push(GraphError::Mismatch {
            message,
            ron,
            ron_label: format!("{format:?}"),
            wgsl,
            wgsl_label: binding.wgsl(),
            help: Some(help),
        });
        false
    }
}
