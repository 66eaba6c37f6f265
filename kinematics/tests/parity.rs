#![allow(clippy::needless_range_loop)]
//! The inverse evaluates pivot shifts with the TFCH structure (ε ≡ 0 along
//! the hinge axis, lateral component odd, axial even) in θ² instead of by
//! Horner's scheme in θ: check it against the general scheme on the same
//! polynomials, and that whatever breaks the structure (a coefficient of the
//! wrong parity, ignored coefficients above the degree) still gives the
//! general scheme's results.

mod common;

use common::*;
use flexfit_kinematics::{HingeShift, Manipulator, Model};

/// The same polynomials with the degree raised past the parity window:
/// the general scheme (the zero coefficients above 6 add exact zeros).
fn general(m: &Manipulator) -> Manipulator {
    let mut g = *m;
    for a in &mut g.arms {
        for h in &mut a.hinges {
            h.degree = 8;
        }
    }
    g
}

fn poses() -> impl Iterator<Item = flexfit_kinematics::Pose> {
    let mut rng = Rng::new(0x5eed_1234_abcd_0001);
    (0..200).map(move |_| workspace_pose(core::array::from_fn(|_| rng.sym())))
}

/// Asserts that `m` and `g` give the same joint vectors, bit for bit, over the
/// first 50 poses.
#[track_caller]
fn assert_same_bits(m: &Manipulator, g: &Manipulator) {
    for p in poses().take(50) {
        let a = m.inverse_with_stats(Model::ImprovedDh, &p).unwrap();
        let b = g.inverse_with_stats(Model::ImprovedDh, &p).unwrap();
        for i in 0..6 {
            for k in 0..6 {
                assert_eq!(a.joints[i][k].to_bits(), b.joints[i][k].to_bits());
            }
        }
    }
}

#[test]
fn parity_hinges_agree_with_the_general_scheme() {
    let m = reference_tfch();
    let g = general(&m);
    let (mut dr, mut dq) = (0.0f64, 0.0f64);
    for p in poses() {
        let a = m.inverse_with_stats(Model::ImprovedDh, &p).unwrap();
        let b = g.inverse_with_stats(Model::ImprovedDh, &p).unwrap();
        for i in 0..6 {
            dr = dr.max((a.actuators[i] - b.actuators[i]).abs());
            for k in 1..6 {
                dq = dq.max((a.joints[i][k] - b.joints[i][k]).abs());
            }
        }
        // and the result is a solution: forward undoes it
        let q = m
            .forward(Model::ImprovedDh, &a.actuators)
            .unwrap()
            .to_array();
        for (x, y) in q.iter().zip(p.to_array()) {
            assert!((x - y).abs() <= 1e-12, "{x} {y}");
        }
    }
    // rounding differences only (the Newton tolerance is 7.4e-15 m)
    assert!(dr <= 1e-15, "set-points differ by {dr:e} m");
    assert!(dq <= 1e-14, "angles differ by {dq:e} rad");
}

#[test]
fn off_structure_hinges_take_the_general_scheme() {
    // Each case: a manipulator whose pair (arms 2, 3) breaks the structure at
    // hinge `k`, and the same polynomials with that hinge's degree raised to
    // 8 in both arms, which takes the general scheme by itself (the zeros
    // above the old degree add exact zeros): the results must be the same
    // bits.
    let base = reference_tfch();
    let raised = |m: &Manipulator, k: usize| {
        let mut g = *m;
        for i in [2, 3] {
            let h = &mut g.arms[i].hinges[k];
            if h.degree > 0 {
                h.degree = 8;
            }
        }
        g
    };
    let mut cases = Vec::new();
    // a coefficient of the wrong parity, in one arm of the pair
    let mut m = base;
    m.arms[3].hinges[0].coefficients[2][3] = 1e-9;
    cases.push((m, raised(&m, 0)));
    // an ignored coefficient above the degree (θ^6 of a degree-5 hinge)
    let mut m = base;
    m.arms[2].hinges[1].degree = 5;
    m.arms[2].hinges[1].coefficients[2][6] = 1e-3;
    let mut g = raised(&m, 1);
    g.arms[2].hinges[1].coefficients[2][6] = 0.0;
    cases.push((m, g));
    // degree 7, beyond the parity window (ε_y's θ^7 in one arm)
    let mut m = base;
    for i in [2, 3] {
        m.arms[i].hinges[3].degree = 7;
    }
    m.arms[2].hinges[3].coefficients[0][7] = 2e-5;
    cases.push((m, raised(&m, 3)));
    // an ideal hinge next to a shifting one, with ignored coefficients above
    // degree 0
    let mut m = base;
    m.arms[3].hinges[2] = HingeShift::IDEAL;
    m.arms[3].hinges[2].coefficients[1][3] = 0.5;
    let mut g = raised(&m, 2);
    g.arms[3].hinges[2] = HingeShift::IDEAL;
    cases.push((m, g));
    for (m, g) in cases {
        assert_same_bits(&m, &g);
    }
}

#[test]
fn an_ideal_hinge_with_ignored_coefficients_is_ideal() {
    let mut clean = reference_tfch();
    clean.arms[4].hinges[3] = HingeShift::IDEAL;
    let mut dirty = clean;
    dirty.arms[4].hinges[3].coefficients[0][5] = 1.0;
    dirty.arms[4].hinges[3].coefficients[2][2] = -1.0;
    assert_same_bits(&clean, &dirty);
}
