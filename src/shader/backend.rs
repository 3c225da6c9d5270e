//! The backend `render` runs, run by `check` too: on Vulkan (the backend the runner uses on Linux) the GPU layer
//! hands the validated naga module to naga's SPIR-V writer, which can fail, or panic, on a module naga's validator
//! accepts (naga 30's GLSL front end with a vector component passed as an `inout` argument, `pMod1(q.z, 2.5)`:
//! "Expression [N] is not cached!"). Each entry point is written as the Vulkan layer writes it (overrides processed,
//! one entry point per module); an error or a panic becomes a [`ShaderError::Backend`] at the expression it names,
//! where it names one.

use naga::valid::ModuleInfo;

use super::{ExpandedSource, Language, ShaderError};
use crate::diag::Span;

/// Writes every entry point of `module` with naga's SPIR-V backend; the first failure, located.
pub(super) fn check_spirv(
    source: &ExpandedSource,
    language: Language,
    module: &naga::Module,
    info: &ModuleInfo,
) -> Result<(), ShaderError> {
    let mut options = naga::back::spv::Options::default();
    options.bounds_check_policies.index = naga::proc::BoundsCheckPolicy::Restrict;
    options.bounds_check_policies.buffer = naga::proc::BoundsCheckPolicy::Restrict;
    options.bounds_check_policies.image_load = naga::proc::BoundsCheckPolicy::Restrict;
    for entry in &module.entry_points {
        let stage = Some((entry.stage, entry.name.as_str()));
        // Overrides without a default get their values from the pipeline at render time: that is render's to check.
        let Ok((module, info)) =
            naga::back::pipeline_constants::process_overrides(module, info, stage, &Default::default())
        else {
            continue;
        };
        let pipeline = naga::back::spv::PipelineOptions { shader_stage: entry.stage, entry_point: entry.name.clone() };
        let written =
            crate::process::catch_panic(|| naga::back::spv::write_vec(&module, &info, &options, Some(&pipeline)));
        let reason = match written {
            Ok(Ok(_)) => continue,
            Ok(Err(error)) => error.to_string(),
            // A panic (a naga bug), caught: its text.
            Err(panic) => panic,
        };
        let message = format!("naga's SPIR-V backend cannot compile entry point `{}`", entry.name);
        let label = expression_named(source, &module, &reason).unwrap_or_else(|| {
            (Span::new(source.root, 0..0), "naga names no expression; the shader is here".to_owned())
        });
        return Err(ShaderError::Backend {
            language: language.name(),
            message: format!("{message}: {reason}"),
            labels: vec![label],
            notes: vec![
                "`check` runs the backend `render` runs on Vulkan: this shader validates, but cannot be compiled"
                    .to_owned(),
                "help: a known case (a naga bug) is a vector component passed as an `inout` or `out` argument \
                 (`f(v.z)` in GLSL): copy the component to a local, pass the local and assign it back"
                    .to_owned(),
            ],
        });
    }
    Ok(())
}

/// The expression a backend message names (`Expression [N]`): its span in the first function that has an
/// expression N with a span, a component access (`v.z`, `v[i]`) preferred; with the source text it covers.
fn expression_named(source: &ExpandedSource, module: &naga::Module, reason: &str) -> Option<(Span, String)> {
    let after = reason.split("Expression [").nth(1)?;
    let index: usize = after.split(']').next()?.trim().parse().ok()?;
    let functions = module.functions.iter().map(|(_, f)| f).chain(module.entry_points.iter().map(|e| &e.function));
    let mut found: Option<(std::ops::Range<usize>, bool)> = None;
    for function in functions {
        let Some((handle, expression)) = function.expressions.iter().nth(index) else { continue };
        let Some(range) = function.expressions.get_span(handle).to_range().filter(|r| !r.is_empty()) else {
            continue;
        };
        let access = matches!(expression, naga::Expression::Access { .. } | naga::Expression::AccessIndex { .. });
        if found.as_ref().is_none_or(|(_, was_access)| access && !was_access) {
            found = Some((range, access));
        }
    }
    let (range, _) = found?;
    let snippet: String = source.text.get(range.clone()).unwrap_or("").chars().take(60).collect();
    Some((source.map(range), format!("naga's SPIR-V backend cannot write this expression (`{snippet}`)")))
}
