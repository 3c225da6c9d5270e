//! Values serde accepts but nothing can use: NaN and infinite numbers (RON reads `NaN` and `inf`) in colours,
//! clear values, constant texture content and uniform vectors, each an error at its own place in the file.
//! (F32 uniform values and ranges are checked by the graph compiler; camera and transforms by the scene builder.)

use codespan_reporting::diagnostic::Diagnostic;

use super::{Document, PipelineSpec, SceneSource, SpecPath, TextureInit, UniformSpec};
use crate::diag::{self, FileId, Span};

fn finite(values: impl IntoIterator<Item = f64>) -> bool {
    values.into_iter().all(f64::is_finite)
}

fn not_finite(at: Span, what: String) -> Diagnostic<FileId> {
    Diagnostic::error()
        .with_message(format!("{what} must be finite (not NaN or infinite)"))
        .with_labels(vec![diag::primary(&at, "here")])
}

/// Errors for every non-finite colour, clear value, constant texture content and uniform vector of a pipeline file.
pub fn pipeline_values(doc: &Document<PipelineSpec>) -> Vec<Diagnostic<FileId>> {
    let root = SpecPath::root();
    let mut errors = Vec::new();
    for (name, texture) in &doc.value.textures {
        if let Some(TextureInit::Constant(value)) = &texture.init
            && !finite(value.map(f64::from))
        {
            let at = doc.span(&root.field("textures").key(name).field("init"));
            errors.push(not_finite(at, format!("texture `{name}`: the constant content")));
        }
    }
    for (name, uniform) in &doc.value.uniforms {
        let values: Vec<f64> = match uniform {
            UniformSpec::F32 { min, max, step, .. } => {
                [min, max, step].into_iter().flatten().map(|v| f64::from(*v)).collect()
            }
            UniformSpec::Vec2 { value } => value.map(f64::from).to_vec(),
            UniformSpec::Vec3 { value } => value.map(f64::from).to_vec(),
            UniformSpec::Vec4 { value } | UniformSpec::Color { value } => value.map(f64::from).to_vec(),
            UniformSpec::I32 { .. } | UniformSpec::U32 { .. } | UniformSpec::Bool { .. } => Vec::new(),
        };
        if !finite(values) {
            let at = doc.span(&root.field("uniforms").key(name));
            errors.push(not_finite(at, format!("uniform `{name}`: every component and bound")));
        }
    }
    for (index, pass) in doc.value.passes.iter().enumerate() {
        if let super::PassKind::Scene { clear, .. } = &pass.kind
            && !finite(*clear)
        {
            let at = doc.span(&root.field("passes").index(index).field("clear"));
            errors.push(not_finite(at, format!("pass `{}`: the clear value", pass.common.name)));
        }
    }
    errors
}

/// Errors for a non-finite light colour or object colour of a scene.
pub fn scene_values(scene: &SceneSource) -> Vec<Diagnostic<FileId>> {
    let root = SpecPath::root();
    let mut errors = Vec::new();
    if !finite(scene.spec.light.color.map(f64::from)) {
        errors.push(not_finite(scene.span(&root.field("light").field("color")), "the light colour".to_owned()));
    }
    for (index, object) in scene.spec.objects.iter().enumerate() {
        if let Some(color) = object.color
            && !finite(color.map(f64::from))
        {
            let at = scene.span(&root.field("objects").index(index).field("color"));
            errors.push(not_finite(at, format!("object {index}: the colour")));
        }
    }
    errors
}
