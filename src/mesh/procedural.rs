//! Meshes the project generates itself: plane, cuboid, UV sphere, torus, stairs and a concave corner.
//!
//! All are built with analytic normals and UVs (origin top-left, `v` down), counter-clockwise seen from the
//! front (outside for solids), and without zero-area triangles.

use std::f32::consts::TAU;

use glam::Vec3;
use serde::Deserialize;

use super::{AttributeNeeds, MeshData, MeshError};

/// Most vertices one procedural mesh may have; more is almost certainly a typo in a segment count.
pub const MAX_PROCEDURAL_VERTICES: u64 = 16_000_000;

/// Largest size or radius accepted, in world units; beyond it f32 positions lose all precision.
pub const MAX_PROCEDURAL_EXTENT: f32 = 1.0e9;

/// A procedural mesh as a scene file writes it, e.g. `Sphere(radius: 0.5)` or `Stairs(steps: 4, size: (1.0,
/// 1.0, 1.0))` in RON. Sizes and radii are world units.
#[derive(Deserialize, Clone, Debug, PartialEq)]
#[serde(deny_unknown_fields)]
pub enum ProceduralMesh {
    /// See [`plane`].
    Plane {
        /// Extent along X and Z.
        size: [f32; 2],
        /// Quads along each side (default 1).
        #[serde(default = "default_plane_subdivisions")]
        subdivisions: u32,
    },
    /// See [`cuboid`].
    Cuboid {
        /// Extent along X, Y and Z.
        size: [f32; 3],
    },
    /// See [`sphere`].
    Sphere {
        /// Radius.
        radius: f32,
        /// Divisions around the Y axis (default 48).
        #[serde(default = "default_sphere_segments")]
        segments: u32,
        /// Divisions from pole to pole (default 24).
        #[serde(default = "default_sphere_rings")]
        rings: u32,
    },
    /// See [`torus`].
    Torus {
        /// Distance from the centre to the middle of the tube.
        major_radius: f32,
        /// Radius of the tube.
        minor_radius: f32,
        /// Divisions around the Y axis (default 48).
        #[serde(default = "default_torus_segments")]
        segments: u32,
        /// Divisions around the tube (default 24).
        #[serde(default = "default_torus_sides")]
        sides: u32,
    },
    /// See [`stairs`].
    Stairs {
        /// Number of steps.
        steps: u32,
        /// Total width (X), height (Y) and depth (Z).
        size: [f32; 3],
    },
    /// See [`concave_corner`].
    ConcaveCorner {
        /// Edge length of the floor and both walls.
        size: f32,
    },
}

fn default_plane_subdivisions() -> u32 {
    1
}
fn default_sphere_segments() -> u32 {
    48
}
fn default_sphere_rings() -> u32 {
    24
}
fn default_torus_segments() -> u32 {
    48
}
fn default_torus_sides() -> u32 {
    24
}

impl ProceduralMesh {
    /// Builds the mesh with only the attributes in `needs` (no normals are generated when they are not needed;
    /// [`MeshData::normals`] is then empty, and [`MeshData::uvs`] is `None` without `needs.uvs`).
    ///
    /// Fails with [`MeshError::BadParameter`] for out-of-range parameters, as the plain functions do.
    pub fn build(&self, needs: AttributeNeeds) -> Result<MeshData, MeshError> {
        match *self {
            Self::Plane { size, subdivisions } => build_plane(size, subdivisions, needs),
            Self::Cuboid { size } => build_cuboid(size, needs),
            Self::Sphere { radius, segments, rings } => build_sphere(radius, segments, rings, needs),
            Self::Torus { major_radius, minor_radius, segments, sides } => {
                build_torus(major_radius, minor_radius, segments, sides, needs)
            }
            Self::Stairs { steps, size } => build_stairs(steps, size, needs),
            Self::ConcaveCorner { size } => build_concave_corner(size, needs),
        }
    }

