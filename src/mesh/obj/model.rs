//! tobj's models to [`MeshData`]: degenerate triangles dropped with their source line, the planned attributes
//! kept, normals computed where the file has none (or unusable ones).

use std::path::Path;

use super::super::validate::{bounding_diagonal_squared, is_degenerate, is_unit};
use super::super::{MeshData, compute_normals};
use super::options::ObjOptions;
use super::scan::{NONE, Plan};
use super::warnings::Warnings;

/// One tobj model on its way to a [`MeshData`].
pub(super) struct Model<'a> {
    pub(super) name: String,
    pub(super) mesh: tobj::Mesh,
    /// 1-based source line of each of the model's triangles.
    pub(super) lines: &'a [u32],
    pub(super) material_color: Option<[f32; 3]>,
}

impl Model<'_> {
    /// Drops degenerate triangles, keeps the planned attributes and computes normals where needed; `None` when
    /// no triangle is left.
    pub(super) fn into_mesh_data(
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
pub(super) struct Vertices {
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
