//! What `pipewright tune` may change in a pipeline file, read from the file itself: every numeric uniform that an AO
//! pass reads and that declares both `min` and `max` (an `F32` in its declared `step`, or a hundredth of its range
//! rounded to a power of ten; an `I32`/`U32` in whole numbers), the repeat count of every AO pass that reads what it
//! writes (a blur or denoise: 0 disables it, up to twice the file's count, at least 4), and the AO texture's
//! resolution when the file writes it as `size: Relative(..)` (in eighths, from ¼ to 1). The AO passes are those the
//! bench counts as the AO's cost (`BenchPoint::ao_passes`). Nothing else is touched: lighting and outline uniforms,
//! which the AO error cannot see, stay as written.

use crate::bench::BenchError;
use crate::bench::sweep;
use crate::graph::{FieldSource, Plan};
use crate::spec::{PipelineSpec, SizeSpec, UniformSpec};
use crate::{Error, Pipeline};

/// The most levels one dimension may have (a wider integer range is left out, with a note).
const MAX_LEVELS: u64 = 1 << 20;

/// The smallest AO scale tried, in eighths of the output size.
const MIN_EIGHTHS: usize = 2;

/// One thing the tune varies.
#[derive(Clone, Debug, PartialEq)]
pub enum Knob {
    /// A uniform: level `i` is `min + i · step`, written with `decimals` decimals (0 for integers).
    Uniform {
        /// The uniform's name.
        name: String,
        /// The range's low end.
        min: f64,
        /// The range's high end.
        max: f64,
        /// One level.
        step: f64,
        /// Decimals the values are written with.
        decimals: usize,
    },
    /// A pass's repeat count: level `i` runs it `i` times (0 disables it).
    Repeat {
        /// The pass.
        pass: String,
    },
    /// The AO texture's `Relative` size: level `i` is `(i + 2) / 8`.
    Scale {
        /// The texture.
        texture: String,
    },
}

/// One dimension of the search: what it varies, how many levels, and the level nearest the file as written.
#[derive(Clone, Debug, PartialEq)]
pub struct Dim {
    /// What it varies.
    pub knob: Knob,
    /// Levels on the lattice.
    pub levels: usize,
    /// The level nearest the file's own value.
    pub start: usize,
    /// The file's own value, as a setting value (`10`, `0.5`).
    pub file_value: String,
}

impl Dim {
    /// The setting's name, as `bench --sweep` writes it: `NAME`, `PASS.repeat`, or `TEXTURE.scale`.
    pub fn name(&self) -> String {
        match &self.knob {
            Knob::Uniform { name, .. } => name.clone(),
            Knob::Repeat { pass } => format!("{pass}.repeat"),
            Knob::Scale { texture } => format!("{texture}.scale"),
        }
    }

    /// The value of `level`, as text.
    pub fn value(&self, level: usize) -> String {
        match &self.knob {
            Knob::Uniform { min, max, step, decimals, .. } => {
                let v = (min + level as f64 * step).min(*max);
                format!("{v:.decimals$}")
            }
            Knob::Repeat { .. } => level.to_string(),
            Knob::Scale { .. } => format!("{}", (level + MIN_EIGHTHS) as f64 / 8.0),
        }
    }

    /// One line for the list of what is searched: `ssao_radius 0.01..4 in 0.01 (file 0.5)`.
    pub fn describe(&self) -> String {
        let (last, file) = (self.value(self.levels - 1), &self.file_value);
        match &self.knob {
            Knob::Uniform { .. } => {
                format!("{} {}..{last} ({} levels; file {file})", self.name(), self.value(0), self.levels)
            }
            Knob::Repeat { .. } => format!("{} 0..{last} (0 disables the pass; file {file})", self.name()),
            Knob::Scale { .. } => format!("{} {}..1 in eighths (file {file})", self.name(), self.value(0)),
        }
    }
}

/// The dimensions of `pipeline` (its plan `plan`, the AO texture `ao`, the passes `ao_passes` the bench counts as
/// the AO's), and notes on ranged uniforms left out.
pub fn dims(pipeline: &Pipeline, plan: &Plan, ao: &str, ao_passes: &[String]) -> (Vec<Dim>, Vec<String>) {
    let spec = &pipeline.loaded.doc.value;
    let mut dims = Vec::new();
    let mut notes = Vec::new();
    for name in ao_uniforms(plan, ao_passes) {
        let Some(uniform) = spec.uniforms.get(&name) else { continue };
        dims.extend(uniform_dim(&name, uniform, &mut notes));
    }
    for pass in &spec.passes {
        let common = &pass.common;
        if !ao_passes.contains(&common.name) || !common.reads.iter().any(|r| common.writes.contains(r)) {
            continue;
        }
        let file = if common.enabled { common.repeat as usize } else { 0 };
        let levels = (2 * common.repeat as usize).max(4) + 1;
        let knob = Knob::Repeat { pass: common.name.clone() };
        dims.push(Dim { knob, levels, start: file.min(levels - 1), file_value: file.to_string() });
    }
    let texture = ao.split('@').next().unwrap_or(ao);
    if let Some(SizeSpec::Relative(scale)) = spec.textures.get(texture).and_then(|t| t.size) {
        let eighths = (f64::from(scale) * 8.0).round() as usize;
        let start = eighths.clamp(MIN_EIGHTHS, 8) - MIN_EIGHTHS;
        let knob = Knob::Scale { texture: texture.to_owned() };
        dims.push(Dim { knob, levels: 8 - MIN_EIGHTHS + 1, start, file_value: format!("{scale}") });
    }
    (dims, notes)
}