    /// Upper bounds of the vertex and index counts [`ProceduralMesh::build`] gives, known before building, so a
    /// mesh too large for the GPU is refused without allocating it. Saturating; parameters are not validated here.
    pub fn count_bounds(&self) -> (u64, u64) {
        let grid =
            |a: u32, b: u32| (grid_vertices(a, b), 6u64.saturating_mul(u64::from(a)).saturating_mul(u64::from(b)));
        match *self {
            Self::Plane { subdivisions, .. } => grid(subdivisions, subdivisions),
            Self::Sphere { segments, rings, .. } => grid(segments, rings),
            Self::Torus { segments, sides, .. } => grid(segments, sides),
            // 22 vertices and at most 11 quads per step, plus the back wall.
            Self::Stairs { steps, .. } => {
                let n = u64::from(steps);
                (22u64.saturating_mul(n).saturating_add(2), 66u64.saturating_mul(n).saturating_add(6))
            }
            Self::Cuboid { .. } => (24, 36),
            Self::ConcaveCorner { .. } => (64, 96),
        }
    }

    /// The shape's kind in lower case (`"sphere"`, `"concave_corner"`, ...), also used as the mesh's name.
    pub fn kind(&self) -> &'static str {
        match self {
            Self::Plane { .. } => "plane",
            Self::Cuboid { .. } => "cuboid",
            Self::Sphere { .. } => "sphere",
            Self::Torus { .. } => "torus",
            Self::Stairs { .. } => "stairs",
            Self::ConcaveCorner { .. } => "concave_corner",
        }
    }
}

/// A flat rectangle in the XZ plane at y = 0, facing +Y, centred at the origin.
///
/// `size` is the extent along X and Z (> 0); `subdivisions` (>= 1) is the number of quads along each side, so
/// the plane has `(subdivisions + 1)^2` vertices. UV (0, 0) is at the -X -Z corner.
pub fn plane(size: [f32; 2], subdivisions: u32) -> Result<MeshData, MeshError> {
    build_plane(size, subdivisions, AttributeNeeds::ALL)
}

/// An axis-aligned box centred at the origin with hard edges: 24 vertices (4 per face) with flat normals.
///
/// `size` is the extent along X, Y and Z (each > 0).
pub fn cuboid(size: [f32; 3]) -> Result<MeshData, MeshError> {
    build_cuboid(size, AttributeNeeds::ALL)
}

/// A UV sphere centred at the origin; the normal at every vertex is its position divided by `radius`.
///
/// `segments` (>= 3) divide the circle around Y, `rings` (>= 2) the arc from the bottom pole (-Y) to the top
/// pole (+Y). The seam (duplicated vertices, u = 0 and u = 1) lies on +X; u grows towards -Z. Each pole has
/// `segments` vertices of its own, giving `2 * segments + (rings - 1) * (segments + 1)` in all.
pub fn sphere(radius: f32, segments: u32, rings: u32) -> Result<MeshData, MeshError> {
    build_sphere(radius, segments, rings, AttributeNeeds::ALL)
}

/// A torus centred at the origin lying in the XZ plane (its axis is Y).
///
/// `major_radius` is the distance from the centre to the middle of the tube, `minor_radius` the tube's radius
/// (0 < minor < major). `segments` (>= 3) divide the circle around Y, `sides` (>= 3) the circle around the tube.
pub fn torus(major_radius: f32, minor_radius: f32, segments: u32, sides: u32) -> Result<MeshData, MeshError> {
    build_torus(major_radius, minor_radius, segments, sides, AttributeNeeds::ALL)
}

/// A solid staircase with flat normals: `steps` (>= 1) equal steps climbing towards -Z.
///
/// `size` is the total width (X, centred on 0), height (Y, from 0 on the base) and depth (Z, centred on 0);
/// each step is `size[1] / steps` high and `size[2] / steps` deep. The mesh is closed and watertight (the side
/// walls and the base share every edge vertex), with sharp creases and concave corners between the treads and
/// risers. UVs are a box projection over the whole staircase.
pub fn stairs(steps: u32, size: [f32; 3]) -> Result<MeshData, MeshError> {
    build_stairs(steps, size, AttributeNeeds::ALL)
}

/// A 90° inner corner: three `size` x `size` quads meeting at the origin, with normals facing inwards.
///
/// The floor lies on y = 0 (facing +Y), one wall on x = 0 (facing +X), the other on z = 0 (facing +Z), each
/// spanning 0..=`size` on its two axes; the corner is open towards +X +Y +Z.
pub fn concave_corner(size: f32) -> Result<MeshData, MeshError> {
    build_concave_corner(size, AttributeNeeds::ALL)
}

