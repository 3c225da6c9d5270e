//! Driver workarounds, each with the driver versions it applies to and how to turn it off.
//!
//! **Uniform blocks as read-only storage buffers on lavapipe before Mesa 23.1.** lavapipe "inlines" uniform values
//! that a shader compares against in `if` and loop conditions (its `lvp_inline_uniforms`, for shaders over 100 SSA
//! values): every time a pipeline or descriptor set is bound, Mesa 22.x reads the bound uniform buffer, clones the
//! shader, folds the values in and JIT-compiles a new variant, and never frees the one it replaces (23.1 added a
//! cache of variants keyed by the values). Each frame binds each pipeline again, so an SSAO shader (a loop bounded
//! by `ssao_samples`, a test against `ssao_threshold`) was recompiled every frame: ~3 ms of JIT per frame and
//! ~0.7 MB that never came back (docs/memory-and-timing.md). Loads from storage buffers are not inlined, and a
//! WGSL struct has the same member offsets in both address spaces, so the runner rewrites `var<uniform>` to
//! `var<storage, read>` in the module it hands to wgpu and binds the same buffers as read-only storage; the shader
//! source, the reflection and the bytes written are unchanged. `PIPEWRIGHT_STORAGE_UNIFORMS=0` turns it off,
//! `=1` forces it on any adapter.

/// The environment variable that overrides [`storage_uniforms_needed`].
pub const STORAGE_UNIFORMS_ENV: &str = "PIPEWRIGHT_STORAGE_UNIFORMS";

/// The first Mesa release whose lavapipe caches inlined-uniform variants (and so no longer leaks one per bind).
const FIXED_IN_MESA: (u32, u32) = (23, 1);

/// `(major, minor)` of the Mesa release in a Vulkan driver-info string such as `Mesa 22.3.6 (LLVM 15.0.6)`.
pub fn mesa_version(driver_info: &str) -> Option<(u32, u32)> {
    let rest = &driver_info[driver_info.find("Mesa ")? + 5..];
    let mut parts = rest.split(|c: char| !c.is_ascii_digit());
    let major = parts.next()?.parse().ok()?;
    let minor = parts.next()?.parse().ok()?;
    Some((major, minor))
}

/// Whether uniform blocks must be bound as storage buffers on this adapter: lavapipe (driver `llvmpipe`) from a
/// Mesa before 23.1, or an unparsable Mesa version on lavapipe (safe side). `override_value` is the environment
/// variable's value: `0` never, `1` always.
pub fn storage_uniforms_needed(driver: &str, driver_info: &str, override_value: Option<&str>) -> bool {
    match override_value {
        Some("0") => return false,
        Some("1") => return true,
        _ => {}
    }
    driver.eq_ignore_ascii_case("llvmpipe") && mesa_version(driver_info).is_none_or(|v| v < FIXED_IN_MESA)
}

/// Rewrites every `var<uniform>` of `module` (and every pointer type into the uniform address space) to read-only
/// storage. Member offsets are the struct type's, shared by both address spaces, so the buffer bytes are the same.
pub fn uniforms_to_storage(module: &mut naga::Module) {
    let storage = naga::AddressSpace::Storage { access: naga::StorageAccess::LOAD };
    for (_, global) in module.global_variables.iter_mut() {
        if global.space == naga::AddressSpace::Uniform {
            global.space = storage;
        }
    }
    // Types are interned in a unique arena: rebuild it with the pointer spaces replaced (handles keep their order).
    let mut types = naga::UniqueArena::new();
    for (_, ty) in module.types.iter() {
        let mut ty = ty.clone();
        match &mut ty.inner {
            naga::TypeInner::Pointer { space, .. } | naga::TypeInner::ValuePointer { space, .. }
                if *space == naga::AddressSpace::Uniform =>
            {
                *space = storage;
            }
            _ => {}
        }
        types.insert(ty, naga::Span::UNDEFINED);
    }
    if types.len() == module.types.len() {
        module.types = types;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn mesa_versions_are_read_from_driver_info() {
        assert_eq!(mesa_version("Mesa 22.3.6 (LLVM 15.0.6)"), Some((22, 3)));
        assert_eq!(mesa_version("Mesa 23.1.0-devel (git-1234)"), Some((23, 1)));
        assert_eq!(mesa_version("NVIDIA 550.54"), None);
        assert_eq!(mesa_version("Mesa x"), None);
    }

    #[test]
    fn the_workaround_applies_to_old_lavapipe_only_unless_overridden() {
        assert!(storage_uniforms_needed("llvmpipe", "Mesa 22.3.6 (LLVM 15.0.6)", None));
        assert!(!storage_uniforms_needed("llvmpipe", "Mesa 23.1.2 (LLVM 15.0.7)", None));
        assert!(!storage_uniforms_needed("llvmpipe", "Mesa 24.0.5", None));
        assert!(storage_uniforms_needed("llvmpipe", "something else", None), "unknown version: safe side");
        assert!(!storage_uniforms_needed("NVIDIA", "550.54", None));
        assert!(!storage_uniforms_needed("llvmpipe", "Mesa 22.3.6", Some("0")));
        assert!(storage_uniforms_needed("NVIDIA", "550.54", Some("1")));
    }

    #[test]
    fn uniform_blocks_become_read_only_storage_with_the_same_offsets() {
        let wgsl = r#"
            struct P { a: f32, b: vec3<f32>, n: u32 }
            @group(0) @binding(0) var<uniform> u: P;
            @fragment fn main() -> @location(0) vec4<f32> {
                var s = 0.0;
                for (var i = 0u; i < u.n; i++) { s += u.a; }
                return vec4<f32>(s, u.b);
            }
        "#;
        let mut module = naga::front::wgsl::parse_str(wgsl).expect("parses");
        let before = offsets(&module);
        uniforms_to_storage(&mut module);
        let spaces: Vec<_> = module.global_variables.iter().map(|(_, g)| g.space).collect();
        assert_eq!(spaces, vec![naga::AddressSpace::Storage { access: naga::StorageAccess::LOAD }]);
        assert!(
            module
                .types
                .iter()
                .all(|(_, t)| !matches!(t.inner, naga::TypeInner::Pointer { space: naga::AddressSpace::Uniform, .. }))
        );
        assert_eq!(offsets(&module), before);
        naga::valid::Validator::new(naga::valid::ValidationFlags::all(), naga::valid::Capabilities::default())
            .validate(&module)
            .expect("the rewritten module validates");
    }

    fn offsets(module: &naga::Module) -> Vec<u32> {
        module
            .types
            .iter()
            .filter_map(|(_, t)| match &t.inner {
                naga::TypeInner::Struct { members, .. } => Some(members.iter().map(|m| m.offset)),
                _ => None,
            })
            .flatten()
            .collect()
    }
}
