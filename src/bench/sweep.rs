//! What a bench sweeps: `--sweep NAME=a,b,c` over a uniform, a pass's repeat (`PASS.repeat`), the resolution
//! scale (`scale`) or the frames rendered before the AO is judged (`frames`, for pipelines that accumulate over
//! frames in persistent textures), crossed with each other for every pipeline file given (variants as whole files). A sweep written
//! `STEM:NAME=a,b,c` applies to the pipeline file with that stem only (files disagree on ranges: the paper's kernel
//! has at most 8 samples, the hemisphere's 64).

use std::path::PathBuf;

use crate::Pipeline;

/// The name that sweeps the resolution: the output size is the bench size times the value.
pub const SCALE: &str = "scale";

/// The name that sweeps the frames rendered before judging: a temporal pipeline's AO after that many frames.
pub const FRAMES: &str = "frames";

/// The most frames a point may render before it is judged (bounded time).
pub const MAX_FRAMES: u32 = 1024;

/// Why a `--sweep` was refused, or a point's settings could not be applied.
#[derive(Debug, thiserror::Error)]
pub enum SweepError {
    /// No `=`.
    #[error("expected NAME=a,b,c in `--sweep {text}` (e.g. ssao_samples=4,8)")]
    Form {
        /// The sweep as written (without its `STEM:`).
        text: String,
    },
    /// No name, or no value.
    #[error("`--sweep {text}` needs a name and at least one value")]
    Empty {
        /// The sweep as written (without its `STEM:`).
        text: String,
    },
    /// A `scale` value outside (0, 8].
    #[error("scale `{value}` must be a number in (0, 8]")]
    Scale {
        /// The value as written.
        value: String,
    },
    /// A `frames` value outside 1..=[`MAX_FRAMES`].
    #[error("frames `{value}` must be a whole number in 1..={MAX_FRAMES}")]
    Frames {
        /// The value as written.
        value: String,
    },
    /// A `PASS.repeat` sweep value that is not a whole number.
    #[error("`{name}` value `{value}` must be a whole number (0 disables the pass)")]
    Repeat {
        /// `PASS.repeat`.
        name: String,
        /// The value as written.
        value: String,
    },
    /// A `PASS.repeat` setting that is not a whole number.
    #[error("`{name}` value `{value}` is not a whole number")]
    NotWhole {
        /// `PASS.repeat`.
        name: String,
        /// The value as written.
        value: String,
    },
    /// A `PASS.repeat` setting for a pass the file lacks.
    #[error("no pass named `{pass}`")]
    NoPass {
        /// The pass.
        pass: String,
    },
    /// A uniform setting the uniform refuses.
    #[error(transparent)]
    Uniform(#[from] crate::spec::overrides::UniformError),
    /// The sweep applies to no pipeline file.
    #[error("no pipeline{scope} has `{name}` (a uniform, PASS.repeat, `scale` or `frames`)")]
    NoFile {
        /// ` among files named `STEM`` when scoped, else empty.
        scope: String,
        /// The sweep's name.
        name: String,
    },
    /// A point's settings failed on one file.
    #[error("{}: {source}", path.display())]
    InFile {
        /// The pipeline file.
        path: PathBuf,
        /// Why.
        source: Box<SweepError>,
    },
}

/// What a sweep varies.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum Axis {
    /// A uniform of the pipeline file, by name (`--set` semantics: type and range are checked).
    Uniform(String),
    /// The `repeat` of the pass of this name; 0 disables it (a denoise left out), any other count enables it.
    Repeat(String),
    /// The resolution scale.
    Scale,
    /// The frames rendered before the AO is judged.
    Frames,
}

/// One `--sweep`.
#[derive(Clone, Debug, PartialEq)]
pub struct Sweep {
    /// What it varies.
    pub axis: Axis,
    /// Its name as written (`ssao_samples`, `blur.repeat`, `scale`).
    pub name: String,
    /// The values, as written.
    pub values: Vec<String>,
    /// The file stem it is restricted to (`STEM:` prefix), if any.
    pub only: Option<String>,
    /// Crossed with the file's other crossed sweeps (`--sweep`), or each value tried alone on the file as written
    /// (`--vary`: one setting at a time, so four of them cost four points each, not a product).
    pub crossed: bool,
}