fn build_plane(size: [f32; 2], subdivisions: u32, needs: AttributeNeeds) -> Result<MeshData, MeshError> {
    let [sx, sz] = [extent("plane size[0]", size[0])?, extent("plane size[1]", size[1])?];
    let s = at_least("plane subdivisions", subdivisions, 1, "must be at least 1")?;
    vertex_budget("plane subdivisions", subdivisions, grid_vertices(s, s))?;
    let mut b = Builder::new(needs);
    for j in 0..=s {
        let tz = j as f32 / s as f32;
        for i in 0..=s {
            let tx = i as f32 / s as f32;
            // size * t rather than a running sum so the far edge lands exactly on size / 2.
            let p = Vec3::new(-0.5 * sx + sx * tx, 0.0, -0.5 * sz + sz * tz);
            b.vertex(p, Vec3::Y, [tx, tz]);
        }
    }
    let row = s + 1;
    for j in 0..s {
        for i in 0..s {
            let a = j * row + i;
            let (right, down, diagonal) = (a + 1, a + row, a + row + 1);
            // (x0,z0) (x0,z1) (x1,z0): edge +Z then +X, whose cross product is +Y.
            b.indices.extend_from_slice(&[a, down, right, right, down, diagonal]);
        }
    }
    Ok(b.finish("plane"))
}

fn build_cuboid(size: [f32; 3], needs: AttributeNeeds) -> Result<MeshData, MeshError> {
    let half = Vec3::new(
        extent("cuboid size[0]", size[0])?,
        extent("cuboid size[1]", size[1])?,
        extent("cuboid size[2]", size[2])?,
    ) * 0.5;
    let mut b = Builder::new(needs);
    for (normal, right, up) in FACE_FRAMES {
        let corner = |su: f32, sv: f32| (normal + right * su + up * sv) * half;
        let corners = [corner(-1.0, -1.0), corner(1.0, -1.0), corner(1.0, 1.0), corner(-1.0, 1.0)];
        let uvs = [[0.0, 1.0], [1.0, 1.0], [1.0, 0.0], [0.0, 0.0]];
        b.quad(corners, normal, uvs);
    }
    Ok(b.finish("cuboid"))
}

fn build_sphere(radius: f32, segments: u32, rings: u32, needs: AttributeNeeds) -> Result<MeshData, MeshError> {
    let radius = extent("sphere radius", radius)?;
    let segments = at_least("sphere segments", segments, 3, "must be at least 3")?;
    let rings = at_least("sphere rings", rings, 2, "must be at least 2")?;
    let (s, r) = (u64::from(segments), u64::from(rings));
    // Each pole has one vertex per segment (so each cap triangle gets its own pole UV); the rings in between
    // repeat their first vertex at u = 1 for the seam.
    vertex_budget("sphere segments x rings", (segments, rings), (2 * s).saturating_add((r - 1) * (s + 1)))?;
    let mut b = Builder::new(needs);
    let pole = |b: &mut Builder, normal: Vec3, v: f32| {
        let first = b.positions.len() as u32;
        for i in 0..segments {
            // Half a segment over: the middle of the cap triangle this vertex tips.
            b.vertex(normal * radius, normal, [(i as f32 + 0.5) / segments as f32, v]);
        }
        first
    };
    let bottom = pole(&mut b, Vec3::NEG_Y, 1.0);
    let first_ring = b.positions.len() as u32;
    for j in 1..rings {
        let t = j as f32 / rings as f32;
        let (sin_e, cos_e) = ((t - 0.5) * std::f32::consts::PI).sin_cos();
        for i in 0..=segments {
            let u = i as f32 / segments as f32;
            let (sin_a, cos_a) = (u * TAU).sin_cos();
            let normal = Vec3::new(cos_e * cos_a, sin_e, -cos_e * sin_a).normalize();
            b.vertex(normal * radius, normal, [u, 1.0 - t]);
        }
    }
    let top = pole(&mut b, Vec3::Y, 0.0);
    let ring = |j: u32, i: u32| first_ring + (j - 1) * (segments + 1) + i;
    // d(position)/d(azimuth) x d(position)/d(elevation) points outwards, so a triangle going one segment on
    // and then one ring up is counter-clockwise seen from outside.
    for i in 0..segments {
        b.indices.extend_from_slice(&[bottom + i, ring(1, i + 1), ring(1, i)]);
    }
    for j in 1..rings - 1 {
        for i in 0..segments {
            let (a, bb, c, d) = (ring(j, i), ring(j, i + 1), ring(j + 1, i), ring(j + 1, i + 1));
            b.indices.extend_from_slice(&[a, bb, c, bb, d, c]);
        }
    }
    for i in 0..segments {
        b.indices.extend_from_slice(&[ring(rings - 1, i), ring(rings - 1, i + 1), top + i]);
    }
    Ok(b.finish("sphere"))
}

