//! Fragment outputs: `@location(i)` writes `writes[i]`, one output per target, and each output's type suits its
//! target's format (float outputs for float and normalised formats, unsigned outputs for unsigned formats).

use super::pass::PassAt;
use crate::graph::compiler::Compiler;
use crate::graph::error::GraphError;
use crate::graph::plan::TextureId;
use crate::graph::resolve::Tables;
use crate::shader::{EntryPoint, Shader, ValueType};

impl Compiler<'_> {
    /// Checks the fragment stage's outputs against the pass's colour targets.
    pub(super) fn check_outputs(
        &mut self,
        at: &PassAt,
        tables: &Tables,
        shader: &Shader,
        fragment: &EntryPoint,
        writes: &[TextureId],
    ) {
        let locations: Vec<u32> = fragment.outputs.iter().map(|o| o.location).collect();
        let expected: Vec<u32> = (0..writes.len() as u32).collect();
        if locations != expected && self.errors.len() == at.errors_before {
            self.errors.push(GraphError::Mismatch {
                message: format!(
                    "pass `{}` writes {} target(s), its shader's @fragment outputs locations {:?}",
                    at.name(),
                    writes.len(),
                    locations
                ),
                ron: self.span(&at.base.field("writes")),
                ron_label: format!("{} target(s)", writes.len()),
                wgsl: shader.span(0..0),
                wgsl_label: format!("@fragment `{}`", fragment.name),
                help: Some("writes[i] receives @location(i); list one texture per output".into()),
            });
        }
        for output in &fragment.outputs {
            let Some(t) = writes.get(output.location as usize) else { continue };
            let format = tables.textures[t.0].format;
            let float_output =
                matches!(output.ty, ValueType::F32 | ValueType::Vec2F | ValueType::Vec3F | ValueType::Vec4F);
            let uint_output = matches!(output.ty, ValueType::U32 | ValueType::Vec4U);
            if (format.is_uint() && !uint_output) || (!format.is_uint() && !float_output) {
                self.errors.push(GraphError::Mismatch {
                    message: format!(
                        "@location({}) is {}, but target `{}` is {format:?}",
                        output.location,
                        output.ty.wgsl(),
                        tables.textures[t.0].name
                    ),
                    ron: self.span(&at.base.field("writes").index(output.location as usize)),
                    ron_label: format!("{format:?}"),
                    wgsl: shader.span(0..0),
                    wgsl_label: format!("@fragment `{}`", fragment.name),
                    help: None,
                });
            }
        }
    }
}
