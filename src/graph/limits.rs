//! The plan against the device limits ([`crate::limits`]) before the GPU sees it: texture sides, colour targets (or
//! storage textures of a compute pass) and sampled textures per pass, as errors at the texture or pass. Mesh buffer sizes are checked in
//! [`crate::scene::limits`].

pub use crate::limits::{DeviceLimits, LimitsSource};

use super::compiler::Compiler;
use super::error::GraphError;
use super::plan::LogicalTexture;
use crate::spec::{LoadedPipeline, PassKind, SpecPath};

/// The limits stage, after `resolve`: records [`check_plan_limits`]'s errors for the resolved textures.
pub(super) fn check(compiler: &mut Compiler, textures: &[LogicalTexture]) {
    let errors = check_plan_limits(compiler.pipeline, &compiler.options.limits, textures);
    compiler.errors.extend(errors);
}

/// Errors for textures larger than the device allows, and passes with more targets or reads than it allows.
pub fn check_plan_limits(
    pipeline: &LoadedPipeline,
    limits: &DeviceLimits,
    textures: &[LogicalTexture],
) -> Vec<GraphError> {
    let root = SpecPath::root();
    let doc = &pipeline.doc;
    let mut errors = Vec::new();
    let max = limits.max_texture_side;
    for texture in textures {
        let (width, height) = texture.size;
        // Sides past the compiler's absolute maximum already have their own error.
        if (width > max || height > max) && width.max(height) <= super::compiler::MAX_TEXTURE_SIDE {
            errors.push(GraphError::Invalid {
                message: format!(
                    "texture `{}` would be {width}×{height} pixels, above {max} pixels per side ({})",
                    texture.name,
                    limits.describe()
                ),
                at: doc.span(&root.field("textures").key(&texture.name)),
                label: "this texture".into(),
                help: Some("use a smaller --size, a smaller `Relative` scale or `Absolute` size".into()),
            });
        }
    }
    for (index, pass) in doc.value.passes.iter().enumerate() {
        let at = root.field("passes").index(index);
        let common = &pass.common;
        // One count against one limit: `what` says it given the count and the limit.
        let mut over =
            |count: usize, max: u32, field: &str, what: &dyn Fn(usize, u32) -> String, label: &str, help: &str| {
                if count > max as usize {
                    errors.push(GraphError::Invalid {
                        message: format!("pass `{}` {} ({})", common.name, what(count, max), limits.describe()),
                        at: doc.span(&at.field(field)),
                        label: label.into(),
                        help: Some(help.into()),
                    });
                }
            };
        let textures = |names: &[String]| names.iter().filter(|n| !doc.value.buffers.contains_key(*n)).count();
        let buffers = common.reads.len() + common.writes.len() - textures(&common.reads) - textures(&common.writes);
        over(
            buffers,
            limits.max_storage_buffers,
            "reads",
            &|n, m| format!("binds {n} storage buffers; at most {m} are allowed in one stage"),
            "these buffers",
            "pack buffers together or split the pass",
        );
        if let PassKind::Compute { .. } = pass.kind {
            over(
                textures(&common.writes),
                limits.max_storage_textures,
                "writes",
                &|n, m| format!("writes {n} storage textures; at most {m} are allowed in one stage"),
                "these textures",
                "split the pass in two",
            );
        } else {
            over(
                textures(&common.writes),
                limits.max_color_attachments,
                "writes",
                &|n, m| format!("writes {n} colour targets; at most {m} are allowed"),
                "these targets",
                "split the pass in two",
            );
        }
        over(
            textures(&common.reads),
            limits.max_sampled_textures,
            "reads",
            &|n, m| format!("reads {n} textures; at most {m} may be sampled in one stage"),
            "these textures",
            "pack textures together or split the pass",
        );
    }
    errors
}
