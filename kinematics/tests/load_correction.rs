//! The improved model with a load-dependent set-point correction: inverse adds Δr(θ) to
//! the chain's set-point, forward inverts that, both consistent to 1e-12 m.

#![allow(clippy::needless_range_loop)]
mod common;

use flexfit_kinematics::{LOAD_CORRECTION_TERMS, LoadCorrection, Manipulator, Model, Pose};

/// A correction of the size the fitter finds (µm over the workspace), with
/// coefficients that are not special in any way.
fn loaded() -> Manipulator {
    let mut m = common::reference();
    let mut s = LoadCorrection {
        degree: 4,
        inverse_scale: 1.0 / 0.2,
        ..LoadCorrection::NONE
    };
    for (k, c) in s.coefficients.iter_mut().enumerate() {
        *c = 3e-7 * (1.7 * k as f64 + 0.3).sin();
    }
    for a in &mut m.arms {
        a.load_correction = s;
    }
    m
}

fn poses() -> Vec<Pose> {
    let half = [2.5e-3, 2.5e-3, 0.5e-3, 45e-3, 45e-3, 10e-3];
    let mut state = 0x2545_f491_4f6c_dd1du64;
    (0..200)
        .map(|_| {
            Pose::from_array(core::array::from_fn(|k| {
                state ^= state << 13;
                state ^= state >> 7;
                state ^= state << 17;
                half[k] * (2.0 * (state >> 11) as f64 / (1u64 << 53) as f64 - 1.0)
            }))
        })
        .collect()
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
