//! From a loaded pipeline file and its shaders' reflection to a [`Plan`]: resolve names into typed handles, check
//! every pass against its shader, cull what the output never reads, plan ping-pong.

use std::collections::{BTreeMap, BTreeSet, HashMap};
use std::path::PathBuf;
use std::sync::Arc;

use naga::ShaderStage;

use super::builtins::{Attribute, Builtin};
use super::error::{GraphError, Warning};
use super::plan::*;
use crate::diag::{self, Report, Span};
use crate::shader::{self, Shader, TextureKind, ValueType};
use crate::spec::{
    AddressMode, Filter, LoadedPipeline, PassKind, PassSpec, SamplerSpec, SizeSpec, SpecPath, UniformSpec,
};

/// Largest texture side the compiler accepts, in pixels (the WebGPU default limit for 2D textures is 8192; desktop
/// adapters, lavapipe included, allow 16384). The executor also checks the device's own limit.
pub const MAX_TEXTURE_SIDE: u32 = 16384;
/// Most iterations a pass may repeat.
pub const MAX_REPEAT: u32 = 1024;
/// Most GPU texture memory a plan may need, in bytes (4 GiB).
pub const MAX_PLAN_BYTES: u64 = 4 << 30;

/// Names of the samplers every pipeline has, with their settings.
pub fn default_samplers() -> Vec<(String, SamplerSpec)> {
    [
        ("linear_clamp", Filter::Linear, AddressMode::ClampToEdge),
        ("nearest_clamp", Filter::Nearest, AddressMode::ClampToEdge),
        ("linear_repeat", Filter::Linear, AddressMode::Repeat),
        ("nearest_repeat", Filter::Nearest, AddressMode::Repeat),
    ]
    .into_iter()
    .map(|(name, filter, address)| (name.to_owned(), SamplerSpec { filter, address }))
    .collect()
}

/// What to compile for.
#[derive(Clone, Debug)]
pub struct CompileOptions {
    /// Output size in pixels.
    pub output_size: (u32, u32),
    /// Show this texture instead of the file's `output` (e.g. `--texture normals`).
    pub output: Option<String>,
    /// Stop after this pass: the texture is taken as it is right after it (e.g. raw AO before the blur).
    pub stop_after: Option<String>,
    /// Let GPU textures with disjoint lifetimes share memory (transient aliasing). On by default.
    pub reuse: bool,
    /// The device limits to check against (default: WebGPU's; see `graph::limits`).
    pub limits: super::limits::DeviceLimits,
}

impl CompileOptions {
    /// Compile at `width`×`height` for the file's own output.
    pub fn new(width: u32, height: u32) -> Self {
        Self { output_size: (width, height), output: None, stop_after: None, reuse: true, limits: Default::default() }
    }

    /// Show texture `NAME`, or `NAME@PASS` — the texture as it is right after pass `PASS` (e.g. `ao@ssao`, the
    /// raw AO before the blur), instead of the file's output.
    pub fn showing(mut self, texture: &str) -> Self {
        let (name, after) = match texture.split_once('@') {
            Some((name, pass)) => (name, Some(pass.to_owned())),
            None => (texture, None),
        };
        self.output = Some(name.to_owned());
        self.stop_after = after;
        self
    }
}

/// A successful compile.
#[derive(Clone, Debug)]
pub struct Compiled {
    /// The plan.
    pub plan: Plan,
    /// Things that are legal but look unintended.
    pub warnings: Vec<Warning>,
}

/// Loaded shaders by path, so several passes (and reloads where nothing changed) share one parse.
#[derive(Default, Debug, Clone)]
pub struct ShaderCache {
    shaders: HashMap<PathBuf, Arc<Shader>>,
}

impl ShaderCache {
    /// Forgets every shader whose file (or included file) is in `changed`.
    pub fn invalidate(&mut self, changed: &[PathBuf]) {
        let canon = |p: &PathBuf| std::fs::canonicalize(p).unwrap_or_else(|_| p.clone());
        let changed: Vec<PathBuf> = changed.iter().map(canon).collect();
        self.shaders.retain(|_, shader| !shader.source.files.iter().any(|f| changed.contains(&canon(f))));
    }
}

/// Compiles with a fresh shader cache.
pub fn compile(pipeline: &LoadedPipeline, options: &CompileOptions) -> Result<Compiled, Report> {
    compile_with_cache(pipeline, options, &mut ShaderCache::default())
}

/// Compiles, loading shaders through `cache`.
pub fn compile_with_cache(
    pipeline: &LoadedPipeline,
    options: &CompileOptions,
    cache: &mut ShaderCache,
) -> Result<Compiled, Report> {
    let mut compiler = Compiler { pipeline, options, errors: Vec::new(), warnings: Vec::new() };
    let plan = compiler.run(cache);
    let report = |compiler: Compiler| {
        let mut diagnostics: Vec<_> = compiler.errors.iter().map(GraphError::to_diagnostic).collect();
        diagnostics.extend(compiler.warnings.iter().map(Warning::to_diagnostic));
        Report { diagnostics, sources: pipeline.sources.clone() }
    };
    match plan {
        Some(plan) if compiler.errors.is_empty() => Ok(Compiled { plan, warnings: compiler.warnings }),
        _ => Err(report(compiler)),
    }
}

