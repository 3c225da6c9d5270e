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
        let range = format!(
            "{}..={}",
            min.map_or("-inf".to_owned(), |m| m.to_string()),
            max.map_or("inf".to_owned(), |m| m.to_string())
        );
        return Err(format!("{v} is outside the range {range} of `{name}`"));
    }
    Ok(())
}

/// Parses `name=value`.
pub fn parse_assignment(text: &str) -> Result<(String, String), String> {
    let (name, value) = text.split_once('=').ok_or_else(|| format!("expected NAME=VALUE, got `{text}`"))?;
    Ok((name.trim().to_owned(), value.trim().to_owned()))
}
