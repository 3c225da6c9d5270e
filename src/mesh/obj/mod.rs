//! Wavefront OBJ loading through tobj, with errors and warnings that name the file, line and column.
//!
//! tobj reports no positions, and panics or misreads on some malformed input, so the file is first scanned
//! here: every statement tobj would read is checked (indices in range, numbers that parse, finite referenced
//! data), and tobj is then handed a canonical copy holding only what the consumer needs (absolute 1-based
//! indices, no comments, no vertex colours, no `vt`/`vn` that are not asked for). tobj does the single-index
//! vertex welding, the polygon fan triangulation, the object/material split and the MTL parsing. Triangles map
//! back to their source `f` line because tobj emits models, and the triangles in them, in file order.

mod canonical;
mod materials;
mod model;
mod options;
mod scan;
mod text;
mod warnings;

use std::path::{Path, PathBuf};

use super::{MeshData, MeshError, MeshWarning};
use materials::{load_libraries, warn_unknown_materials};
use model::Model;
pub use options::ObjOptions;
use scan::Scan;
use text::decode;
use warnings::Warnings;

/// The meshes of one OBJ file and the problems that did not stop loading it.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct LoadedObj {
    /// One mesh per tobj model that kept at least one triangle, in file order. tobj starts a model at each
    /// `o`/`g` statement and at each `usemtl` that changes the material, so one object may give several.
    pub meshes: Vec<MeshData>,
    /// Dropped degenerate triangles, replaced normals, missing material libraries and the like, in the order
    /// found. Repeats of one kind past the first 20 are summarised in one warning at the end.
    pub warnings: Vec<MeshWarning>,
    /// Every material library the file names (`mtllib`), resolved beside it, whether or not it could be read: the
    /// files that decide the meshes' colours, which live mode watches with the OBJ.
    pub material_libraries: Vec<PathBuf>,
}

/// Loads every object in the OBJ file at `path`, triangulated (polygons as fans) and single-indexed.
///
/// Per mesh: positions; normals when `options.needs.normals` (the file's when every face has them, otherwise
/// computed angle-weighted with `options.crease_degrees`; zero-length or non-finite file normals are replaced by
/// computed ones with a warning); UVs when `options.needs.uvs` and every face has them (flipped to the GPU's
/// top-left origin); the object's material `Kd` from its MTL library when that loads. Negative (relative)
/// indices are resolved. Indices must refer to data defined on earlier lines, as the OBJ format says.
///
/// Degenerate triangles (a repeated vertex, or area below 1e-12 times the mesh's bounding-box diagonal
/// squared) are dropped with a warning naming their `f` line. A missing or broken MTL file only costs the
/// colour (and a warning). Objects left without triangles are skipped.
///
/// Errors: [`MeshError::Io`] when the file cannot be read; [`MeshError::Obj`] with the 1-based line and column
/// for a malformed statement, an index outside the data defined so far, or a non-finite vertex position (or UV)
/// that a face uses (naming the `v`/`vt` line); [`MeshError::Empty`] when no triangle remains;
/// [`MeshError::BadParameter`] for a crease angle outside 0..=180.
pub fn load_obj(path: &Path, options: &ObjOptions) -> Result<LoadedObj, MeshError> {
    if let Some(crease) = options.crease_degrees
        && !(0.0..=180.0).contains(&crease)
    {
        return Err(MeshError::BadParameter {
            what: "crease_degrees".to_owned(),
            value: format!("{crease:?}"),
            reason: "must be between 0 and 180 degrees",
        });
    }
    let bytes = crate::fsio::read_bytes(path, crate::fsio::FileKind::Obj)
        .map_err(|e| MeshError::Io { path: path.to_owned(), message: e.reason() })?;
    let mut warnings = Warnings::default();
    let text = decode(bytes, path, &mut warnings);
    let directory = path.parent().unwrap_or(Path::new(""));
    let scan = Scan::run(&text, path, directory, options.needs, &mut warnings)?;
    let plan = scan.plan(&text, path, options.needs, &mut warnings)?;
    let libraries = load_libraries(&scan, directory, path, &mut warnings);
    warn_unknown_materials(&scan, &libraries, path, &mut warnings);

    let (canonical, triangle_lines) = scan.canonical_text(&plan);
    // The struct update keeps this compiling should another crate switch on tobj's optional fields.
    #[allow(clippy::needless_update, reason = "tobj features can add fields")]
    let tobj_options = tobj::LoadOptions {
        single_index: true,
        triangulate: true,
        ignore_points: true,
        ignore_lines: true,
        ..Default::default()
    };
    let (models, materials) = tobj::load_obj_buf(&mut canonical.as_bytes(), &tobj_options, |library| {
        libraries.get(library).cloned().unwrap_or(Err(tobj::LoadError::OpenFileFailed))
    })
    .map_err(|e| MeshError::Obj {
        path: path.to_owned(),
        line: 0,
        column: 0,
        message: format!("tobj rejected the file after it passed this loader's checks: {e}"),
    })?;
    let materials = materials.unwrap_or_default();

    let stem = path.file_stem().map_or_else(|| "mesh".to_owned(), |s| s.to_string_lossy().into_owned());
    let mut meshes = Vec::new();
    let mut first_triangle = 0;
    for model in models {
        let triangles = model.mesh.indices.len() / 3;
        let lines = triangle_lines.get(first_triangle..first_triangle + triangles).unwrap_or(&[]);
        first_triangle += triangles;
        let color = model
            .mesh
            .material_id
            .and_then(|id| materials.get(id))
            .and_then(|m| m.diffuse)
            .filter(|c| c.iter().all(|v| v.is_finite()));
        // tobj's name for statements before any `o`/`g`: the file's own name says more.
        let name = if model.name == "unnamed_object" { stem.clone() } else { model.name };
        let mesh = Model { name, mesh: model.mesh, lines, material_color: color };
        if let Some(mesh) = mesh.into_mesh_data(path, options, &plan, &mut warnings) {
            meshes.push(mesh);
        }
    }
    if meshes.is_empty() {
        return Err(MeshError::Empty { path: path.to_owned() });
    }
    let mut material_libraries: Vec<PathBuf> = libraries.keys().map(|name| directory.join(name)).collect();
    material_libraries.sort();
    Ok(LoadedObj { meshes, warnings: warnings.finish(), material_libraries })
}
