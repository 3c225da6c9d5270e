//! Stage 4, scheduling: forwards over the file's passes in order, every enabled pass up to the requested one must
//! read only what an earlier pass wrote this frame (or what is persistent or static content); each pass that survived
//! culling becomes a [`PlannedPass`] with its GPU textures from [`PingPong`].

use std::collections::BTreeSet;

use super::check::Checked;
use super::compiler::Compiler;
use super::cull::Kept;
use super::error::GraphError;
use super::pingpong::PingPong;
use super::plan::{
    CullReason, CulledPass, PlannedPass, PlannedPassKind, StorageBindingPlan, TextureBindingPlan, TextureId, UniformId,
};
use super::resolve::{Resolved, Tables};
use crate::shader::TextureKind;
use crate::spec::{Load, PassKind, SpecPath};

/// The passes in execution order, what was dropped, and the GPU textures so far.
pub(super) struct Scheduled {
    /// Surviving passes.
    pub(super) passes: Vec<PlannedPass>,
    /// Dropped passes with their index in the file.
    pub(super) culled: Vec<(usize, CulledPass)>,
    /// GPU textures and current versions.
    pub(super) pingpong: PingPong,
    /// Textures some enabled pass up to the requested one writes.
    pub(super) written: BTreeSet<TextureId>,
    /// Uniforms a surviving pass reads.
    pub(super) used_uniforms: BTreeSet<UniformId>,
}

