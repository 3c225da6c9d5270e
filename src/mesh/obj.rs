//! Wavefront OBJ loading through tobj, with errors and warnings that name the file, line and column.
//!
//! tobj reports no positions, and panics or misreads on some malformed input, so the file is first scanned
//! here: every statement tobj would read is checked (indices in range, numbers that parse, finite referenced
//! data), and tobj is then handed a canonical copy holding only what the consumer needs (absolute 1-based
//! indices, no comments, no vertex colours, no `vt`/`vn` that are not asked for). tobj does the single-index
//! vertex welding, the polygon fan triangulation, the object/material split and the MTL parsing. Triangles map
//! back to their source `f` line because tobj emits models, and the triangles in them, in file order.

use std::collections::hash_map::Entry;
use std::collections::{HashMap, HashSet};
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use super::validate::{bounding_diagonal_squared, is_degenerate, is_unit};
use super::{AttributeNeeds, MeshData, MeshError, MeshWarning, compute_normals};

/// How a file is loaded.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct ObjOptions {
    /// Which attributes to read or compute; the rest are neither parsed nor kept.
    pub needs: AttributeNeeds,
    /// When normals are computed (the file has none, or `needs.normals` and some faces lack them), faces meeting
    /// at more than this angle in degrees (0..=180) keep a hard edge; `None` smooths everything. Normals read
    /// from the file are used as they are.
    pub crease_degrees: Option<f32>,
}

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

/// Marks an absent attribute index in a face corner.
const NONE: u32 = u32::MAX;

/// Repeats of one warning kind kept before the rest are only counted.
const WARNINGS_PER_KIND: usize = 20;

/// Collects warnings, keeping the first [`WARNINGS_PER_KIND`] of each repeatable kind.
#[derive(Default)]
struct Warnings {
    list: Vec<MeshWarning>,
    /// (kind, file, how many were counted) per repeatable kind, in first-seen order.
    counts: Vec<(&'static str, PathBuf, usize)>,
}

impl Warnings {
    fn push(&mut self, path: &Path, line: usize, message: String) {
        self.list.push(MeshWarning { path: path.to_owned(), line, message });
    }

    /// Like `push`, but only the first [`WARNINGS_PER_KIND`] of `kind` are kept; the rest are summarised.
    fn push_capped(&mut self, kind: &'static str, path: &Path, line: usize, message: String) {
        let count = match self.counts.iter_mut().find(|(k, p, _)| *k == kind && p == path) {
            Some((_, _, count)) => count,
            None => {
                self.counts.push((kind, path.to_owned(), 0));
                let last = self.counts.len() - 1;
                &mut self.counts[last].2
            }
        };
        *count += 1;
        if *count <= WARNINGS_PER_KIND {
            self.push(path, line, message);
        }
    }

    fn finish(mut self) -> Vec<MeshWarning> {
        for (kind, path, count) in std::mem::take(&mut self.counts) {
            if count > WARNINGS_PER_KIND {
                let message = format!("{} more {kind} warnings not shown", count - WARNINGS_PER_KIND);
                self.push(&path, 0, message);
            }
        }
        self.list
    }
}

/// The file as text: invalid UTF-8 is replaced (with a warning) so one bad byte in a comment or name does not
/// lose the mesh; a byte-order mark is dropped so the first statement is still recognised.
fn decode(bytes: Vec<u8>, path: &Path, warnings: &mut Warnings) -> String {
    let text = match crate::fsio::read::decode(path, bytes) {
        Ok(text) => text,
        Err(bad) => {
            let message = format!("not valid UTF-8 from column {}; the invalid bytes were replaced", bad.column);
            warnings.push(path, bad.line, message);
            bad.lossy
        }
    };
    match text.strip_prefix('\u{feff}') {
        Some(rest) => rest.to_owned(),
        None => text,
    }
}

/// Whitespace-separated tokens of `line` with their byte offsets into it.
fn tokens(line: &str) -> impl Iterator<Item = (usize, &str)> {
    line.split_whitespace().map(move |t| (t.as_ptr() as usize - line.as_ptr() as usize, t))
}

/// The text of `line` from its second token on, trimmed; empty when there is none.
fn remainder<'a>(line: &'a str, rest: &[(usize, &str)]) -> &'a str {
    rest.first().map_or("", |&(start, _)| line[start..].trim())
}

