//! What a shader's function bodies do that its declarations do not say: mip levels named by a constant
//! (`textureSampleLevel(t, s, uv, 3.0)`, `textureLoad(t, xy, 3)`), which the graph checks against the texture's level
//! count, and whether a vertex stage reads `@builtin(instance_index)`.

use std::ops::Range;

use naga::{Binding, BuiltIn, Expression, Handle, Literal, SampleLevel, ShaderStage, TypeInner};

/// A sample or load of a texture global at a mip level the shader fixes with a constant.
#[derive(Clone, Debug, PartialEq)]
pub struct ConstantLevel {
    /// The texture global's name.
    pub texture: String,
    /// The level (a float level as written, e.g. `3.0`; an integer level exactly).
    pub level: f64,
    /// Byte range of the call in the expanded source.
    pub span: Range<usize>,
}

/// Every sample and load of a texture global at a constant mip level, in every function of `module`.
pub fn constant_levels(module: &naga::Module) -> Vec<ConstantLevel> {
    let mut found = Vec::new();
    let functions = module.functions.iter().map(|(_, f)| f).chain(module.entry_points.iter().map(|e| &e.function));
    for function in functions {
        for (handle, expression) in function.expressions.iter() {
            let (image, level) = match expression {
                Expression::ImageSample { image, level: SampleLevel::Exact(level), .. } => (*image, *level),
                Expression::ImageLoad { image, level: Some(level), .. } => (*image, *level),
                _ => continue,
            };
            let Expression::GlobalVariable(global) = function.expressions[image] else { continue };
            let Some(value) = constant_value(module, &function.expressions, level) else { continue };
            let texture = module.global_variables[global].name.clone().unwrap_or_default();
            let span = function.expressions.get_span(handle).to_range().unwrap_or(0..0);
            found.push(ConstantLevel { texture, level: value, span });
        }
    }
    found
}

/// The value of a level expression when it is a literal or a module constant (followed through conversions).
fn constant_value(
    module: &naga::Module,
    expressions: &naga::Arena<Expression>,
    handle: Handle<Expression>,
) -> Option<f64> {
    match &expressions[handle] {
        Expression::Literal(literal) => literal_value(*literal),
        Expression::Constant(constant) => {
            constant_value(module, &module.global_expressions, module.constants[*constant].init)
        }
        Expression::As { expr, convert: Some(_), .. } => constant_value(module, expressions, *expr),
        _ => None,
    }
}

fn literal_value(literal: Literal) -> Option<f64> {
    Some(match literal {
        Literal::F32(v) => f64::from(v),
        Literal::F64(v) => v,
        Literal::U32(v) => f64::from(v),
        Literal::I32(v) => f64::from(v),
        Literal::U64(v) => v as f64,
        Literal::I64(v) => v as f64,
        Literal::AbstractInt(v) => v as f64,
        Literal::AbstractFloat(v) => v,
        _ => return None,
    })
}

/// Where a vertex entry point takes `@builtin(instance_index)` (as an argument or a member of an argument struct):
/// the byte range of the first `instance_index` in `text` (naga keeps no span of an argument), or `None`.
pub fn instance_index_input(module: &naga::Module, text: &str) -> Option<Range<usize>> {
    let is_instance = |b: Option<&Binding>| matches!(b, Some(Binding::BuiltIn(BuiltIn::InstanceIndex)));
    let takes = |binding: Option<&Binding>, ty: Handle<naga::Type>| {
        is_instance(binding)
            || match &module.types[ty].inner {
                TypeInner::Struct { members, .. } => members.iter().any(|m| is_instance(m.binding.as_ref())),
                _ => false,
            }
    };
    let vertex = module.entry_points.iter().filter(|e| e.stage == ShaderStage::Vertex);
    let mut arguments = vertex.flat_map(|e| e.function.arguments.iter());
    if !arguments.any(|a| takes(a.binding.as_ref(), a.ty)) {
        return None;
    }
    let name = "instance_index";
    Some(text.find(name).map_or(0..0, |at| at..at + name.len()))
}
