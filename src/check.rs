//! `pipewright check`: what `render` would reject in a pipeline file (its scene's meshes included) without
//! rendering, and the machine-readable form of the result (`check --json`).
//!
//! May use: the library's entry points (`load`, `graph`, `scene`), `diag`, serde_json.

use std::path::Path;

use codespan_reporting::diagnostic::Diagnostic;

use crate::diag::{FileId, Sources};
use crate::graph::{CompileOptions, Compiled};
use crate::limits::DeviceLimits;
use crate::mesh::MeshWarning;
use crate::{Error, Pipeline};

/// A file that passed: its pipeline, the compile result with its warnings, the meshes' warnings.
pub struct Checked {
    /// The loaded pipeline (its `sources` render the warnings).
    pub pipeline: Pipeline,
    /// The plan and the compiler's warnings.
    pub compiled: Compiled,
    /// Warnings from loading the scene's meshes.
    pub mesh_warnings: Vec<MeshWarning>,
}

impl Checked {
    /// The compiler's warnings as diagnostics.
    pub fn warnings(&self) -> Vec<Diagnostic<FileId>> {
        self.compiled.warnings.iter().map(|w| w.to_diagnostic()).collect()
    }

    /// The `check --json` entry of this file (`ok: true`, the compiler's and the meshes' warnings).
    pub fn json(&self, path: &Path) -> serde_json::Value {
        let mut entry = json_entry(path, true, &self.pipeline.loaded.sources, &self.warnings());
        if let Some(list) = entry["diagnostics"].as_array_mut() {
            list.extend(self.mesh_warnings.iter().map(mesh_warning_json));
        }
        entry
    }
}

/// Loads `path`, compiles it at `size` against `limits` and loads its scene as `render` would.
pub fn check_file(path: &Path, size: (u32, u32), limits: &DeviceLimits) -> Result<Checked, Error> {
    let pipeline = crate::load(path)?;
    let mut options = CompileOptions::new(size.0, size.1);
    options.limits = limits.clone();
    let compiled = pipeline.compile(&options)?;
    let scene = pipeline.load_scene_within(&compiled.plan, Some(limits))?;
    let mesh_warnings = scene.map(|scene| scene.warnings).unwrap_or_default();
    Ok(Checked { pipeline, compiled, mesh_warnings })
}

/// The `check --json` entry of a file that failed with `error`: its diagnostics with file, line and column when it
/// is a file error, else the message alone.
pub fn error_json(path: &Path, error: &Error) -> serde_json::Value {
    match error {
        Error::File(report) => json_entry(path, false, &report.sources, &report.diagnostics),
        other => serde_json::json!({
            "file": path.to_string_lossy(),
            "ok": false,
            "diagnostics": [{"severity": "error", "message": other.to_string()}],
        }),
    }
}

fn mesh_warning_json(warning: &MeshWarning) -> serde_json::Value {
    serde_json::json!({
        "severity": "warning",
        "message": warning.message,
        "file": warning.path.display().to_string(),
        "line": (warning.line > 0).then_some(warning.line),
        "column": serde_json::Value::Null,
        "notes": [],
    })
}

fn json_entry(path: &Path, ok: bool, sources: &Sources, diagnostics: &[Diagnostic<FileId>]) -> serde_json::Value {
    let items: Vec<serde_json::Value> = diagnostics
        .iter()
        .map(|d| {
            let (file, line, column) = match d.labels.first() {
                Some(l) => {
                    let (line, column) = sources.line_column(l.file_id, l.range.start);
                    (Some(sources.path(l.file_id).display().to_string()), Some(line), Some(column))
                }
                None => (None, None, None),
            };
            serde_json::json!({
                "severity": format!("{:?}", d.severity).to_lowercase(),
                "message": d.message,
                "file": file,
                "line": line,
                "column": column,
                "notes": d.notes,
            })
        })
        .collect();
    // `to_string_lossy`: serde_json refuses a path that is not UTF-8, and the report must still be written.
    serde_json::json!({"file": path.to_string_lossy(), "ok": ok, "diagnostics": items})
}