/// Parses `NAME=a,b,c`.
pub fn parse_sweep(text: &str) -> Result<Sweep, SweepError> {
    let (only, rest) = match text.split_once('=').map(|(head, _)| head.split_once(':')) {
        Some(Some((stem, _))) => (Some(stem.trim().to_owned()), &text[stem.len() + 1..]),
        _ => (None, text),
    };
    let mut sweep = parse_unscoped(rest)?;
    sweep.only = only;
    Ok(sweep)
}

fn parse_unscoped(text: &str) -> Result<Sweep, SweepError> {
    let (name, values) = text.split_once('=').ok_or_else(|| SweepError::Form { text: text.to_owned() })?;
    let name = name.trim().to_owned();
    let values: Vec<String> = values.split(',').map(|v| v.trim().to_owned()).filter(|v| !v.is_empty()).collect();
    if name.is_empty() || values.is_empty() {
        return Err(SweepError::Empty { text: text.to_owned() });
    }
    let axis = if name == SCALE {
        for v in &values {
            match v.parse::<f32>() {
                Ok(s) if s.is_finite() && s > 0.0 && s <= 8.0 => {}
                _ => return Err(SweepError::Scale { value: v.clone() }),
            }
        }
        Axis::Scale
    } else if name == FRAMES {
        for v in &values {
            if !v.parse::<u32>().is_ok_and(|f| (1..=MAX_FRAMES).contains(&f)) {
                return Err(SweepError::Frames { value: v.clone() });
            }
        }
        Axis::Frames
    } else if let Some(pass) = name.strip_suffix(".repeat") {
        for v in &values {
            if v.parse::<u32>().is_err() {
                return Err(SweepError::Repeat { name, value: v.clone() });
            }
        }
        Axis::Repeat(pass.to_owned())
    } else {
        Axis::Uniform(name.clone())
    };
    Ok(Sweep { axis, name, values, only: None, crossed: true })
}

/// One configuration to measure.
#[derive(Clone, Debug, PartialEq)]
pub struct Point {
    /// The pipeline file.
    pub pipeline: PathBuf,
    /// `(sweep name, value)` for the sweeps that apply to this file and differ from what it says.
    pub settings: Vec<(String, String)>,
    /// The resolution scale (1 unless swept).
    pub scale: f32,
    /// Frames rendered before the AO is judged (1 unless swept).
    pub frames: u32,
}

impl Point {
    /// A short unique label: the file stem and its settings.
    pub fn label(&self) -> String {
        let stem = self.pipeline.file_stem().map_or_else(String::new, |s| s.to_string_lossy().into_owned());
        if self.settings.is_empty() {
            return stem;
        }
        let settings: Vec<String> = self.settings.iter().map(|(k, v)| format!("{k}={v}")).collect();
        format!("{stem} {}", settings.join(" "))
    }
}

/// Applies a point's settings other than `scale` and `frames` (which are not in the file) to a freshly loaded
/// pipeline.
pub fn apply(pipeline: &mut Pipeline, settings: &[(String, String)]) -> Result<(), SweepError> {
    for (name, value) in settings {
        if name == SCALE || name == FRAMES {
            continue;
        }
        if let Some(pass) = name.strip_suffix(".repeat") {
            let repeat: u32 =
                value.parse().map_err(|_| SweepError::NotWhole { name: name.clone(), value: value.clone() })?;
            let spec = &mut pipeline.loaded.doc.value;
            let found = spec.passes.iter_mut().find(|p| p.common.name == pass);
            let common = &mut found.ok_or_else(|| SweepError::NoPass { pass: pass.to_owned() })?.common;
            // 0 disables the pass; any other count runs it that many times, enabling a pass the file disables.
            common.enabled = repeat > 0;
            if repeat > 0 {
                common.repeat = repeat;
            }
        } else {
            crate::spec::overrides::set_uniform(&mut pipeline.loaded.doc.value, name, value)?;
        }
    }
    Ok(())
}

