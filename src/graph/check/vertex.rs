//! Vertex inputs of a scene pass: each `@location` input of the vertex stage is an attribute the runner provides
//! (position, normal, uv; `instance`, per copy), by name, with its type.

use super::pass::PassAt;
use crate::graph::builtins::Attribute;
use crate::graph::compiler::Compiler;
use crate::graph::error::GraphError;
use crate::shader::{EntryPoint, Shader};

impl Compiler<'_> {
    /// The attributes the vertex stage reads, by location.
    pub(super) fn check_vertex_inputs(
        &mut self,
        at: &PassAt,
        shader: &Shader,
        vertex: &EntryPoint,
    ) -> Vec<(u32, Attribute)> {
        let mut attributes = Vec::new();
        for input in &vertex.inputs {
            let message = match Attribute::from_name(&input.name) {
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
                wgsl: shader.span(0..0),
                wgsl_label: format!("in @vertex `{}`", vertex.name),
                help: None,
            });
        }
        attributes
    }
}