struct Compiler<'a> {
    pipeline: &'a LoadedPipeline,
    options: &'a CompileOptions,
    errors: Vec<GraphError>,
    warnings: Vec<Warning>,
}

/// A pass after name resolution and shader checks, before culling.
struct Checked {
    shader: Arc<Shader>,
    reads: Vec<(shader::TextureBinding, TextureId)>,
    writes: Vec<TextureId>,
    depth: Option<TextureId>,
    samplers: Vec<SamplerBindingPlan>,
    uniforms: Vec<UniformBlockPlan>,
    attributes: Vec<(u32, Attribute)>,
    used_uniforms: Vec<UniformId>,
}

impl Compiler<'_> {
    fn span(&self, path: &SpecPath) -> Span {
        self.pipeline.doc.span(path)
    }

    fn invalid(&mut self, at: Span, message: impl Into<String>, label: impl Into<String>, help: Option<String>) {
        self.errors.push(GraphError::Invalid { message: message.into(), at, label: label.into(), help });
    }

    fn run(&mut self, cache: &mut ShaderCache) -> Option<Plan> {
        let spec = &self.pipeline.doc.value;
        let root = SpecPath::root();
        let (width, height) = self.options.output_size;
        if width == 0 || height == 0 || width > MAX_TEXTURE_SIDE || height > MAX_TEXTURE_SIDE {
            self.errors.push(GraphError::Invalid {
                message: format!("output size {width}×{height} is outside 1..={MAX_TEXTURE_SIDE} pixels per side"),
                at: self.span(&root.field("output")),
                label: "the output".into(),
                help: Some("pass a smaller --size".into()),
            });
            return None;
        }

        // Textures: names → ids, sizes resolved against the output.
        let names: Vec<&String> = spec.textures.keys().collect();
        let mut textures = Vec::new();
        for (name, texture) in &spec.textures {
            let at = self.span(&root.field("textures").key(name).field("size"));
            let size = match texture.size {
                SizeSpec::Relative(scale) if scale.is_finite() && scale > 0.0 && scale <= 16.0 => {
                    (((width as f32 * scale).round() as u32).max(1), ((height as f32 * scale).round() as u32).max(1))
                }
                SizeSpec::Relative(scale) => {
                    self.invalid(
                        at,
                        format!("texture `{name}`: relative size {scale} is outside (0, 16]"),
                        "here",
                        None,
                    );
                    (1, 1)
                }
                SizeSpec::Absolute(w, h) => (w, h),
            };
            if size.0 == 0 || size.1 == 0 || size.0 > MAX_TEXTURE_SIDE || size.1 > MAX_TEXTURE_SIDE {
                self.invalid(
                    self.span(&root.field("textures").key(name)),
                    format!(
                        "texture `{name}` would be {}×{} pixels; each side must be within 1..={MAX_TEXTURE_SIDE}",
                        size.0, size.1
                    ),
                    "this texture",
                    Some("use a smaller size or `Relative(scale)`".into()),
                );
            }
            textures.push(LogicalTexture {
                name: name.clone(),
                format: texture.format,
                size,
                init: texture.init.clone(),
                persistent: texture.persistent,
                physical: Vec::new(),
                last: None,
            });
        }
        self.errors.extend(super::limits::check_plan_limits(self.pipeline, &self.options.limits, &textures));
        let texture_id = |name: &str| names.iter().position(|n| n.as_str() == name).map(TextureId);

        let mut samplers = default_samplers();
        for (name, sampler) in &spec.samplers {
            match samplers.iter_mut().find(|(n, _)| n == name) {
                Some(existing) => existing.1 = *sampler,
                None => samplers.push((name.clone(), *sampler)),
            }
        }
        let mut uniforms: Vec<PlannedUniform> = spec
            .uniforms
            .iter()
            .map(|(name, spec)| PlannedUniform { name: name.clone(), spec: spec.clone(), used: false })
            .collect();
        for (name, uniform) in &spec.uniforms {
            if Builtin::from_name(name).is_some() {
                self.invalid(
                    self.span(&root.field("uniforms").key_name(name)),
                    format!("uniform `{name}` has the name of a built-in"),
                    "reserved",
                    Some("the runner fills built-ins itself; rename the uniform".into()),
                );
            }
            self.check_uniform_range(name, uniform);
        }

        // The output, or the texture asked for instead.
        let output_name = self.options.output.clone().unwrap_or_else(|| spec.output.clone());
        let Some(output) = texture_id(&output_name) else {
            let suggestion = diag::did_you_mean(&output_name, names.iter().map(|n| n.as_str())).map(str::to_owned);
            self.errors.push(GraphError::Unknown {
                what: "texture",
                name: output_name.clone(),
                at: self.span(&root.field("output")),
                suggestion,
                context: None,
            });
            return None;
        };

        // Pass names are unique; `stop_after` must name one.
        let mut seen = BTreeMap::new();
        for (index, pass) in spec.passes.iter().enumerate() {
            if let Some(first) = seen.insert(pass.common.name.clone(), index) {
                self.errors.push(GraphError::Invalid {
                    message: format!("two passes are named `{}`", pass.common.name),
                    at: self.span(&root.field("passes").index(index).field("name")),
                    label: "second use".into(),
                    help: Some(format!("the first is pass {} of the list", first + 1)),
                });
            }
        }
        let stop_index = match &self.options.stop_after {
            None => spec.passes.len().saturating_sub(1),
            Some(name) => match spec.passes.iter().position(|p| &p.common.name == name) {
                Some(index) => index,
                None => {
                    let suggestion =
                        diag::did_you_mean(name, spec.passes.iter().map(|p| p.common.name.as_str())).map(str::to_owned);
                    self.errors.push(GraphError::Unknown {
                        what: "pass",
                        name: name.clone(),
                        at: self.span(&root.field("passes")),
                        suggestion,
                        context: None,
                    });
                    return None;
                }
            },
        };

        // Check every enabled pass against its shader, whether or not it survives culling: `check` must see all.
        let mut checked: Vec<Option<Checked>> = Vec::new();
        for (index, pass) in spec.passes.iter().enumerate() {
            if !pass.common.enabled {
                checked.push(None);
                continue;
            }
            checked.push(self.check_pass(index, pass, &texture_id, &names, &textures, &samplers, &uniforms, cache));
        }
        if !self.errors.is_empty() {
            return None;
        }

        // Culling, backwards from the output. Persistent textures read before they are written carry a need into
        // the end of the previous frame, so iterate to a fixed point.
        let mut keep = vec![false; spec.passes.len()];
        let mut carried: BTreeSet<TextureId> = BTreeSet::new();
        loop {
            let mut needed: BTreeSet<TextureId> = carried.clone();
            needed.insert(output);
            for index in (0..=stop_index.min(spec.passes.len().saturating_sub(1))).rev() {
                let Some(Some(pass)) = checked.get(index) else { continue };
                let produces = pass.writes.iter().chain(pass.depth.iter()).any(|t| needed.contains(t));
                if produces {
                    keep[index] = true;
                }
                if keep[index] {
                    for written in pass.writes.iter().chain(pass.depth.iter()) {
                        needed.remove(written);
                    }
                    for (_, read) in &pass.reads {
                        needed.insert(*read);
                    }
                }
            }
            let next: BTreeSet<TextureId> =
                needed.iter().copied().filter(|t| textures[t.0].persistent).collect::<BTreeSet<_>>();
            let grown: BTreeSet<TextureId> = carried.union(&next).copied().collect();
            if grown == carried {
                break;
            }
            carried = grown;
        }

        // Forward: read-before-write checks and ping-pong planning over the kept passes.
        let mut physical: Vec<PhysicalTexture> = Vec::new();
        let mut current: HashMap<TextureId, usize> = HashMap::new(); // logical → index into its physical list
        let mut written: BTreeSet<TextureId> = BTreeSet::new();
        let written_by_kept: BTreeSet<TextureId> = checked
            .iter()
            .enumerate()
            .filter(|(i, _)| keep[*i])
            .filter_map(|(_, c)| c.as_ref())
            .flat_map(|c| c.writes.iter().chain(c.depth.iter()).copied())
            .collect();
        let mut passes = Vec::new();
        let mut culled = Vec::new();
        let mut used_uniforms = BTreeSet::new();
        let ensure =
            |textures: &mut Vec<LogicalTexture>, physical: &mut Vec<PhysicalTexture>, t: TextureId, n: usize| {
                while textures[t.0].physical.len() < n {
                    let copy = textures[t.0].physical.len();
                    let logical = &textures[t.0];
                    let label = if copy == 0 { logical.name.clone() } else { format!("{}#{copy}", logical.name) };
                    physical.push(PhysicalTexture {
                        label,
                        logical: t,
                        format: logical.format,
                        size: logical.size,
                        render_target: false,
                        sampled: false,
                        init: if copy == 0 { logical.init.clone() } else { None },
                    });
                    textures[t.0].physical.push(PhysicalId(physical.len() - 1));
                }
            };
        for (index, pass_spec) in spec.passes.iter().enumerate() {
            let name = pass_spec.common.name.clone();
            if !pass_spec.common.enabled {
                culled.push(CulledPass { name, reason: CullReason::Disabled });
                continue;
            }
            if index > stop_index {
                culled.push(CulledPass { name, reason: CullReason::AfterRequestedPoint });
                continue;
            }
            let Some(pass) = checked[index].take() else { continue };
            // Read-before-write is an error for every enabled pass, kept or not: the order is wrong either way.
            for (binding, texture) in &pass.reads {
                let t = &textures[texture.0];
                let static_init = t.init.is_some() && !written_by_kept.contains(texture);
                if !written.contains(texture) && !t.persistent && !static_init {
                    let read_index = pass_spec
                        .common
                        .reads
                        .iter()
                        .position(|r| r == &t.name || pass_spec.common.bind.get(&binding.name) == Some(r));
                    let path = root.field("passes").index(index).field("reads");
                    let at = self.span(&match read_index {
                        Some(i) => path.index(i),
                        None => path,
                    });
                    let writer = spec.passes.iter().skip(index + 1).find(|p| {
                        p.common.enabled
                            && (p.common.writes.contains(&t.name)
                                || matches!(&p.kind, PassKind::Scene { depth: Some(d), .. } if d == &t.name))
                    });
                    let help = match writer {
                        Some(w) => format!("`{}` writes it, but later: move that pass before `{name}`", w.common.name),
                        None => {
                            "no earlier pass writes it; give it `init` content or make it `persistent: true`".into()
                        }
                    };
                    self.errors.push(GraphError::Invalid {
                        message: format!("pass `{name}` reads `{}` before anything wrote it this frame", t.name),
                        at,
                        label: "read here".into(),
                        help: Some(help),
                    });
                }
            }
            for t in pass.writes.iter().chain(pass.depth.iter()) {
                written.insert(*t);
            }
            if !keep[index] {
                culled.push(CulledPass { name, reason: CullReason::NotNeeded });
                continue;
            }
            used_uniforms.extend(pass.used_uniforms.iter().map(|u| u.0));

            // Ping-pong: a texture both read and written flips between two GPU textures every iteration.
            let feedback: BTreeSet<TextureId> =
                pass.writes.iter().copied().filter(|w| pass.reads.iter().any(|(_, r)| r == w)).collect();
            for (_, t) in &pass.reads {
                ensure(&mut textures, &mut physical, *t, if feedback.contains(t) { 2 } else { 1 });
            }
            for t in pass.writes.iter().chain(pass.depth.iter()) {
                ensure(&mut textures, &mut physical, *t, if feedback.contains(t) { 2 } else { 1 });
            }
            let repeat = pass_spec.common.repeat;
            let sets = if feedback.is_empty() || repeat == 1 { 1 } else { 2 };
            let mut targets = Vec::new();
            let mut state = current.clone();
            for _ in 0..sets {
                let reads =
                    pass.reads.iter().map(|(_, t)| textures[t.0].physical[*state.get(t).unwrap_or(&0)]).collect();
                let writes = pass
                    .writes
                    .iter()
                    .map(|t| {
                        let now = *state.get(t).unwrap_or(&0);
                        let slot = if feedback.contains(t) { 1 - now } else { now };
                        textures[t.0].physical[slot]
                    })
                    .collect();
                for t in &feedback {
                    let now = *state.get(t).unwrap_or(&0);
                    state.insert(*t, 1 - now);
                }
                targets.push(IterationTargets { reads, writes });
            }
            // After `repeat` iterations each feedback texture flipped `repeat` times.
            for t in &feedback {
                let now = *current.get(t).unwrap_or(&0);
                current.insert(*t, if repeat % 2 == 1 { 1 - now } else { now });
            }
            for target in &targets {
                for p in &target.reads {
                    physical[p.0].sampled = true;
                }
                for p in &target.writes {
                    physical[p.0].render_target = true;
                }
            }
            let depth = pass.depth.map(|t| {
                let p = textures[t.0].physical[*current.get(&t).unwrap_or(&0)];
                physical[p.0].render_target = true;
                p
            });
            let kind = match &pass_spec.kind {
                PassKind::Scene { clear, cull, .. } => {
                    PlannedPassKind::Scene { depth, clear: *clear, cull: *cull, attributes: pass.attributes.clone() }
                }
                PassKind::Fullscreen => PlannedPassKind::Fullscreen,
            };
            let target_size =
                pass.writes.first().or(pass.depth.as_ref()).map_or(self.options.output_size, |t| textures[t.0].size);
            passes.push(PlannedPass {
                name,
                index,
                kind,
                shader: pass.shader.clone(),
                writes: pass.writes.clone(),
                textures: pass
                    .reads
                    .iter()
                    .map(|(binding, t)| TextureBindingPlan {
                        slot: binding.slot,
                        texture: *t,
                        kind: binding.kind,
                        filterable: textures[t.0].format.is_filterable() && binding.kind == TextureKind::Float,
                    })
                    .collect(),
                samplers: pass.samplers,
                uniforms: pass.uniforms,
                repeat,
                targets,
                target_size,
            });
        }
        if !self.errors.is_empty() {
            return None;
        }

        // The output must be produced (or be static content).
        if !written.contains(&output) && textures[output.0].init.is_none() && !textures[output.0].persistent {
            self.errors.push(GraphError::Invalid {
                message: format!("nothing writes the output `{}`", textures[output.0].name),
                at: self.span(&root.field("output")),
                label: "output".into(),
                help: Some("add a pass that writes it, or enable the one that does".into()),
            });
            return None;
        }
        ensure(&mut textures, &mut physical, output, 1);
        let output_physical = textures[output.0].physical[*current.get(&output).unwrap_or(&0)];

        for (index, texture) in textures.iter_mut().enumerate() {
            texture.last = texture.physical.get(*current.get(&TextureId(index)).unwrap_or(&0)).copied();
        }
        // A persistent texture that ends the frame in its second GPU texture is copied back, so every frame starts
        // from the first.
        let frame_end_copies = textures
            .iter()
            .enumerate()
            .filter(|(_, t)| t.persistent && t.physical.len() > 1)
            .filter_map(|(index, t)| {
                let now = *current.get(&TextureId(index)).unwrap_or(&0);
                (now != 0).then(|| FrameEndCopy { from: t.physical[now], to: t.physical[0] })
            })
            .collect();

        for (index, uniform) in uniforms.iter_mut().enumerate() {
            uniform.used = used_uniforms.contains(&index);
        }
        for culled_pass in &culled {
            if culled_pass.reason == CullReason::NotNeeded {
                let index = spec.passes.iter().position(|p| p.common.name == culled_pass.name).unwrap_or(0);
                self.warnings.push(Warning {
                    message: format!("pass `{}` is culled: {}", culled_pass.name, culled_pass.reason),
                    at: Some(self.span(&root.field("passes").index(index).field("name"))),
                });
            }
        }
        if self.options.output.is_none() && self.options.stop_after.is_none() {
            for texture in &textures {
                if texture.physical.is_empty() {
                    self.warnings.push(Warning {
                        message: format!("texture `{}` is never used by a surviving pass: not allocated", texture.name),
                        at: Some(self.span(&root.field("textures").key_name(&texture.name))),
                    });
                }
            }
            for uniform in &uniforms {
                if !uniform.used {
                    self.warnings.push(Warning {
                        message: format!("uniform `{}` is not read by any surviving pass", uniform.name),
                        at: Some(self.span(&root.field("uniforms").key_name(&uniform.name))),
                    });
                }
            }
        }

        let attributes: Vec<Attribute> = passes
            .iter()
            .flat_map(|p| match &p.kind {
                PlannedPassKind::Scene { attributes, .. } => attributes.iter().map(|(_, a)| *a).collect(),
                PlannedPassKind::Fullscreen => Vec::new(),
            })
            .collect::<BTreeSet<_>>()
            .into_iter()
            .collect();
        let draws_scene = passes.iter().any(|p| matches!(p.kind, PlannedPassKind::Scene { .. }));
        if draws_scene && self.pipeline.scene.is_none() {
            self.errors.push(GraphError::Invalid {
                message: "a scene pass needs a scene, and the pipeline names none".into(),
                at: self.span(&root.field("passes")),
                label: "a scene pass is in here".into(),
                help: Some("add `scene: File(\"../assets/scenes/default.ron\")`".into()),
            });
            return None;
        }

        let mut plan = Plan {
            output_size: self.options.output_size,
            textures,
            physical,
            samplers,
            uniforms,
            passes,
            culled,
            output: (output, output_physical),
            frame_end_copies,
            attributes,
            draws_scene,
            allocation: Vec::new(),
        };
        plan.allocation = super::alias::assign(&plan, self.options.reuse);
        let plan_bytes = plan.total_bytes();
        if plan_bytes > MAX_PLAN_BYTES {
            self.errors.push(GraphError::Invalid {
                message: format!(
                    "the plan needs {} of textures, more than the {} allowed",
                    human_bytes(plan_bytes),
                    human_bytes(MAX_PLAN_BYTES)
                ),
                at: self.span(&root.field("textures")),
                label: "these textures".into(),
                help: Some("render smaller (--size) or use smaller formats".into()),
            });
            return None;
        }
        Some(plan)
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
            self.invalid(at.clone(), format!("uniform `{name}`: min {min} is above max {max}"), "here", None);
        }
        if let Some(value) = value
            && (!value.is_finite() || min.is_some_and(|m| value < m) || max.is_some_and(|m| value > m))
        {
            self.invalid(at, format!("uniform `{name}`: value {value} is outside its range"), "here", None);
        }
    }

    #[allow(clippy::too_many_arguments)]
    fn check_pass(
        &mut self,
        index: usize,
        pass: &PassSpec,
        texture_id: &dyn Fn(&str) -> Option<TextureId>,
        names: &[&String],
        textures: &[LogicalTexture],
        samplers: &[(String, SamplerSpec)],
        uniforms: &[PlannedUniform],
        cache: &mut ShaderCache,
    ) -> Option<Checked> {
        let base = SpecPath::root().field("passes").index(index);
        let common = &pass.common;
        let pass_name = &common.name;
        let errors_before = self.errors.len();
        let unknown_texture = |this: &mut Self, name: &str, at: Span| {
            let suggestion = diag::did_you_mean(name, names.iter().map(|n| n.as_str())).map(str::to_owned);
            this.errors.push(GraphError::Unknown {
                what: "texture",
                name: name.to_owned(),
                at,
                suggestion,
                context: None,
            });
        };

        if common.repeat == 0 || common.repeat > MAX_REPEAT {
            self.invalid(
                self.span(&base.field("repeat")),
                format!("pass `{pass_name}`: repeat {} is outside 1..={MAX_REPEAT}", common.repeat),
                "here",
                None,
            );
        }
        // Names in reads / writes / depth / bind must exist.
        let mut reads = Vec::new();
        for (i, read) in common.reads.iter().enumerate() {
            match texture_id(read) {
                Some(t) => reads.push(t),
                None => unknown_texture(self, read, self.span(&base.field("reads").index(i))),
            }
        }
        let mut writes = Vec::new();
        for (i, write) in common.writes.iter().enumerate() {
            let at = self.span(&base.field("writes").index(i));
            match texture_id(write) {
                Some(t) => {
                    let format = textures[t.0].format;
                    if !format.is_color_renderable() {
                        let help = if format.is_depth() {
                            Some("a depth texture is written through a scene pass's `depth` field".to_owned())
                        } else {
                            Some("pick a renderable format such as Rgba16Float".to_owned())
                        };
                        self.invalid(
                            at,
                            format!("texture `{write}` has format {format:?}, which cannot be rendered to"),
                            "written here",
                            help,
                        );
                    } else if writes.contains(&t) {
                        self.invalid(at, format!("pass `{pass_name}` writes `{write}` twice"), "second time", None);
                    } else {
                        writes.push(t);
                    }
                }
                None => unknown_texture(self, write, at),
            }
        }
        let mut depth = None;
        if let PassKind::Scene { depth: Some(name), .. } = &pass.kind {
            let at = self.span(&base.field("depth"));
            match texture_id(name) {
                Some(t) if textures[t.0].format.is_depth() => {
                    if reads.contains(&t) {
                        self.invalid(
                            at,
                            format!("pass `{pass_name}` both reads and depth-tests `{name}`"),
                            "here",
                            None,
                        );
                    }
                    depth = Some(t);
                }
                Some(t) => self.invalid(
                    at,
                    format!("`{name}` is the depth target but has the colour format {:?}", textures[t.0].format),
                    "depth target",
                    Some("use Depth32Float".into()),
                ),
                None => unknown_texture(self, name, at),
            }
        }
        if common.writes.is_empty() && depth.is_none() {
            self.invalid(
                self.span(&base),
                format!("pass `{pass_name}` writes nothing"),
                "this pass",
                Some("list its targets in `writes`".into()),
            );
        }
        // All targets of one pass have one size.
        let sizes: BTreeSet<(u32, u32)> = writes.iter().chain(depth.iter()).map(|t| textures[t.0].size).collect();
        if sizes.len() > 1 {
            self.invalid(
                self.span(&base.field("writes")),
                format!("the targets of pass `{pass_name}` differ in size: {sizes:?}"),
                "these targets",
                Some("give every target of one pass the same size class".into()),
            );
        }

        // The shader.
        let shader_at = self.span(&base.field("shader"));
        let path = crate::spec::resolve(self.pipeline.doc.dir(), &common.shader);
        let shader = match cache.shaders.get(&path) {
            Some(shader) => shader.clone(),
            None => match shader::load_shader(&self.pipeline.sources, &path, Some(shader_at.clone())) {
                Ok(shader) => {
                    let shader = Arc::new(shader);
                    cache.shaders.insert(path.clone(), shader.clone());
                    shader
                }
                Err(error) => {
                    self.errors.push(GraphError::Shader(error));
                    return None;
                }
            },
        };
        let interface = &shader.interface;
        let wgsl_root = shader.span(0..0);

        // Entry points.
        let vertex = interface.entry(ShaderStage::Vertex);
        let fragment = interface.entry(ShaderStage::Fragment);
        let is_scene = matches!(pass.kind, PassKind::Scene { .. });
        if fragment.len() != 1 || (is_scene && vertex.len() != 1) {
            let want = if is_scene { "one @vertex and one @fragment entry point" } else { "one @fragment entry point" };
            self.errors.push(GraphError::Mismatch {
                message: format!("a {} pass needs {want}", pass.kind_name()),
                ron: shader_at.clone(),
                ron_label: format!("pass `{pass_name}` uses this shader"),
                wgsl: wgsl_root.clone(),
                wgsl_label: format!("has {} vertex and {} fragment entry points", vertex.len(), fragment.len()),
                help: (!is_scene && !vertex.is_empty())
                    .then(|| "fullscreen passes get their vertex stage from the runner; drop the @vertex".into()),
            });
            return None;
        }
        for (name, reason, span) in &interface.unsupported {
            self.errors.push(GraphError::Mismatch {
                message: format!("shader global `{name}` cannot be bound: {reason}"),
                ron: shader_at.clone(),
                ron_label: format!("pass `{pass_name}`"),
                wgsl: shader.span(span.clone()),
                wgsl_label: "declared here".into(),
                help: None,
            });
        }

        // Texture globals bind pipeline textures by name (or through `bind`), and must be listed in `reads`.
        let mut bound = Vec::new();
        for binding in &interface.textures {
            let wgsl = shader.span(binding.span.clone());
            let texture_name = common.bind.get(&binding.name).cloned().unwrap_or_else(|| binding.name.clone());
            let Some(t) = texture_id(&texture_name) else {
                let suggestion = diag::did_you_mean(&texture_name, names.iter().map(|n| n.as_str())).map(str::to_owned);
                self.errors.push(GraphError::Unknown {
                    what: "texture",
                    name: texture_name,
                    at: wgsl,
                    suggestion,
                    context: Some((self.span(&base.field("reads")), format!("pass `{pass_name}` reads these"))),
                });
                continue;
            };
            if !reads.contains(&t) {
                self.errors.push(GraphError::Mismatch {
                    message: format!(
                        "shader reads texture `{texture_name}`, which pass `{pass_name}` does not list in `reads`"
                    ),
                    ron: self.span(&base.field("reads")),
                    ron_label: format!("add \"{texture_name}\" here"),
                    wgsl,
                    wgsl_label: "declared here".into(),
                    help: None,
                });
                continue;
            }
            let format = textures[t.0].format;
            if !format.readable_as(binding.kind) {
                self.errors.push(GraphError::Mismatch {
                    message: format!(
                        "texture `{texture_name}` is {format:?}, which a `{}` cannot read",
                        binding.kind.wgsl()
                    ),
                    ron: self.span(&SpecPath::root().field("textures").key(&texture_name).field("format")),
                    ron_label: format!("{format:?}"),
                    wgsl,
                    wgsl_label: binding.kind.wgsl().into(),
                    help: Some(format!("declare it as `{}`", format.natural_kind().wgsl())),
                });
                continue;
            }
            bound.push((binding.clone(), t));
        }
        for (i, read) in common.reads.iter().enumerate() {
            if let Some(t) = texture_id(read)
                && !bound.iter().any(|(_, b)| *b == t)
                && self.errors.len() == errors_before
            {
                self.warnings.push(Warning {
                    message: format!("pass `{pass_name}` lists `{read}` in `reads`, but its shader never declares it"),
                    at: Some(self.span(&base.field("reads").index(i))),
                });
            }
        }
        for wgsl_name in common.bind.keys() {
            if !interface.textures.iter().any(|t| &t.name == wgsl_name) {
                self.errors.push(GraphError::Invalid {
                    message: format!("`bind` renames `{wgsl_name}`, but the shader declares no texture of that name"),
                    at: self.span(&base.field("bind").key_name(wgsl_name)),
                    label: "here".into(),
                    help: None,
                });
            }
        }

        // Samplers by name.
        let mut sampler_plans = Vec::new();
        for binding in &interface.samplers {
            let wgsl = shader.span(binding.span.clone());
            if binding.comparison {
                self.errors.push(GraphError::Mismatch {
                    message: format!("comparison sampler `{}` is not supported", binding.name),
                    ron: shader_at.clone(),
                    ron_label: format!("pass `{pass_name}`"),
                    wgsl,
                    wgsl_label: "declared here".into(),
                    help: Some("use `sampler` and compare in the shader".into()),
                });
                continue;
            }
            match samplers.iter().position(|(n, _)| n == &binding.name) {
                Some(s) => sampler_plans.push(SamplerBindingPlan {
                    slot: binding.slot,
                    sampler: SamplerId(s),
                    filtering: samplers[s].1.filter == Filter::Linear,
                }),
                None => {
                    let suggestion =
                        diag::did_you_mean(&binding.name, samplers.iter().map(|(n, _)| n.as_str())).map(str::to_owned);
                    self.errors.push(GraphError::Unknown {
                        what: "sampler",
                        name: binding.name.clone(),
                        at: wgsl,
                        suggestion,
                        context: None,
                    });
                }
            }
        }
        // A filtering sampler next to a non-filterable texture fails pipeline creation on the GPU with a vaguer
        // message; say it here, naming both.
        if sampler_plans.iter().any(|s| s.filtering) {
            for (binding, t) in &bound {
                let format = textures[t.0].format;
                if binding.kind == TextureKind::Float && !format.is_filterable() {
                    self.warnings.push(Warning {
                        message: format!(
                            "pass `{pass_name}` has a filtering sampler and reads `{}` ({format:?}, not filterable): sample it with textureLoad or a nearest sampler",
                            textures[t.0].name
                        ),
                        at: Some(shader.span(binding.span.clone())),
                    });
                }
            }
        }

        // Uniform members bind built-ins or pipeline uniforms of the same name, with the same type.
        let mut blocks = Vec::new();
        let mut used_uniforms = Vec::new();
        for block in &interface.uniforms {
            let mut fields = Vec::new();
            let mut per_object = false;
            for member in &block.members {
                let wgsl = shader.span(member.span.clone());
                if let Some(builtin) = Builtin::from_name(&member.name) {
                    if builtin.per_object() && !is_scene {
                        self.errors.push(GraphError::Mismatch {
                            message: format!("`{}` is a per-object built-in, only scene passes have it", member.name),
                            ron: shader_at.clone(),
                            ron_label: format!("`{pass_name}` is a fullscreen pass"),
                            wgsl,
                            wgsl_label: "declared here".into(),
                            help: None,
                        });
                        continue;
                    }
                    if builtin.ty() != member.ty {
                        self.errors.push(GraphError::Mismatch {
                            message: format!(
                                "built-in `{}` is a {}, the shader declares {}",
                                member.name,
                                builtin.ty().wgsl(),
                                member.ty.wgsl()
                            ),
                            ron: shader_at.clone(),
                            ron_label: format!("pass `{pass_name}`"),
                            wgsl,
                            wgsl_label: format!("declare it `{}: {}`", member.name, builtin.ty().wgsl()),
                            help: None,
                        });
                        continue;
                    }
                    per_object |= builtin.per_object();
                    fields.push(UniformField { offset: member.offset, source: FieldSource::Builtin(builtin) });
                    continue;
                }
                let Some(u) = uniforms.iter().position(|u| u.name == member.name) else {
                    let candidates = uniforms
                        .iter()
                        .map(|u| u.name.as_str())
                        .chain(Builtin::ALL.iter().map(|b| b.name()))
                        .collect::<Vec<_>>();
                    let suggestion = diag::did_you_mean(&member.name, candidates).map(str::to_owned);
                    self.errors.push(GraphError::Unknown {
                        what: "uniform",
                        name: member.name.clone(),
                        at: wgsl,
                        suggestion,
                        context: Some((
                            self.span(&SpecPath::root().field("uniforms")),
                            "declare it in `uniforms`".into(),
                        )),
                    });
                    continue;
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
                    continue;
                }
                used_uniforms.push(UniformId(u));
                fields.push(UniformField { offset: member.offset, source: FieldSource::Uniform(UniformId(u)) });
            }
            blocks.push(UniformBlockPlan {
                name: block.name.clone(),
                slot: block.slot,
                size: block.size,
                fields,
                per_object: per_object && is_scene,
            });
        }

        // Vertex inputs by name (scene passes).
        let mut attributes = Vec::new();
        if is_scene {
            for input in &vertex[0].inputs {
                match Attribute::from_name(&input.name) {
                    Some(attribute) if attribute.ty() == input.ty => attributes.push((input.location, attribute)),
                    Some(attribute) => self.errors.push(GraphError::Mismatch {
                        message: format!(
                            "vertex attribute `{}` is a {}, the shader declares {}",
                            input.name,
                            attribute.ty().wgsl(),
                            input.ty.wgsl()
                        ),
                        ron: shader_at.clone(),
                        ron_label: format!("pass `{pass_name}`"),
                        wgsl: wgsl_root.clone(),
                        wgsl_label: format!("in @vertex `{}`", vertex[0].name),
                        help: None,
                    }),
                    None => self.errors.push(GraphError::Mismatch {
                        message: format!(
                            "vertex input `{}` is not an attribute the runner provides (position, normal, uv)",
                            input.name
                        ),
                        ron: shader_at.clone(),
                        ron_label: format!("pass `{pass_name}`"),
                        wgsl: wgsl_root.clone(),
                        wgsl_label: format!("in @vertex `{}`", vertex[0].name),
                        help: None,
                    }),
                }
            }
        }

        // Fragment outputs: @location(i) writes writes[i].
        let outputs = &fragment[0].outputs;
        let locations: Vec<u32> = outputs.iter().map(|o| o.location).collect();
        let expected: Vec<u32> = (0..writes.len() as u32).collect();
        if locations != expected && self.errors.len() == errors_before {
            self.errors.push(GraphError::Mismatch {
                message: format!(
                    "pass `{pass_name}` writes {} target(s), its shader's @fragment outputs locations {:?}",
                    writes.len(),
                    locations
                ),
                ron: self.span(&base.field("writes")),
                ron_label: format!("{} target(s)", writes.len()),
                wgsl: wgsl_root.clone(),
                wgsl_label: format!("@fragment `{}`", fragment[0].name),
                help: Some("writes[i] receives @location(i); list one texture per output".into()),
            });
        }
        for output in outputs {
            if let Some(t) = writes.get(output.location as usize) {
                let format = textures[t.0].format;
                let float_output =
                    matches!(output.ty, ValueType::F32 | ValueType::Vec2F | ValueType::Vec3F | ValueType::Vec4F);
                let uint_output = matches!(output.ty, ValueType::U32 | ValueType::Vec4U);
                if (format.is_uint() && !uint_output) || (!format.is_uint() && !float_output) {
                    self.errors.push(GraphError::Mismatch {
                        message: format!(
                            "@location({}) is {}, but target `{}` is {format:?}",
                            output.location,
                            output.ty.wgsl(),
                            textures[t.0].name
                        ),
                        ron: self.span(&base.field("writes").index(output.location as usize)),
                        ron_label: format!("{format:?}"),
                        wgsl: wgsl_root.clone(),
                        wgsl_label: format!("@fragment `{}`", fragment[0].name),
                        help: None,
                    });
                }
            }
        }

        if self.errors.len() > errors_before {
            return None;
        }
        Some(Checked {
            shader,
            reads: bound,
            writes,
            depth,
            samplers: sampler_plans,
            uniforms: blocks,
            attributes,
            used_uniforms,
        })
    }
}

/// The WGSL type a uniform of the file binds to.
pub fn uniform_type(spec: &UniformSpec) -> ValueType {
    match spec {
        UniformSpec::F32 { .. } => ValueType::F32,
        UniformSpec::I32 { .. } => ValueType::I32,
        UniformSpec::U32 { .. } | UniformSpec::Bool { .. } => ValueType::U32,
        UniformSpec::Vec2 { .. } => ValueType::Vec2F,
        UniformSpec::Vec3 { .. } => ValueType::Vec3F,
        UniformSpec::Vec4 { .. } | UniformSpec::Color { .. } => ValueType::Vec4F,
    }
}
