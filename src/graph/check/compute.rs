//! A compute pass's entry point and dispatch: the shader has exactly one `@compute` entry point, its
//! `@workgroup_size` fits the device, and the dispatch (`PerPixel("tex")`: one invocation per texel of a declared
//! texture; `Groups(x, y, z)`) comes to a workgroup count within the device's per-axis limit.

use naga::ShaderStage;

use super::mips::PassMip;
use super::pass::PassAt;
use crate::graph::compiler::Compiler;
use crate::graph::error::GraphError;
use crate::graph::plan::level_size;
use crate::graph::resolve::Tables;
use crate::shader::{EntryPoint, Shader};
use crate::spec::{Dispatch, PassKind};

impl Compiler<'_> {
    /// The shader's one `@compute` entry point, or `None` with an error naming both sides.
    pub(super) fn check_compute_entry<'s>(&mut self, at: &PassAt, shader: &'s Shader) -> Option<&'s EntryPoint> {
        let compute = shader.interface.entry(ShaderStage::Compute);
        if compute.len() == 1 {
            return Some(compute[0]);
        }
        let raster = shader.interface.entry_points.len() - compute.len();
        self.errors.push(GraphError::Mismatch {
            message: "a Compute pass needs one @compute entry point".into(),
            ron: at.shader_at.clone(),
            ron_label: format!("pass `{}` uses this shader", at.name()),
            wgsl: shader.span(0..0),
            wgsl_label: format!("has {} @compute entry points", compute.len()),
            help: (compute.is_empty() && raster > 0)
                .then(|| "a shader with @vertex/@fragment entry points runs in a Scene or Fullscreen pass".into()),
        });
        None
    }

    /// Workgroups per dispatch, one count per level the pass writes in turn, or `None` with an error (unknown
    /// texture, a count of zero or over the limit, a workgroup larger than the device allows).
    pub(super) fn check_dispatch(
        &mut self,
        at: &PassAt,
        tables: &Tables,
        shader: &Shader,
        entry: &EntryPoint,
        mip: Option<&PassMip>,
    ) -> Option<Vec<[u32; 3]>> {
        let PassKind::Compute { dispatch } = &at.spec.kind else { return None };
        let limits = &self.options.limits;
        let size = entry.workgroup_size;
        let too_big = size.iter().zip(limits.max_workgroup_size).any(|(s, max)| *s > max);
        let invocations = size.iter().map(|s| u64::from(*s)).product::<u64>();
        if too_big || invocations > u64::from(limits.max_workgroup_invocations) {
            let [mx, my, mz] = limits.max_workgroup_size;
            self.errors.push(GraphError::Mismatch {
                message: format!(
                    "@workgroup_size({}, {}, {}) of `{}` is {invocations} invocations; at most {mx}×{my}×{mz} and {} \
                     invocations are allowed ({})",
                    size[0],
                    size[1],
                    size[2],
                    entry.name,
                    limits.max_workgroup_invocations,
                    limits.describe()
                ),
                ron: at.shader_at.clone(),
                ron_label: format!("pass `{}` uses this shader", at.name()),
                wgsl: shader.span(entry.workgroup_span.clone()),
                wgsl_label: "this workgroup size".into(),
                help: Some("8×8 (64 invocations) suits a per-pixel pass".into()),
            });
            return None;
        }
        let dispatch_at = at.base.field("dispatch");
        // A `PerPixel` texture the pass writes level by level is covered at each level's size; one it only reads, at
        // level 0's.
        let (per_pixel, given) = match dispatch {
            Dispatch::PerPixel(name) => {
                let Some(t) = tables.texture(name) else {
                    let span = self.span(&dispatch_at.index(0));
                    self.unknown("texture", name, span, tables.texture_names(), None);
                    return None;
                };
                (Some((tables.textures[t.0].size, at.spec.common.writes.iter().any(|w| w == name))), [0; 3])
            }
            Dispatch::Groups(x, y, z) => (None, [*x, *y, *z]),
        };
        let mut per_level = Vec::new();
        for level in mip.map_or(vec![0], |m| m.levels.clone()) {
            let groups = match per_pixel {
                Some((texture_size, written)) => {
                    let (width, height) = level_size(texture_size, if written { level } else { 0 });
                    [width.div_ceil(size[0].max(1)), height.div_ceil(size[1].max(1)), 1]
                }
                None => given,
            };
            self.check_group_count(at, dispatch, groups)?;
            per_level.push(groups);
        }
        Some(per_level)
    }

    /// A workgroup count within the device's per-axis limit, or `None` with an error at the dispatch.
    fn check_group_count(&mut self, at: &PassAt, dispatch: &Dispatch, groups: [u32; 3]) -> Option<()> {
        let dispatch_at = at.base.field("dispatch");
        let max = self.options.limits.max_workgroups_per_dimension;
        if let Some(axis) = groups.iter().position(|g| *g == 0 || *g > max) {
            let what =
                if groups[axis] == 0 { "no workgroups".to_owned() } else { format!("{} workgroups", groups[axis]) };
            let index = if matches!(dispatch, Dispatch::Groups(..)) { axis } else { 0 };
            let limits = self.options.limits.describe();
            self.invalid(
                self.span(&dispatch_at.index(index)),
                format!(
                    "pass `{}` dispatches {what} on {}; 1..={max} are allowed ({limits})",
                    at.name(),
                    ["x", "y", "z"][axis]
                ),
                "this dispatch",
                None,
            );
            return None;
        }
        Some(())
    }
}