fn build_torus(
    major_radius: f32,
    minor_radius: f32,
    segments: u32,
    sides: u32,
    needs: AttributeNeeds,
) -> Result<MeshData, MeshError> {
    let major = extent("torus major_radius", major_radius)?;
    let minor = extent("torus minor_radius", minor_radius)?;
    if minor >= major {
        return Err(bad("torus minor_radius", minor_radius, "must be smaller than major_radius"));
    }
    let segments = at_least("torus segments", segments, 3, "must be at least 3")?;
    let sides = at_least("torus sides", sides, 3, "must be at least 3")?;
    vertex_budget("torus segments x sides", (segments, sides), grid_vertices(segments, sides))?;
    let mut b = Builder::new(needs);
    for j in 0..=sides {
        let t = j as f32 / sides as f32;
        let (sin_v, cos_v) = (t * TAU).sin_cos();
        for i in 0..=segments {
            let s = i as f32 / segments as f32;
            let (sin_u, cos_u) = (s * TAU).sin_cos();
            let ring_radius = major + minor * cos_v;
            let p = Vec3::new(ring_radius * cos_u, minor * sin_v, -ring_radius * sin_u);
            let normal = Vec3::new(cos_v * cos_u, sin_v, -cos_v * sin_u).normalize();
            b.vertex(p, normal, [s, t]);
        }
    }
    // d(position)/du x d(position)/dv is outward (at u = v = 0 it is +X), so a triangle going one segment on
    // and then one side up is counter-clockwise seen from outside.
    let stride = segments + 1;
    for j in 0..sides {
        for i in 0..segments {
            let a = j * stride + i;
            let (bb, c, d) = (a + 1, a + stride, a + stride + 1);
            b.indices.extend_from_slice(&[a, bb, c, bb, d, c]);
        }
    }
    Ok(b.finish("torus"))
}