fn applies(path: &std::path::Path, pipeline: &Pipeline, sweep: &Sweep) -> bool {
    let stem = path.file_stem().map(|s| s.to_string_lossy());
    if sweep.only.as_deref().is_some_and(|only| stem.as_deref() != Some(only)) {
        return false;
    }
    let spec = &pipeline.loaded.doc.value;
    match &sweep.axis {
        Axis::Uniform(name) => spec.uniforms.contains_key(name),
        Axis::Repeat(pass) => spec.passes.iter().any(|p| &p.common.name == pass),
        Axis::Scale | Axis::Frames => true,
    }
}

/// Every point: for each pipeline, the file as written, then the cross product of the crossed sweeps that apply to
/// it (a sweep naming a uniform or pass the file lacks is left out for that file), then each value of each
/// uncrossed sweep alone, without points equal to the file as written or to each other. Fails when a value is invalid for a file, or a sweep applies to no file.
pub fn points(pipelines: &[(PathBuf, Pipeline)], sweeps: &[Sweep]) -> Result<Vec<Point>, SweepError> {
    for sweep in sweeps {
        if !pipelines.iter().any(|(path, p)| applies(path, p, sweep)) {
            let scope = sweep.only.as_ref().map(|s| format!(" among files named `{s}`")).unwrap_or_default();
            return Err(SweepError::NoFile { scope, name: sweep.name.clone() });
        }
    }
    let mut out = Vec::new();
    for (path, pipeline) in pipelines {
        let mut seen: Vec<(crate::spec::PipelineSpec, u32, u32)> = Vec::new();
        let mut combos: Vec<Vec<(String, String)>> = vec![Vec::new()];
        for sweep in sweeps.iter().filter(|s| s.crossed && applies(path, pipeline, s)) {
            combos = combos
                .into_iter()
                .flat_map(|combo| {
                    sweep.values.iter().map(move |v| {
                        let mut c = combo.clone();
                        c.push((sweep.name.clone(), v.clone()));
                        c
                    })
                })
                .collect();
        }
        for sweep in sweeps.iter().filter(|s| !s.crossed && applies(path, pipeline, s)) {
            combos.extend(sweep.values.iter().map(|v| vec![(sweep.name.clone(), v.clone())]));
        }
        // The file as written comes first, so it is never dropped as a duplicate of a sweep point.
        combos.insert(0, Vec::new());
        for settings in combos {
            let mut variant = pipeline.clone();
            apply(&mut variant, &settings)
                .map_err(|e| SweepError::InFile { path: path.clone(), source: Box::new(e) })?;
            let value = |name: &str| settings.iter().find(|(k, _)| k == name).map(|(_, v)| v.as_str());
            let scale = value(SCALE).and_then(|v| v.parse::<f32>().ok()).unwrap_or(1.0);
            let frames = value(FRAMES).and_then(|v| v.parse::<u32>().ok()).unwrap_or(1);
            let key = (variant.loaded.doc.value.clone(), scale.to_bits(), frames);
            if seen.contains(&key) {
                continue;
            }
            seen.push(key);
            // Keep only the settings that change something, so labels say what differs from the file.
            let settings = settings.into_iter().filter(|s| !setting_is_default(pipeline, s)).collect();
            out.push(Point { pipeline: path.clone(), settings, scale, frames });
        }
    }
    Ok(out)
}

