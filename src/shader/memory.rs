//! Per-invocation memory: naga accepts a function-local or `var<private>` array of any size (`array<f32, 100000000>`),
//! and the driver then needs that much memory for every invocation (lavapipe grew past 2 GiB, or ran for minutes).
//! Each such variable is held to [`MAX_INVOCATION_VARIABLE_BYTES`], located at its declaration.

use super::{ExpandedSource, ShaderError};

/// Most bytes one function-local or private variable may have. 64 KiB is 16,384 `f32`s, far more than GPUs keep per
/// invocation without spilling to memory; large data belongs in a storage buffer or a texture.
pub const MAX_INVOCATION_VARIABLE_BYTES: u64 = 64 << 10;

/// The first function-local or private variable of `module` larger than [`MAX_INVOCATION_VARIABLE_BYTES`].
pub(super) fn check_invocation_memory(source: &ExpandedSource, module: &naga::Module) -> Result<(), ShaderError> {
    let ctx = module.to_ctx();
    // A size past naga's own type limit counts as too large.
    let size = |ty: naga::Handle<naga::Type>| module.types[ty].inner.try_size(ctx).map_or(u64::MAX, u64::from);
    let privates = module
        .global_variables
        .iter()
        .filter(|(_, v)| v.space == naga::AddressSpace::Private)
        .map(|(h, v)| ("private", v.name.clone(), size(v.ty), module.global_variables.get_span(h)));
    let functions = module.functions.iter().map(|(_, f)| f).chain(module.entry_points.iter().map(|e| &e.function));
    let locals = functions.flat_map(|f| {
        f.local_variables
            .iter()
            .map(move |(h, v)| ("function-local", v.name.clone(), size(v.ty), f.local_variables.get_span(h)))
    });
    let too_big = privates.chain(locals).find(|(_, _, bytes, _)| *bytes > MAX_INVOCATION_VARIABLE_BYTES);
    let Some((kind, name, bytes, span)) = too_big else { return Ok(()) };
    let name = name.unwrap_or_else(|| "(unnamed)".to_owned());
    Err(ShaderError::Unsupported {
        message: format!(
            "{kind} variable `{name}` needs {bytes} bytes per invocation, more than the {MAX_INVOCATION_VARIABLE_BYTES} \
             a shader variable may have"
        ),
        at: source.map(span.to_range().unwrap_or(0..0)),
        label: format!("{bytes} bytes for every invocation"),
        help: Some("keep large data in a storage buffer or a texture, or make the array smaller".to_owned()),
    })
}
