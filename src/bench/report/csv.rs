//! `bench.csv`: one header row, then one row per point in the given (sweep) order, written by the `csv` crate. The
//! fixed columns are the fields of [`Row`], so each name is tied to its value by serde; then `set.<name>` for every
//! setting name any point has and `pass_ms.<name>` for every pass name any point has (in order of first
//! appearance), empty where a point lacks it.

use std::collections::BTreeMap;
use std::fmt;
use std::path::Path;

use serde::{Serialize, Serializer};

use super::super::pareto::pareto_front;
use super::super::point::BenchPoint;

/// Why `bench.csv` could not be made or written.
#[derive(Debug, thiserror::Error)]
pub enum CsvError {
    /// The CSV writer refused a record.
    #[error("cannot write the bench CSV: {source}")]
    Encode {
        /// The writer's error.
        #[from]
        source: ::csv::Error,
    },
    /// The file could not be written.
    #[error(transparent)]
    Write(#[from] crate::fsio::WriteError),
}

/// A number as Rust prints it (`{}`: the shortest text that reads back to the same f64; `NaN`, `inf`), not as the
/// `csv` crate would (`ryu`: `1.0` for 1): the file's bytes stay what they were.
#[derive(Clone, Copy, Default)]
struct Number(f64);

impl Serialize for Number {
    fn serialize<S: Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        serializer.collect_str(&self.0)
    }
}

impl fmt::Debug for Number {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}", self.0)
    }
}

/// The fixed columns of one row, in file order: `ao_*` are the validation split's with a split (`train_*` empty
/// without one); `raw_ao_rmse`, `cpu_ms`, FLIP and the conditions are empty where absent.
#[derive(Default, Serialize)]
struct Row<'p> {
    label: &'p str,
    pipeline: &'p str,
    /// `name=value; …`.
    settings: String,
    is_paper: bool,
    is_no_ao: bool,
    pareto: bool,
    gpu_ms: Number,
    gpu_ms_min: Number,
    gpu_ms_max: Number,
    ao_ms: Number,
    ao_ms_min: Number,
    ao_ms_max: Number,
    /// Space-separated pass names.
    ao_passes: String,
    rounds: u32,
    cpu_ms: Option<Number>,
    timing_source: &'p str,
    /// `uniform` or `storage`.
    uniforms: Option<&'p str>,
    driver: Option<&'p str>,
    profile: Option<&'p str>,
    /// Unfitted.
    ao_rmse: Number,
    ao_rmse_occluded: Number,
    ao_skill: Number,
    ao_bias: Number,
    ao_rmse_no_ao: Number,
    ao_rmse_occluded_no_ao: Number,
    raw_ao_rmse: Option<Number>,
    ao_rmse_fitted: Number,
    remap_a: Number,
    remap_b: Number,
    pixels: usize,
    occluded_pixels: usize,
    flip_mean: Option<Number>,
    flip_p99: Option<Number>,
    train_ao_rmse: Option<Number>,
    train_ao_skill: Option<Number>,
}

impl<'p> Row<'p> {
    fn of(p: &'p BenchPoint, on_front: bool) -> Self {
        let conditions = p.conditions.as_ref();
        Row {
            label: &p.label,
            pipeline: &p.pipeline,
            settings: p.settings.iter().map(|(k, v)| format!("{k}={v}")).collect::<Vec<_>>().join("; "),
            is_paper: p.is_paper,
            is_no_ao: p.is_no_ao,
            pareto: on_front,
            gpu_ms: Number(p.gpu_ms),
            gpu_ms_min: Number(p.gpu_ms_spread.0),
            gpu_ms_max: Number(p.gpu_ms_spread.1),
            ao_ms: Number(p.ao_ms),
            ao_ms_min: Number(p.ao_ms_spread.0),
            ao_ms_max: Number(p.ao_ms_spread.1),
            ao_passes: p.ao_passes.join(" "),
            rounds: p.rounds,
            cpu_ms: p.cpu_ms.map(Number),
            timing_source: &p.timing_source,
            uniforms: conditions.map(|c| c.uniforms.name()),
            driver: conditions.map(|c| c.driver.as_str()),
            profile: conditions.map(|c| c.profile),
            ao_rmse: Number(p.ao.rmse),
            ao_rmse_occluded: Number(p.ao.rmse_occluded),
            ao_skill: Number(p.ao.skill),
            ao_bias: Number(p.ao.bias),
            ao_rmse_no_ao: Number(p.ao.rmse_no_ao),
            ao_rmse_occluded_no_ao: Number(p.ao.rmse_occluded_no_ao),
            raw_ao_rmse: p.raw_ao.map(|r| Number(r.rmse)),
            ao_rmse_fitted: Number(p.ao.rmse_fitted),
            remap_a: Number(p.ao.remap.0),
            remap_b: Number(p.ao.remap.1),
            pixels: p.ao.pixels,
            occluded_pixels: p.ao.occluded_pixels,
            flip_mean: p.flip_mean.map(Number),
            flip_p99: p.flip_p99.map(Number),
            train_ao_rmse: p.train.map(|t| Number(t.rmse)),
            train_ao_skill: p.train.map(|t| Number(t.skill)),
        }
    }
}