/// 1-based character column of byte offset `offset` in `line`.
fn column(line: &str, offset: usize) -> usize {
    line.get(..offset).map_or(1, |prefix| prefix.chars().count() + 1)
}

/// The part of a line before any `#` comment.
fn strip_comment(line: &str) -> &str {
    line.split_once('#').map_or(line, |(before, _)| before)
}

/// `"1 vertex"` / `"6 vertices"`.
fn count_of(n: usize, one: &str, many: &str) -> String {
    if n == 1 { format!("1 {one}") } else { format!("{n} {many}") }
}

fn obj_error(path: &Path, line: usize, column: usize, message: String) -> MeshError {
    MeshError::Obj { path: path.to_owned(), line, column, message }
}

/// One `f` statement with at least three corners.
struct Face {
    /// 1-based line.
    line: u32,
    /// First corner in [`Scan::corners`].
    first: u32,
    /// Number of corners (>= 3).
    len: u32,
}

/// A statement that shapes tobj's models, kept in file order.
enum Event {
    /// `o` or `g` with its name.
    Object(String),
    /// `usemtl` with the material name and its 1-based line.
    UseMaterial(String, u32),
    /// The material library files an `mtllib` statement names, and its 1-based line.
    Library(Vec<String>, u32),
    /// A face, by index into [`Scan::faces`].
    Face(u32),
}

/// Everything the scan learnt about the file.
#[derive(Default)]
struct Scan {
    /// Positions after the optional `w` division; may be non-finite (checked where used).
    positions: Vec<[f32; 3]>,
    /// 1-based line of each `v`.
    position_lines: Vec<u32>,
    /// Texture coordinates, parsed only when UVs are needed (otherwise empty while `texcoord_lines` counts).
    texcoords: Vec<[f32; 2]>,
    texcoord_lines: Vec<u32>,
    /// Normals, parsed only when normals are needed.
    normals: Vec<[f32; 3]>,
    normal_lines: Vec<u32>,
    /// Face corners as 0-based (position, texcoord, normal); [`NONE`] where absent.
    corners: Vec<[u32; 3]>,
    faces: Vec<Face>,
    events: Vec<Event>,
}

/// What the canonical copy keeps, decided once the whole file has been seen.
struct Plan {
    uvs: bool,
    file_normals: bool,
}

