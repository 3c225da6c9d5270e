//! Occlusion rays in packets. All of a pixel's occlusion rays share one origin and one length, so they traverse the
//! scene's BVH2 together, 64 at a time, four per box test, with a mask of the rays still in each subtree.
//!
//! Every ray sees exactly the box tests obvhs' own traversal would make (the same operations on the same values, so
//! the same outcome, bit for bit) and the same triangles, and is occluded exactly when it would be there. Three things
//! make it cheaper, none of which changes a result:
//! - the box offsets `min − origin`, `max − origin` and a triangle's vertices minus the origin are computed once for
//!   the packet instead of once per ray;
//! - a box that contains the origin passes obvhs' slab test for every direction (each axis gives an interval
//!   around 0), so such boxes are not tested: per pixel, the tree is entered below them (`frontier`);
//! - a box farther than the ray length (plus a margin far above rounding) along some axis fails it for every
//!   direction, so it is skipped without testing the lanes.
//!
//! Which rays go together does not matter for the result (a pixel's AO counts the occluded rays), only for speed:
//! rays of neighbouring strata point in similar directions, so a packet is a tile of the strata grid.

use glam::{Vec3, Vec3A, Vec4};
use obvhs::bvh2::{Bvh2, node::Bvh2Node};

use super::scene::ReferenceScene;
use super::watertight::Tri;
use super::watertight::{Shear, relative};

/// Rays per packet (one bit each in a `u64` mask).
pub(super) const LANES: usize = 64;
/// Rays per box test.
const WIDTH: usize = 4;
const CHUNKS: usize = LANES / WIDTH;

/// How a pixel's `cols × rows` strata are cut into packets: tiles of `width × height` strata (at most 64), row-major
/// within the tile and from tile to tile, so one row of tiles is a contiguous run of samples.
#[derive(Clone, Copy, Debug)]
pub(super) struct Tiling {
    /// Strata per row.
    cols: u32,
    /// Tile width and height in strata.
    width: u32,
    height: u32,
}

impl Tiling {
    pub(super) fn new(cols: u32) -> Self {
        let width = cols.clamp(1, 8);
        Self { cols, width, height: LANES as u32 / width }
    }

    /// Strata rows per row of tiles.
    pub(super) fn band_rows(&self) -> u32 {
        self.height
    }

    /// Packets in one row of tiles.
    pub(super) fn packets(&self) -> usize {
        self.cols.div_ceil(self.width) as usize
    }

    /// The slot (packet · 64 + lane) of stratum `(cx, cy)`, `cy` counted from the band's first row.
    pub(super) fn slot(&self, cx: u32, cy: u32) -> usize {
        let (packet, lane) = (cx / self.width, (cy % self.height) * self.width + cx % self.width);
        packet as usize * LANES + lane as usize
    }
}

/// A node to start from, found per pixel: a leaf whose box holds the origin (its triangles are tested for every ray)
/// or a node whose parent's box holds it but its own does not (its box is tested).
#[derive(Clone, Copy, Debug)]
enum Entry {
    Leaf(u32),
    Test(u32),
}

/// A batch of rays from one origin: per packet, the lanes in use, the inverse directions (obvhs' `safe_inverse`,
/// as its `Ray` has them) four lanes at a time, and each lane's shear. Reused from pixel to pixel.
#[derive(Default)]
pub(super) struct RayBatch {
    origin: Vec3A,
    present: Vec<u64>,
    inverse: Vec<[Vec4; 3]>,
    shear: Vec<Shear>,
    frontier: Vec<Entry>,
    stack: Vec<(u32, u64)>,
}

impl RayBatch {
    /// Empties the batch for `packets` packets of rays from `origin`.
    pub(super) fn reset(&mut self, origin: Vec3, packets: usize) {
        self.origin = Vec3A::from(origin);
        self.present.clear();
        self.present.resize(packets, 0);
        self.inverse.clear();
        self.inverse.resize(packets * CHUNKS, [Vec4::ONE; 3]);
        self.shear.clear();
        self.shear.resize(packets * LANES, Shear::default());
    }