fn build_stairs(steps: u32, size: [f32; 3], needs: AttributeNeeds) -> Result<MeshData, MeshError> {
    let w = extent("stairs size[0]", size[0])?;
    let h = extent("stairs size[1]", size[1])?;
    let d = extent("stairs size[2]", size[2])?;
    let n = at_least("stairs steps", steps, 1, "must be at least 1")?;
    vertex_budget("stairs steps", steps, 22 * u64::from(n) + 2)?;
    let (x0, x1) = (-0.5 * w, 0.5 * w);
    // Step k rises from y(k) to y(k + 1) at z(k) and its tread runs back to z(k + 1).
    let y = |k: u32| h * (k as f32 / n as f32);
    let z = |k: u32| 0.5 * d - d * (k as f32 / n as f32);
    let lo = Vec3::new(x0, 0.0, -0.5 * d);
    let extent = Vec3::new(w, h, d);
    let mut b = Builder::new(needs);
    let quad = |b: &mut Builder, corners: [Vec3; 4], normal: Vec3| {
        let uvs = corners.map(|p| box_uv(p, normal, lo, extent));
        b.quad(corners, normal, uvs);
    };
    for k in 0..n {
        let (y0, y1, zf, zb) = (y(k), y(k + 1), z(k), z(k + 1));
        let riser = [Vec3::new(x0, y0, zf), Vec3::new(x1, y0, zf), Vec3::new(x1, y1, zf), Vec3::new(x0, y1, zf)];
        quad(&mut b, riser, Vec3::Z);
        let tread = [Vec3::new(x0, y1, zf), Vec3::new(x1, y1, zf), Vec3::new(x1, y1, zb), Vec3::new(x0, y1, zb)];
        quad(&mut b, tread, Vec3::Y);
        // The base is split per step so its edge vertices match the side walls' (no T-junctions).
        let base = [Vec3::new(x0, 0.0, zf), Vec3::new(x1, 0.0, zf), Vec3::new(x1, 0.0, zb), Vec3::new(x0, 0.0, zb)];
        quad(&mut b, base, Vec3::NEG_Y);
    }
    let zn = z(n);
    let back = [Vec3::new(x0, 0.0, zn), Vec3::new(x1, 0.0, zn), Vec3::new(x1, h, zn), Vec3::new(x0, h, zn)];
    quad(&mut b, back, Vec3::NEG_Z);

    for (x, normal) in [(x0, Vec3::NEG_X), (x1, Vec3::X)] {
        for k in 0..n {
            let (zf, zb) = (z(k), z(k + 1));
            // Column k of the side profile, from the base up to tread k. Its front edge carries the top corner
            // of column k - 1 so the wall meets riser k and the previous column vertex to vertex.
            let mut outline = vec![Vec3::new(x, 0.0, zb), Vec3::new(x, 0.0, zf)];
            if k > 0 {
                outline.push(Vec3::new(x, y(k), zf));
            }
            outline.push(Vec3::new(x, y(k + 1), zf));
            outline.push(Vec3::new(x, y(k + 1), zb));
            let first = b.positions.len() as u32;
            for &p in &outline {
                b.vertex(p, normal, box_uv(p, normal, lo, extent));
            }
            // A fan from the back-bottom corner: the column is convex, and that corner is collinear with no
            // other pair of consecutive outline points, so no fan triangle has zero area.
            for i in 1..outline.len() as u32 - 1 {
                b.triangle_facing([first, first + i, first + i + 1], normal);
            }
        }
    }
    Ok(b.finish("stairs"))
}

fn build_concave_corner(size: f32, needs: AttributeNeeds) -> Result<MeshData, MeshError> {
    let s = extent("concave_corner size", size)?;
    let (lo, extent) = (Vec3::ZERO, Vec3::splat(s));
    let mut b = Builder::new(needs);
    let walls = [
        ([Vec3::ZERO, Vec3::new(s, 0.0, 0.0), Vec3::new(s, 0.0, s), Vec3::new(0.0, 0.0, s)], Vec3::Y),
        ([Vec3::ZERO, Vec3::new(0.0, 0.0, s), Vec3::new(0.0, s, s), Vec3::new(0.0, s, 0.0)], Vec3::X),
        ([Vec3::ZERO, Vec3::new(s, 0.0, 0.0), Vec3::new(s, s, 0.0), Vec3::new(0.0, s, 0.0)], Vec3::Z),
    ];
    for (corners, normal) in walls {
        b.quad(corners, normal, corners.map(|p| box_uv(p, normal, lo, extent)));
    }
    Ok(b.finish("concave_corner"))
}

/// (outward normal, right, up) of each cube face as seen from outside; right x up = normal.
const FACE_FRAMES: [(Vec3, Vec3, Vec3); 6] = [
    (Vec3::X, Vec3::NEG_Z, Vec3::Y),
    (Vec3::NEG_X, Vec3::Z, Vec3::Y),
    (Vec3::Y, Vec3::X, Vec3::NEG_Z),
    (Vec3::NEG_Y, Vec3::X, Vec3::Z),
    (Vec3::Z, Vec3::X, Vec3::Y),
    (Vec3::NEG_Z, Vec3::NEG_X, Vec3::Y),
];

/// Box-projected UV of `p` on a face with axis-aligned `normal`, over the box `lo..lo + extent`: the face's
/// right and up directions (as in [`FACE_FRAMES`]) map to u and (flipped) v in 0..=1.
fn box_uv(p: Vec3, normal: Vec3, lo: Vec3, extent: Vec3) -> [f32; 2] {
    let (right, up) =
        FACE_FRAMES.iter().find(|(n, _, _)| n.dot(normal) > 0.5).map_or((Vec3::X, Vec3::Y), |&(_, r, u)| (r, u));
    let hi = lo + extent;
    // Coordinate along an axis-aligned unit direction, 0 at the box's low side in that direction.
    let along = |dir: Vec3| {
        let start = if dir.min_element() < 0.0 { -hi.dot(dir.abs()) } else { lo.dot(dir) };
        (p.dot(dir) - start) / extent.dot(dir.abs())
    };
    [along(right), 1.0 - along(up)]
}