impl Scan {
    fn run(
        text: &str,
        path: &Path,
        directory: &Path,
        needs: AttributeNeeds,
        warnings: &mut Warnings,
    ) -> Result<Self, MeshError> {
        let mut scan = Self::default();
        // Reused across lines: one allocation instead of one per statement.
        let mut rest: Vec<(usize, &str)> = Vec::new();
        for (number, raw) in text.lines().enumerate() {
            let number = number + 1;
            let line = strip_comment(raw);
            let mut words = tokens(line);
            let Some((_, keyword)) = words.next() else {
                continue;
            };
            rest.clear();
            rest.extend(words);
            let err = |offset: usize, message: String| obj_error(path, number, column(raw, offset), message);
            let end = line.trim_end().len();
            let line_u32 = u32::try_from(number).map_err(|_| err(0, "the file has too many lines".to_owned()))?;
            match keyword {
                "v" => {
                    if rest.len() < 3 {
                        return Err(err(end, format!("a vertex needs 3 coordinates, found {}", rest.len())));
                    }
                    let mut p = [0.0f32; 3];
                    for (slot, &(offset, word)) in p.iter_mut().zip(&rest) {
                        *slot = parse_number(word).ok_or_else(|| err(offset, not_a_number(word)))?;
                    }
                    // Four values are x y z w (homogeneous); other extras are vertex colours, unused here.
                    if let [_, _, _, (offset, word)] = rest[..] {
                        let w = parse_number(word).ok_or_else(|| err(offset, not_a_number(word)))?;
                        if w == 0.0 {
                            return Err(err(offset, "the vertex weight w is 0".to_owned()));
                        }
                        p = p.map(|c| c / w);
                    }
                    scan.positions.push(p);
                    scan.position_lines.push(line_u32);
                }
                "vt" => {
                    if needs.uvs {
                        let Some(&(offset, word)) = rest.first() else {
                            return Err(err(end, "a texture coordinate needs at least 1 value".to_owned()));
                        };
                        let u = parse_number(word).ok_or_else(|| err(offset, not_a_number(word)))?;
                        // `vt u` alone is a 1D coordinate: v defaults to 0, as the format says.
                        let v = match rest.get(1) {
                            Some(&(offset, word)) => {
                                parse_number(word).ok_or_else(|| err(offset, not_a_number(word)))?
                            }
                            None => 0.0,
                        };
                        scan.texcoords.push([u, v]);
                    }
                    scan.texcoord_lines.push(line_u32);
                }
                "vn" => {
                    if needs.normals {
                        if rest.len() < 3 {
                            return Err(err(end, format!("a normal needs 3 components, found {}", rest.len())));
                        }
                        let mut n = [0.0f32; 3];
                        for (slot, &(offset, word)) in n.iter_mut().zip(&rest) {
                            *slot = parse_number(word).ok_or_else(|| err(offset, not_a_number(word)))?;
                        }
                        scan.normals.push(n);
                    }
                    scan.normal_lines.push(line_u32);
                }
                "f" => {
                    let first = scan.corners.len();
                    for &(offset, word) in &rest {
                        let corner = scan.corner(word, raw, offset, path, number)?;
                        scan.corners.push(corner);
                    }
                    if rest.len() < 3 {
                        scan.corners.truncate(first);
                        let what = count_of(rest.len(), "vertex", "vertices");
                        warnings.push(path, number, format!("face with {what} ignored: a triangle needs 3"));
                        continue;
                    }
                    let too_many = || err(0, "the file has too many face corners".to_owned());
                    let face = Face {
                        line: line_u32,
                        first: u32::try_from(first).map_err(|_| too_many())?,
                        len: u32::try_from(rest.len()).map_err(|_| too_many())?,
                    };
                    scan.events.push(Event::Face(scan.faces.len() as u32));
                    scan.faces.push(face);
                }
                "o" | "g" => {
                    scan.events.push(Event::Object(remainder(line, &rest).to_owned()));
                }
                "usemtl" => {
                    // Taken whole, inner spacing included, to match the `newmtl` name tobj reads from the MTL.
                    let name = remainder(line, &rest).to_owned();
                    if name.is_empty() {
                        warnings.push(path, number, "usemtl without a material name ignored".to_owned());
                    } else {
                        scan.events.push(Event::UseMaterial(name, line_u32));
                    }
                }
                "mtllib" => {
                    let whole = remainder(line, &rest);
                    if whole.is_empty() {
                        warnings.push(path, number, "mtllib without a file name ignored".to_owned());
                        continue;
                    }
                    // The format allows several names; tobj reads one name with spaces. Take the whole text as one
                    // file when such a file exists, else split it.
                    let names = if directory.join(whole).is_file() {
                        vec![whole.to_owned()]
                    } else {
                        whole.split_whitespace().map(str::to_owned).collect()
                    };
                    scan.events.push(Event::Library(names, line_u32));
                }
                // `l` polylines and `p` points draw no triangles; smoothing groups, curves and the rest are
                // not geometry this loader uses.
                _ => {}
            }
        }
        Ok(scan)
    }

