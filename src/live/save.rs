//! Saving the panel's pass order, enabled flags, repeat counts and uniform values without destroying the user's
//! file: the original text is edited in place of the values that changed — comments and layout kept — and written
//! to a new file beside it (`NAME.edited-N.ron`, the first N not taken). The original is never written.

use std::ops::Range;
use std::path::{Path, PathBuf};

use crate::live::session::LiveSession;
use crate::spec::{self, PassSpec, PipelineSpec, SpecPath, UniformSpec};

/// Why the edited copy was not saved.
#[derive(Debug, thiserror::Error)]
pub enum SaveError {
    /// The file on disk cannot take the edits (it no longer parses, or lacks a pass or uniform the panel edited).
    #[error("{reason}")]
    Edit {
        /// What is wrong, in words.
        reason: String,
    },
    /// The copy could not be written.
    #[error(transparent)]
    Write(#[from] crate::fsio::WriteError),
}

/// Writes the edited copy beside the file, under the first `NAME.edited-N.ron` not taken (never over a file, even
/// one created meanwhile); returns its path.
pub fn save_beside(session: &LiveSession) -> Result<PathBuf, SaveError> {
    let loaded = &session.pipeline().loaded;
    let text = loaded.sources.text(loaded.doc.file);
    // Only what the user changed in the panel; the file's own values are left as written.
    let values: Vec<(String, UniformSpec)> =
        session.overlay().uniforms.iter().map(|(name, value)| (name.clone(), value.clone())).collect();
    let edited = edit_text(&text, &loaded.doc.path, &loaded.doc.value.passes, &values)
        .map_err(|reason| SaveError::Edit { reason })?;
    let original = &loaded.doc.path;
    let stem = original.file_stem().map_or_else(|| "pipeline".into(), |s| s.to_string_lossy().into_owned());
    let dir = original.parent().filter(|d| !d.as_os_str().is_empty()).unwrap_or(Path::new("."));
    let candidates = (1..=10_000).map(|n| dir.join(format!("{stem}.edited-{n}.ron")));
    Ok(crate::fsio::write_new(dir, candidates, edited.as_bytes())?)
}

/// Writes the texture the viewer shows (`shown`, `None`: the output) at mip level `level`, as the last frame left it,
/// beside the pipeline file as `STEM.TEXTURE[-levelL].exr` (or `.npy`), under the first free name (`-2`, `-3`, ...
/// before the extension), never over a file. Returns the path and what it holds.
pub fn save_shown(
    session: &LiveSession,
    gpu: &crate::gpu::Gpu,
    (shown, level): (Option<&str>, u32),
    file: crate::output::TextureFile,
) -> Result<(PathBuf, String), SaveError> {
    let executor = session.executor();
    let plan = executor.plan();
    let (name, physical) = match shown.and_then(|name| plan.texture_by_name(name)) {
        Some(id) => {
            let physical = plan.readable(id).map_err(|e| SaveError::Edit { reason: e.to_string() })?;
            (plan.textures[id.0].name.clone(), physical)
        }
        None => (plan.textures[plan.output.0.0].name.clone(), plan.output.1),
    };
    let level = level.min(plan.physical[physical.0].mip_levels.saturating_sub(1));
    let texels = executor
        .read_physical_bytes(gpu, physical, level)
        .map_err(|e| SaveError::Edit { reason: format!("cannot read `{name}` back: {e}") })?;
    let (bytes, note) =
        crate::output::encode_texture(&texels, file).map_err(|e| SaveError::Edit { reason: e.to_string() })?;
    let original = &session.pipeline().loaded.doc.path;
    let stem = original.file_stem().map_or_else(|| "pipeline".into(), |s| s.to_string_lossy().into_owned());
    let dir = original.parent().filter(|d| !d.as_os_str().is_empty()).unwrap_or(Path::new("."));
    let level_part = if level > 0 { format!("-level{level}") } else { String::new() };
    let base = format!("{stem}.{name}{level_part}");
    let extension = file.extension();
    let candidates = std::iter::once(dir.join(format!("{base}.{extension}")))
        .chain((2..=10_000).map(|n| dir.join(format!("{base}-{n}.{extension}"))));
    Ok((crate::fsio::write_new(dir, candidates, &bytes)?, note))
}

/// The original `text` with its passes in the order of `passes` (matched by name) and its uniform values replaced
/// by `values` where they differ.
pub fn edit_text(
    text: &str,
    path: &Path,
    passes: &[PassSpec],
    values: &[(String, UniformSpec)],
) -> Result<String, String> {
    let original: spec::Document<PipelineSpec> =
        spec::parse_document(0, path, text).map_err(|e| format!("the file on disk no longer parses: {e}"))?;
    let root = SpecPath::root();
    let mut edits: Vec<(Range<usize>, String)> = Vec::new();
    if passes.len() != original.value.passes.len() {
        return Err("the file on disk has a different number of passes; reload first".into());
    }
    for (slot, pass) in passes.iter().enumerate() {
        let from = original
            .value
            .passes
            .iter()
            .position(|p| p.common.name == pass.common.name)
            .ok_or_else(|| format!("pass `{}` is not in the file on disk; reload first", pass.common.name))?;
        let base = root.field("passes").index(from);
        let range = original.tree.locate(&base);
        let mut pass_text = text[range.clone()].to_owned();
        let before = &original.value.passes[from].common;
        let offset = range.start;
        // Field edits inside the pass, back to front so earlier offsets stay valid.
        let mut inner: Vec<(Range<usize>, String)> = Vec::new();
        for (field, changed, value) in [
            ("repeat", before.repeat != pass.common.repeat, pass.common.repeat.to_string()),
            ("enabled", before.enabled != pass.common.enabled, pass.common.enabled.to_string()),
        ] {
            if !changed {
                continue;
            }
            let at = original.tree.locate(&base.field(field));
            if at != range {
                inner.push((at.start - offset..at.end - offset, value));
            } else {
                // Not written in the file: add it before the pass's closing parenthesis.
                let close = pass_text.rfind(')').unwrap_or(pass_text.len());
                let head = pass_text[..close].trim_end();
                let comma = if head.ends_with(',') || head.ends_with('(') { "" } else { "," };
                inner.push((head.len()..close, format!("{comma} {field}: {value}")));
            }
        }
        inner.sort_by_key(|(r, _)| std::cmp::Reverse(r.start));
        for (r, value) in inner {
            pass_text.replace_range(r, &value);
        }
        let slot_range = original.tree.locate(&root.field("passes").index(slot));
        edits.push((slot_range, pass_text));
    }
    for (name, value) in values {
        let Some(before) = original.value.uniforms.get(name) else { continue };
        let at = original.tree.locate(&root.field("uniforms").key(name).field("value"));
        if same_at_precision(text.get(at.clone()).unwrap_or(""), before, value) {
            continue;
        }
        edits.push((at, format_value(value)));
    }
    edits.sort_by_key(|(r, _)| std::cmp::Reverse(r.start));
    let mut out = text.to_owned();
    for (range, value) in edits {
        out.replace_range(range, &value);
    }
    Ok(out)
}

/// Whether `value` is the file's value `before` (written as `written` in the file) up to the noise of a number
/// passing through f32 and a widget's f64: `0.01` in the file and `0.010000001` from an untouched slider are the
/// same value, `0.01` and `0.011` are not. A difference counts only when it is above f32 round-trip noise (a
/// relative 1e-5) or reaches half a unit of the last digit the file writes. A type change is always a change.
pub fn same_at_precision(written: &str, before: &UniformSpec, value: &UniformSpec) -> bool {
    if std::mem::discriminant(before) != std::mem::discriminant(value) {
        return false;
    }
    let (a, b) = (super::overlay::components(before), super::overlay::components(value));
    let decimals: Vec<usize> = written
        .split(|c: char| !(c.is_ascii_digit() || c == '.' || c == '-' || c == '+' || c == 'e' || c == 'E'))
        .filter(|word| word.chars().any(|c| c.is_ascii_digit()))
        .map(|word| if word.contains(['e', 'E']) { 9 } else { word.split_once('.').map_or(0, |(_, f)| f.len()) })
        .collect();
    if decimals.len() != a.len() {
        // Not written number by number (e.g. `true`): compare exactly.
        return a == b;
    }
    a.iter().zip(&b).zip(&decimals).all(|((x, y), d)| {
        let noise = (1e-5 * x.abs().max(y.abs())).min(0.5 * 10f64.powi(-(*d as i32)));
        (x - y).abs() <= noise
    })
}

fn format_value(value: &UniformSpec) -> String {
    let list = |v: &[f32]| format!("({})", v.iter().map(|x| format!("{x:?}")).collect::<Vec<_>>().join(", "));
    match value {
        UniformSpec::F32 { value, .. } => format!("{value:?}"),
        UniformSpec::I32 { value, .. } => value.to_string(),
        UniformSpec::U32 { value, .. } => value.to_string(),
        UniformSpec::Bool { value } => value.to_string(),
        UniformSpec::Vec2 { value } => list(value),
        UniformSpec::Vec3 { value } => list(value),
        UniformSpec::Vec4 { value } | UniformSpec::Color { value } => list(value),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn an_untouched_value_after_an_f32_f64_round_trip_is_no_change() {
        let f = |value: f32| UniformSpec::F32 { value, min: None, max: None, step: None };
        let file = f("0.01".parse().expect("f32"));
        let slider = f(f32::from_bits(file_bits(&file) + 1)); // one ulp up: what an untouched slider gave
        assert!(same_at_precision("0.01", &file, &slider));
        assert!(same_at_precision("0.2", &f(0.2), &f(0.19999999)));
        assert!(!same_at_precision("0.01", &file, &f(0.011)));
        assert!(!same_at_precision("0.5", &f(0.5), &f(0.25)));
        let color = |value: [f32; 4]| UniformSpec::Color { value };
        assert!(same_at_precision(
            "(0.8, 0.85, 0.9, 1.0)",
            &color([0.8, 0.85, 0.9, 1.0]),
            &color([0.8, 0.85, 0.90000004, 1.0])
        ));
        assert!(!same_at_precision(
            "(0.8, 0.85, 0.9, 1.0)",
            &color([0.8, 0.85, 0.9, 1.0]),
            &color([0.8, 0.85, 0.8, 1.0])
        ));
        let u = |value: u32| UniformSpec::U32 { value, min: None, max: None };
        assert!(!same_at_precision("8", &u(8), &u(7)));
        assert!(!same_at_precision("8", &u(8), &f(8.0)), "a type change");
    }

    fn file_bits(spec: &UniformSpec) -> u32 {
        match spec {
            UniformSpec::F32 { value, .. } => value.to_bits(),
            _ => 0,
        }
    }

    #[test]
    fn reorders_passes_and_changes_values_keeping_comments() {
        let text = r#"// header comment
(
    uniforms: { "k": F32(value: 0.5, min: 0.0, max: 1.0) }, // a uniform
    passes: [
        Fullscreen(name: "a", shader: "a.wgsl", writes: ["x"]), // first
        Fullscreen(name: "b", shader: "b.wgsl", writes: ["y"], repeat: 2),
    ],
    output: "y",
)
"#;
        let doc: spec::Document<PipelineSpec> = spec::parse_document(0, Path::new("p.ron"), text).expect("parses");
        let mut passes = doc.value.passes.clone();
        passes.swap(0, 1);
        passes[0].common.repeat = 5;
        passes[1].common.enabled = false;
        let values =
            vec![("k".to_owned(), UniformSpec::F32 { value: 0.25, min: Some(0.0), max: Some(1.0), step: None })];
        let edited = edit_text(text, Path::new("p.ron"), &passes, &values).expect("edits");
        assert!(edited.starts_with("// header comment"), "{edited}");
        assert!(edited.contains("// a uniform") && edited.contains("// first"), "{edited}");
        assert!(edited.contains(r#""k": F32(value: 0.25,"#), "{edited}");
        let b = edited.find(r#"name: "b""#).expect("b");
        let a = edited.find(r#"name: "a""#).expect("a");
        assert!(b < a, "order swapped: {edited}");
        assert!(edited.contains("repeat: 5"), "{edited}");
        assert!(edited.contains(r#"writes: ["x"], enabled: false)"#), "{edited}");
        // And it still parses to what the panel had.
        let reparsed: spec::Document<PipelineSpec> =
            spec::parse_document(0, Path::new("p.ron"), &edited).expect("parses");
        assert_eq!(reparsed.value.passes, passes);
    }
}
