#![allow(clippy::needless_range_loop)]
//! Checks against numbers computed by hand, not by the crate.

mod common;

use common::*;
use flexfit_kinematics::{Model, Pose};

/// Arms 1, 3, 5 are along +Z: a pure z translation is a pure actuator stroke.
#[test]
fn basic_dh_z_translation_moves_vertical_arms_straight() {
    let m = reference();
    for dz in [-5e-4, -1.25e-4, 1e-7, 3e-4, 5e-4] {
        let p = Pose::new(0.0, 0.0, dz, 0.0, 0.0, 0.0);
        for model in [Model::BasicDh, Model::ImprovedDh] {
            let s = m.inverse_with_stats(model, &p).unwrap();
            for i in [0, 2, 4] {
                assert_eq!(s.actuators[i], dz, "{model:?} arm {}", i + 1);
                assert_eq!(&s.joints[i][1..], &[0.0; 5], "{model:?} arm {}", i + 1);
            }
            // The horizontal arms must bend; their chains still reach the pose.
            for i in [1, 3, 5] {
                assert!(s.joints[i][1..].iter().any(|&t| t != 0.0));
                let t = chain_4x4(&m.arms[i], model == Model::ImprovedDh, &s.joints[i]);
                let (pos, rot) = max_diff(&t, &pose_4x4(&p));
                assert!(pos < 1e-13 && rot < 1e-12, "{pos:e} {rot:e}");
            }
        }
    }
}

/// First order: r = |p' − b| − |p − b| by hand for a z translation.
#[test]
fn first_order_z_translation_by_hand() {
    let m = reference();
    for dz in [-5e-4, 2e-4, 5e-4] {
        let a = m
            .inverse(Model::FirstOrder, &Pose::new(0.0, 0.0, dz, 0.0, 0.0, 0.0))
            .unwrap();
        for i in 0..6 {
            let expected = if i & 1 == 0 {
                dz // p' − b = (ARM + dz) z
            } else {
                (ARM * ARM + dz * dz).sqrt() - ARM // p' − b = ARM z_i + dz Z, z_i ⟂ Z
            };
            assert!(
                (a[i] - expected).abs() < 1e-17,
                "arm {}: {} vs {expected}",
                i + 1,
                a[i]
            );
        }
    }
}

/// First order for a general pose: p' = t + R p with R from eq. 6–7 by hand.
#[test]
fn first_order_general_pose_by_hand() {
    let m = reference();
    let mut rng = Rng::new(7);
    for _ in 0..200 {
        let p = workspace_pose(core::array::from_fn(|_| rng.sym()));
        let r = pose_4x4(&p);
        let a = m.inverse(Model::FirstOrder, &p).unwrap();
        for (i, arm) in m.arms.iter().enumerate() {
            let pp: [f64; 3] = core::array::from_fn(|k| {
                r[k][3] + (0..3).map(|j| r[k][j] * arm.attach[j]).sum::<f64>()
            });
            let norm = |v: [f64; 3]| (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt();
            let expected = norm(core::array::from_fn(|k| pp[k] - arm.base[k]))
                - norm(core::array::from_fn(|k| arm.attach[k] - arm.base[k]));
            assert!(
                (a[i] - expected).abs() < 1e-16,
                "arm {}: {:e}",
                i + 1,
                a[i] - expected
            );
        }
    }
}

/// The crate's own chain (ArmParams::chain_transform) agrees with the 4×4
/// product written out in the tests, with and without pivot shift.
#[test]
fn chain_transform_matches_4x4_product() {
    let m = reference();
    let mut rng = Rng::new(11);
    for _ in 0..200 {
        let q: [f64; 6] = core::array::from_fn(|k| {
            if k == 0 {
                1e-3 * rng.sym()
            } else {
                0.3 * rng.sym()
            }
        });
        for (i, arm) in m.arms.iter().enumerate() {
            for shift in [false, true] {
                let (rot, t) = arm.chain_transform(shift, &q).unwrap();
                let mine = chain_4x4(arm, shift, &q);
                for r in 0..3 {
                    assert!(
                        (t[r] - mine[r][3]).abs() < 1e-16,
                        "arm {} shift {shift}",
                        i + 1
                    );
                    for c in 0..3 {
                        assert!((rot[r][c] - mine[r][c]).abs() < 1e-15);
                    }
                }
            }
        }
    }
}

/// The pivot shift matters: the improved and the basic model differ by about
/// the size of ε, i.e. micrometres, at a large pose.
#[test]
fn pivot_shift_changes_setpoints_by_micrometres() {
    let m = reference();
    let p = workspace_pose([1.0, 1.0, 1.0, 1.0, 1.0, 1.0]);
    let b = m.inverse(Model::BasicDh, &p).unwrap();
    let i = m.inverse(Model::ImprovedDh, &p).unwrap();
    let d = b
        .iter()
        .zip(&i)
        .map(|(x, y)| (x - y).abs())
        .fold(0.0, f64::max);
    assert!(d > 1e-7 && d < 1e-4, "{d:e}");
}