    /// Parses one face corner `v`, `v/vt`, `v//vn` or `v/vt/vn` starting at byte `offset` of `raw`, resolving
    /// negative indices against the data defined so far.
    fn corner(&self, word: &str, raw: &str, offset: usize, path: &Path, number: usize) -> Result<[u32; 3], MeshError> {
        let mut corner = [NONE; 3];
        let mut part_offset = offset;
        let counts = [self.positions.len(), self.texcoord_lines.len(), self.normal_lines.len()];
        const WHAT: [(&str, &str, &str); 3] = [
            ("face index", "vertex", "vertices"),
            ("texture coordinate index", "texture coordinate", "texture coordinates"),
            ("normal index", "normal", "normals"),
        ];
        if word.split('/').count() > 3 {
            let message = format!("face vertex '{word}' has more than 3 parts (v/vt/vn)");
            return Err(obj_error(path, number, column(raw, offset), message));
        }
        for (slot, part) in word.split('/').enumerate() {
            let err = |message: String| obj_error(path, number, column(raw, part_offset), message);
            if part.is_empty() {
                if slot == 0 {
                    return Err(err(format!("face vertex '{word}' has no position index")));
                }
            } else {
                let (label, one, many) = WHAT[slot];
                let count = counts[slot];
                let index: i64 = part.parse().map_err(|_| err(format!("cannot read '{part}' as an index")))?;
                let resolved = match index {
                    0 => return Err(err(format!("{label} 0 is invalid: OBJ indices start at 1"))),
                    i if i > 0 => i - 1,
                    i => count as i64 + i,
                };
                if resolved >= count as i64 {
                    return Err(err(format!("{label} {index} is past the {}", count_of(count, one, many))));
                }
                if resolved < 0 {
                    let defined = count_of(count, one, many);
                    return Err(err(format!("{label} {index} reaches before the first of the {defined}")));
                }
                // In 0..count, and count is at most the number of lines, which was checked to fit u32.
                corner[slot] = u32::try_from(resolved).map_err(|_| err(format!("{label} {index} is too large")))?;
            }
            part_offset += part.len() + 1;
        }
        Ok(corner)
    }

    /// Decides which attributes the canonical copy keeps, and checks that everything it keeps is usable.
    fn plan(&self, text: &str, path: &Path, needs: AttributeNeeds, warnings: &mut Warnings) -> Result<Plan, MeshError> {
        let uvs = needs.uvs && self.uniform(1, "texture coordinates", "UVs are dropped", path, warnings);
        let file_normals = needs.normals && self.uniform(2, "normals", "normals are computed", path, warnings);
        let mut warned = HashSet::new();
        for face in &self.faces {
            for corner in self.face_corners(face) {
                let p = corner[0] as usize;
                if self.positions.get(p).is_some_and(|p| !p.iter().all(|c| c.is_finite())) {
                    return Err(self.non_finite_error(
                        text,
                        path,
                        self.position_lines[p],
                        face.line,
                        "vertex position",
                    ));
                }
                if uvs
                    && let Some(uv) = self.texcoords.get(corner[1] as usize)
                    && !uv.iter().all(|c| c.is_finite())
                {
                    let line = self.texcoord_lines[corner[1] as usize];
                    return Err(self.non_finite_error(text, path, line, face.line, "texture coordinate"));
                }
                let n = corner[2] as usize;
                if file_normals && self.normals.get(n).is_some_and(|v| !usable_normal(v)) && warned.insert(n) {
                    let message = "zero-length or non-finite normal replaced by a computed one".to_owned();
                    warnings.push_capped("bad normal", path, self.normal_lines[n] as usize, message);
                }
            }
        }
        Ok(Plan { uvs, file_normals })
    }

    /// True when every face corner has attribute `slot` (1: texcoord, 2: normal). When only some do, warns at
    /// the first face that lacks it and returns false: a mesh cannot mix vertices with and without it.
    fn uniform(&self, slot: usize, what: &str, consequence: &str, path: &Path, warnings: &mut Warnings) -> bool {
        let lacks = |face: &&Face| self.face_corners(face).any(|c| c[slot] == NONE);
        let Some(first_lacking) = self.faces.iter().find(lacks) else {
            return !self.faces.is_empty();
        };
        if self.faces.iter().any(|f| self.face_corners(f).any(|c| c[slot] != NONE)) {
            let message = format!("this face has no {what} but others do; the file's {consequence}");
            warnings.push(path, first_lacking.line as usize, message);
        }
        false
    }

