//! Angle-weighted vertex normals, with optional crease splitting so hard edges stay hard.

use glam::Vec3;

/// Normal given to a vertex no usable triangle touches (unreferenced, or only zero-area triangles).
const FALLBACK_NORMAL: [f32; 3] = [0.0, 1.0, 0.0];

/// Slack on the crease test so exactly coplanar faces (dot product a rounding error below 1) still join at a
/// crease angle of 0.
const CREASE_COS_SLACK: f32 = 1e-6;

/// Computes angle-weighted smooth vertex normals for a triangle list.
///
/// `indices` is a triangle list of 0-based indices into `positions`; a trailing partial triangle and triangles
/// with an out-of-range index are dropped from the result. Each triangle adds its unit face normal (from its
/// counter-clockwise winding), weighted by its corner angle, to each of its vertices; zero-area triangles add
/// nothing.
///
/// Without `crease_degrees` the vertices are kept as they are. With it (degrees, clamped to 0..=180; NaN means
/// no crease), the faces around a vertex are grouped: two faces sharing an edge at that vertex join a group
/// when their normals differ by at most the crease angle. Each group gets its own copy of the vertex, so edges
/// sharper than the angle stay hard (a cube at 30° gives 24 vertices with face normals).
///
/// A vertex (or group) whose accumulated normal is zero gets the normal of its first non-degenerate face; one
/// with no such face gets +Y. No normal is ever NaN.
///
/// Returns `(positions, normals, indices, original)`: the new vertex positions, their unit normals, the
/// rewritten triangle list, and for each new vertex the 0-based index of the input vertex it copies (so other
/// attributes such as UVs can be remapped with `original.iter().map(|&i| uvs[i as usize])`). Every input
/// vertex appears at least once, in input order.
///
/// Runs in O(V + T log T): faces are found through a per-vertex incidence list, never by a global search.
#[expect(clippy::type_complexity, reason = "the agreed interface: positions, normals, indices, original")]
pub fn compute_normals(
    positions: &[[f32; 3]],
    indices: &[u32],
    crease_degrees: Option<f32>,
) -> (Vec<[f32; 3]>, Vec<[f32; 3]>, Vec<u32>, Vec<u32>) {
    let vertex_count = positions.len();
    let triangles: Vec<[u32; 3]> = indices
        .chunks_exact(3)
        .map(|t| [t[0], t[1], t[2]])
        .filter(|t| t.iter().all(|&i| (i as usize) < vertex_count))
        .collect();
    let faces: Vec<FaceInfo> = triangles.iter().map(|t| FaceInfo::new(positions, *t)).collect();
    let incidence = Incidence::new(vertex_count, &triangles);

    let crease_cos =
        crease_degrees.filter(|d| !d.is_nan()).map(|d| d.clamp(0.0, 180.0).to_radians().cos() - CREASE_COS_SLACK);
    let Some(crease_cos) = crease_cos else {
        let normals = (0..vertex_count).map(|v| group_normal(incidence.corners(v).iter().copied(), &faces)).collect();
        let flat = triangles.iter().flatten().copied().collect();
        let original = (0..vertex_count as u32).collect();
        return (positions.to_vec(), normals, flat, original);
    };

    let mut out_positions = Vec::with_capacity(vertex_count);
    let mut out_normals = Vec::with_capacity(vertex_count);
    let mut original = Vec::with_capacity(vertex_count);
    // New vertex index for each triangle corner (triangle * 3 + corner).
    let mut corner_vertex = vec![0u32; triangles.len() * 3];
    let mut grouping = Grouping::default();

    for (v, &position) in positions.iter().enumerate() {
        let corners = incidence.corners(v);
        if corners.is_empty() {
            out_positions.push(position);
            out_normals.push(FALLBACK_NORMAL);
            original.push(v as u32);
            continue;
        }
        let groups = grouping.group(v as u32, corners, &triangles, &faces, crease_cos);
        for members in groups {
            let new_index = out_positions.len() as u32;
            out_positions.push(position);
            out_normals.push(group_normal(members.clone(), &faces));
            original.push(v as u32);
            for corner in members {
                corner_vertex[corner as usize] = new_index;
            }
        }
    }
    (out_positions, out_normals, corner_vertex, original)
}

/// Per-triangle data the weighting needs.
struct FaceInfo {
    /// Unit face normal; `None` for zero-area (or non-finite) triangles, which contribute nothing.
    normal: Option<Vec3>,
    /// Interior angle in radians at each corner.
    angles: [f32; 3],
}

impl FaceInfo {
    fn new(positions: &[[f32; 3]], tri: [u32; 3]) -> Self {
        let p = tri.map(|i| Vec3::from_array(positions[i as usize]));
        let normal = (p[1] - p[0]).cross(p[2] - p[0]).try_normalize();
        let angles = std::array::from_fn(|k| {
            let e1 = p[(k + 1) % 3] - p[k];
            let e2 = p[(k + 2) % 3] - p[k];
            // atan2 of |cross| and dot is accurate for thin triangles, unlike acos of the normalised dot.
            let angle = e1.cross(e2).length().atan2(e1.dot(e2));
            if angle.is_finite() { angle } else { 0.0 }
        });
        Self { normal, angles }
    }
}

