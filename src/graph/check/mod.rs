//! Stage 2, every enabled pass against its shader: one checker per concern, each in its own file — what the pass
//! reads and draws into (`targets`), texture bindings (`textures`), samplers (`samplers`), uniform-struct members
//! (`uniforms`), vertex inputs (`vertex`) and fragment outputs (`outputs`). This file runs them in order for one
//! pass, loads the shader and checks its entry points.
//!
//! The texture, sampler and uniform checkers only need the shader's interface, so they serve any pass kind; the
//! target, entry-point, vertex and output checks are those of the raster kinds (`Scene`, `Fullscreen`). A compute
//! pass has its own entry-point and dispatch check (`compute`) and storage-texture check (`storage`), and reuses
//! the rest.

mod buffers;
mod compute;
mod draws;
mod layers;
mod levels;
mod mips;
mod outputs;
mod pass;
mod samplers;
mod state;
mod storage;
mod targets;
mod textures;
mod uniforms;
mod vertex;
pub mod work;

use std::sync::Arc;

use naga::ShaderStage;

use self::pass::PassAt;
use super::builtins::Attribute;
use super::cache::ShaderCache;
use super::compiler::{Compiler, MAX_REPEAT, cached_shader};
use super::error::GraphError;
use super::plan::{BufferBindingPlan, BufferId, SamplerBindingPlan, TextureId, UniformBlockPlan, UniformId};
use super::resolve::Tables;
use crate::shader::{self, EntryPoint, Shader};
use crate::spec::{PassSpec, SpecPath};
pub(super) use draws::PassView;
pub(super) use mips::PassMip;

/// A pass after name resolution and shader checks, before culling: typed handles only.
pub(super) struct Checked {
    /// The shader it runs.
    pub(super) shader: Arc<Shader>,
    /// The shader's texture bindings and the texture each binds.
    pub(super) reads: Vec<(shader::TextureBinding, TextureId)>,
    /// The file's `reads` list, resolved, in file order (to point at one of them).
    pub(super) listed: Vec<TextureId>,
    /// Colour targets, location order.
    pub(super) writes: Vec<TextureId>,
    /// Depth attachment (scene passes).
    pub(super) depth: Option<TextureId>,
    /// Sampler bindings.
    pub(super) samplers: Vec<SamplerBindingPlan>,
    /// Uniform buffers.
    pub(super) uniforms: Vec<UniformBlockPlan>,
    /// Vertex attributes by location (scene passes).
    pub(super) attributes: Vec<(u32, Attribute)>,
    /// Pipeline uniforms its shader reads.
    pub(super) used_uniforms: Vec<UniformId>,
    /// Storage-texture bindings and the texture each binds (compute passes).
    pub(super) storage: Vec<(shader::StorageTextureBinding, TextureId)>,
    /// Workgroups per dispatch, one entry per level it writes in turn (compute passes).
    pub(super) dispatch: Option<Vec<[u32; 3]>>,
    /// Each colour target's blend and load (`load: Load`: the pass reads what it holds).
    pub(super) target_state: Vec<state::TargetState>,
    /// The mip level each iteration writes, and the level of a texture it also reads.
    pub(super) mip: PassMip,
    /// Storage-buffer bindings.
    pub(super) buffers: Vec<BufferBindingPlan>,
    /// Its camera and, for a scene pass, the objects it draws.
    pub(super) view: PassView,
    /// The layer each iteration writes, in order (`[0]` unless the pass has `layer`; one per layer for `Each`).
    pub(super) layers: Vec<u32>,
}

impl Checked {
    /// Every texture it writes: colour targets (or storage textures), then depth.
    pub(super) fn written(&self) -> impl Iterator<Item = TextureId> + '_ {
        self.writes.iter().chain(self.depth.iter()).copied()
    }

    /// Storage buffers whose content it reads (every binding: a `read_write` one is updated in place).
    pub(super) fn buffers_read(&self) -> impl Iterator<Item = BufferId> + '_ {
        self.buffers.iter().map(|b| b.buffer)
    }

    /// Storage buffers it writes.
    pub(super) fn buffers_written(&self) -> impl Iterator<Item = BufferId> + '_ {
        self.buffers.iter().filter(|b| b.writable).map(|b| b.buffer)
    }

    /// Every texture whose earlier content it reads: sampled textures, read-only and read-write storage textures,
    /// and its colour targets when it loads them.
    pub(super) fn read(&self) -> impl Iterator<Item = TextureId> + '_ {
        let loaded = self.storage.iter().filter(|(b, _)| b.access != shader::StorageAccess::Write).map(|(_, t)| *t);
        let loads = |(_, (_, load)): &(&TextureId, &state::TargetState)| *load == Some(crate::spec::Load::Load);
        let targets = self.writes.iter().zip(&self.target_state).filter(loads).map(|(t, _)| *t);
        self.reads.iter().map(|(_, t)| *t).chain(loaded).chain(targets)
    }

    /// Textures it reads and writes as two versions (ping-pong): written, and sampled or read as read-only storage
    /// (a `read_write` storage texture is modified in place instead). A pass that runs once per mip level reads
    /// another level of what it writes: one version.
    pub(super) fn feedback(&self) -> impl Iterator<Item = TextureId> + '_ {
        let per_level = self.mip.per_level();
        let read_only = |t: &TextureId| {
            self.reads.iter().any(|(_, r)| r == t)
                || self.storage.iter().any(|(b, s)| s == t && b.access == shader::StorageAccess::Read)
        };
        self.writes.iter().copied().filter(move |t| !per_level && read_only(t))
    }
}