    /// Puts the ray along `dir` in `slot`. A ray the watertight test cannot take (zero or non-finite direction) is
    /// left out: it is never occluded, as in the one-ray query. The reference of [`RayBatch::set4`].
    #[cfg(test)]
    pub(super) fn set(&mut self, slot: usize, dir: Vec3) {
        let Some(shear) = Shear::new(dir) else { return };
        let (packet, lane) = (slot / LANES, slot % LANES);
        self.present[packet] |= 1 << lane;
        self.shear[slot] = shear;
        let (chunk, lane4) = (&mut self.inverse[slot / WIDTH], slot % WIDTH);
        use obvhs::ray::safe_inverse;
        chunk[0][lane4] = safe_inverse(dir.x);
        chunk[1][lane4] = safe_inverse(dir.y);
        chunk[2][lane4] = safe_inverse(dir.z);
    }

    /// [`RayBatch::set`] for up to four rays at once (x, y and z per lane; `slots.len()` lanes used), with the same
    /// operations lane by lane: the divisions of [`Shear::new`] and obvhs' `safe_inverse` four at a time.
    pub(super) fn set4(&mut self, slots: &[usize], [x, y, z]: [Vec4; 3]) {
        let (ax, ay, az) = (x.abs(), y.abs(), z.abs());
        let usable = (x.is_finite_mask() & y.is_finite_mask() & z.is_finite_mask())
            & !(x.cmpeq(Vec4::ZERO) & y.cmpeq(Vec4::ZERO) & z.cmpeq(Vec4::ZERO));
        // Shear::new: the major axis kz, then kx, ky after it, swapped when dir[kz] < 0.
        let major_x = ax.cmpge(ay) & ax.cmpge(az);
        let major_y = !major_x & ay.cmpge(az);
        let pick = |on_x: Vec4, on_y: Vec4, on_z: Vec4| Vec4::select(major_x, on_x, Vec4::select(major_y, on_y, on_z));
        let dz = pick(x, y, z);
        let (next, after) = (pick(y, z, x), pick(z, x, y));
        let negative = dz.cmplt(Vec4::ZERO);
        let (dx, dy) = (Vec4::select(negative, after, next), Vec4::select(negative, next, after));
        let (sx, sy) = (dx / dz, dy / dz);
        let reciprocal = [Vec4::ONE / x, Vec4::ONE / y, Vec4::ONE / z];
        let sz = pick(reciprocal[0], reciprocal[1], reciprocal[2]);
        // safe_inverse: ±1/ε for components no larger than ε, 1/x otherwise.
        let (epsilon, huge) = (Vec4::splat(f32::EPSILON), Vec4::splat(1.0 / f32::EPSILON));
        let inverse =
            [(x, ax), (y, ay), (z, az)].map(|(d, a)| Vec4::select(a.cmple(epsilon), huge.copysign(d), Vec4::ONE / d));
        let (usable, major_x, major_y, negative) =
            (usable.bitmask(), major_x.bitmask(), major_y.bitmask(), negative.bitmask());
        for (lane, &slot) in slots.iter().enumerate().take(WIDTH) {
            if usable & (1 << lane) == 0 {
                continue;
            }
            let kz: u8 = if major_x & (1 << lane) != 0 {
                0
            } else if major_y & (1 << lane) != 0 {
                1
            } else {
                2
            };
            let (mut kx, mut ky) = ((kz + 1) % 3, (kz + 2) % 3);
            if negative & (1 << lane) != 0 {
                std::mem::swap(&mut kx, &mut ky);
            }
            self.shear[slot] = Shear::from_parts([kx, ky, kz], [sx[lane], sy[lane], sz[lane]]);
            self.present[slot / LANES] |= 1 << (slot % LANES);
            let (chunk, lane4) = (&mut self.inverse[slot / WIDTH], slot % WIDTH);
            for axis in 0..3 {
                chunk[axis][lane4] = inverse[axis][lane];
            }
        }
    }

