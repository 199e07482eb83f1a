//! Stepping allocates nothing: a counting global allocator watches the hot paths.

use cpgmotion_core::cpg::{Network, NetworkBatch, NetworkParams, DEFAULT_STIFFNESS};
use cpgmotion_core::mocap::Axis;
use cpgmotion_core::mocap::Axis::{X, Y, Z};
use cpgmotion_core::player::euler::bvh_angles;
use glam::{DQuat, EulerRot};
use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;

struct Counting;

thread_local! {
    // Per thread: the test harness's own threads may allocate meanwhile.
    static ALLOCATIONS: Cell<usize> = const { Cell::new(0) };
}

fn allocations() -> usize {
    ALLOCATIONS.with(|c| c.get())
}

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        ALLOCATIONS.with(|c| c.set(c.get() + 1));
        unsafe { System.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        unsafe { System.dealloc(ptr, layout) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

#[test]
fn stepping_single_and_batched_networks_does_not_allocate() {
    let p = NetworkParams::humanoid(DEFAULT_STIFFNESS);
    let mut single = Network::new(&p).unwrap();
    let mut batch = NetworkBatch::new(&p, 1000).unwrap();
    let before = allocations();
    single.step(500);
    batch.step(50);
    for _ in 0..100 {
        single.advance(1.0 / 60.0).unwrap();
        batch.advance(1.0 / 60.0).unwrap();
    }
    let after = allocations();
    assert_eq!(after - before, 0, "allocations while stepping");
    assert!(batch.time() > 1.0);
}

#[test]
fn bvh_angles_does_not_allocate() {
    let qs: Vec<DQuat> = (0..100)
        .map(|i| {
            let t = i as f64;
            DQuat::from_euler(EulerRot::ZXY, 0.37 * t, 1.3 * (0.11 * t).sin(), -0.23 * t)
        })
        .collect();
    let orders: [&[Axis]; 6] = [&[Z, X, Y], &[Z, X, Z], &[X, Y], &[Y], &[], &[X, X, Y]];
    let mut out = [0.0; 3];
    let mut previous = [0.0; 3];
    let before = allocations();
    for axes in orders {
        let n = axes.len();
        for &q in &qs {
            bvh_angles(q, axes, Some(&previous[..n]), &mut out[..n]);
            previous = out;
        }
    }
    assert_eq!(allocations() - before, 0);
}
