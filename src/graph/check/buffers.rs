//! Storage buffers: each `var<storage, ..>` array of the shader binds the file's buffer of its name (or the one
//! `bind` renames it to); a `read` buffer must be in the pass's `reads`, a `read_write` one in its `writes` (compute
//! passes only: a raster pass's storage is read-only); the element type and a fixed array length must be the file's.
//! A buffer the pass lists but the shader never declares is an error too: it would be bound to nothing.

use super::pass::PassAt;
use crate::graph::compiler::Compiler;
use crate::graph::error::GraphError;
use crate::graph::plan::{BufferBindingPlan, BufferId};
use crate::graph::resolve::Tables;
use crate::shader::{Shader, StorageBufferBinding, ValueType};
use crate::spec::Element;

impl Compiler<'_> {
    /// Each storage-buffer global of the shader with the buffer it binds.
    pub(super) fn check_buffers(&mut self, at: &PassAt, tables: &Tables, shader: &Shader) -> Vec<BufferBindingPlan> {
        let mut bound = Vec::new();
        for binding in &shader.interface.storage_buffers {
            if let Some(buffer) = self.bind_buffer(at, tables, shader, binding) {
                bound.push(BufferBindingPlan { slot: binding.slot, buffer, writable: binding.writable });
            }
        }
        let common = &at.spec.common;
        for (field, list) in [("reads", &common.reads), ("writes", &common.writes)] {
            for (i, name) in list.iter().enumerate() {
                if let Some(b) = tables.buffer(name)
                    && !bound.iter().any(|p| p.buffer == b)
                    && self.errors.len() == at.errors_before
                {
                    self.invalid(
                        self.span(&at.base.field(field).index(i)),
                        format!(
                            "pass `{}` lists buffer `{name}`, but its shader declares no storage array of that name",
                            at.name()
                        ),
                        "listed here",
                        Some("declare `var<storage, read> NAME: array<..>` (or `read_write` in a compute pass)".into()),
                    );
                }
            }
        }
        bound
    }

    /// The buffer one storage global binds, or `None` with an error naming both sides.
    fn bind_buffer(
        &mut self,
        at: &PassAt,
        tables: &Tables,
        shader: &Shader,
        binding: &StorageBufferBinding,
    ) -> Option<BufferId> {
        let wgsl = shader.span(binding.span.clone());
        let name = at.spec.common.bind.get(&binding.name).unwrap_or(&binding.name);
        let Some(b) = tables.buffer(name) else {
            let names = tables.buffers.iter().map(|b| b.name.as_str());
            let context = Some((self.span(&at.base.field("reads")), format!("pass `{}`", at.name())));
            self.unknown("buffer", name, wgsl, names, context);
            return None;
        };
        let spec = tables.buffers[b.0].spec;
        let common = &at.spec.common;
        let (field, listed) = if binding.writable { ("writes", &common.writes) } else { ("reads", &common.reads) };
        let mismatch = |message: String, ron_label: &str, help: Option<String>| GraphError::Mismatch {
            message,
            ron: self.span(&at.base.field(field)),
            ron_label: ron_label.into(),
            wgsl: wgsl.clone(),
            wgsl_label: binding.wgsl(),
            help,
        };
        let error = if binding.writable && !at.is_compute() {
            Some(mismatch(
                format!("pass `{}` is a {} pass: its storage buffers are read-only", at.name(), at.spec.kind_name()),
                "this pass",
                Some("declare it `var<storage, read>`, or write it in a Compute pass".into()),
            ))
        } else if !listed.iter().any(|n| n == name) {
            Some(mismatch(
                format!(
                    "shader {} buffer `{name}`, which pass `{}` does not list in `{field}`",
                    if binding.writable { "writes" } else { "reads" },
                    at.name()
                ),
                &format!("pass `{}` {field} these", at.name()),
                Some(format!("add \"{name}\" to `{field}`")),
            ))
        } else if !element_matches(spec.element, &binding.element) {
            Some(mismatch(
                format!(
                    "buffer `{name}` holds {:?} elements; the shader declares {}",
                    spec.element,
                    binding.element.wgsl()
                ),
                &format!("{field} `{name}`"),
                Some(format!(
                    "declare `array<{}>`, or give the buffer `element: ..` of the shader's type",
                    element_wgsl(spec.element)
                )),
            ))
        } else if binding.length.is_some_and(|n| n != spec.length) {
            Some(mismatch(
                format!(
                    "buffer `{name}` has {} elements; the shader's array has {}",
                    spec.length,
                    binding.length.unwrap_or(0)
                ),
                &format!("{field} `{name}`"),
                Some("give both the same length, or declare a runtime-sized `array<T>`".into()),
            ))
        } else {
            None
        };
        match error {
            Some(error) => {
                self.errors.push(error);
                None
            }
            None => Some(b),
        }
    }
}

/// Whether a WGSL element type is the file's element type.
fn element_matches(element: Element, wgsl: &ValueType) -> bool {
    matches!(
        (element, wgsl),
        (Element::U32, ValueType::U32)
            | (Element::I32, ValueType::I32)
            | (Element::F32, ValueType::F32)
            | (Element::Vec2, ValueType::Vec2F)
            | (Element::Vec4, ValueType::Vec4F)
    )
}

/// The WGSL spelling of an element type.
fn element_wgsl(element: Element) -> &'static str {
    match element {
        Element::U32 => "u32",
        Element::I32 => "i32",
        Element::F32 => "f32",
        Element::Vec2 => "vec2<f32>",
        Element::Vec4 => "vec4<f32>",
    }
}
