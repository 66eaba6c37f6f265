#![allow(clippy::needless_range_loop)]
//! The Newton loops stop after a step too small to matter instead of
//! evaluating the residual it leaves: check that what they return still meets
//! the residual tolerance (1e-13 × arm length, 1e-13 rad) on the crate's own
//! chain, for the inverse and the forward kinematics.

mod common;

use common::*;
use flexfit_kinematics::{Manipulator, Model, Pose};

/// Largest position [m] and rotation-matrix element difference between every
/// arm's chain at `joints` and the pose.
fn chain_error(m: &Manipulator, model: Model, p: &Pose, joints: &[[f64; 6]; 6]) -> (f64, f64) {
    let r = p.rotation().unwrap();
    let t = p.translation();
    let (mut pos, mut rot) = (0.0f64, 0.0f64);
    for i in 0..6 {
        let (ri, ti) = m.arms[i]
            .chain_transform(model == Model::ImprovedDh, &joints[i])
            .unwrap();
        for j in 0..3 {
            pos = pos.max((ti[j] - t[j]).abs());
            for k in 0..3 {
                rot = rot.max((ri[j][k] - r[j][k]).abs());
            }
        }
    }
    (pos, rot)
}

#[test]
fn early_exit_meets_the_residual_tolerance() {
    let m = reference();
    let mut rng = Rng::new(4);
    // 7.4e-15 m and 1e-13 rad, plus the round-off of the global transform.
    let (pos_tol, rot_tol) = (1e-14, 2e-13);
    for p in corners_then_random(3064, &mut rng) {
        for model in [Model::BasicDh, Model::ImprovedDh] {
            let s = m.inverse_with_stats(model, &p).unwrap();
            let (pos, rot) = chain_error(&m, model, &p, &s.joints);
            assert!(
                pos <= pos_tol && rot <= rot_tol,
                "{model:?} inverse at {p:?}: {pos:e} m, {rot:e}"
            );
            let f = m.forward_with_stats(model, &s.actuators).unwrap();
            let (pos, rot) = chain_error(&m, model, &f.pose, &f.joints);
            assert!(
                pos <= pos_tol && rot <= rot_tol,
                "{model:?} forward at {p:?}: {pos:e} m, {rot:e}"
            );
        }
    }
}