    fn face_corners<'a>(&'a self, face: &Face) -> impl Iterator<Item = [u32; 3]> + 'a {
        let range = face.first as usize..(face.first + face.len) as usize;
        self.corners.get(range).unwrap_or(&[]).iter().copied()
    }

    /// The error for a non-finite `v`/`vt` on `data_line` that the face on `face_line` uses, pointing at the
    /// first non-finite number on that line (or the `w` that made it so).
    fn non_finite_error(&self, text: &str, path: &Path, data_line: u32, face_line: u32, what: &str) -> MeshError {
        let raw = text.lines().nth(data_line as usize - 1).unwrap_or("");
        let numbers: Vec<(usize, &str)> = tokens(strip_comment(raw)).skip(1).collect();
        let bad = numbers.iter().find(|(_, w)| parse_number(w).is_some_and(|v| !v.is_finite()));
        let offset = bad.or(numbers.get(3)).map_or(0, |&(offset, _)| offset);
        let message = format!("{what} is not finite; the face on line {face_line} uses it");
        obj_error(path, data_line as usize, column(raw, offset), message)
    }

    /// The canonical OBJ text for tobj, and the 1-based source line of each triangle it will produce, in order.
    fn canonical_text(&self, plan: &Plan) -> (String, Vec<u32>) {
        let mut out = String::with_capacity(self.positions.len() * 32 + self.corners.len() * 12);
        // `{:?}` prints the shortest text that reads back to the same f32, so tobj sees exactly these values.
        for p in &self.positions {
            let p = if p.iter().all(|c| c.is_finite()) { *p } else { [0.0; 3] };
            let _ = writeln!(out, "v {:?} {:?} {:?}", p[0], p[1], p[2]);
        }
        if plan.uvs {
            for uv in &self.texcoords {
                // OBJ puts v = 0 at the image's bottom, the GPU at its top.
                let uv = if uv.iter().all(|c| c.is_finite()) { *uv } else { [0.0; 2] };
                let _ = writeln!(out, "vt {:?} {:?}", uv[0], 1.0 - uv[1]);
            }
        }
        if plan.file_normals {
            for n in &self.normals {
                // Zeros mark the normals to recompute after tobj; they cannot be confused with a usable one.
                let n = if usable_normal(n) { *n } else { [0.0; 3] };
                let _ = writeln!(out, "vn {:?} {:?} {:?}", n[0], n[1], n[2]);
            }
        }
        let mut triangle_lines = Vec::with_capacity(self.corners.len());
        for event in &self.events {
            match event {
                Event::Object(name) => {
                    let _ = writeln!(out, "o {name}");
                }
                Event::UseMaterial(name, _) => {
                    let _ = writeln!(out, "usemtl {name}");
                }
                Event::Library(names, _) => {
                    for name in names {
                        let _ = writeln!(out, "mtllib {name}");
                    }
                }
                &Event::Face(index) => {
                    let Some(face) = self.faces.get(index as usize) else {
                        continue;
                    };
                    out.push('f');
                    for [v, vt, vn] in self.face_corners(face) {
                        let _ = write!(out, " {}", v + 1);
                        match (plan.uvs, plan.file_normals) {
                            (true, true) => {
                                let _ = write!(out, "/{}/{}", vt + 1, vn + 1);
                            }
                            (true, false) => {
                                let _ = write!(out, "/{}", vt + 1);
                            }
                            (false, true) => {
                                let _ = write!(out, "//{}", vn + 1);
                            }
                            (false, false) => {}
                        }
                    }
                    out.push('\n');
                    triangle_lines.extend(std::iter::repeat_n(face.line, face.len as usize - 2));
                }
            }
        }
        (out, triangle_lines)
    }
}

/// Parses an OBJ number the way tobj does (Rust's f32 grammar, which also accepts `nan` and `inf`).
fn parse_number(word: &str) -> Option<f32> {
    word.parse().ok()
}

fn not_a_number(word: &str) -> String {
    format!("cannot read '{word}' as a number")
}