impl Compiler<'_> {
    /// Orders and plans the passes; read-before-write problems are recorded as errors.
    pub(super) fn schedule(&mut self, resolved: &Resolved, checked: &[Option<Checked>], kept: &Kept) -> Scheduled {
        let keep = &kept.0;
        let tables = &resolved.tables;
        let written_by_kept: BTreeSet<TextureId> = checked
            .iter()
            .zip(keep)
            .filter(|(_, keep)| **keep)
            .filter_map(|(c, _)| c.as_ref())
            .flat_map(Checked::written)
            .collect();
        let mut scheduled = Scheduled {
            passes: Vec::new(),
            culled: Vec::new(),
            pingpong: PingPong::new(tables.textures.len()),
            written: BTreeSet::new(),
            used_uniforms: BTreeSet::new(),
        };
        for (index, pass_spec) in self.pipeline.doc.value.passes.iter().enumerate() {
            let name = pass_spec.common.name.clone();
            let reason = if !pass_spec.common.enabled {
                Some(CullReason::Disabled)
            } else if index > resolved.stop_index {
                Some(CullReason::AfterRequestedPoint)
            } else {
                None
            };
            if let Some(reason) = reason {
                scheduled.culled.push((index, CulledPass { name, reason }));
                continue;
            }
            let Some(pass) = &checked[index] else { continue };
            // Read-before-write is an error for every enabled pass, kept or not: the order is wrong either way.
            self.check_read_order(index, checked, tables, &scheduled.written, &written_by_kept);
            scheduled.written.extend(pass.written());
            if !keep[index] {
                scheduled.culled.push((index, CulledPass { name, reason: CullReason::NotNeeded }));
                continue;
            }
            scheduled.used_uniforms.extend(pass.used_uniforms.iter().copied());
            let planned = self.plan_pass(index, pass, tables, &mut scheduled.pingpong);
            scheduled.passes.push(planned);
        }
        scheduled
    }

    /// Each texture pass `index` reads must have been written earlier this frame, be persistent, or be static
    /// initial content that no kept pass overwrites.
    fn check_read_order(
        &mut self,
        index: usize,
        checked: &[Option<Checked>],
        tables: &Tables,
        written: &BTreeSet<TextureId>,
        written_by_kept: &BTreeSet<TextureId>,
    ) {
        let passes = &self.pipeline.doc.value.passes;
        let Some(pass) = &checked[index] else { return };
        for texture in pass.read() {
            let t = &tables.textures[texture.0];
            let static_init = t.init.is_some() && !written_by_kept.contains(&texture);
            if written.contains(&texture) || t.persistent || static_init {
                continue;
            }
            let path = SpecPath::root().field("passes").index(index).field("reads");
            let at = self.span(&match pass.listed.iter().position(|r| *r == texture) {
                Some(i) => path.index(i),
                None => path,
            });
            let writer = (index + 1..checked.len())
                .find(|&later| checked[later].as_ref().is_some_and(|c| c.written().any(|w| w == texture)));
            let name = &passes[index].common.name;
            let help = match writer {
                Some(w) => format!("`{}` writes it, but later: move that pass before `{name}`", passes[w].common.name),
                None => "no earlier pass writes it; give it `init` content or make it `persistent: true`".into(),
            };
            self.errors.push(GraphError::Invalid {
                message: format!("pass `{name}` reads `{}` before anything wrote it this frame", t.name),
                at,
                label: "read here".into(),
                help: Some(help),
            });
        }
    }

    /// A surviving pass with its GPU textures.
    fn plan_pass(&self, index: usize, pass: &Checked, tables: &Tables, pingpong: &mut PingPong) -> PlannedPass {
        let spec = &self.pipeline.doc.value.passes[index];
        let target_size = pass.written().next().map_or(self.options.output_size, |t| tables.textures[t.0].size);
        // A pass that runs once per mip level repeats once per level (its `repeat` is 1).
        let repeat = if pass.mip.per_level() {
            pass.mip.levels.len() as u32
        } else if pass.layers.len() > 1 {
            pass.layers.len() as u32 // once per layer (`layer: Each`; its `repeat` is 1)
        } else {
            spec.common.repeat
        };
        let (targets, depth) = pingpong.plan_pass(&tables.textures, pass, repeat, target_size);
        let kind = match &spec.kind {
            PassKind::Scene { clear, cull, .. } => {
                let albedo = pass.shader.interface.textures.iter().find(|t| t.name == super::builtins::ALBEDO_TEXTURE);
                PlannedPassKind::Scene {
                    depth,
                    clear: *clear,
                    cull: *cull,
                    attributes: pass.attributes.clone(),
                    albedo: albedo.map(|t| t.slot),
                    objects: pass.view.objects.clone(),
                }
            }
            PassKind::Fullscreen => PlannedPassKind::Fullscreen,
            PassKind::Compute { .. } => PlannedPassKind::Compute {
                groups: pass.dispatch.clone().unwrap_or_else(|| vec![[1, 1, 1]]),
                storage: pass
                    .storage
                    .iter()
                    .map(|(binding, t)| StorageBindingPlan {
                        slot: binding.slot,
                        texture: *t,
                        format: tables.textures[t.0].format,
                        access: binding.access,
                    })
                    .collect(),
            },
        };
        let textures = pass
            .reads
            .iter()
            .map(|(binding, t)| TextureBindingPlan {
                slot: binding.slot,
                texture: *t,
                kind: binding.kind,
                view: binding.view,
                filterable: tables.textures[t.0].format.is_filterable() && binding.kind == TextureKind::Float,
            })
            .collect();
        let clears = pass
            .target_state
            .iter()
            .map(|(_, load)| match (&spec.kind, load) {
                (_, Some(Load::Load)) => None,
                (PassKind::Scene { clear, .. }, _) => Some(*clear),
                (_, Some(Load::Clear(clear))) => Some(*clear),
                (_, None) => Some([0.0; 4]),
            })
            .collect();
        PlannedPass {
            blends: pass.target_state.iter().map(|(blend, _)| *blend).collect(),
            clears,
            name: spec.common.name.clone(),
            index,
            kind,
            shader: pass.shader.clone(),
            writes: pass.writes.clone(),
            textures,
            samplers: pass.samplers.clone(),
            uniforms: pass.uniforms.clone(),
            buffers: pass.buffers.clone(),
            repeat,
            targets,
            target_size,
            camera: pass.view.camera,
        }
    }
}
