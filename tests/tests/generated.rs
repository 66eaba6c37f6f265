//! The generated crate: same numbers as the kinematics crate with the fitted constants,
//! allocation-free, and no input makes it panic.

use flexfit_generated::{
    Actuators, MANIPULATOR, Model, PREPARED, Pose, Prepared, forward, forward_free_mirror, inverse,
    inverse_free_mirror,
};
use flexfit_tests::{fits, reference_geometry};
use proptest::prelude::*;
use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;
use std::sync::atomic::{AtomicUsize, Ordering};

struct Counting;
static ALLOCATIONS: AtomicUsize = AtomicUsize::new(0);

thread_local! {
    // only the measuring thread counts: the test harness runs other tests concurrently
    static MEASURING: Cell<bool> = const { Cell::new(false) };
}

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        if MEASURING.with(|m| m.get()) {
            ALLOCATIONS.fetch_add(1, Ordering::SeqCst);
        }
        unsafe { System.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        unsafe { System.dealloc(ptr, layout) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

fn workspace_poses() -> Vec<Pose> {
    let mut out = vec![];
    for &x in &[-2.5e-3, 0.0, 2.5e-3] {
        for &y in &[-2.5e-3, 1.0e-3, 2.5e-3] {
            for &(z, a, b, c) in &[
                (0.0, 0.0, 0.0, 0.0),
                (5e-4, 45e-3, -45e-3, 1e-2),
                (-5e-4, -45e-3, 45e-3, -1e-2),
            ] {
                out.push(Pose::new(x, y, z, a, b, c));
            }
        }
    }
    out
}

#[test]
fn generated_equals_the_kinematics_crate_with_the_same_constants_bit_for_bit() {
    for p in workspace_poses() {
        let g = inverse(&p).unwrap();
        let k = MANIPULATOR.inverse(Model::ImprovedDh, &p).unwrap();
        assert_eq!(g.map(f64::to_bits), k.map(f64::to_bits));
        let pg = forward(&g).unwrap();
        let pk = MANIPULATOR.forward(Model::ImprovedDh, &k).unwrap();
        assert_eq!(
            pg.to_array().map(f64::to_bits),
            pk.to_array().map(f64::to_bits)
        );
    }
}

#[test]
fn prepared_constants_are_those_of_the_manipulator() {
    // written by the generator, recomputed here from the parameters
    assert_eq!(PREPARED, Prepared::new(&MANIPULATOR));
    assert!(PREPARED.is_consistent());
    // the reference design's hinges have the parity of a symmetric hinge: the fast path is the one taken
    assert!(PREPARED.arms.iter().all(|a| a.parity == [true; 4]));
}

#[test]
fn free_mirror_forward_undoes_its_inverse() {
    // FK(IK(p)) = p for the free mirror as for the held one: the fixed-point inversion
    // of the pose shift converges to round-off, and the set-points differ from the held
    // mirror's (by up to ~1 µm at the corners)
    let mut moved: f64 = 0.0;
    for p in workspace_poses() {
        let r = inverse_free_mirror(&p).unwrap();
        let back = forward_free_mirror(&r).unwrap().to_array();
        let want = p.to_array();
        for k in 0..6 {
            assert!((back[k] - want[k]).abs() < 1e-12, "{p:?} {k}: {}", back[k]);
        }
        let held = inverse(&p).unwrap();
        moved = moved.max((0..6).fold(0.0f64, |a, k| a.max((r[k] - held[k]).abs())));
    }
    assert!(moved > 1e-8, "{moved}");
}

#[test]
fn generated_constants_are_the_current_fit_of_the_reference_geometry() {
    // the constants are the fit rounded to 12 significant digits: set-points agree with
    // the unrounded fit to far below a nanometre
    let g = reference_geometry();
    let m = flexfit_fitter::nominal::manipulator::manipulator(&g, Some(&fits(&g))).unwrap();
    let load = flexfit_fitter::nominal::load_correction::fit_geometry(&g, &m).unwrap();
    let m = flexfit_fitter::nominal::manipulator::with_load_correction(&m, &load.shift);
    for p in workspace_poses() {
        let a = inverse(&p).unwrap();
        let b = m.inverse(Model::ImprovedDh, &p).unwrap();
        for k in 0..6 {
            assert!(
                (a[k] - b[k]).abs() < 1e-14,
                "{p:?} arm {}: {} vs {}",
                k + 1,
                a[k],
                b[k]
            );
        }
    }
}

#[test]
fn inverse_and_forward_do_not_allocate() {
    let poses = workspace_poses();
    let mut sink = 0.0;
    let before = ALLOCATIONS.load(Ordering::SeqCst);
    MEASURING.with(|m| m.set(true));
    for p in &poses {
        let r: Actuators = inverse(p).unwrap();
        sink += forward(&r).unwrap().x;
        let r: Actuators = inverse_free_mirror(p).unwrap();
        sink += forward_free_mirror(&r).unwrap().x;
    }
    MEASURING.with(|m| m.set(false));
    let after = ALLOCATIONS.load(Ordering::SeqCst);
    assert_eq!(
        after - before,
        0,
        "allocations during {} inverse/forward pairs",
        poses.len()
    );
    assert!(sink.is_finite());
}

proptest! {
    #[test]
    fn no_bit_pattern_panics(bits in proptest::array::uniform6(any::<u64>())) {
        let v = bits.map(f64::from_bits);
        if let Ok(r) = inverse(&Pose::from_array(v)) {
            prop_assert!(r.iter().all(|x| x.is_finite()));
        }
        if let Ok(p) = forward(&v) {
            prop_assert!(p.to_array().iter().all(|x| x.is_finite()));
        }
        if let Ok(r) = inverse_free_mirror(&Pose::from_array(v)) {
            prop_assert!(r.iter().all(|x| x.is_finite()));
        }
        if let Ok(p) = forward_free_mirror(&v) {
            prop_assert!(p.to_array().iter().all(|x| x.is_finite()));
        }
    }
}
