//! The canonical OBJ text handed to tobj: only what the consumer needs, absolute 1-based indices, numbers that
//! read back to the same f32.

use std::fmt::Write as _;

use super::scan::{Event, Plan, Scan, usable_normal};

impl Scan {
    /// The canonical OBJ text for tobj, and the 1-based source line of each triangle it will produce, in order.
    pub(super) fn canonical_text(&self, plan: &Plan) -> (String, Vec<u32>) {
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
