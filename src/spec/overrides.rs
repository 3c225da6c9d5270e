//! `--set name=value`: overriding a uniform's value from the command line (or a sweep).

use super::{PipelineSpec, UniformSpec};

/// Why a `--set` (or a sweep's setting) was refused.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum UniformError {
    /// The pipeline has no uniform of this name.
    #[error("no uniform named `{name}`{hint}")]
    NoUniform {
        /// The name asked for.
        name: String,
        /// ` (did you mean `x`?)`, or empty.
        hint: String,
    },
    /// The text does not parse as the uniform's type.
    #[error("`{text}` is not {kind} for `{name}`")]
    NotA {
        /// The value as written.
        text: String,
        /// What it should be, in words (`an f32`, `true/false`, `a list of finite numbers`).
        kind: &'static str,
        /// The uniform.
        name: String,
    },
    /// A vector uniform given the wrong number of components.
    #[error("`{name}` takes {want} components, `{text}` has {got}")]
    Components {
        /// The uniform.
        name: String,
        /// Components it takes.
        want: usize,
        /// The value as written.
        text: String,
        /// Components given.
        got: usize,
    },
    /// The value is outside the uniform's declared range.
    #[error("{value} is outside the range {range} of `{name}`")]
    OutOfRange {
        /// The value, as the user wrote it.
        value: String,
        /// `min..=max`.
        range: String,
        /// The uniform.
        name: String,
    },
    /// Not written `NAME=VALUE`.
    #[error("expected NAME=VALUE, got `{text}`")]
    Assignment {
        /// What was written.
        text: String,
    },
}

/// Sets uniform `name` from text: a number, `true`/`false`, or comma-separated components (`1,0,0,1`).
/// The value must fit the uniform's declared type and range.
pub fn set_uniform(spec: &mut PipelineSpec, name: &str, text: &str) -> Result<(), UniformError> {
    let Some(uniform) = spec.uniforms.get_mut(name) else {
        let names: Vec<&str> = spec.uniforms.keys().map(String::as_str).collect();
        let hint =
            crate::diag::did_you_mean(name, names).map(|s| format!(" (did you mean `{s}`?)")).unwrap_or_default();
        return Err(UniformError::NoUniform { name: name.to_owned(), hint });
    };
    let not_a = |kind: &'static str| UniformError::NotA { text: text.to_owned(), kind, name: name.to_owned() };
    let floats = || -> Result<Vec<f32>, UniformError> {
        text.split(',')
            .map(|c| match c.trim().parse::<f32>() {
                Ok(v) if v.is_finite() => Ok(v),
                _ => Err(not_a("a list of finite numbers")),
            })
            .collect()
    };
    let fixed = |want: usize| -> Result<Vec<f32>, UniformError> {
        let v = floats()?;
        if v.len() == want {
            Ok(v)
        } else {
            Err(UniformError::Components { name: name.to_owned(), want, text: text.to_owned(), got: v.len() })
        }
    };
    match uniform {
        UniformSpec::F32 { value, min, max, .. } => {
            let v: f32 = text.trim().parse().map_err(|_| not_a("an f32"))?;
            check_range(name, f64::from(v), min.map(f64::from), max.map(f64::from))?;
            *value = v;
        }
        UniformSpec::I32 { value, min, max } => {
            let v: i32 = text.trim().parse().map_err(|_| not_a("an i32"))?;
            check_range(name, f64::from(v), min.map(f64::from), max.map(f64::from))?;
            *value = v;
        }
        UniformSpec::U32 { value, min, max } => {
            let v: u32 = text.trim().parse().map_err(|_| not_a("a u32"))?;
            check_range(name, f64::from(v), min.map(f64::from), max.map(f64::from))?;
            *value = v;
        }
        UniformSpec::Bool { value } => {
            *value = match text.trim() {
                "true" | "1" => true,
                "false" | "0" => false,
                _ => return Err(not_a("true/false")),
            }
        }
        UniformSpec::Vec2 { value } => value.copy_from_slice(&fixed(2)?),
        UniformSpec::Vec3 { value } => value.copy_from_slice(&fixed(3)?),
        UniformSpec::Vec4 { value } | UniformSpec::Color { value } => value.copy_from_slice(&fixed(4)?),
    }
    Ok(())
}

fn check_range(name: &str, v: f64, min: Option<f64>, max: Option<f64>) -> Result<(), UniformError> {
    if !v.is_finite() || min.is_some_and(|m| v < m) || max.is_some_and(|m| v > m) {
        let range =
            format!("{}..={}", min.map_or("-inf".to_owned(), show_number), max.map_or("inf".to_owned(), show_number));
        return Err(UniformError::OutOfRange { value: show_number(v), range, name: name.to_owned() });
    }
    Ok(())
}

/// A number as the user wrote it: an `f32` widened to `f64` prints as the `f32` (`0.001`, not
/// `0.0010000000474974513`); any other value as itself.
pub fn show_number(x: f64) -> String {
    let narrow = x as f32;
    if f64::from(narrow) == x { narrow.to_string() } else { x.to_string() }
}

/// Parses `name=value`.
pub fn parse_assignment(text: &str) -> Result<(String, String), UniformError> {
    let (name, value) = text.split_once('=').ok_or_else(|| UniformError::Assignment { text: text.to_owned() })?;
    Ok((name.trim().to_owned(), value.trim().to_owned()))
}

#[cfg(test)]
mod tests {
    #[test]
    fn ranges_print_as_written() {
        assert_eq!(super::show_number(f64::from(0.001f32)), "0.001");
        assert_eq!(super::show_number(2.0), "2");
        let error = super::check_range("r", 3.0, Some(f64::from(0.001f32)), Some(2.0)).expect_err("out of range");
        assert_eq!(error.to_string(), "3 is outside the range 0.001..=2 of `r`");
    }
}