/// The uniforms the AO passes' shaders read, in the order the plan binds them.
fn ao_uniforms(plan: &Plan, ao_passes: &[String]) -> Vec<String> {
    let mut names: Vec<String> = Vec::new();
    for pass in plan.passes.iter().filter(|p| ao_passes.contains(&p.name)) {
        for field in pass.uniforms.iter().flat_map(|block| &block.fields) {
            if let FieldSource::Uniform(id) = field.source
                && let Some(uniform) = plan.uniforms.get(id.0)
                && !names.contains(&uniform.name)
            {
                names.push(uniform.name.clone());
            }
        }
    }
    names
}

/// The dimension of a ranged numeric uniform; `None` for one without both ends or of another type, and for a range
/// too wide to search in whole steps (with a note).
fn uniform_dim(name: &str, uniform: &UniformSpec, notes: &mut Vec<String>) -> Option<Dim> {
    let (value, min, max, step, decimals) = match *uniform {
        UniformSpec::F32 { value, min: Some(min), max: Some(max), step } if min < max => {
            let (min, max) = (f64::from(min), f64::from(max));
            let step = step
                .map(f64::from)
                .filter(|s| *s > 0.0)
                .unwrap_or_else(|| 10f64.powf(((max - min) / 100.0).log10().floor()));
            let decimals = decimals_of(step).max(decimals_of(min));
            (f64::from(value), min, max, step, decimals)
        }
        UniformSpec::I32 { value, min: Some(min), max: Some(max) } if min < max => {
            (f64::from(value), f64::from(min), f64::from(max), 1.0, 0)
        }
        UniformSpec::U32 { value, min: Some(min), max: Some(max) } if min < max => {
            (f64::from(value), f64::from(min), f64::from(max), 1.0, 0)
        }
        _ => return None,
    };
    // f32 ends and steps are a few ulps off their decimal values: 0.05 / 0.0005 reads as 99.99999.
    let levels = ((max - min) / step + 1e-4).floor() as u64 + 1;
    if levels > MAX_LEVELS {
        notes.push(format!("`{name}` left out: {levels} steps from {min} to {max} are too many to search"));
        return None;
    }
    let start = (((value - min) / step).round().max(0.0) as usize).min(levels as usize - 1);
    let knob = Knob::Uniform { name: name.to_owned(), min, max, step, decimals };
    let file_value = if decimals == 0 { format!("{value}") } else { format!("{}", value as f32) };
    Some(Dim { knob, levels: levels as usize, start, file_value })
}

/// The fewest decimals (at most 7) that write `x` to within a thousandth of its last digit (0 for 0).
fn decimals_of(x: f64) -> usize {
    if x == 0.0 {
        return 0;
    }
    (0..7)
        .find(|d| {
            let scaled = (x * 10f64.powi(*d as i32)).abs();
            scaled >= 1.0 - 1e-6 && (scaled - scaled.round()).abs() < 1e-3
        })
        .unwrap_or(7)
}

/// The settings of lattice point `x`: `(name, value)` for every dimension whose value differs from the file's.
pub fn settings(dims: &[Dim], x: &[usize], file: &PipelineSpec) -> Vec<(String, String)> {
    let mut out = Vec::new();
    for (dim, level) in dims.iter().zip(x) {
        let value = dim.value(*level);
        if !same_as_file(dim, &value, file) {
            out.push((dim.name(), value));
        }
    }
    out
}

fn same_as_file(dim: &Dim, value: &str, file: &PipelineSpec) -> bool {
    match &dim.knob {
        Knob::Uniform { name, .. } => {
            let mut spec = file.clone();
            crate::spec::overrides::set_uniform(&mut spec, name, value).is_ok() && spec.uniforms == file.uniforms
        }
        Knob::Repeat { .. } | Knob::Scale { .. } => *value == dim.file_value,
    }
}