impl Compiler<'_> {
    /// Checks every enabled pass (`None` for disabled ones and for passes with errors).
    pub(super) fn check_passes(&mut self, tables: &Tables, cache: &mut ShaderCache) -> Vec<Option<Checked>> {
        let passes = &self.pipeline.doc.value.passes;
        let mut checked = Vec::with_capacity(passes.len());
        for (index, pass) in passes.iter().enumerate() {
            checked.push(if pass.common.enabled { self.check_pass(index, pass, tables, cache) } else { None });
        }
        self.check_frame_work(tables, &checked);
        checked
    }

    fn check_pass(
        &mut self,
        index: usize,
        pass: &PassSpec,
        tables: &Tables,
        cache: &mut ShaderCache,
    ) -> Option<Checked> {
        let base = SpecPath::root().field("passes").index(index);
        let shader_at = self.span(&base.field("shader"));
        let at = PassAt { spec: pass, base, shader_at, errors_before: self.errors.len() };
        self.check_repeat(&at);
        let listed = self.resolve_reads(&at, tables);
        let (writes, depth) = if at.is_compute() {
            (self.check_storage_targets(&at, tables), None)
        } else {
            self.check_targets(&at, tables, &listed)
        };
        let written: Vec<TextureId> = writes.iter().chain(depth.iter()).copied().collect();
        let layers = self.check_layers(&at, tables, &written, &listed);
        let target_state = if at.is_compute() { Vec::new() } else { self.check_pass_state(&at, tables, &writes) };
        let mip = self.check_mip(&at, tables, &writes, &listed);
        let view = self.check_view(&at);

        let path = crate::spec::resolve(self.pipeline.doc.dir(), &pass.common.shader);
        let shader = match cached_shader(cache, self.pipeline, path, at.shader_at.clone(), at.stages()) {
            Ok(shader) => shader,
            Err(error) => {
                self.errors.push(GraphError::Shader(error));
                return None;
            }
        };
        let (raster, dispatch) = if at.is_compute() {
            let entry = self.check_compute_entry(&at, &shader)?;
            (None, self.check_dispatch(&at, tables, &shader, entry, mip.as_ref()))
        } else {
            (Some(self.check_entry_points(&at, &shader)?), None)
        };
        self.check_unsupported_globals(&at, &shader);
        self.check_binding_limits(&at, &shader);
        let storage = self.check_storage_textures(&at, tables, &shader, &listed, &writes);
        let reads = self.check_textures(&at, tables, &shader, &listed, &storage);
        let buffers = self.check_buffers(&at, tables, &shader);
        let samplers = self.check_samplers(&at, tables, &shader, &reads);
        let one_level: Vec<TextureId> = match &mip {
            Some(m) if m.per_level() => listed.iter().copied().filter(|t| writes.contains(t)).collect(),
            _ => Vec::new(),
        };
        self.check_constant_levels(&at, tables, &shader, &reads, &one_level);
        let (uniforms, used_uniforms) = self.check_uniforms(&at, tables, &shader);
        let mut attributes = Vec::new();
        if let Some((vertex, fragment)) = raster {
            if let Some(vertex) = vertex {
                attributes = self.check_vertex_inputs(&at, &shader, vertex);
                self.check_instancing(&at, &shader, &attributes, &view);
            }
            self.check_interstage(&at, &shader, vertex, fragment);
            self.check_outputs(&at, tables, &shader, fragment, &writes);
        }

        if self.errors.len() > at.errors_before {
            return None;
        }
        let (mip, layers) = (mip?, layers?);
        Some(Checked {
            shader,
            reads,
            listed,
            writes,
            depth,
            samplers,
            uniforms,
            attributes,
            used_uniforms,
            storage,
            dispatch,
            target_state,
            mip,
            layers,
            buffers,
            view,
        })
    }

    fn check_repeat(&mut self, at: &PassAt) {
        let repeat = at.spec.common.repeat;
        if repeat == 0 || repeat > MAX_REPEAT {
            self.invalid(
                self.span(&at.base.field("repeat")),
                format!("pass `{}`: repeat {repeat} is outside 1..={MAX_REPEAT}", at.name()),
                "here",
                None,
            );
        }
    }

    /// A scene pass needs one vertex and one fragment entry point, a fullscreen pass one fragment entry point and
    /// no vertex one (it would be silently ignored). Returns them (the vertex one for scene passes only).
    fn check_entry_points<'s>(
        &mut self,
        at: &PassAt,
        shader: &'s Shader,
    ) -> Option<(Option<&'s EntryPoint>, &'s EntryPoint)> {
        let interface = &shader.interface;
        let vertex = interface.entry(ShaderStage::Vertex);
        let fragment = interface.entry(ShaderStage::Fragment);
        let is_scene = at.is_scene();
        if fragment.len() != 1 || (is_scene && vertex.len() != 1) {
            let want = if is_scene { "one @vertex and one @fragment entry point" } else { "one @fragment entry point" };
            self.errors.push(GraphError::Mismatch {
                message: format!("a {} pass needs {want}", at.spec.kind_name()),
                ron: at.shader_at.clone(),
                ron_label: format!("pass `{}` uses this shader", at.name()),
                wgsl: shader.span(0..0),
                wgsl_label: format!("has {} vertex and {} fragment entry points", vertex.len(), fragment.len()),
                help: (!is_scene && !vertex.is_empty())
                    .then(|| "fullscreen passes get their vertex stage from the runner; drop the @vertex".into()),
            });
            return None;
        }
        if let (false, Some(own)) = (is_scene, vertex.first()) {
            self.errors.push(GraphError::Mismatch {
                message: format!("a {} pass runs the runner's vertex stage, not the shader's own", at.spec.kind_name()),
                ron: at.shader_at.clone(),
                ron_label: format!("pass `{}` uses this shader", at.name()),
                wgsl: shader.span(own.span.clone()),
                wgsl_label: format!("@vertex `{}` would be ignored", own.name),
                help: Some(
                    "drop the @vertex (the runner draws a full-screen triangle with `uv` at @location(0)), or draw \
                     the scene with a Scene pass"
                        .into(),
                ),
            });
            return None;
        }
        Some((if is_scene { Some(vertex[0]) } else { None }, fragment[0]))
    }

    /// What the shader binds must fit the device: bind group indices, samplers and uniform blocks (the file's lists
    /// are counted against the texture and buffer limits in `graph::limits`). Each error points at the first
    /// declaration over the limit.
    fn check_binding_limits(&mut self, at: &PassAt, shader: &Shader) {
        let limits = &self.options.limits;
        let interface = &shader.interface;
        let slots = interface
            .textures
            .iter()
            .map(|t| (t.slot, &t.span))
            .chain(interface.storage_textures.iter().map(|t| (t.slot, &t.span)))
            .chain(interface.samplers.iter().map(|s| (s.slot, &s.span)))
            .chain(interface.uniforms.iter().map(|u| (u.slot, &u.span)))
            .chain(interface.storage_buffers.iter().map(|b| (b.slot, &b.span)));
        let mut over = Vec::new();
        if let Some((slot, span)) = slots.clone().find(|(slot, _)| slot.group >= limits.max_bind_groups) {
            over.push((
                format!("uses @group({}); groups 0..{} exist", slot.group, limits.max_bind_groups),
                span.clone(),
            ));
        }
        let max_binding = limits.max_bindings_per_bind_group;
        if let Some((slot, span)) = slots.clone().find(|(slot, _)| slot.binding >= max_binding) {
            over.push((format!("uses @binding({}); bindings 0..{max_binding} exist", slot.binding), span.clone()));
        }
        let counted: [(usize, u32, &str, Option<&std::ops::Range<usize>>); 2] = [
            (
                interface.samplers.len(),
                limits.max_samplers,
                "samplers",
                interface.samplers.get(limits.max_samplers as usize).map(|s| &s.span),
            ),
            (
                interface.uniforms.len(),
                limits.max_uniform_blocks,
                "uniform blocks",
                interface.uniforms.get(limits.max_uniform_blocks as usize).map(|u| &u.span),
            ),
        ];
        for (count, max, what, first_over) in counted {
            if let Some(span) = first_over {
                over.push((format!("binds {count} {what}; at most {max} are allowed"), span.clone()));
            }
        }
        for (what, span) in over {
            self.errors.push(GraphError::Mismatch {
                message: format!("the shader of pass `{}` {what} ({})", at.name(), limits.describe()),
                ron: at.shader_at.clone(),
                ron_label: format!("pass `{}` uses this shader", at.name()),
                wgsl: shader.span(span),
                wgsl_label: "over the limit".into(),
                help: Some("merge bindings (one uniform struct, fewer samplers) or split the pass".into()),
            });
        }
    }

    fn check_unsupported_globals(&mut self, at: &PassAt, shader: &Shader) {
        for (name, reason, span) in &shader.interface.unsupported {
            self.errors.push(GraphError::Mismatch {
                message: format!("shader global `{name}` cannot be bound: {reason}"),
                ron: at.shader_at.clone(),
                ron_label: format!("pass `{}`", at.name()),
                wgsl: shader.span(span.clone()),
                wgsl_label: "declared here".into(),
                help: None,
            });
        }
    }
}
