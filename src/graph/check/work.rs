//! The work of a frame (issue 25 row 9): a dispatch within every per-axis limit can still run for minutes
//! (`Groups(65535, 65535, 64)`), so the frame as a whole has a budget of shader invocations, counted before anything
//! runs: a compute pass's workgroups × workgroup size × runs, a raster pass's target pixels × runs × draws (one
//! draw for a `Fullscreen` pass, one per scene object for a `Scene` pass; overdraw is not counted). Every enabled
//! pass counts, culled or not, so what `check` accepts does not depend on the texture shown. The error is at the
//! pass whose work crosses the budget; `--allow-long-frames` ([`crate::graph::CompileOptions::allow_long_frames`])
//! lifts it.

use super::Checked;
use crate::graph::compiler::Compiler;
use crate::graph::plan::level_size;
use crate::graph::resolve::Tables;
use crate::spec::{Dispatch, PassKind, PassSpec, SpecPath};

/// Shader invocations a frame may run (2³⁴, about 17 billion): about 8 300 full-screen passes at 1920×1080. The
/// largest shipped pipeline needs 64,564,224 at 1920×1080 (about 2²⁶), so the budget leaves it a factor of 266, and
/// refuses what runs for minutes (`Groups(65535, 65535, 64)` of one invocation each: 2.7·10¹¹).
pub const FRAME_WORK_BUDGET: u64 = 1 << 34;

impl Compiler<'_> {
    /// The frame's work against [`FRAME_WORK_BUDGET`]: an error at the first pass that brings it past.
    pub(in crate::graph) fn check_frame_work(&mut self, tables: &Tables, checked: &[Option<Checked>]) {
        if self.options.allow_long_frames {
            return;
        }
        let draws = self.pipeline.scene.as_ref().map_or(1, |s| s.spec.objects.len().max(1)) as u64;
        let passes = &self.pipeline.doc.value.passes;
        let mut total = 0u64;
        for (index, (pass, checked)) in passes.iter().zip(checked).enumerate() {
            let Some(checked) = checked else { continue };
            let work = pass_work(pass, checked, tables, draws);
            total = total.saturating_add(work);
            if total <= FRAME_WORK_BUDGET {
                continue;
            }
            let base = SpecPath::root().field("passes").index(index);
            let at = match &pass.kind {
                PassKind::Compute { dispatch: Dispatch::Groups(..), .. } => base.field("dispatch"),
                _ => base,
            };
            let message = format!(
                "pass `{}` brings the frame's work to {total} shader invocations (this pass {work}), past the budget \
                 of {FRAME_WORK_BUDGET}",
                pass.common.name
            );
            let help = "a frame this long stalls the GPU for seconds or minutes: dispatch fewer workgroups, repeat \
                        less or render smaller; `--allow-long-frames` lifts the budget";
            self.invalid(self.span(&at), message, "this pass", Some(help.into()));
            return;
        }
    }
}

/// The invocations one pass runs in a frame.
fn pass_work(pass: &PassSpec, checked: &Checked, tables: &Tables, draws: u64) -> u64 {
    let repeat = u64::from(pass.common.repeat);
    if let Some(levels) = &checked.dispatch {
        let entry = checked.shader.interface.entry(naga::ShaderStage::Compute);
        let size = entry.first().map_or([1; 3], |e| e.workgroup_size);
        let per_group = size.iter().map(|s| u64::from(*s)).product::<u64>();
        let groups = levels.iter().map(|g| g.iter().map(|n| u64::from(*n)).product::<u64>()).sum::<u64>();
        return groups.saturating_mul(per_group).saturating_mul(repeat);
    }
    let Some(target) = checked.writes.first().or(checked.depth.as_ref()) else { return 0 };
    let size = tables.textures[target.0].size;
    let pixels = checked.mip.levels.iter().map(|l| level_size(size, *l)).map(|(w, h)| u64::from(w) * u64::from(h));
    let draws = if matches!(pass.kind, PassKind::Scene { .. }) { draws } else { 1 };
    pixels.sum::<u64>().saturating_mul(repeat).saturating_mul(draws)
}
