//! The improved model with a load-dependent set-point correction: inverse adds Δr(θ) to
//! the chain's set-point, forward inverts that, both consistent to 1e-12 m.

#![allow(clippy::needless_range_loop)]
mod common;

use common::assert_near;
use flexfit_kinematics::{LOAD_CORRECTION_TERMS, LoadCorrection, Manipulator, Model, Pose};

/// The reference design with [`common::with_load_correction`].
fn loaded() -> Manipulator {
    common::with_load_correction(&common::reference())
}

fn poses() -> Vec<Pose> {
    common::xorshift_poses(200, 0x2545_f491_4f6c_dd1d)
}

#[test]
fn inverse_adds_the_correction_at_the_chain_angles() {
    let (plain, m) = (common::reference(), loaded());
    let mut largest: f64 = 0.0;
    for p in poses() {
        let a = plain.inverse_with_stats(Model::ImprovedDh, &p).unwrap();
        let b = m.inverse_with_stats(Model::ImprovedDh, &p).unwrap();
        for i in 0..6 {
            let q = a.joints[i];
            let d = m.arms[i]
                .load_correction
                .correction(&[q[1], q[2], q[3], q[4], q[5]]);
            // same chain, same angles; the set-point moves by exactly Δr(θ)
            assert_eq!(b.joints[i][1..], a.joints[i][1..]);
            assert_eq!(b.actuators[i], a.actuators[i] + d);
            assert_eq!(b.joints[i][0], b.actuators[i]);
            largest = largest.max(d.abs());
        }
    }
    assert!(
        largest > 1e-7,
        "the test correction is too small to test: {largest:e}"
    );
}

#[test]
fn forward_inverts_the_corrected_inverse() {
    let m = loaded();
    let mut worst: f64 = 0.0;
    for p in poses() {
        let r = m.inverse(Model::ImprovedDh, &p).unwrap();
        let back = m.forward(Model::ImprovedDh, &r).unwrap();
        for (x, y) in back.to_array().iter().zip(p.to_array()) {
            worst = worst.max((x - y).abs());
        }
    }
    assert!(worst < 1e-12, "{worst:e}");
}

#[test]
fn neutral_stays_exactly_zero() {
    let m = loaded();
    assert_eq!(
        m.inverse(Model::ImprovedDh, &Pose::NEUTRAL).unwrap(),
        [0.0; 6]
    );
    assert_eq!(
        m.forward(Model::ImprovedDh, &[0.0; 6]).unwrap(),
        Pose::NEUTRAL
    );
}

#[test]
fn the_correction_only_acts_in_the_improved_model() {
    let (plain, m) = (common::reference(), loaded());
    let p = Pose::new(1e-3, -2e-3, 3e-4, 0.03, -0.02, 0.005);
    for model in [Model::FirstOrder, Model::BasicDh] {
        assert_eq!(
            m.inverse(model, &p).unwrap(),
            plain.inverse(model, &p).unwrap()
        );
    }
    assert_eq!(LOAD_CORRECTION_TERMS, 125);
}

#[test]
fn non_finite_coefficients_give_an_error_not_a_panic() {
    let mut m = loaded();
    m.arms[2].load_correction.coefficients[7] = f64::NAN;
    let p = Pose::new(1e-3, 1e-3, 0.0, 0.01, 0.01, 0.0);
    assert!(m.forward(Model::ImprovedDh, &[1e-4; 6]).is_err());
    assert!(m.inverse(Model::ImprovedDh, &p).is_err());
    assert!(m.validate().is_err());
    assert!(loaded().validate().is_ok());
}

#[test]
fn horner_equals_the_sum_over_the_monomials() {
    for degree in 1..=4 {
        let mut s = LoadCorrection::<f64> {
            degree,
            inverse_scale: 4.0,
            ..LoadCorrection::NONE
        };
        for (k, c) in s.coefficients.iter_mut().enumerate() {
            *c = 1e-7 * (1.0 + k as f64).sin();
        }
        let th = [0.11, -0.07, 0.05, 0.2, -0.13];
        let mut m = [0.0; LOAD_CORRECTION_TERMS];
        s.monomials(&th, &mut m);
        let direct: f64 = (0..s.terms()).map(|k| s.coefficients[k] * m[k]).sum();
        let h = s.correction(&th);
        assert_near(h, direct, 1e-15, 1e-7, degree);
        // the gradient against central differences of the value
        let (v, g) = s.correction_and_gradient(&th);
        assert_eq!(v.to_bits(), h.to_bits());
        for k in 0..5 {
            let e = 1e-6;
            let (mut up, mut down) = (th, th);
            up[k] += e;
            down[k] -= e;
            let fd = (s.correction(&up) - s.correction(&down)) / (2.0 * e);
            assert_near(g[k], fd, 1e-7, 1e-6, format_args!("{degree} {k}"));
        }
    }
}
