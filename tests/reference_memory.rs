//! The reference tracer's memory is bounded and stated: building its scene takes at most
//! `REFERENCE_BYTES_PER_TRIANGLE` heap bytes per input triangle at the peak (the triangle list given to it included),
//! which with `MAX_REFERENCE_TRIANGLES` bounds what `reference` and `bench` can take beside the scene's meshes.
//!
//! Peak heap is counted by this binary's own allocator, so this file holds this one test: another test running in
//! parallel would add its allocations to the peak.

use std::alloc::{GlobalAlloc, Layout, System};
use std::sync::atomic::{AtomicUsize, Ordering};

use glam::Vec3;
use pipewright::reference::{MAX_REFERENCE_TRIANGLES, REFERENCE_BYTES_PER_TRIANGLE, ReferenceScene};

/// The system allocator, counting the bytes allocated now and the most ever allocated at once.
struct Counting;

static NOW: AtomicUsize = AtomicUsize::new(0);
static PEAK: AtomicUsize = AtomicUsize::new(0);

fn grew(bytes: usize) {
    let now = NOW.fetch_add(bytes, Ordering::SeqCst) + bytes;
    PEAK.fetch_max(now, Ordering::SeqCst);
}

// SAFETY: every call is forwarded unchanged to the system allocator; only counters are updated beside it.
unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        // SAFETY: the caller's contract for `alloc` is passed on as it is.
        let pointer = unsafe { System.alloc(layout) };
        if !pointer.is_null() {
            grew(layout.size());
        }
        pointer
    }

    unsafe fn alloc_zeroed(&self, layout: Layout) -> *mut u8 {
        // SAFETY: as `alloc`.
        let pointer = unsafe { System.alloc_zeroed(layout) };
        if !pointer.is_null() {
            grew(layout.size());
        }
        pointer
    }

    unsafe fn dealloc(&self, pointer: *mut u8, layout: Layout) {
        // SAFETY: `pointer` came from this allocator with `layout`, as the caller guarantees.
        unsafe { System.dealloc(pointer, layout) };
        NOW.fetch_sub(layout.size(), Ordering::SeqCst);
    }

    unsafe fn realloc(&self, pointer: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        // SAFETY: as `dealloc` and `alloc`.
        let moved = unsafe { System.realloc(pointer, layout, new_size) };
        if !moved.is_null() {
            NOW.fetch_sub(layout.size(), Ordering::SeqCst);
            grew(new_size);
        }
        moved
    }
}

#[global_allocator]
static ALLOCATOR: Counting = Counting;

/// A bumpy `n × n` height field (two triangles a cell) with every tenth triangle repeated: the duplicate set, the
/// BVH build and the reordering all take their share.
fn terrain(n: usize) -> Vec<[Vec3; 3]> {
    let height = |i: usize, j: usize| ((i * 7 + j * 13) % 17) as f32 * 0.01 + (i as f32 * 0.1).sin() * 0.2;
    let at = |i: usize, j: usize| Vec3::new(i as f32 * 0.01, height(i, j), j as f32 * 0.01);
    let mut tris = Vec::with_capacity(n * n * 2 + n * n / 5 + 1);
    for i in 0..n {
        for j in 0..n {
            tris.push([at(i, j), at(i, j + 1), at(i + 1, j + 1)]);
            tris.push([at(i, j), at(i + 1, j + 1), at(i + 1, j)]);
            if (i + j) % 5 == 0 {
                tris.push([at(i, j), at(i, j + 1), at(i + 1, j + 1)]);
            }
        }
    }
    tris
}

#[test]
fn the_tracer_scene_stays_within_its_stated_bytes_per_triangle() {
    let before = NOW.load(Ordering::SeqCst);
    PEAK.store(before, Ordering::SeqCst);
    let tris = terrain(400);
    let count = tris.len() as u64;
    let scene = ReferenceScene::new(tris);
    let peak = (PEAK.load(Ordering::SeqCst) - before) as u64;
    let per_triangle = peak as f64 / count as f64;
    eprintln!(
        "{count} triangles: peak {peak} bytes, {per_triangle:.0} a triangle (bound {REFERENCE_BYTES_PER_TRIANGLE})"
    );
    assert!(scene.triangle_count() > 0 && scene.duplicate_triangle_count() > 0, "{scene:?}");
    assert!(peak <= count * REFERENCE_BYTES_PER_TRIANGLE, "{per_triangle:.0} bytes a triangle");
    // The limit is what the bound is for: at most 2 GiB at the largest scene taken.
    const { assert!(MAX_REFERENCE_TRIANGLES * REFERENCE_BYTES_PER_TRIANGLE <= 2 << 30) };
}
