//! `--set name=value`: overriding a uniform's value from the command line (or a sweep).

use super::{PipelineSpec, UniformSpec};

/// Sets uniform `name` from text: a number, `true`/`false`, or comma-separated components (`1,0,0,1`).
/// The value must fit the uniform's declared type and range.
pub fn set_uniform(spec: &mut PipelineSpec, name: &str, text: &str) -> Result<(), String> {
    let Some(uniform) = spec.uniforms.get_mut(name) else {
        let names: Vec<&str> = spec.uniforms.keys().map(String::as_str).collect();
        let hint =
            crate::diag::did_you_mean(name, names).map(|s| format!(" (did you mean `{s}`?)")).unwrap_or_default();
        return Err(format!("no uniform named `{name}`{hint}"));
    };
    let floats = || -> Result<Vec<f32>, String> {
        text.split(',')
            .map(|c| match c.trim().parse::<f32>() {
                Ok(v) if v.is_finite() => Ok(v),
                _ => Err(format!("`{text}` is not a list of finite numbers for `{name}`")),
            })
            .collect()
    };
    let fixed = |want: usize| -> Result<Vec<f32>, String> {
        let v = floats()?;
        if v.len() == want { Ok(v) } else { Err(format!("`{name}` takes {want} components, `{text}` has {}", v.len())) }
    };
    match uniform {
        UniformSpec::F32 { value, min, max, .. } => {
            let v: f32 = text.trim().parse().map_err(|_| format!("`{text}` is not an f32 for `{name}`"))?;
            check_range(name, f64::from(v), min.map(f64::from), max.map(f64::from))?;
            *value = v;
        }
        UniformSpec::I32 { value, min, max } => {
            let v: i32 = text.trim().parse().map_err(|_| format!("`{text}` is not an i32 for `{name}`"))?;
            check_range(name, f64::from(v), min.map(f64::from), max.map(f64::from))?;
            *value = v;
        }
        UniformSpec::U32 { value, min, max } => {
            let v: u32 = text.trim().parse().map_err(|_| format!("`{text}` is not a u32 for `{name}`"))?;
            check_range(name, f64::from(v), min.map(f64::from), max.map(f64::from))?;
            *value = v;
        }
        UniformSpec::Bool { value } => {
            *value = match text.trim() {
                "true" | "1" => true,
                "false" | "0" => false,
                _ => return Err(format!("`{text}` is not true/false for `{name}`")),
            }
        }
        UniformSpec::Vec2 { value } => value.copy_from_slice(&fixed(2)?),
        UniformSpec::Vec3 { value } => value.copy_from_slice(&fixed(3)?),
        UniformSpec::Vec4 { value } | UniformSpec::Color { value } => value.copy_from_slice(&fixed(4)?),
    }
    Ok(())
}

fn check_range(name: &str, v: f64, min: Option<f64>, max: Option<f64>) -> Result<(), String> {
    if !v.is_finite() || min.is_some_and(|m| v < m) || max.is_some_and(|m| v > m) {
        let range =
            format!("{}..={}", min.map_or("-inf".to_owned(), show_number), max.map_or("inf".to_owned(), show_number));
        return Err(format!("{} is outside the range {range} of `{name}`", show_number(v)));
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
pub fn parse_assignment(text: &str) -> Result<(String, String), String> {
    let (name, value) = text.split_once('=').ok_or_else(|| format!("expected NAME=VALUE, got `{text}`"))?;
    Ok((name.trim().to_owned(), value.trim().to_owned()))
}

#[cfg(test)]
mod tests {
    #[test]
    fn ranges_print_as_written() {
        assert_eq!(super::show_number(f64::from(0.001f32)), "0.001");
        assert_eq!(super::show_number(2.0), "2");
        let error = super::check_range("r", 3.0, Some(f64::from(0.001f32)), Some(2.0)).expect_err("out of range");
        assert_eq!(error, "3 is outside the range 0.001..=2 of `r`");
    }
}