/// Angle-weighted, normalised sum of the face normals at the given corners (`triangle * 3 + corner`), falling
/// back to the first non-degenerate face's normal, then to +Y.
fn group_normal(corners: impl Iterator<Item = u32> + Clone, faces: &[FaceInfo]) -> [f32; 3] {
    let mut sum = Vec3::ZERO;
    for corner in corners.clone() {
        let face = &faces[corner as usize / 3];
        if let Some(n) = face.normal {
            sum += n * face.angles[corner as usize % 3];
        }
    }
    if let Some(n) = sum.try_normalize() {
        return n.to_array();
    }
    corners.filter_map(|c| faces[c as usize / 3].normal).next().map_or(FALLBACK_NORMAL, |n| n.to_array())
}

/// For each vertex, the triangle corners (`triangle * 3 + corner`) that use it, in triangle order (CSR layout).
struct Incidence {
    offsets: Vec<u32>,
    corners: Vec<u32>,
}

impl Incidence {
    fn new(vertex_count: usize, triangles: &[[u32; 3]]) -> Self {
        let mut offsets = vec![0u32; vertex_count + 1];
        for &i in triangles.iter().flatten() {
            offsets[i as usize + 1] += 1;
        }
        for v in 0..vertex_count {
            offsets[v + 1] += offsets[v];
        }
        let mut next: Vec<u32> = offsets[..vertex_count].to_vec();
        let mut corners = vec![0u32; triangles.len() * 3];
        for (corner, &i) in triangles.iter().flatten().enumerate() {
            let slot = &mut next[i as usize];
            corners[*slot as usize] = corner as u32;
            *slot += 1;
        }
        Self { offsets, corners }
    }

    fn corners(&self, v: usize) -> &[u32] {
        &self.corners[self.offsets[v] as usize..self.offsets[v + 1] as usize]
    }
}

/// Scratch space for splitting one vertex's faces into smoothing groups, reused across vertices.
#[derive(Default)]
struct Grouping {
    /// Union-find parent per local corner.
    parent: Vec<u32>,
    /// (other vertex of an edge at this vertex, local corner), sorted so corners sharing an edge are adjacent.
    edges: Vec<(u32, u32)>,
    /// Group number of each root (by local corner), `usize::MAX` when not yet numbered.
    group_of: Vec<usize>,
    /// (group number, corner) for every corner at the vertex, sorted into groups.
    order: Vec<(usize, u32)>,
}

impl Grouping {
    /// Groups the corners at vertex `v`; returns the groups in order of their first corner.
    fn group<'a>(
        &'a mut self,
        v: u32,
        corners: &[u32],
        triangles: &[[u32; 3]],
        faces: &[FaceInfo],
        crease_cos: f32,
    ) -> impl Iterator<Item = impl Iterator<Item = u32> + Clone + 'a> + 'a {
        let count = corners.len();
        self.parent.clear();
        self.parent.extend(0..count as u32);
        self.edges.clear();
        for (local, &corner) in corners.iter().enumerate() {
            let tri = triangles[corner as usize / 3];
            let k = corner as usize % 3;
            for other in [tri[(k + 1) % 3], tri[(k + 2) % 3]] {
                if other != v {
                    self.edges.push((other, local as u32));
                }
            }
        }
        self.edges.sort_unstable();
        for pair in self.edges.windows(2) {
            let ((a_vertex, a), (b_vertex, b)) = (pair[0], pair[1]);
            if a_vertex != b_vertex {
                continue;
            }
            let normal = |local: u32| faces[corners[local as usize] as usize / 3].normal;
            // Zero-area faces join nothing: they would bridge groups that a real crease separates.
            if let (Some(na), Some(nb)) = (normal(a), normal(b))
                && na.dot(nb) >= crease_cos
            {
                union(&mut self.parent, a, b);
            }
        }

        // A zero-area face is never unioned, so it sits alone in its set; fold it into the first real group so
        // it gets no vertex of its own. Real groups have real roots because the smaller root wins in `union`.
        // With no real face at all, everything folds into the first corner's group: one vertex.
        let fold_into = (0..count).find(|&l| faces[corners[l] as usize / 3].normal.is_some()).unwrap_or(0);
        self.group_of.clear();
        self.group_of.resize(count, usize::MAX);
        self.order.clear();
        let mut group_count = 0;
        for local in 0..count {
            let mut root = find(&mut self.parent, local as u32) as usize;
            if faces[corners[root] as usize / 3].normal.is_none() {
                root = find(&mut self.parent, fold_into as u32) as usize;
            }
            if self.group_of[root] == usize::MAX {
                self.group_of[root] = group_count;
                group_count += 1;
            }
            self.order.push((self.group_of[root], corners[local]));
        }
        // Corners are unique, so this orders groups by first appearance and each group's corners by triangle.
        self.order.sort_unstable();
        let order = &self.order;
        order.chunk_by(|a, b| a.0 == b.0).map(|run| run.iter().map(|&(_, corner)| corner))
    }
}

fn find(parent: &mut [u32], mut x: u32) -> u32 {
    while parent[x as usize] != x {
        // Path halving keeps the trees flat without recursion.
        parent[x as usize] = parent[parent[x as usize] as usize];
        x = parent[x as usize];
    }
    x
}

fn union(parent: &mut [u32], a: u32, b: u32) {
    let (ra, rb) = (find(parent, a), find(parent, b));
    if ra != rb {
        // The smaller root wins so a group's root is its first corner, which keeps output order stable.
        let (lo, hi) = (ra.min(rb), ra.max(rb));
        parent[hi as usize] = lo;
    }
}