/// A file normal that can be normalised (finite and not too close to zero).
fn usable_normal(n: &[f32; 3]) -> bool {
    glam::Vec3::from_array(*n).try_normalize().is_some()
}

/// Reads every material library the file names, keyed by the name tobj will ask for. A library that cannot be
/// read or parsed becomes an error result (tobj then loads the file without its materials) and a warning.
fn load_libraries(
    scan: &Scan,
    directory: &Path,
    obj_path: &Path,
    warnings: &mut Warnings,
) -> HashMap<PathBuf, tobj::MTLLoadResult> {
    let mut libraries = HashMap::new();
    for event in &scan.events {
        let Event::Library(names, line) = event else {
            continue;
        };
        for name in names {
            if let Entry::Vacant(slot) = libraries.entry(PathBuf::from(name)) {
                slot.insert(load_library(&directory.join(name), obj_path, *line as usize, warnings));
            }
        }
    }
    libraries
}

fn load_library(path: &Path, obj_path: &Path, obj_line: usize, warnings: &mut Warnings) -> tobj::MTLLoadResult {
    let bytes = match crate::fsio::read_bytes(path, crate::fsio::FileKind::Mtl) {
        Ok(bytes) => bytes,
        Err(e) => {
            let message =
                format!("cannot read material library {}: {}; its materials get no colour", path.display(), e.reason());
            warnings.push(obj_path, obj_line, message);
            return Err(tobj::LoadError::OpenFileFailed);
        }
    };
    let text = decode(bytes, path, warnings);
    for (number, line) in text.lines().enumerate() {
        let words: Vec<&str> = line.split_whitespace().collect();
        let Some(&key) = words.first() else { continue };
        if !matches!(key, "Ka" | "Kd" | "Ks" | "Ke") {
            continue;
        }
        // tobj panics on a colour with fewer than three values, so that never reaches it.
        if words.len() < 4 {
            let message = format!("{key} needs 3 values; the library is ignored");
            warnings.push(path, number + 1, message);
            return Err(tobj::LoadError::MaterialParseError);
        }
        let values = words[1..4].iter().map(|w| parse_number(w));
        if key == "Kd" && values.clone().all(|v| v.is_some()) && !values.flatten().all(f32::is_finite) {
            warnings.push(path, number + 1, "Kd is not finite; the material gets no colour".to_owned());
        }
    }
    tobj::load_mtl_buf(&mut text.as_bytes()).inspect_err(|e| {
        // tobj's MTL errors depend on one line alone, so the first line that fails by itself is the culprit.
        let line = text.lines().position(|l| tobj::load_mtl_buf(&mut l.as_bytes()).is_err()).map_or(0, |i| i + 1);
        let message = format!("cannot parse the material library ({e}); its materials get no colour");
        warnings.push(path, line, message);
    })
}

/// Warns once per `usemtl` name that no loaded library defines.
fn warn_unknown_materials(
    scan: &Scan,
    libraries: &HashMap<PathBuf, tobj::MTLLoadResult>,
    path: &Path,
    warnings: &mut Warnings,
) {
    let known: HashSet<&str> =
        libraries.values().flatten().flat_map(|(_, names)| names.keys().map(String::as_str)).collect();
    let mut warned = HashSet::new();
    for event in &scan.events {
        if let Event::UseMaterial(name, line) = event
            && !known.contains(name.as_str())
            && warned.insert(name.as_str())
        {
            let message = format!("material '{name}' is not defined by any loaded material library; no colour");
            warnings.push(path, *line as usize, message);
        }
    }
}

/// One tobj model on its way to a [`MeshData`].
struct Model<'a> {
    name: String,
    mesh: tobj::Mesh,
    /// 1-based source line of each of the model's triangles.
    lines: &'a [u32],
    material_color: Option<[f32; 3]>,
}