/// Accumulates vertices and triangles, skipping the attributes not asked for.
struct Builder {
    needs: AttributeNeeds,
    positions: Vec<[f32; 3]>,
    normals: Vec<[f32; 3]>,
    uvs: Vec<[f32; 2]>,
    indices: Vec<u32>,
}

impl Builder {
    fn new(needs: AttributeNeeds) -> Self {
        Self { needs, positions: Vec::new(), normals: Vec::new(), uvs: Vec::new(), indices: Vec::new() }
    }

    fn vertex(&mut self, position: Vec3, normal: Vec3, uv: [f32; 2]) -> u32 {
        let index = self.positions.len() as u32;
        self.positions.push(position.to_array());
        if self.needs.normals {
            self.normals.push(normal.to_array());
        }
        if self.needs.uvs {
            self.uvs.push(uv);
        }
        index
    }

    /// Adds a triangle wound counter-clockwise about `normal`, reversing the given order if needed.
    fn triangle_facing(&mut self, [a, b, c]: [u32; 3], normal: Vec3) {
        let p = |i: u32| Vec3::from_array(self.positions[i as usize]);
        let geometric = (p(b) - p(a)).cross(p(c) - p(a));
        let tri = if geometric.dot(normal) >= 0.0 { [a, b, c] } else { [a, c, b] };
        self.indices.extend_from_slice(&tri);
    }

    /// Adds a planar quad (corners in order around its outline, either direction) as two triangles facing
    /// `normal`, with four vertices of its own so its edges stay hard.
    fn quad(&mut self, corners: [Vec3; 4], normal: Vec3, uvs: [[f32; 2]; 4]) {
        let first = self.positions.len() as u32;
        for (p, uv) in corners.into_iter().zip(uvs) {
            self.vertex(p, normal, uv);
        }
        self.triangle_facing([first, first + 1, first + 2], normal);
        self.triangle_facing([first, first + 2, first + 3], normal);
    }

    fn finish(self, name: &str) -> MeshData {
        MeshData {
            name: name.to_owned(),
            positions: self.positions,
            normals: self.normals,
            uvs: self.needs.uvs.then_some(self.uvs),
            indices: self.indices,
            material_color: None,
        }
    }
}

fn bad(what: &str, value: impl std::fmt::Debug, reason: &'static str) -> MeshError {
    MeshError::BadParameter { what: what.to_owned(), value: format!("{value:?}"), reason }
}

/// A size or radius: finite, > 0 and at most [`MAX_PROCEDURAL_EXTENT`].
fn extent(what: &str, value: f32) -> Result<f32, MeshError> {
    if !value.is_finite() {
        Err(bad(what, value, "must be finite"))
    } else if value <= 0.0 {
        Err(bad(what, value, "must be greater than 0"))
    } else if value > MAX_PROCEDURAL_EXTENT {
        Err(bad(what, value, "must be at most 1e9"))
    } else {
        Ok(value)
    }
}

/// A count of at least `min`; `reason` says so in words (it must be `'static` for [`MeshError::BadParameter`]).
fn at_least(what: &str, value: u32, min: u32, reason: &'static str) -> Result<u32, MeshError> {
    if value >= min { Ok(value) } else { Err(bad(what, value, reason)) }
}

/// Vertices of a `(columns + 1) x (rows + 1)` grid; cannot overflow for u32 inputs.
fn grid_vertices(columns: u32, rows: u32) -> u64 {
    (u64::from(columns) + 1).saturating_mul(u64::from(rows) + 1)
}

fn vertex_budget(what: &str, value: impl std::fmt::Debug, vertices: u64) -> Result<(), MeshError> {
    if vertices > MAX_PROCEDURAL_VERTICES {
        Err(bad(what, value, "gives more than 16 million vertices"))
    } else {
        Ok(())
    }
}
