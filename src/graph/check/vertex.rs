//! Vertex inputs of a scene pass: each `@location` input of the vertex stage is an attribute the runner provides
//! (position, normal, uv; `instance`, per copy), by name, with its type, at a location the device has. Inter-stage values: every
//! location under the device's limit, and each fragment input one the vertex stage (the shader's, or the runner's
//! full-screen triangle with `uv` at `@location(0)`) writes.

use super::pass::PassAt;
use crate::graph::builtins::Attribute;
use crate::graph::compiler::Compiler;
use crate::graph::error::GraphError;
use crate::shader::{EntryPoint, Interstage, Shader, ValueType};

impl Compiler<'_> {
    /// The attributes the vertex stage reads, by location.
    pub(super) fn check_vertex_inputs(
        &mut self,
        at: &PassAt,
        shader: &Shader,
        vertex: &EntryPoint,
    ) -> Vec<(u32, Attribute)> {
        let max = self.options.limits.max_vertex_attributes;
        let mut attributes = Vec::new();
        for input in &vertex.inputs {
            let message = match Attribute::from_name(&input.name) {
                _ if input.location >= max => format!(
                    "vertex input `{}` is at @location({}); vertex attributes have locations 0..{max} ({})",
                    input.name,
                    input.location,
                    self.options.limits.describe()
                ),
                Some(attribute) if attribute.ty() == input.ty => {
                    attributes.push((input.location, attribute));
                    continue;
                }
                Some(attribute) => format!(
                    "vertex attribute `{}` is a {}, the shader declares {}",
                    input.name,
                    attribute.ty().wgsl(),
                    input.ty.wgsl()
                ),
                None => format!(
                    "vertex input `{}` is not an attribute the runner provides (position, normal, uv, instance)",
                    input.name
                ),
            };
            self.errors.push(GraphError::Mismatch {
                message,
                ron: at.shader_at.clone(),
                ron_label: format!("pass `{}`", at.name()),
                wgsl: shader.location_span(vertex, input.location, &input.name),
                wgsl_label: format!("in @vertex `{}`", vertex.name),
                help: None,
            });
        }
        attributes
    }

    /// Vertex outputs and fragment inputs: under the device's inter-stage limit, and every fragment input written
    /// by the vertex stage (`vertex` is `None` for the runner's full-screen triangle).
    pub(super) fn check_interstage(
        &mut self,
        at: &PassAt,
        shader: &Shader,
        vertex: Option<&EntryPoint>,
        fragment: &EntryPoint,
    ) {
        let max = self.options.limits.max_inter_stage_variables;
        let runner_uv = [Interstage { name: "uv".into(), location: 0, ty: ValueType::Vec2F }];
        let written: &[Interstage] = vertex.map_or(&runner_uv, |v| &v.outputs);
        let sides = vertex.iter().flat_map(|v| v.outputs.iter().map(move |o| (*v, o, "output")));
        let sides = sides.chain(fragment.inputs.iter().map(|i| (fragment, i, "input")));
        let mut problems = Vec::new();
        for (entry, value, side) in sides {
            let stage = if entry.stage == naga::ShaderStage::Vertex { "@vertex" } else { "@fragment" };
            let problem = if value.location >= max {
                format!(
                    "{stage} {side} `{}` is at @location({}); inter-stage values have locations 0..{max} ({})",
                    value.name,
                    value.location,
                    self.options.limits.describe()
                )
            } else if side == "input" && !written.iter().any(|w| w.location == value.location && fits(&w.ty, &value.ty))
            {
                let from = if vertex.is_some() {
                    "its @vertex stage writes no such value".to_owned()
                } else {
                    "the runner's vertex stage writes only `uv: vec2<f32>` at @location(0)".to_owned()
                };
                format!(
                    "@fragment input `{}` at @location({}) ({}): {from}",
                    value.name,
                    value.location,
                    value.ty.wgsl()
                )
            } else {
                continue;
            };
            problems.push((problem, shader.location_span(entry, value.location, &value.name), entry.name.clone()));
        }
        for (message, wgsl, entry) in problems {
            self.errors.push(GraphError::Mismatch {
                message,
                ron: at.shader_at.clone(),
                ron_label: format!("pass `{}`", at.name()),
                wgsl,
                wgsl_label: format!("in `{entry}`"),
                help: None,
            });
        }
    }
}

/// Whether a fragment input of type `read` can take a vertex output of type `written` (the same scalar, no more
/// components).
fn fits(written: &ValueType, read: &ValueType) -> bool {
    use ValueType::*;
    let float = |t: &ValueType| match t {
        F32 => Some(1),
        Vec2F => Some(2),
        Vec3F => Some(3),
        Vec4F => Some(4),
        _ => None,
    };
    match (float(written), float(read)) {
        (Some(w), Some(r)) => r <= w,
        _ => written == read,
    }
}
