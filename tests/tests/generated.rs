//! The generated crate: the constants the builder fits now, evaluated bit for bit as
//! the kinematics crate evaluates them, allocation-free, and no input makes it panic.

use counting_alloc::allocations_during;
use flexfit_fitter::nominal::set_point_map;
use flexfit_fitter::nominal::{Constants, ModelKind, Nominal};
use flexfit_generated::{
    Actuators, FREE_MIRROR, MANIPULATOR, PREPARED, Pose, Prepared, SET_POINT_MAP,
    SET_POINT_MAP_START_TERMS, SET_POINT_MAP_TERMS, SetPointMap, forward, forward_free_mirror,
    inverse, inverse_free_mirror,
};
use flexfit_tests::reference_model;
use proptest::prelude::*;
use std::sync::OnceLock;

// The kinematics crate's counting allocator, so that both crates' tests
// count alike.
#[path = "../../kinematics/tests/common/counting_alloc.rs"]
mod counting_alloc;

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

/// The model the builder fits now from the reference geometry, independently of the
/// generated crate's constants.
fn fitted_now() -> &'static Nominal {
    static M: OnceLock<Nominal> = OnceLock::new();
    M.get_or_init(|| reference_model(ModelKind::ImprovedDhLoadFree, Constants::Fit))
}

#[test]
fn generated_constants_are_what_the_builder_fits_now_bit_for_bit() {
    // the generator rounds every fitted constant to 12 digits and so does the builder:
    // a model fitted now from the same file is the crate's, bit for bit
    let m = fitted_now();
    assert_eq!(m.manipulator, MANIPULATOR);
    assert_eq!(m.free_mirror, Some(FREE_MIRROR));
}

/// The poses are equal bit for bit.
fn same_bits(a: &Pose, b: &Pose) {
    assert_eq!(
        a.to_array().map(f64::to_bits),
        b.to_array().map(f64::to_bits),
        "{a:?} vs {b:?}"
    );
}

/// The set-point map fitted now from the model fitted now.
fn map_fitted_now() -> SetPointMap<f64, SET_POINT_MAP_TERMS, SET_POINT_MAP_START_TERMS> {
    let g = flexfit_tests::reference_geometry();
    let search = set_point_map::fit(&fitted_now().manipulator, g.workspace().half_ranges());
    search.map.unwrap().to_map().unwrap()
}

#[test]
fn generated_functions_are_the_fitted_model_and_its_map() {
    // inverse, forward and their free-mirror versions of the generated crate against
    // the kinematics crate evaluating the model and the set-point map fitted now: inside
    // the box the map's values (its straight-line code computes the kinematics' Horner
    // schemes; `==`, which holds for a zero of either sign), within the map's error of
    // the model's Newton solution; outside, the model bit for bit
    let m = fitted_now();
    let map = map_fitted_now();
    assert_eq!(Some(map), SET_POINT_MAP);
    assert!(map.is_valid());
    let held = m.reduced(ModelKind::ImprovedDhLoad).unwrap();
    let mut inside = 0;
    for p in workspace_poses() {
        let g = inverse(&p).unwrap();
        let k = held.inverse(&p).unwrap();
        let pg = forward(&g).unwrap();
        if map.contains(&p) {
            inside += 1;
            assert_eq!(Some(g), map.inverse(&MANIPULATOR, &p).unwrap(), "{p:?}");
            for i in 0..6 {
                assert!(
                    (g[i] - k[i]).abs() <= set_point_map::SET_POINT_MAP_MAX_ERROR,
                    "{p:?} arm {}",
                    i + 1
                );
            }
            assert_eq!(Some(pg), map.forward(&MANIPULATOR, &g).unwrap(), "{p:?}");
        } else {
            assert_eq!(g.map(f64::to_bits), k.map(f64::to_bits), "{p:?}");
            same_bits(&pg, &held.forward(&g).unwrap());
        }
        // and forward undoes inverse to round-off
        for (a, b) in pg.to_array().iter().zip(p.to_array()) {
            assert!((a - b).abs() < 1e-12, "{p:?}: {a} vs {b}");
        }
        let gf = inverse_free_mirror(&p).unwrap();
        assert_eq!(
            Some(gf),
            inverse(&FREE_MIRROR.held_pose(&p).unwrap()).ok(),
            "{p:?}"
        );
        let kf = m.inverse(&p).unwrap();
        for i in 0..6 {
            assert!(
                (gf[i] - kf[i]).abs() <= set_point_map::SET_POINT_MAP_MAX_ERROR,
                "{p:?} arm {}",
                i + 1
            );
        }
        let back = forward_free_mirror(&gf).unwrap();
        for (a, b) in back.to_array().iter().zip(p.to_array()) {
            assert!((a - b).abs() < 1e-12, "{p:?}: {a} vs {b}");
        }
    }
    assert!(inside >= 27, "{inside} of the poses in the box");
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
fn inverse_and_forward_do_not_allocate() {
    let poses = workspace_poses();
    let (sink, allocations) = allocations_during(|| {
        let mut sink = 0.0;
        for p in &poses {
            let r: Actuators = inverse(p).unwrap();
            sink += forward(&r).unwrap().x;
            let r: Actuators = inverse_free_mirror(p).unwrap();
            sink += forward_free_mirror(&r).unwrap().x;
        }
        sink
    });
    assert_eq!(
        allocations,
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
