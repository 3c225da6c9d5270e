//! The scan that runs before tobj: every statement tobj would read is checked, with the file's line and column in
//! each error (indices in range, numbers that parse, finite referenced data), and what the canonical copy needs is
//! kept ([`Scan`]).

use std::collections::HashSet;
use std::path::Path;

use super::super::{AttributeNeeds, MeshError};
use super::text::{column, count_of, not_a_number, obj_error, parse_number, remainder, strip_comment, tokens};
use super::warnings::Warnings;

/// Marks an absent attribute index in a face corner.
pub(super) const NONE: u32 = u32::MAX;

/// One `f` statement with at least three corners.
pub(super) struct Face {
    /// 1-based line.
    pub(super) line: u32,
    /// First corner in [`Scan::corners`].
    pub(super) first: u32,
    /// Number of corners (>= 3).
    pub(super) len: u32,
}

/// A statement that shapes tobj's models, kept in file order.
pub(super) enum Event {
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
pub(super) struct Scan {
    /// Positions after the optional `w` division; may be non-finite (checked where used).
    pub(super) positions: Vec<[f32; 3]>,
    /// 1-based line of each `v`.
    pub(super) position_lines: Vec<u32>,
    /// Texture coordinates, parsed only when UVs are needed (otherwise empty while `texcoord_lines` counts).
    pub(super) texcoords: Vec<[f32; 2]>,
    pub(super) texcoord_lines: Vec<u32>,
    /// Normals, parsed only when normals are needed.
    pub(super) normals: Vec<[f32; 3]>,
    pub(super) normal_lines: Vec<u32>,
    /// Face corners as 0-based (position, texcoord, normal); [`NONE`] where absent.
    pub(super) corners: Vec<[u32; 3]>,
    pub(super) faces: Vec<Face>,
    pub(super) events: Vec<Event>,
}

/// What the canonical copy keeps, decided once the whole file has been seen.
pub(super) struct Plan {
    pub(super) uvs: bool,
    pub(super) file_normals: bool,
}

/// One statement (a line with a keyword) being scanned.
struct Statement<'a> {
    path: &'a Path,
    /// The line as written, comment included: columns count from its start.
    raw: &'a str,
    /// The line before any comment.
    line: &'a str,
    /// 1-based line number.
    number: usize,
    /// The tokens after the keyword, with their byte offsets into the line.
    rest: &'a [(usize, &'a str)],
}

impl Statement<'_> {
    /// An error at byte `offset` of the line.
    fn err(&self, offset: usize, message: String) -> MeshError {
        obj_error(self.path, self.number, column(self.raw, offset), message)
    }

    /// The byte offset just past the statement's last token: where a missing value is reported.
    fn end(&self) -> usize {
        self.line.trim_end().len()
    }
}