/// The names of [`Row`]'s fields, in order, as the `csv` crate writes a struct's header.
fn fixed_header() -> Result<Vec<String>, ::csv::Error> {
    let mut writer = ::csv::WriterBuilder::new().has_headers(true).from_writer(Vec::new());
    writer.serialize(Row::default())?;
    let bytes = writer.into_inner().map_err(|e| ::csv::Error::from(e.into_error()))?;
    let mut reader = ::csv::ReaderBuilder::new().has_headers(true).from_reader(bytes.as_slice());
    Ok(reader.headers()?.iter().map(str::to_owned).collect())
}

/// Every name of `names` in order of first appearance.
fn first_seen<'p>(names: impl Iterator<Item = &'p str>) -> Vec<&'p str> {
    let mut seen: Vec<&str> = Vec::new();
    for name in names {
        if !seen.contains(&name) {
            seen.push(name);
        }
    }
    seen
}

/// The CSV [`write_csv`] writes, as a string (RFC 4180 line endings; numbers at full precision). A pass listed
/// twice in one point is summed.
pub fn csv_string(points: &[BenchPoint]) -> Result<String, CsvError> {
    let front = pareto_front(points);
    let setting_names = first_seen(points.iter().flat_map(|p| p.settings.iter().map(|(n, _)| n.as_str())));
    let pass_names = first_seen(points.iter().flat_map(|p| p.passes.iter().map(|(n, _)| n.as_str())));
    let mut writer =
        ::csv::WriterBuilder::new().has_headers(false).terminator(::csv::Terminator::CRLF).from_writer(Vec::new());
    let header = fixed_header()?
        .into_iter()
        .chain(setting_names.iter().map(|n| format!("set.{n}")))
        .chain(pass_names.iter().map(|n| format!("pass_ms.{n}")));
    writer.write_record(header)?;
    for (i, p) in points.iter().enumerate() {
        let mut pass_ms: BTreeMap<&str, f64> = BTreeMap::new();
        for (name, ms) in &p.passes {
            *pass_ms.entry(name).or_insert(0.0) += ms;
        }
        let settings: Vec<Option<&str>> = setting_names
            .iter()
            .map(|name| p.settings.iter().find(|(k, _)| k == name).map(|(_, v)| v.as_str()))
            .collect();
        let passes: Vec<Option<Number>> =
            pass_names.iter().map(|name| pass_ms.get(name).copied().map(Number)).collect();
        writer.serialize((Row::of(p, front.contains(&i)), settings, passes))?;
    }
    let bytes = writer.into_inner().map_err(|e| ::csv::Error::from(e.into_error()))?;
    // The writer was given only `&str`s and numbers' text.
    Ok(String::from_utf8_lossy(&bytes).into_owned())
}

/// Writes [`csv_string`] to `path` (the folder must exist).
pub fn write_csv(points: &[BenchPoint], path: &Path) -> Result<(), CsvError> {
    Ok(crate::fsio::write_atomic(path, csv_string(points)?.as_bytes())?)
}