impl Model<'_> {
    /// Drops degenerate triangles, keeps the planned attributes and computes normals where needed; `None` when
    /// no triangle is left.
    fn into_mesh_data(
        self,
        path: &Path,
        options: &ObjOptions,
        plan: &Plan,
        warnings: &mut Warnings,
    ) -> Option<MeshData> {
        let mesh = self.mesh;
        let positions: Vec<[f32; 3]> = mesh.positions.chunks_exact(3).map(|c| [c[0], c[1], c[2]]).collect();
        let count = positions.len();
        let diagonal_squared = bounding_diagonal_squared(&positions, &mesh.indices);
        let mut indices = Vec::with_capacity(mesh.indices.len());
        for (t, tri) in mesh.indices.chunks_exact(3).enumerate() {
            let tri = [tri[0], tri[1], tri[2]];
            if is_degenerate(&positions, tri, diagonal_squared) {
                let line = self.lines.get(t).map_or(0, |&l| l as usize);
                let message = "degenerate triangle (zero area or a repeated vertex) dropped".to_owned();
                warnings.push_capped("degenerate triangle", path, line, message);
            } else {
                indices.extend_from_slice(&tri);
            }
        }
        if indices.is_empty() {
            return None;
        }
        let uvs = (plan.uvs && mesh.texcoords.len() == 2 * count)
            .then(|| mesh.texcoords.chunks_exact(2).map(|c| [c[0], c[1]]).collect::<Vec<_>>());
        let file_normals = (options.needs.normals && plan.file_normals && mesh.normals.len() == 3 * count)
            .then(|| mesh.normals.chunks_exact(3).map(|c| [c[0], c[1], c[2]]).collect::<Vec<_>>());
        let mut vertices = Vertices { positions, uvs, normals: file_normals };
        vertices.drop_unused(&mut indices);

        let Vertices { positions, uvs, normals: file_normals } = vertices;
        let (positions, normals, indices, uvs) = if !options.needs.normals {
            (positions, Vec::new(), indices, uvs)
        } else if let Some(mut normals) = file_normals {
            let mut any_bad = false;
            for n in &mut normals {
                match glam::Vec3::from_array(*n).try_normalize() {
                    Some(unit) => *n = unit.to_array(),
                    None => any_bad = true,
                }
            }
            if any_bad {
                // Smooth normals over the same vertices (no crease split, which would renumber them).
                let (_, computed, _, _) = compute_normals(&positions, &indices, None);
                for (n, c) in normals.iter_mut().zip(computed) {
                    if !is_unit(n) {
                        *n = c;
                    }
                }
            }
            (positions, normals, indices, uvs)
        } else {
            let (positions, normals, indices, original) = compute_normals(&positions, &indices, options.crease_degrees);
            let uvs = uvs.map(|uvs| original.iter().map(|&i| uvs[i as usize]).collect());
            (positions, normals, indices, uvs)
        };
        Some(MeshData { name: self.name, positions, normals, uvs, indices, material_color: self.material_color })
    }
}

/// Per-vertex arrays of one mesh, kept aligned while unused vertices are removed.
struct Vertices {
    positions: Vec<[f32; 3]>,
    uvs: Option<Vec<[f32; 2]>>,
    normals: Option<Vec<[f32; 3]>>,
}

impl Vertices {
    /// Removes vertices no index refers to (left by dropped triangles), keeping the others in order.
    fn drop_unused(&mut self, indices: &mut [u32]) {
        let mut new_index = vec![NONE; self.positions.len()];
        for &i in indices.iter() {
            new_index[i as usize] = 0;
        }
        if new_index.iter().all(|&n| n == 0) {
            return;
        }
        let mut next = 0;
        for slot in &mut new_index {
            if *slot == 0 {
                *slot = next;
                next += 1;
            }
        }
        fn keep<T: Copy>(values: &mut Vec<T>, new_index: &[u32]) {
            let mut i = 0;
            values.retain(|_| {
                i += 1;
                new_index[i - 1] != NONE
            });
        }
        keep(&mut self.positions, &new_index);
        if let Some(uvs) = &mut self.uvs {
            keep(uvs, &new_index);
        }
        if let Some(normals) = &mut self.normals {
            keep(normals, &new_index);
        }
        for i in indices.iter_mut() {
            *i = new_index[*i as usize];
        }
    }
}
