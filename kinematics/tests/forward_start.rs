#![allow(clippy::needless_range_loop)]
//! The forward kinematics of the chain models starts from one rigid-rod
//! (first-order) Newton step with closed-form joint estimates: over the
//! workspace that saves a chain iteration, and it must never change what is
//! reached.

mod common;

use common::*;
use flexfit_kinematics::{Model, Pose};

#[test]
fn forward_needs_at_most_four_chain_iterations_over_the_workspace() {
    let m = reference();
    let mut rng = Rng::new(11);
    for p in corners_then_random(1064, &mut rng) {
        for model in [Model::BasicDh, Model::ImprovedDh] {
            let a = m.inverse(model, &p).unwrap();
            let f = m.forward_with_stats(model, &a).unwrap();
            assert!(f.iterations <= 4, "{model:?} {p:?}: {}", f.iterations);
            let (pa, qa) = (p.to_array(), f.pose.to_array());
            for k in 0..6 {
                assert!((pa[k] - qa[k]).abs() <= 1e-12, "{model:?} {p:?}: {k}");
            }
        }
    }
}

/// A single non-zero set-point (the start is not the neutral pose) and the
/// all-zero set-points (it is, exactly).
#[test]
fn start_from_rigid_rods_and_from_neutral() {
    let m = reference();
    let f = m.forward_with_stats(Model::ImprovedDh, &[0.0; 6]).unwrap();
    assert_eq!(f.pose, Pose::NEUTRAL);
    assert_eq!(f.iterations, 0);
    let mut a = [0.0; 6];
    a[2] = 1e-4;
    let f = m.forward_with_stats(Model::ImprovedDh, &a).unwrap();
    let back = m.inverse(Model::ImprovedDh, &f.pose).unwrap();
    for k in 0..6 {
        assert!((back[k] - a[k]).abs() <= 1e-13, "{k}: {back:?}");
    }
}

/// Raising the hinges' degree over zero coefficients (as a generated crate's
/// fits have, with the component along the hinge axis identically zero)
/// changes nothing, bit for bit: leading zero terms add exact zeros.
#[test]
fn zero_high_order_terms_change_nothing() {
    let m = reference();
    let mut m6 = m;
    for arm in &mut m6.arms {
        for h in &mut arm.hinges {
            h.degree = 6;
        }
    }
    let mut rng = Rng::new(5);
    for _ in 0..200 {
        let p = workspace_pose(core::array::from_fn(|_| rng.sym()));
        let a = m.inverse(Model::ImprovedDh, &p).unwrap();
        let a6 = m6.inverse(Model::ImprovedDh, &p).unwrap();
        assert_eq!(a.map(f64::to_bits), a6.map(f64::to_bits), "{p:?}");
        let f = m.forward(Model::ImprovedDh, &a).unwrap();
        let f6 = m6.forward(Model::ImprovedDh, &a).unwrap();
        assert_eq!(
            f.to_array().map(f64::to_bits),
            f6.to_array().map(f64::to_bits),
            "{p:?}"
        );
    }
}