    /// The leaves and subtrees rays from the origin can reach (see [`Entry`]), boxes farther than `limit` dropped.
    fn find_frontier(&mut self, nodes: &[Bvh2Node], limit: f32) {
        self.frontier.clear();
        self.stack.clear();
        if !nodes.is_empty() {
            self.stack.push((0, 0));
        }
        while let Some((index, _)) = self.stack.pop() {
            let Some(node) = nodes.get(index as usize) else { continue };
            let (lo, hi) = offsets(node, self.origin);
            if lo.cmple(Vec3A::ZERO).all() && hi.cmpge(Vec3A::ZERO).all() {
                if node.is_leaf() {
                    self.frontier.push(Entry::Leaf(index));
                } else {
                    self.stack.push((node.first_index, 0));
                    self.stack.push((node.first_index + 1, 0));
                }
            } else if gap(lo, hi) <= limit {
                self.frontier.push(Entry::Test(index));
            }
        }
    }

    /// The lanes of `mask` in `packet` whose ray passes obvhs' slab test of `node`'s box (`Aabb::intersect_ray`
    /// `< tmax`): entry ≤ exit, exit ≥ 0 and entry < `tmax`.
    #[inline]
    fn box_mask(&self, lo: Vec3A, hi: Vec3A, packet: usize, mask: u64, tmax: f32) -> u64 {
        let (lx, ly, lz) = (Vec4::splat(lo.x), Vec4::splat(lo.y), Vec4::splat(lo.z));
        let (hx, hy, hz) = (Vec4::splat(hi.x), Vec4::splat(hi.y), Vec4::splat(hi.z));
        let tmax = Vec4::splat(tmax);
        let mut hits = 0;
        let mut left = mask;
        while left != 0 {
            let chunk = left.trailing_zeros() as usize / WIDTH;
            left &= !(0xF << (chunk * WIDTH));
            let [ix, iy, iz] = self.inverse[packet * CHUNKS + chunk];
            let (ax, bx) = (lx * ix, hx * ix);
            let (ay, by) = (ly * iy, hy * iy);
            let (az, bz) = (lz * iz, hz * iz);
            let entry = ax.min(bx).max(ay.min(by)).max(az.min(bz));
            let exit = ax.max(bx).min(ay.max(by)).min(az.max(bz));
            let pass = exit.cmpge(entry) & exit.cmpge(Vec4::ZERO) & entry.cmplt(tmax);
            hits |= u64::from(pass.bitmask()) << (chunk * WIDTH);
        }
        hits & mask
    }
}

/// `min − origin` and `max − origin` of a node's box, as obvhs' slab test computes them.
#[inline]
fn offsets(node: &Bvh2Node, origin: Vec3A) -> (Vec3A, Vec3A) {
    let aabb = node.aabb();
    (aabb.min - origin, aabb.max - origin)
}

/// How far the box lies beyond the origin along its farthest-away axis (0 when the origin is inside).
#[inline]
fn gap(lo: Vec3A, hi: Vec3A) -> f32 {
    lo.max(-hi).max_element()
}

/// The gap beyond which a box fails the slab test of every ray of length `tmax` from the origin, or infinity.
///
/// A box `g > 0` beyond the origin along axis `j` gives a ray moving away from it an exit below 0, and one moving
/// towards it an entry of at least `g · |1/d_j|` rounded twice, where `|1/d_j| ≥ 1 − 2⁻²²` for a unit direction
/// (`safe_inverse` only makes tiny components' inverses larger in magnitude): so at least `g (1 − 2⁻²¹)`, which is
/// `≥ tmax` when `g > tmax (1 + 10⁻⁴)`. For a `tmax` so small that the products could underflow, nothing is dropped.
fn drop_limit(tmax: f32) -> f32 {
    if tmax >= 1e-30 { tmax * 1.0001 } else { f32::INFINITY }
}

impl ReferenceScene {
    /// How many rays of `batch` hit a triangle (either side) with `0 < t < tmax`, ignoring triangle `skip`; the rays
    /// must have unit directions. The same count as [`ReferenceScene::occluded`] ray by ray.
    pub(super) fn count_occluded(&self, batch: &mut RayBatch, tmax: f32, skip: Option<u32>) -> u32 {
        let Some((bvh, tris)) = self.parts() else { return 0 };
        let limit = drop_limit(tmax);
        batch.find_frontier(&bvh.nodes, limit);
        let traversal = Traversal { bvh, tris, tmax, limit, skip };
        (0..batch.present.len()).map(|packet| traversal.packet(batch, packet).count_ones()).sum()
    }