fn setting_is_default(pipeline: &Pipeline, setting: &(String, String)) -> bool {
    if setting.0 == SCALE {
        return setting.1.parse::<f32>().is_ok_and(|s| s == 1.0);
    }
    if setting.0 == FRAMES {
        return setting.1.parse::<u32>().is_ok_and(|f| f == 1);
    }
    let mut variant = pipeline.clone();
    apply(&mut variant, std::slice::from_ref(setting)).is_ok() && variant.loaded.doc.value == pipeline.loaded.doc.value
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sweeps_parse_by_kind_and_reject_bad_values() {
        assert_eq!(parse_sweep("ssao_samples=4, 8").unwrap().axis, Axis::Uniform("ssao_samples".into()));
        assert_eq!(parse_sweep("blur.repeat=1,10").unwrap().axis, Axis::Repeat("blur".into()));
        assert_eq!(parse_sweep("scale=0.5,1").unwrap().axis, Axis::Scale);
        let scoped = parse_sweep("ssao_hemisphere:ssao_samples=16,32").unwrap();
        assert_eq!((scoped.only.as_deref(), scoped.name.as_str()), (Some("ssao_hemisphere"), "ssao_samples"));
        assert!(parse_sweep("ssao_samples").is_err());
        assert!(parse_sweep("x=").is_err());
        assert!(parse_sweep("blur.repeat=-1").is_err());
        assert!(parse_sweep("blur.repeat=0").is_ok(), "0 disables the pass");
        assert!(parse_sweep("scale=-1").is_err());
        assert!(parse_sweep("scale=nan").is_err());
        assert_eq!(parse_sweep("frames=1,16").unwrap().axis, Axis::Frames);
        assert!(parse_sweep("frames=0").is_err());
        assert!(parse_sweep("frames=1025").is_err());
        assert!(parse_sweep("frames=2.5").is_err());
    }

    fn paper() -> (PathBuf, Pipeline) {
        let path = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("pipelines/ssao_toon.ron");
        let pipeline = crate::load(&path).expect("the paper's pipeline loads");
        (path, pipeline)
    }

    #[test]
    fn points_cross_the_sweeps_and_drop_the_file_as_written() {
        let sweeps = [parse_sweep("ssao_samples=4,8").unwrap(), parse_sweep("blur.repeat=1,10").unwrap()];
        let points = points(&[paper()], &sweeps).unwrap();
        let labels: Vec<String> = points.iter().map(Point::label).collect();
        // 8 samples and 10 repeats is the file as written: it appears once, first, without settings.
        assert_eq!(
            labels,
            [
                "ssao_toon",
                "ssao_toon ssao_samples=4 blur.repeat=1",
                "ssao_toon ssao_samples=4",
                "ssao_toon blur.repeat=1"
            ]
        );
    }

    #[test]
    fn a_repeat_of_zero_disables_the_pass() {
        let (_, mut pipeline) = paper();
        apply(&mut pipeline, &[("blur.repeat".into(), "0".into())]).unwrap();
        let blur = pipeline.loaded.doc.value.passes.iter().find(|p| p.common.name == "blur").expect("blur");
        assert!(!blur.common.enabled);
        assert_eq!(blur.common.repeat, 10, "the file's repeat is left alone");
        apply(&mut pipeline, &[("blur.repeat".into(), "2".into())]).unwrap();
        let blur = pipeline.loaded.doc.value.passes.iter().find(|p| p.common.name == "blur").expect("blur");
        assert!(blur.common.enabled && blur.common.repeat == 2, "a count turns a disabled pass back on");
    }

    #[test]
    fn an_uncrossed_sweep_tries_each_value_alone() {
        let mut alone = parse_sweep("ssao_radius=0.25,1.0").unwrap();
        alone.crossed = false;
        let sweeps = [parse_sweep("ssao_samples=4,8").unwrap(), alone];
        let labels: Vec<String> = points(&[paper()], &sweeps).unwrap().iter().map(Point::label).collect();
        // 8 samples is the file as written; the radii are not crossed with 4 samples.
        assert_eq!(
            labels,
            ["ssao_toon", "ssao_toon ssao_samples=4", "ssao_toon ssao_radius=0.25", "ssao_toon ssao_radius=1.0"]
        );
    }

    #[test]
    fn a_sweep_no_file_has_is_an_error_and_out_of_range_values_are_refused() {
        let nowhere = points(&[paper()], &[parse_sweep("nope=1").unwrap()]).unwrap_err().to_string();
        assert!(nowhere.contains("no pipeline has"), "{nowhere}");
        let elsewhere = points(&[paper()], &[parse_sweep("other:ssao_samples=4").unwrap()]).unwrap_err().to_string();
        assert!(elsewhere.contains("among files named `other`"), "{elsewhere}");
        let here = points(&[paper()], &[parse_sweep("ssao_toon:ssao_samples=4").unwrap()]).unwrap();
        assert_eq!(here.len(), 2);
        let error = points(&[paper()], &[parse_sweep("ssao_samples=64").unwrap()]).unwrap_err().to_string();
        assert!(error.contains("ssao_samples"), "{error}");
    }
}
