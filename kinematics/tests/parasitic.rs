#![allow(clippy::needless_range_loop)]
//! Hinges with a parasitic rotation, through the public API: the improved model's joints
//! reach the pose through a 4×4 chain product written out here with the joint
//! Trans(ε(θ)) · Rot(θ) · Rot_a(φ_a(θ)) · Rot_b(φ_b(θ)), forward and inverse agree,
//! `Prepared` gives `Manipulator`'s bits, and the basic model ignores the rotation.

mod common;

use common::*;
use flexfit_kinematics::{
    ArmParams, FORWARD_MAX_ITERATIONS, HingeShift, MAX_TERMS, Manipulator, Model,
    ParasiticRotation, Prepared,
};

/// A parasitic rotation of a cross-spring pivot's size: φ_a odd, φ_b even, 0.33 mrad at
/// 15° (rad / rad^i).
fn parasitic(sign: f64) -> ParasiticRotation {
    let mut c = [[0.0; MAX_TERMS]; 2];
    c[0][3] = -6.7e-5 * sign;
    c[0][5] = -3.6e-2 * sign;
    c[1][2] = -1.3e-4;
    c[1][4] = -7.2e-2;
    c[1][6] = 5.8e-2;
    ParasiticRotation {
        coefficients: c,
        degree: 6,
    }
}

fn with_parasitic(m: &Manipulator) -> Manipulator {
    let mut out = *m;
    for arm in &mut out.arms {
        for (k, h) in arm.hinges.iter_mut().enumerate() {
            h.parasitic = parasitic(if k & 1 == 0 { 1.0 } else { -1.0 });
        }
    }
    out
}

/// The reference sequence's chain with the parasitic factors, as `chain_4x4`.
fn chain_with_parasitic(arm: &ArmParams, q: &[f64; 6]) -> M4 {
    let f = &arm.frame;
    let fb = &arm.base_frame;
    let base: M4 = [
        [fb[0][0], fb[1][0], fb[2][0], arm.base[0]],
        [fb[0][1], fb[1][1], fb[2][1], arm.base[1]],
        [fb[0][2], fb[1][2], fb[2][2], arm.base[2]],
        [0.0, 0.0, 0.0, 1.0],
    ];
    let rtp: [f64; 3] =
        core::array::from_fn(|k| -(0..3).map(|j| f[k][j] * arm.attach[j]).sum::<f64>());
    let end: M4 = [
        [f[0][0], f[0][1], f[0][2], rtp[0]],
        [f[1][0], f[1][1], f[1][2], rtp[1]],
        [f[2][0], f[2][1], f[2][2], rtp[2]],
        [0.0, 0.0, 0.0, 1.0],
    ];
    let hinge = |h: &HingeShift, x_axis: bool, t: f64| -> M4 {
        let e = trans(core::array::from_fn(|k| {
            poly(&h.coefficients[k], h.degree, t)
        }));
        let p = &h.parasitic;
        let (a, b) = (
            poly(&p.coefficients[0], p.degree, t),
            poly(&p.coefficients[1], p.degree, t),
        );
        let (turn, first) = if x_axis {
            (rx(t), ry(a))
        } else {
            (ry(t), rx(a))
        };
        [e, turn, first, rz(b)]
            .iter()
            .skip(1)
            .fold(e, |acc, m| mat4_mul(&acc, m))
    };
    let l = &arm.lengths;
    let h = &arm.hinges;
    let factors = [
        base,
        tz(q[0] + l[0]),
        hinge(&h[0], true, q[1]),
        tz(l[1]),
        hinge(&h[1], false, q[2]),
        tz(l[2]),
        rz(q[3]),
        tz(l[3]),
        hinge(&h[2], true, q[4]),
        tz(l[4]),
        hinge(&h[3], false, q[5]),
        tz(l[5]),
        end,
    ];
    factors
        .iter()
        .skip(1)
        .fold(factors[0], |acc, m| mat4_mul(&acc, m))
}

#[test]
fn the_improved_model_reaches_the_pose_through_the_parasitic_chain() {
    let m = with_parasitic(&reference());
    assert!(m.validate().is_ok());
    assert!(m.has_parasitic_rotation() && !reference().has_parasitic_rotation());
    assert!(!m.takes_specialised_path(Model::ImprovedDh));
    assert!(m.takes_specialised_path(Model::BasicDh));
    let mut moved = 0.0f64;
    for p in xorshift_poses(24, 0x2545_f491_4f6c_dd1d) {
        let s = m.inverse_with_stats(Model::ImprovedDh, &p).unwrap();
        let plain = reference()
            .inverse_with_stats(Model::ImprovedDh, &p)
            .unwrap();
        for i in 0..6 {
            let t = chain_with_parasitic(&m.arms[i], &s.joints[i]);
            let (pos, rot) = max_diff(&t, &pose_4x4(&p));
            assert!(pos < 1e-13 && rot < 1e-12, "arm {}: {pos:e} {rot:e}", i + 1);
            for k in 1..6 {
                moved = moved.max((s.joints[i][k] - plain.joints[i][k]).abs());
            }
        }
        // the forward kinematics inverts it
        let f = m
            .forward_with_stats(Model::ImprovedDh, &s.actuators)
            .unwrap();
        assert!(f.iterations <= FORWARD_MAX_ITERATIONS);
        let d = f.pose.to_array();
        let e = p.to_array();
        for k in 0..6 {
            assert!((d[k] - e[k]).abs() < 1e-12, "{p:?} coordinate {k}");
        }
        // Prepared: the same bits
        let q = Prepared::new(&m);
        assert!(q.parasitic && q.is_consistent());
        let a = q.inverse(Model::ImprovedDh, &p).unwrap();
        assert_eq!(a.map(f64::to_bits), s.actuators.map(f64::to_bits));
        // the basic model does not read the hinges
        for model in [Model::BasicDh, Model::FirstOrder] {
            let a = q.inverse(model, &p).unwrap();
            let b = reference().inverse(model, &p).unwrap();
            assert_eq!(a.map(f64::to_bits), b.map(f64::to_bits), "{model:?}");
        }
    }
    // the rotation changes the joints measurably (the torsion link takes up the
    // rotation about the arm axis, ~1e-4 rad at these angles)
    assert!(moved > 1e-6, "{moved:e}");
}

#[test]
fn a_non_finite_parasitic_coefficient_is_refused() {
    let mut m = with_parasitic(&reference());
    m.arms[2].hinges[1].parasitic.coefficients[1][4] = f64::NAN;
    assert!(m.validate().is_err());
    let mut m = with_parasitic(&reference());
    m.arms[0].hinges[0].parasitic.degree = MAX_TERMS;
    assert!(m.validate().is_err());
    // and a NaN is not "no rotation": it reaches the general path, whose result is an
    // error, never a panic
    let mut m = reference();
    m.arms[4].hinges[3].parasitic.coefficients[0][0] = f64::NAN;
    assert!(m.has_parasitic_rotation());
    let p = xorshift_poses(1, 7)[0];
    assert!(m.inverse(Model::ImprovedDh, &p).is_err());
}
