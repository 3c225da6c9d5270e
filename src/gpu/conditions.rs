//! How a timing was taken: the adapter and its driver version, how uniform blocks were bound, and the build profile.
//!
//! Two timings are comparable only when all three agree: on Mesa before 23.1 the storage-uniform workaround
//! ([`super::workaround`]) costs shaders unequally (9× for a loop that reads uniforms, 1.2× for a blur), a different
//! driver version moves every pass, and the build profile moves the CPU side of a frame (and, on a CPU adapter,
//! nothing of the GPU side: lavapipe is a system library). Every figure the bench, `profile`, `render --timings` and
//! the hand-written comparison print carries one of these, and a ranking refuses points whose conditions differ.

use std::fmt;

use super::context::Gpu;

/// How uniform blocks reach the shaders.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum UniformBinding {
    /// As uniform buffers, as the shaders declare them.
    Uniform,
    /// As read-only storage buffers (the lavapipe workaround of [`super::workaround`]).
    Storage,
}

impl UniformBinding {
    /// The short name used in tables and CSV columns: `uniform` or `storage`.
    pub fn name(self) -> &'static str {
        match self {
            UniformBinding::Uniform => "uniform",
            UniformBinding::Storage => "storage",
        }
    }
}

/// The build profile of the code that recorded the frames: `release` or `debug` (from `debug_assertions`).
pub fn build_profile() -> &'static str {
    if cfg!(debug_assertions) { "debug" } else { "release" }
}

/// Everything a timing depends on besides the work itself.
#[derive(Clone, Debug, PartialEq, Eq, Hash)]
pub struct TimingConditions {
    /// The adapter's name, e.g. `llvmpipe (LLVM 19.1.7, 256 bits)`.
    pub adapter: String,
    /// The driver and its version, e.g. `llvmpipe Mesa 25.0.7-2~bpo12+1 (LLVM 19.1.7)`.
    pub driver: String,
    /// How uniform blocks were bound.
    pub uniforms: UniformBinding,
    /// `release` or `debug`.
    pub profile: &'static str,
}

impl TimingConditions {
    /// A one-line form for CSV cells and logs: `adapter; driver; uniforms bound as uniform; release build`.
    pub fn line(&self) -> String {
        self.to_string()
    }
}

impl fmt::Display for TimingConditions {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "{}; driver {}; uniform blocks bound as {}; {} build",
            self.adapter,
            self.driver,
            self.uniforms.name(),
            self.profile
        )
    }
}

/// Timings taken under different conditions were asked to be compared.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
#[error(
    "refusing to compare timings taken under different conditions: `{first_label}` was timed on {first} but \
     `{other_label}` on {other}; time both in one run (same adapter, driver, uniform binding and build)"
)]
pub struct MixedConditions {
    /// The first point's name.
    pub first_label: String,
    /// Its conditions.
    pub first: Box<TimingConditions>,
    /// The first point that differs.
    pub other_label: String,
    /// Its conditions.
    pub other: Box<TimingConditions>,
}

/// `Ok` when every labelled condition is equal to the first; else the first that differs. Unlabelled (`None`)
/// entries, such as a baseline that was never timed, are skipped.
pub fn same_conditions<'a>(
    items: impl IntoIterator<Item = (&'a str, Option<&'a TimingConditions>)>,
) -> Result<(), MixedConditions> {
    let mut first: Option<(&str, &TimingConditions)> = None;
    for (label, conditions) in items {
        let Some(conditions) = conditions else { continue };
        match first {
            None => first = Some((label, conditions)),
            Some((first_label, first_conditions)) if first_conditions != conditions => {
                return Err(MixedConditions {
                    first_label: first_label.to_owned(),
                    first: Box::new(first_conditions.clone()),
                    other_label: label.to_owned(),
                    other: Box::new(conditions.clone()),
                });
            }
            Some(_) => {}
        }
    }
    Ok(())
}

impl Gpu {
    /// The conditions every timing taken on this device is taken under.
    pub fn timing_conditions(&self) -> TimingConditions {
        let info = &self.info;
        let driver = if info.driver_info.is_empty() {
            info.driver.clone()
        } else {
            format!("{} {}", info.driver, info.driver_info)
        };
        TimingConditions {
            adapter: format!("{} ({:?}, {:?})", info.name, info.device_type, info.backend),
            driver,
            uniforms: if self.storage_uniforms { UniformBinding::Storage } else { UniformBinding::Uniform },
            profile: build_profile(),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn on(uniforms: UniformBinding, driver: &str) -> TimingConditions {
        TimingConditions {
            adapter: "llvmpipe (Cpu, Vulkan)".into(),
            driver: driver.into(),
            uniforms,
            profile: "release",
        }
    }

    #[test]
    fn equal_conditions_compare_and_a_difference_is_named() {
        let a = on(UniformBinding::Uniform, "llvmpipe Mesa 25.0.7");
        let b = on(UniformBinding::Storage, "llvmpipe Mesa 25.0.7");
        let c = on(UniformBinding::Uniform, "llvmpipe Mesa 22.3.6");
        assert_eq!(same_conditions([("x", Some(&a)), ("none", None), ("y", Some(&a))]), Ok(()));
        let err = same_conditions([("x", Some(&a)), ("y", Some(&b))]).unwrap_err();
        assert_eq!(err.other_label, "y");
        let text = err.to_string();
        assert!(text.contains("`x` was timed on") && text.contains("bound as uniform"), "{text}");
        assert!(text.contains("`y` on") && text.contains("bound as storage"), "{text}");
        assert!(same_conditions([("x", Some(&a)), ("z", Some(&c))]).is_err(), "a driver version differs");
    }

    #[test]
    fn the_line_names_adapter_driver_binding_and_profile() {
        let line = on(UniformBinding::Storage, "llvmpipe Mesa 22.3.6 (LLVM 15.0.6)").line();
        assert_eq!(
            line,
            "llvmpipe (Cpu, Vulkan); driver llvmpipe Mesa 22.3.6 (LLVM 15.0.6); uniform blocks bound as storage; \
             release build"
        );
    }
}
