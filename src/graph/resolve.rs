//! Stage 1, names → typed handles: the file's textures (sizes resolved against the output), samplers (the default
//! set, then the file's), uniforms (reserved names, ranges), the output, the retained textures and the pass to stop
//! after. After this stage nothing looks a texture, sampler or uniform up by name except the checkers reading the
//! file's own `reads`/`writes`/`bind` and the shader's declarations.

use std::collections::{BTreeMap, BTreeSet};

use super::builtins::Builtin;
use super::compiler::{Compiler, MAX_TEXTURE_SIDE, default_samplers};
use super::error::GraphError;
use super::plan::{BufferId, LogicalTexture, PlannedBuffer, PlannedUniform, TextureId, full_mip_levels};
use crate::spec::overrides::show_number;
use crate::spec::{Mips, SamplerSpec, SizeSpec, SpecPath, TextureSpec, UniformSpec};

/// What the names of the file stand for: the tables the checkers resolve names against.
pub(super) struct Tables {
    /// The file's textures, in file order ([`TextureId`] indexes it).
    pub(super) textures: Vec<LogicalTexture>,
    /// Samplers, the default set first ([`super::plan::SamplerId`] indexes it).
    pub(super) samplers: Vec<(String, SamplerSpec)>,
    /// The file's uniforms ([`super::plan::UniformId`] indexes it).
    pub(super) uniforms: Vec<PlannedUniform>,
    /// The file's storage buffers ([`BufferId`] indexes it).
    pub(super) buffers: Vec<PlannedBuffer>,
}

impl Tables {
    /// The texture of this name.
    pub(super) fn texture(&self, name: &str) -> Option<TextureId> {
        self.textures.iter().position(|t| t.name == name).map(TextureId)
    }

    /// The storage buffer of this name.
    pub(super) fn buffer(&self, name: &str) -> Option<BufferId> {
        self.buffers.iter().position(|b| b.name == name).map(BufferId)
    }

    /// Every texture name, for "did you mean".
    pub(super) fn texture_names(&self) -> impl Iterator<Item = &str> {
        self.textures.iter().map(|t| t.name.as_str())
    }
}

/// The file after name resolution.
pub(super) struct Resolved {
    /// Textures, samplers, uniforms.
    pub(super) tables: Tables,
    /// The texture shown or saved.
    pub(super) output: TextureId,
    /// Textures the caller reads back.
    pub(super) retained: BTreeSet<TextureId>,
    /// The last pass that may run (index into the file's `passes`).
    pub(super) stop_index: usize,
}