    /// The occluded lanes of every packet of `batch`, for tests.
    #[cfg(test)]
    pub(super) fn occluded_lanes(&self, batch: &mut RayBatch, tmax: f32, skip: Option<u32>) -> Vec<u64> {
        let Some((bvh, tris)) = self.parts() else { return vec![0; batch.present.len()] };
        let limit = drop_limit(tmax);
        batch.find_frontier(&bvh.nodes, limit);
        let traversal = Traversal { bvh, tris, tmax, limit, skip };
        (0..batch.present.len()).map(|packet| traversal.packet(batch, packet)).collect()
    }
}

/// One pixel's query.
struct Traversal<'a> {
    bvh: &'a Bvh2,
    tris: &'a [Tri],
    tmax: f32,
    limit: f32,
    skip: Option<u32>,
}

impl Traversal<'_> {
    /// The occluded lanes of `packet`.
    fn packet(&self, batch: &mut RayBatch, packet: usize) -> u64 {
        let present = batch.present[packet];
        let mut alive = present;
        let mut stack = std::mem::take(&mut batch.stack);
        stack.clear();
        for entry in &batch.frontier {
            if alive == 0 {
                break;
            }
            match *entry {
                Entry::Leaf(index) => self.leaf(batch, &self.bvh.nodes[index as usize], packet, alive, &mut alive),
                Entry::Test(index) => {
                    let node = &self.bvh.nodes[index as usize];
                    let (lo, hi) = offsets(node, batch.origin);
                    let mask = batch.box_mask(lo, hi, packet, alive, self.tmax);
                    if mask == 0 {
                        continue;
                    }
                    if node.is_leaf() {
                        self.leaf(batch, node, packet, mask, &mut alive);
                    } else {
                        stack.push((node.first_index, mask));
                        self.descend(batch, packet, &mut stack, &mut alive);
                    }
                }
            }
        }
        batch.stack = stack;
        present & !alive
    }

    /// Tests the children of the inner nodes on `stack` (first child index, lanes that passed the node's box) until
    /// it is empty or every lane is occluded, nearer child first.
    fn descend(&self, batch: &RayBatch, packet: usize, stack: &mut Vec<(u32, u64)>, alive: &mut u64) {
        let nodes = &self.bvh.nodes;
        while let Some((first, mask)) = stack.pop() {
            let mask = mask & *alive;
            if mask == 0 {
                continue;
            }
            let mut near: Option<(u32, u64, f32)> = None;
            for index in [first, first + 1] {
                let node = &nodes[index as usize];
                let (lo, hi) = offsets(node, batch.origin);
                let distance = gap(lo, hi);
                if distance > self.limit {
                    continue;
                }
                let hits = batch.box_mask(lo, hi, packet, mask & *alive, self.tmax);
                if hits == 0 {
                    continue;
                }
                if node.is_leaf() {
                    self.leaf(batch, node, packet, hits, alive);
                    if *alive == 0 {
                        stack.clear();
                        return;
                    }
                } else {
                    match near {
                        Some((other, other_hits, d)) if d <= distance => {
                            stack.push((node.first_index, hits));
                            near = Some((other, other_hits, d));
                        }
                        Some((other, other_hits, _)) => {
                            stack.push((other, other_hits));
                            near = Some((node.first_index, hits, distance));
                        }
                        None => near = Some((node.first_index, hits, distance)),
                    }
                }
            }
            if let Some((first, hits, _)) = near {
                stack.push((first, hits));
            }
        }
    }

    /// Tests the lanes of `mask` still in `alive` against `leaf`'s triangles, clearing each lane that is blocked.
    #[inline]
    fn leaf(&self, batch: &RayBatch, leaf: &Bvh2Node, packet: usize, mask: u64, alive: &mut u64) {
        let start = leaf.first_index as usize;
        for tri in self.tris.iter().skip(start).take(leaf.prim_count as usize) {
            let mut lanes = mask & *alive;
            if lanes == 0 {
                return;
            }
            if Some(tri.id) == self.skip {
                continue;
            }
            let rel = relative(tri, batch.origin);
            while lanes != 0 {
                let lane = lanes.trailing_zeros() as usize;
                lanes &= lanes - 1;
                if batch.shear[packet * LANES + lane].blocks(&rel, self.tmax) {
                    *alive &= !(1 << lane);
                }
            }
        }
    }
}
