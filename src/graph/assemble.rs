//! Stage 5, the plan itself: the output must be produced, each texture's final GPU texture, the copies that bring
//! persistent ping-pong textures back to their first GPU texture, warnings about what is unused, the vertex
//! attributes the scene must provide, memory aliasing and the memory limit.

use std::collections::BTreeSet;

use super::builtins::Attribute;
use super::compiler::{Compiler, MAX_PLAN_BYTES};
use super::error::{GraphError, Warning};
use super::pingpong::PingPong;
use super::plan::{
    CullReason, CulledPass, FrameEndCopy, LogicalTexture, Plan, PlannedPassKind, PlannedUniform, TextureId, UniformId,
    human_bytes,
};
use super::resolve::{Resolved, Tables};
use super::schedule::Scheduled;
use crate::spec::SpecPath;

impl Compiler<'_> {
    /// The plan, or `None` with an error recorded.
    pub(super) fn assemble(&mut self, resolved: Resolved, scheduled: Scheduled) -> Option<Plan> {
        let Resolved { tables: Tables { mut textures, samplers, mut uniforms, mut buffers }, output, retained, .. } =
            resolved;
        let Scheduled { passes, culled, mut pingpong, written, used_uniforms } = scheduled;
        let output_texture = &textures[output.0];
        if !written.contains(&output) && output_texture.init.is_none() && !output_texture.persistent {
            self.errors.push(GraphError::Invalid {
                message: format!("nothing writes the output `{}`", output_texture.name),
                at: self.span(&SpecPath::root().field("output")),
                label: "output".into(),
                help: Some("add a pass that writes it, or enable the one that does".into()),
            });
            return None;
        }
        if self.options.output_level >= output_texture.mip_levels {
            self.errors.push(GraphError::Invalid {
                message: format!(
                    "`{}` has {} mip level(s); level {} was asked for",
                    output_texture.name, output_texture.mip_levels, self.options.output_level
                ),
                at: self.span(&SpecPath::root().field("textures").key(&output_texture.name)),
                label: "this texture".into(),
                help: Some(format!("levels are 0..={}", output_texture.mip_levels - 1)),
            });
            return None;
        }
        pingpong.ensure(&textures, output, 1);
        let output_physical = pingpong.current(output)?;
        let frame_end_copies = frame_end_copies(&textures, &pingpong);
        for (index, texture) in textures.iter_mut().enumerate() {
            texture.physical = pingpong.of[index].clone();
            texture.last = pingpong.current(TextureId(index));
        }
        for pass in &passes {
            for binding in &pass.buffers {
                buffers[binding.buffer.0].used = true;
            }
        }
        for (index, uniform) in uniforms.iter_mut().enumerate() {
            uniform.used = used_uniforms.contains(&UniformId(index));
        }
        self.warn_unused(&culled, &textures, &uniforms);

        let attributes: Vec<Attribute> = passes
            .iter()
            .flat_map(|p| match &p.kind {
                PlannedPassKind::Scene { attributes, .. } => attributes.iter().map(|(_, a)| *a).collect(),
                PlannedPassKind::Fullscreen | PlannedPassKind::Compute { .. } => Vec::new(),
            })
            .collect::<BTreeSet<_>>()
            .into_iter()
            .collect();
        // A pass with a named camera needs the scene loaded for its matrices, whether or not a pass draws it.
        let draws_scene = passes.iter().any(|p| matches!(p.kind, PlannedPassKind::Scene { .. }) || p.camera.is_some());
        if draws_scene && self.pipeline.scene.is_none() {
            self.errors.push(GraphError::Invalid {
                message: "a scene pass needs a scene, and the pipeline names none".into(),
                at: self.span(&SpecPath::root().field("passes")),
                label: "a scene pass is in here".into(),
                help: Some("add `scene: File(\"../assets/scenes/default.ron\")`".into()),
            });
            return None;
        }

        let mut plan = Plan {
            output_size: self.options.output_size,
            textures,
            physical: pingpong.physical,
            samplers,
            uniforms,
            buffers,
            passes,
            culled: culled.into_iter().map(|(_, c)| c).collect(),
            output: (output, output_physical),
            output_level: self.options.output_level,
            frame_end_copies,
            attributes,
            draws_scene,
            retained,
            allocation: Vec::new(),
        };
        plan.allocation = super::alias::assign(&plan, self.options.reuse);
        self.check_memory(&plan)?;
        Some(plan)
    }

    /// Culled passes, and (for the file's own output) textures and uniforms nothing surviving uses.
    fn warn_unused(
        &mut self,
        culled: &[(usize, CulledPass)],
        textures: &[LogicalTexture],
        uniforms: &[PlannedUniform],
    ) {
        let root = SpecPath::root();
        for (index, culled_pass) in culled {
            if culled_pass.reason == CullReason::NotNeeded {
                self.warnings.push(Warning {
                    message: format!("pass `{}` is culled: {}", culled_pass.name, culled_pass.reason),
                    at: Some(self.span(&root.field("passes").index(*index).field("name"))),
                });
            }
        }
        if self.options.output.is_some() || self.options.stop_after.is_some() {
            return;
        }
        for texture in textures.iter().filter(|t| t.physical.is_empty()) {
            self.warnings.push(Warning {
                message: format!("texture `{}` is never used by a surviving pass: not allocated", texture.name),
                at: Some(self.span(&root.field("textures").key_name(&texture.name))),
            });
        }
        for uniform in uniforms.iter().filter(|u| !u.used) {
            self.warnings.push(Warning {
                message: format!("uniform `{}` is not read by any surviving pass", uniform.name),
                at: Some(self.span(&root.field("uniforms").key_name(&uniform.name))),
            });
        }
    }

    fn check_memory(&mut self, plan: &Plan) -> Option<()> {
        let plan_bytes = plan.total_bytes();
        if plan_bytes <= MAX_PLAN_BYTES {
            return Some(());
        }
        self.errors.push(GraphError::Invalid {
            message: format!(
                "the plan needs {} of textures, more than the {} allowed",
                human_bytes(plan_bytes),
                human_bytes(MAX_PLAN_BYTES)
            ),
            at: self.span(&SpecPath::root().field("textures")),
            label: "these textures".into(),
            help: Some("render smaller (--size) or use smaller formats".into()),
        });
        None
    }
}

/// A persistent texture that ends the frame in its second GPU texture is copied back, so every frame starts from
/// the first.
fn frame_end_copies(textures: &[LogicalTexture], pingpong: &PingPong) -> Vec<FrameEndCopy> {
    textures
        .iter()
        .enumerate()
        .filter(|(index, t)| t.persistent && pingpong.of[*index].len() > 1)
        .filter_map(|(index, _)| {
            let of = &pingpong.of[index];
            let now = pingpong.now(TextureId(index));
            (now != 0).then(|| FrameEndCopy { from: of[now], to: of[0] })
        })
        .collect()
}
