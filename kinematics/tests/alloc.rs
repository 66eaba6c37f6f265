#![allow(clippy::needless_range_loop)]
//! The kinematics never allocates: a counting global allocator sees nothing.

mod common;

use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;
use std::sync::atomic::{AtomicUsize, Ordering};

use common::*;
use flexfit_kinematics::{Model, Pose};

struct Counting;

static ALLOCATIONS: AtomicUsize = AtomicUsize::new(0);

thread_local! {
    // Only this test's thread counts, so the harness cannot interfere.
    static COUNTING: Cell<bool> = const { Cell::new(false) };
}

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        if COUNTING.with(|c| c.get()) {
            ALLOCATIONS.fetch_add(1, Ordering::Relaxed);
        }
        unsafe { System.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        unsafe { System.dealloc(ptr, layout) }
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        if COUNTING.with(|c| c.get()) {
            ALLOCATIONS.fetch_add(1, Ordering::Relaxed);
        }
        unsafe { System.realloc(ptr, layout, new_size) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

#[test]
fn inverse_and_forward_do_not_allocate() {
    let m = reference();
    let m32 = manipulator_f32(&m);
    let mut rng = Rng::new(3);
    let poses: Vec<Pose> = (0..200)
        .map(|_| workspace_pose(core::array::from_fn(|_| rng.sym())))
        .chain([
            Pose::new(f64::NAN, 0.0, 0.0, 0.0, 0.0, 0.0),
            Pose::new(1.0, 0.0, 0.0, 3.0, 3.0, 3.0),
        ])
        .collect();
    let mut results = Vec::with_capacity(poses.len() * 6);
    let mut ok = 0usize;

    COUNTING.with(|c| c.set(true));
    for p in &poses {
        for model in [Model::FirstOrder, Model::BasicDh, Model::ImprovedDh] {
            let inv = m.inverse_with_stats(model, p);
            if let Ok(s) = &inv {
                let fwd = m.forward_with_stats(model, &s.actuators);
                ok += fwd.is_ok() as usize;
                let p32 = Pose::from_array(p.to_array().map(|v| v as f32));
                ok += m32.inverse(model, &p32).is_ok() as usize;
            }
            results.push(inv.is_ok());
        }
    }
    let _ = m.validate();
    COUNTING.with(|c| c.set(false));

    assert_eq!(ALLOCATIONS.load(Ordering::Relaxed), 0);
    assert!(ok > 1000, "the calls must actually have run ({ok})");
    assert_eq!(results.len(), poses.len() * 3);
}