impl Compiler<'_> {
    /// Resolves every name the options and the file's tables hold. `None` only where nothing later could be
    /// checked (bad output size, unknown output, retained texture or stop pass); other errors are recorded and
    /// resolution goes on, so the passes are still checked.
    pub(super) fn resolve(&mut self) -> Option<Resolved> {
        self.check_output_size()?;
        let textures = self.resolve_textures();
        let samplers = self.resolve_samplers();
        let uniforms = self.resolve_uniforms();
        let buffers = self.resolve_buffers(&textures);
        let tables = Tables { textures, samplers, uniforms, buffers };
        let output = self.resolve_output(&tables)?;
        let retained = self.resolve_retained(&tables)?;
        self.check_pass_names();
        let stop_index = self.resolve_stop_index()?;
        Some(Resolved { tables, output, retained, stop_index })
    }

    fn check_output_size(&mut self) -> Option<()> {
        let (width, height) = self.options.output_size;
        if width == 0 || height == 0 || width > MAX_TEXTURE_SIDE || height > MAX_TEXTURE_SIDE {
            self.errors.push(GraphError::Invalid {
                message: format!("output size {width}×{height} is outside 1..={MAX_TEXTURE_SIDE} pixels per side"),
                at: self.span(&SpecPath::root().field("output")),
                label: "the output".into(),
                help: Some("pass a smaller --size".into()),
            });
            return None;
        }
        Some(())
    }

    fn resolve_textures(&mut self) -> Vec<LogicalTexture> {
        let spec = &self.pipeline.doc.value;
        let mut textures = Vec::new();
        for (name, texture) in &spec.textures {
            if texture.init.is_some() && !texture.format.takes_init() {
                let at = self.span(&SpecPath::root().field("textures").key(name).field("init"));
                let message = format!("texture `{name}`: a {:?} texture cannot take `init` content", texture.format);
                let help = "a depth texture is written by the depth test of a Scene pass: drop `init`, or give the \
                            content to a colour texture (R32Float) and sample that";
                self.invalid(at, message, "here", Some(help.into()));
            }
            let size = self.texture_size(name, texture);
            let mip_levels = self.mip_levels(name, texture, size);
            if let Some(problem) = super::dimension::texture_problem(texture, size, &self.options.limits) {
                let at = self.span(&SpecPath::root().field("textures").key(name).field("dimension"));
                self.invalid(at, format!("texture `{name}` {problem}"), "here", None);
            }
            textures.push(LogicalTexture {
                name: name.clone(),
                format: texture.format,
                size,
                init: texture.init.clone(),
                image: self.pipeline.images.get(name).cloned(),
                persistent: texture.persistent,
                mip_levels,
                dimension: texture.dimension,
                physical: Vec::new(),
                last: None,
            });
        }
        textures
    }

    /// A texture's size in pixels; records an error (and returns a placeholder) when it is out of range.
    fn texture_size(&mut self, name: &str, texture: &TextureSpec) -> (u32, u32) {
        let (width, height) = self.options.output_size;
        let path = SpecPath::root().field("textures").key(name);
        if let Some(image) = self.pipeline.images.get(name) {
            return (image.width, image.height);
        }
        let size = match texture.size.unwrap_or_default() {
            SizeSpec::Relative(scale) if scale.is_finite() && scale > 0.0 && scale <= 16.0 => {
                (((width as f32 * scale).round() as u32).max(1), ((height as f32 * scale).round() as u32).max(1))
            }
            SizeSpec::Relative(scale) => {
                let at = self.span(&path.field("size"));
                self.invalid(at, format!("texture `{name}`: relative size {scale} is outside (0, 16]"), "here", None);
                (1, 1)
            }
            SizeSpec::Absolute(w, h) => (w, h),
        };
        if size.0 == 0 || size.1 == 0 || size.0 > MAX_TEXTURE_SIDE || size.1 > MAX_TEXTURE_SIDE {
            self.invalid(
                self.span(&path),
                format!(
                    "texture `{name}` would be {}×{} pixels; each side must be within 1..={MAX_TEXTURE_SIDE}",
                    size.0, size.1
                ),
                "this texture",
                Some("use a smaller size or `Relative(scale)`".into()),
            );
        }
        size
    }

    /// A texture's mip level count; records an error (and returns 1) when `Levels(n)` is out of range.
    fn mip_levels(&mut self, name: &str, texture: &TextureSpec, size: (u32, u32)) -> u32 {
        let full = full_mip_levels(size);
        match texture.mips {
            None => 1,
            Some(Mips::Full) => full,
            Some(Mips::Levels(n)) if (1..=full).contains(&n) => n,
            Some(Mips::Levels(n)) => {
                let at = self.span(&SpecPath::root().field("textures").key(name).field("mips"));
                self.invalid(
                    at,
                    format!("texture `{name}`: {n} mip levels, but a {}×{} texture has 1..={full}", size.0, size.1),
                    "here",
                    Some("`mips: Full` gives every level down to 1×1".into()),
                );
                1
            }
        }
    }

    /// The file's storage buffers: a length of at least one, within the binding-size limit, and no texture's name.
    fn resolve_buffers(&mut self, textures: &[LogicalTexture]) -> Vec<PlannedBuffer> {
        let max = self.options.limits.max_storage_buffer_binding_size;
        let mut buffers = Vec::new();
        for (name, spec) in &self.pipeline.doc.value.buffers {
            let at = self.span(&SpecPath::root().field("buffers").key(name));
            let bytes = u64::from(spec.length) * u64::from(spec.element.bytes());
            if spec.length == 0 || bytes > max {
                self.invalid(
                    self.span(&SpecPath::root().field("buffers").key(name).field("length")),
                    format!(
                        "buffer `{name}`: {} elements of {} bytes; 1 ..= {max} bytes are allowed ({})",
                        spec.length,
                        spec.element.bytes(),
                        self.options.limits.describe()
                    ),
                    "here",
                    None,
                );
            }
            if textures.iter().any(|t| &t.name == name) {
                self.invalid(at, format!("`{name}` names both a texture and a buffer"), "the buffer", None);
            }
            buffers.push(PlannedBuffer { name: name.clone(), spec: *spec, used: false });
        }
        buffers
    }

    fn resolve_samplers(&self) -> Vec<(String, SamplerSpec)> {
        let mut samplers = default_samplers();
        for (name, sampler) in &self.pipeline.doc.value.samplers {
            match samplers.iter_mut().find(|(n, _)| n == name) {
                Some(existing) => existing.1 = *sampler,
                None => samplers.push((name.clone(), *sampler)),
            }
        }
        samplers
    }

    fn resolve_uniforms(&mut self) -> Vec<PlannedUniform> {
        let spec = &self.pipeline.doc.value;
        let uniforms = spec
            .uniforms
            .iter()
            .map(|(name, spec)| PlannedUniform { name: name.clone(), spec: spec.clone(), used: false })
            .collect();
        for (name, uniform) in &spec.uniforms {
            if Builtin::from_name(name).is_some() {
                self.invalid(
                    self.span(&SpecPath::root().field("uniforms").key_name(name)),
                    format!("uniform `{name}` has the name of a built-in"),
                    "reserved",
                    Some("the runner fills built-ins itself; rename the uniform".into()),
                );
            }
            self.check_uniform_range(name, uniform);
        }
        uniforms
    }

    fn check_uniform_range(&mut self, name: &str, uniform: &UniformSpec) {
        let (value, min, max) = match uniform {
            UniformSpec::F32 { value, min, max, .. } => {
                (Some(f64::from(*value)), min.map(f64::from), max.map(f64::from))
            }
            UniformSpec::I32 { value, min, max } => (Some(f64::from(*value)), min.map(f64::from), max.map(f64::from)),
            UniformSpec::U32 { value, min, max } => (Some(f64::from(*value)), min.map(f64::from), max.map(f64::from)),
            _ => (None, None, None),
        };
        let at = self.span(&SpecPath::root().field("uniforms").key(name));
        if let (Some(min), Some(max)) = (min, max)
            && min > max
        {
            let (min, max) = (show_number(min), show_number(max));
            self.invalid(at.clone(), format!("uniform `{name}`: min {min} is above max {max}"), "here", None);
        }
        if let Some(value) = value
            && (!value.is_finite() || min.is_some_and(|m| value < m) || max.is_some_and(|m| value > m))
        {
            let value = show_number(value);
            self.invalid(at, format!("uniform `{name}`: value {value} is outside its range"), "here", None);
        }
    }

    /// The output, or the texture asked for instead.
    fn resolve_output(&mut self, tables: &Tables) -> Option<TextureId> {
        let spec = &self.pipeline.doc.value;
        let name = self.options.output.as_deref().unwrap_or(&spec.output);
        let output = tables.texture(name);
        if output.is_none() {
            let at = self.span(&SpecPath::root().field("output"));
            self.unknown("texture", name, at, tables.texture_names(), None);
        }
        let problem = output.and_then(|t| super::dimension::output_problem(name, tables.textures[t.0].dimension));
        if let Some((message, help)) = problem {
            self.invalid(self.span(&SpecPath::root().field("output")), message, "the output", Some(help));
        }
        output
    }

    /// Textures the caller will read back: never memory-shared.
    fn resolve_retained(&mut self, tables: &Tables) -> Option<BTreeSet<TextureId>> {
        let mut retained = BTreeSet::new();
        for name in &self.options.retained {
            let Some(t) = tables.texture(name) else {
                let at = self.span(&SpecPath::root().field("textures"));
                self.unknown("texture", name, at, tables.texture_names(), None);
                return None;
            };
            retained.insert(t);
        }
        Some(retained)
    }

    /// Pass names are unique.
    fn check_pass_names(&mut self) {
        let mut seen = BTreeMap::new();
        for (index, pass) in self.pipeline.doc.value.passes.iter().enumerate() {
            if let Some(first) = seen.insert(pass.common.name.as_str(), index) {
                self.errors.push(GraphError::Invalid {
                    message: format!("two passes are named `{}`", pass.common.name),
                    at: self.span(&SpecPath::root().field("passes").index(index).field("name")),
                    label: "second use".into(),
                    help: Some(format!("the first is pass {} of the list", first + 1)),
                });
            }
        }
    }

    /// `stop_after` must name a pass.
    fn resolve_stop_index(&mut self) -> Option<usize> {
        let passes = &self.pipeline.doc.value.passes;
        let Some(name) = &self.options.stop_after else { return Some(passes.len().saturating_sub(1)) };
        let index = passes.iter().position(|p| &p.common.name == name);
        if index.is_none() {
            let at = self.span(&SpecPath::root().field("passes"));
            self.unknown("pass", name, at, passes.iter().map(|p| p.common.name.as_str()), None);
        }
        index
    }
}
