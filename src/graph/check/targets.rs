//! What a pass reads and draws into: the names in `reads`, `writes` and `depth` exist, colour targets are
//! renderable and listed once, the depth target has a depth format and is not also read, the pass writes
//! something, and all its targets have one size.

use std::collections::BTreeSet;

use super::pass::PassAt;
use crate::graph::compiler::Compiler;
use crate::graph::plan::TextureId;
use crate::graph::resolve::Tables;
use crate::spec::PassKind;

impl Compiler<'_> {
    /// The pass's `reads`, resolved (unknown names are errors and left out).
    pub(super) fn resolve_reads(&mut self, at: &PassAt, tables: &Tables) -> Vec<TextureId> {
        let mut reads = Vec::new();
        for (i, read) in at.spec.common.reads.iter().enumerate() {
            if tables.buffer(read).is_some() {
                continue; // a storage buffer (`check/buffers`)
            }
            match tables.texture(read) {
                Some(t) => reads.push(t),
                None => {
                    let span = self.span(&at.base.field("reads").index(i));
                    self.unknown("texture", read, span, tables.texture_names(), None);
                }
            }
        }
        reads
    }

    /// The colour targets (location order) and the depth target.
    pub(super) fn check_targets(
        &mut self,
        at: &PassAt,
        tables: &Tables,
        reads: &[TextureId],
    ) -> (Vec<TextureId>, Option<TextureId>) {
        let writes = self.check_colour_targets(at, tables);
        let depth = self.check_depth_target(at, tables, reads);
        if at.spec.common.writes.is_empty() && depth.is_none() {
            self.invalid(
                self.span(&at.base),
                format!("pass `{}` writes nothing", at.name()),
                "this pass",
                Some("list its targets in `writes`".into()),
            );
        }
        let sizes: BTreeSet<(u32, u32)> =
            writes.iter().chain(depth.iter()).map(|t| tables.textures[t.0].size).collect();
        if sizes.len() > 1 {
            self.invalid(
                self.span(&at.base.field("writes")),
                format!("the targets of pass `{}` differ in size: {sizes:?}", at.name()),
                "these targets",
                Some("give every target of one pass the same size class".into()),
            );
        }
        self.check_target_bytes(at, tables, &writes);
        (writes, depth)
    }

    /// The bytes one sample of the colour targets takes, in `writes` (location) order with each format's alignment,
    /// against the device's `maxColorAttachmentBytesPerSample` (as WebGPU counts it when the pipeline is made).
    fn check_target_bytes(&mut self, at: &PassAt, tables: &Tables, writes: &[TextureId]) {
        let costs = writes.iter().filter_map(|t| tables.textures[t.0].format.target_byte_cost());
        let total = costs.fold(0u32, |total, (cost, align)| total.next_multiple_of(align) + cost);
        let max = self.options.limits.max_color_attachment_bytes_per_sample;
        if total > max {
            self.invalid(
                self.span(&at.base.field("writes")),
                format!(
                    "the colour targets of pass `{}` take {total} bytes a sample, above {max} ({})",
                    at.name(),
                    self.options.limits.describe()
                ),
                "these targets",
                Some("use smaller formats (Rgba16Float for Rgba32Float) or split the pass in two".into()),
            );
        }
    }

    fn check_colour_targets(&mut self, at: &PassAt, tables: &Tables) -> Vec<TextureId> {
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
            let format = tables.textures[t.0].format;
            if !format.is_color_renderable() {
                let help = if format.is_depth() {
                    "a depth texture is written through a scene pass's `depth` field"
                } else {
                    "pick a renderable format such as Rgba16Float"
                };
                self.invalid(
                    span,
                    format!("texture `{write}` has format {format:?}, which cannot be rendered to"),
                    "written here",
                    Some(help.to_owned()),
                );
            } else if writes.contains(&t) {
                self.invalid(span, format!("pass `{}` writes `{write}` twice", at.name()), "second time", None);
            } else {
                writes.push(t);
            }
        }
        writes
    }

    fn check_depth_target(&mut self, at: &PassAt, tables: &Tables, reads: &[TextureId]) -> Option<TextureId> {
        let PassKind::Scene { depth: Some(name), .. } = &at.spec.kind else { return None };
        let span = self.span(&at.base.field("depth"));
        let Some(t) = tables.texture(name) else {
            self.unknown("texture", name, span, tables.texture_names(), None);
            return None;
        };
        let format = tables.textures[t.0].format;
        if !format.is_depth() {
            self.invalid(
                span,
                format!("`{name}` is the depth target but has the colour format {format:?}"),
                "depth target",
                Some("use Depth32Float".into()),
            );
            return None;
        }
        if reads.contains(&t) {
            self.invalid(span, format!("pass `{}` both reads and depth-tests `{name}`", at.name()), "here", None);
        }
        Some(t)
    }
}
