//! From a loaded pipeline file and its shaders' reflection to a [`Plan`]: the stages in a line, each a function of
//! the last one's value — `resolve` (names → handles: `Resolved`), `limits` (the device limits the textures and
//! passes must fit), `check` (every pass against its shader: `Checked`), `cull` (what the output needs: `Kept`),
//! `schedule` (order and ping-pong: `Scheduled`), `assemble` (the `Plan`). The shared state is `compiler`.

use super::cache::ShaderCache;
use super::compiler::Compiler;
pub use super::compiler::{
    CompileOptions, MAX_PLAN_BYTES, MAX_REPEAT, MAX_TEXTURE_SIDE, default_samplers, uniform_type,
};
use super::error::{GraphError, Warning};
use super::plan::Plan;
use super::{check, cull, limits, resolve, schedule};
use crate::diag::Report;
use crate::spec::LoadedPipeline;

/// A successful compile.
#[derive(Clone, Debug)]
pub struct Compiled {
    /// The plan.
    pub plan: Plan,
    /// Things that are legal but look unintended.
    pub warnings: Vec<Warning>,
}

/// Compiles with a fresh shader cache.
pub fn compile(pipeline: &LoadedPipeline, options: &CompileOptions) -> Result<Compiled, Report> {
    compile_with_cache(pipeline, options, &mut ShaderCache::default())
}

/// Compiles, loading shaders through `cache`.
pub fn compile_with_cache(
    pipeline: &LoadedPipeline,
    options: &CompileOptions,
    cache: &mut ShaderCache,
) -> Result<Compiled, Report> {
    cache.begin_compile();
    let mut compiler = Compiler { pipeline, options, errors: Vec::new(), warnings: Vec::new() };
    let plan = run(&mut compiler, cache);
    let report = |compiler: Compiler| {
        let mut diagnostics: Vec<_> = compiler.errors.iter().map(GraphError::to_diagnostic).collect();
        diagnostics.extend(compiler.warnings.iter().map(Warning::to_diagnostic));
        Report { diagnostics, sources: pipeline.sources.clone() }
    };
    match plan {
        Some(plan) if compiler.errors.is_empty() => Ok(Compiled { plan, warnings: compiler.warnings }),
        _ => Err(report(compiler)),
    }
}

/// The stages in order; `None` when one of them failed (the errors say why).
pub(super) fn run(compiler: &mut Compiler, cache: &mut ShaderCache) -> Option<Plan> {
    let resolved: resolve::Resolved = compiler.resolve()?;
    limits::check(compiler, &resolved.tables.textures);
    // Every enabled pass is checked, whether or not it survives culling: `check` must see all.
    let checked: Vec<Option<check::Checked>> = compiler.check_passes(&resolved.tables, cache);
    if !compiler.errors.is_empty() {
        return None;
    }
    let kept: cull::Kept = cull::needed(&checked, &resolved);
    let scheduled: schedule::Scheduled = compiler.schedule(&resolved, &checked, &kept);
    if !compiler.errors.is_empty() {
        return None;
    }
    compiler.assemble(resolved, scheduled)
}