impl Scan {
    /// Reads every statement of `text` (the file at `path`, whose material libraries are beside it in
    /// `directory`), parsing only the attributes `needs` asks for.
    pub(super) fn run(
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
            let statement = Statement { path, raw, line, number, rest: &rest };
            let line_u32 =
                u32::try_from(number).map_err(|_| statement.err(0, "the file has too many lines".to_owned()))?;
            match keyword {
                "v" => scan.vertex(&statement, line_u32)?,
                "vt" => scan.texcoord(&statement, line_u32, needs.uvs)?,
                "vn" => scan.normal(&statement, line_u32, needs.normals)?,
                "f" => scan.face(&statement, line_u32, warnings)?,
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
                "mtllib" => scan.library(&statement, line_u32, directory, warnings),
                // `l` polylines and `p` points draw no triangles; smoothing groups, curves and the rest are
                // not geometry this loader uses.
                _ => {}
            }
        }
        Ok(scan)
    }

    /// `v x y z [w]`.
    fn vertex(&mut self, statement: &Statement, line: u32) -> Result<(), MeshError> {
        let (rest, err) = (statement.rest, |offset, message| statement.err(offset, message));
        if rest.len() < 3 {
            return Err(err(statement.end(), format!("a vertex needs 3 coordinates, found {}", rest.len())));
        }
        let mut p = [0.0f32; 3];
        for (slot, &(offset, word)) in p.iter_mut().zip(rest) {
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
        self.positions.push(p);
        self.position_lines.push(line);
        Ok(())
    }

    /// `vt u [v [w]]`: parsed when UVs are `needed`, counted always (face indices refer to it).
    fn texcoord(&mut self, statement: &Statement, line: u32, needed: bool) -> Result<(), MeshError> {
        let err = |offset, message| statement.err(offset, message);
        if needed {
            let Some(&(offset, word)) = statement.rest.first() else {
                return Err(err(statement.end(), "a texture coordinate needs at least 1 value".to_owned()));
            };
            let u = parse_number(word).ok_or_else(|| err(offset, not_a_number(word)))?;
            // `vt u` alone is a 1D coordinate: v defaults to 0, as the format says.
            let v = match statement.rest.get(1) {
                Some(&(offset, word)) => parse_number(word).ok_or_else(|| err(offset, not_a_number(word)))?,
                None => 0.0,
            };
            self.texcoords.push([u, v]);
        }
        self.texcoord_lines.push(line);
        Ok(())
    }

    /// `vn x y z`: parsed when normals are `needed`, counted always.
    fn normal(&mut self, statement: &Statement, line: u32, needed: bool) -> Result<(), MeshError> {
        let (rest, err) = (statement.rest, |offset, message| statement.err(offset, message));
        if needed {
            if rest.len() < 3 {
                return Err(err(statement.end(), format!("a normal needs 3 components, found {}", rest.len())));
            }
            let mut n = [0.0f32; 3];
            for (slot, &(offset, word)) in n.iter_mut().zip(rest) {
                *slot = parse_number(word).ok_or_else(|| err(offset, not_a_number(word)))?;
            }
            self.normals.push(n);
        }
        self.normal_lines.push(line);
        Ok(())
    }

    /// `f v1 v2 v3 …`: fewer than three corners is a warning, not a face.
    fn face(&mut self, statement: &Statement, line: u32, warnings: &mut Warnings) -> Result<(), MeshError> {
        let (rest, number) = (statement.rest, statement.number);
        let first = self.corners.len();
        for &(offset, word) in rest {
            let corner = self.corner(word, statement.raw, offset, statement.path, number)?;
            self.corners.push(corner);
        }
        if rest.len() < 3 {
            self.corners.truncate(first);
            let what = count_of(rest.len(), "vertex", "vertices");
            warnings.push(statement.path, number, format!("face with {what} ignored: a triangle needs 3"));
            return Ok(());
        }
        let too_many = || statement.err(0, "the file has too many face corners".to_owned());
        let face = Face {
            line,
            first: u32::try_from(first).map_err(|_| too_many())?,
            len: u32::try_from(rest.len()).map_err(|_| too_many())?,
        };
        self.events.push(Event::Face(self.faces.len() as u32));
        self.faces.push(face);
        Ok(())
    }

    /// `mtllib name…`, the names resolved against `directory` only to tell one name with spaces from several.
    fn library(&mut self, statement: &Statement, line: u32, directory: &Path, warnings: &mut Warnings) {
        let whole = remainder(statement.line, statement.rest);
        if whole.is_empty() {
            warnings.push(statement.path, statement.number, "mtllib without a file name ignored".to_owned());
            return;
        }
        // The format allows several names; tobj reads one name with spaces. Take the whole text as one file when
        // such a file exists, else split it.
        let names = if directory.join(whole).is_file() {
            vec![whole.to_owned()]
        } else {
            whole.split_whitespace().map(str::to_owned).collect()
        };
        self.events.push(Event::Library(names, line));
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
    pub(super) fn plan(
        &self,
        text: &str,
        path: &Path,
        needs: AttributeNeeds,
        warnings: &mut Warnings,
    ) -> Result<Plan, MeshError> {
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

    pub(super) fn face_corners<'a>(&'a self, face: &Face) -> impl Iterator<Item = [u32; 3]> + 'a {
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
}

/// A file normal that can be normalised (finite and not too close to zero).
pub(super) fn usable_normal(n: &[f32; 3]) -> bool {
    glam::Vec3::from_array(*n).try_normalize().is_some()
}