/// `base` with `settings` (from [`settings`]) applied: uniforms and repeats as `bench --sweep` applies them, the AO
/// scale as the texture's `Relative` size.
pub fn apply(base: &Pipeline, settings: &[(String, String)]) -> Result<Pipeline, Error> {
    let mut pipeline = base.clone();
    let (scales, others): (Vec<_>, Vec<_>) = settings.iter().cloned().partition(|(name, _)| name.ends_with(".scale"));
    sweep::apply(&mut pipeline, &others)?;
    for (name, value) in scales {
        let texture = name.trim_end_matches(".scale");
        let scale: f32 =
            value.parse().map_err(|_| BenchError::NotANumber { name: name.clone(), value: value.clone() })?;
        let spec = &mut pipeline.loaded.doc.value;
        let found = spec.textures.get_mut(texture).ok_or_else(|| BenchError::NoTexture { name: texture.to_owned() })?;
        found.size = Some(SizeSpec::Relative(scale));
    }
    Ok(pipeline)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_declared_step_is_the_lattice_and_values_keep_its_decimals() {
        let mut notes = Vec::new();
        let f = |value, min, max, step| UniformSpec::F32 { value, min: Some(min), max: Some(max), step };
        let dim = uniform_dim("r", &f(0.5, 0.01, 4.0, Some(0.01)), &mut notes).expect("a dim");
        assert_eq!(dim.levels, 400);
        assert_eq!((dim.value(0), dim.value(dim.start), dim.value(399)), ("0.01".into(), "0.50".into(), "4.00".into()));
        let bias = uniform_dim("b", &f(0.002, 0.0, 0.05, Some(0.0005)), &mut notes).expect("a dim");
        assert_eq!((bias.levels, bias.value(bias.start)), (101, "0.0020".into()));
        // No step: a hundredth of the range, rounded down to a power of ten.
        let free = uniform_dim("p", &f(2.0, 1.0, 4.0, None), &mut notes).expect("a dim");
        assert_eq!((free.levels, free.value(1), free.value(free.start)), (301, "1.01".into(), "2.00".into()));
        let samples = UniformSpec::U32 { value: 16, min: Some(1), max: Some(64) };
        let dim = uniform_dim("n", &samples, &mut notes).expect("a dim");
        assert_eq!((dim.levels, dim.start, dim.value(0), dim.value(63)), (64, 15, "1".into(), "64".into()));
        assert!(notes.is_empty(), "{notes:?}");
        assert_eq!(uniform_dim("c", &UniformSpec::Color { value: [0.0; 4] }, &mut notes), None, "no range");
        let open = UniformSpec::F32 { value: 1.0, min: Some(0.0), max: None, step: None };
        assert_eq!(uniform_dim("o", &open, &mut notes), None, "one end only");
        let wide = UniformSpec::I32 { value: 0, min: Some(i32::MIN), max: Some(i32::MAX) };
        assert!(notes.is_empty(), "{notes:?}");
        assert_eq!(uniform_dim("w", &wide, &mut notes), None);
        assert!(notes[0].contains("`w` left out"), "{notes:?}");
    }

    #[test]
    fn the_ao_passes_uniforms_repeats_and_scale_are_the_dims() {
        let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("pipelines/gtao_half_bilinear.ron");
        let pipeline = crate::load(&path).unwrap_or_else(|e| panic!("{e}"));
        let plan = pipeline.compile(&crate::graph::CompileOptions::new(64, 36)).unwrap_or_else(|e| panic!("{e}")).plan;
        let (dims, _) = dims(&pipeline, &plan, "ao", &["gtao".to_owned(), "denoise".to_owned()]);
        let names: Vec<String> = dims.iter().map(Dim::name).collect();
        assert!(names.contains(&"gtao_radius".to_owned()) && names.contains(&"bilateral_depth_sigma".to_owned()));
        assert!(!names.iter().any(|n| n.starts_with("outline") || n == "shininess"), "{names:?}");
        assert!(names.contains(&"denoise.repeat".to_owned()) && !names.contains(&"gtao.repeat".to_owned()));
        let scale = dims.iter().find(|d| d.name() == "ao.scale").expect("the AO scale");
        assert_eq!((scale.value(scale.start), scale.levels), ("0.5".to_owned(), 7));
        // The file as written has no settings; a changed level is one setting, applied as written.
        let start: Vec<usize> = dims.iter().map(|d| d.start).collect();
        assert_eq!(settings(&dims, &start, &pipeline.loaded.doc.value), Vec::<(String, String)>::new());
        let mut moved = start.clone();
        let at = dims.iter().position(|d| d.name() == "ao.scale").expect("scale");
        moved[at] += 2;
        let changed = settings(&dims, &moved, &pipeline.loaded.doc.value);
        assert_eq!(changed, [("ao.scale".to_owned(), "0.75".to_owned())]);
        let applied = apply(&pipeline, &changed).expect("applies");
        assert_eq!(applied.loaded.doc.value.textures["ao"].size, Some(SizeSpec::Relative(0.75)));
    }
}
