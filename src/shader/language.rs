//! Which front end reads a shader: WGSL, or GLSL through naga's GLSL front end with the stage its file extension
//! names (`.frag`, `.comp`, `.vert`) or, for `.glsl`, the stage of the pass that runs it.

use std::path::Path;

use naga::ShaderStage;

use super::error::ShaderError;
use crate::diag::Span;

/// The stages a pass kind runs from its shader (what decides a `.glsl` file's stage).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum PassStages {
    /// A Fullscreen pass: a fragment stage (the runner supplies the vertex stage).
    Fragment,
    /// A Compute pass: a compute stage.
    Compute,
    /// A Scene pass: a vertex and a fragment stage from one module.
    VertexFragment,
}

/// The language a shader is written in, as its front end reads it.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Language {
    /// WGSL (any extension but the GLSL ones): every entry point of the module.
    Wgsl,
    /// GLSL of one stage: a module with the one entry point `main`.
    Glsl(ShaderStage),
}

impl Language {
    /// The name used in messages (`WGSL`, `GLSL`).
    pub fn name(self) -> &'static str {
        match self {
            Language::Wgsl => "WGSL",
            Language::Glsl(_) => "GLSL",
        }
    }
}

/// The GLSL extensions and the stage each names (`.glsl` has none: the pass decides).
const GLSL_EXTENSIONS: [(&str, Option<ShaderStage>); 4] = [
    ("frag", Some(ShaderStage::Fragment)),
    ("comp", Some(ShaderStage::Compute)),
    ("vert", Some(ShaderStage::Vertex)),
    ("glsl", None),
];

/// Whether `path` names a GLSL file (by its extension, case-insensitively).
pub fn is_glsl(path: &Path) -> bool {
    glsl_extension(path).is_some()
}

fn glsl_extension(path: &Path) -> Option<Option<ShaderStage>> {
    let extension = path.extension()?.to_str()?.to_ascii_lowercase();
    GLSL_EXTENSIONS.iter().find(|(name, _)| *name == extension).map(|(_, stage)| *stage)
}

/// The language of the shader at `path`, run by a pass of `stages`. A GLSL module has one stage, so a GLSL shader
/// in a Scene pass (which needs a vertex and a fragment stage from one module) is refused, located at `named_at`
/// (where the pipeline names the shader) or else at the start of `root` (the shader itself).
pub fn language(
    path: &Path,
    stages: PassStages,
    named_at: Option<&Span>,
    root: &Span,
) -> Result<Language, ShaderError> {
    let Some(stage) = glsl_extension(path) else { return Ok(Language::Wgsl) };
    if stages == PassStages::VertexFragment {
        return Err(ShaderError::Unsupported {
            message: "a GLSL shader cannot run in a Scene pass: a GLSL module has one stage, and a Scene pass needs a \
                      vertex and a fragment stage from one module"
                .to_owned(),
            at: named_at.unwrap_or(root).clone(),
            label: "a GLSL shader in a Scene pass".to_owned(),
            help: Some(
                "write the Scene pass's shader in WGSL (`@vertex` and `@fragment` in one file); GLSL runs in \
                 Fullscreen (`.frag`) and Compute (`.comp`) passes"
                    .to_owned(),
            ),
        });
    }
    Ok(Language::Glsl(stage.unwrap_or(match stages {
        PassStages::Compute => ShaderStage::Compute,
        PassStages::Fragment | PassStages::VertexFragment => ShaderStage::Fragment,
    })))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_extension_names_the_stage_and_glsl_takes_the_pass_s() {
        let root = Span::new(0, 0..0);
        let of = |path: &str, stages| language(Path::new(path), stages, None, &root).ok();
        assert_eq!(of("a.wgsl", PassStages::VertexFragment), Some(Language::Wgsl));
        assert_eq!(of("a.frag", PassStages::Compute), Some(Language::Glsl(ShaderStage::Fragment)));
        assert_eq!(of("a.COMP", PassStages::Fragment), Some(Language::Glsl(ShaderStage::Compute)));
        assert_eq!(of("a.vert", PassStages::Fragment), Some(Language::Glsl(ShaderStage::Vertex)));
        assert_eq!(of("a.glsl", PassStages::Fragment), Some(Language::Glsl(ShaderStage::Fragment)));
        assert_eq!(of("a.glsl", PassStages::Compute), Some(Language::Glsl(ShaderStage::Compute)));
        assert_eq!(of("a.frag", PassStages::VertexFragment), None, "GLSL in a Scene pass is refused");
        assert!(!is_glsl(Path::new("glsl")) && is_glsl(Path::new("x/y.glsl")));
    }
}
