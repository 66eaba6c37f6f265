#![allow(clippy::needless_range_loop)]
//! `Prepared` (the per-arm constants worked out once) computes what `Manipulator`
//! computes, bit for bit, for every model, with general and parity hinges, ideal
//! hinges and a mounting rotation; and it notices constants that do not belong to its
//! parameters.

mod common;

use common::*;
use flexfit_kinematics::{
    HingeShift, LOAD_CORRECTION_TERMS, LoadCorrection, Manipulator, Model, Pose, Prepared,
};

/// The test hinges with only the coefficients with the parity of a symmetric hinge (lateral odd, axial
/// even), so that the parity path runs.
fn with_parity(m: &Manipulator) -> Manipulator {
    let mut out = *m;
    for arm in &mut out.arms {
        for (k, h) in arm.hinges.iter_mut().enumerate() {
            let lateral = if k & 1 == 0 { 1 } else { 0 };
            for i in 0..h.coefficients[0].len() {
                h.coefficients[1 - lateral][i] = 0.0;
                if i % 2 == 0 {
                    h.coefficients[lateral][i] = 0.0;
                } else {
                    h.coefficients[2][i] = 0.0;
                }
            }
        }
    }
    out
}

/// Arm 2 mounted turned by 2 mrad about its x axis, arm 5 with ideal hinges.
fn mixed(m: &Manipulator) -> Manipulator {
    let mut out = *m;
    let (s, c) = 2e-3f64.sin_cos();
    let f = out.arms[1].base_frame;
    // columns y, z turned about x
    for k in 0..3 {
        out.arms[1].base_frame[1][k] = c * f[1][k] + s * f[2][k];
        out.arms[1].base_frame[2][k] = -s * f[1][k] + c * f[2][k];
    }
    out.arms[4].hinges = [HingeShift::IDEAL; 4];
    out
}

/// Every arm's hinges scaled by its own factor, and a degree-4 load correction
/// of realistic size (≤ 0.3 µm) with its own coefficients and scale on every arm.
fn distinct(m: &Manipulator) -> Manipulator {
    let mut out = *m;
    for (i, arm) in out.arms.iter_mut().enumerate() {
        let f = 1.0 + 0.07 * i as f64;
        for c in arm
            .hinges
            .iter_mut()
            .flat_map(|h| h.coefficients.iter_mut().flatten())
        {
            *c *= f;
        }
        let mut ls = LoadCorrection {
            degree: 4,
            inverse_scale: 4.0 + 0.5 * i as f64,
            ..LoadCorrection::NONE
        };
        for (k, c) in ls
            .coefficients
            .iter_mut()
            .enumerate()
            .take(LOAD_CORRECTION_TERMS)
        {
            *c = 3e-8 * (1.3 * k as f64 + i as f64).sin();
        }
        arm.load_correction = ls;
    }
    out
}

/// Arm 1's correction of degree 3 and arm 4's of degree 2 (their pairs take the
/// arm-by-arm path, the lower degree once in each lane), and arm 6's none.
fn mixed_load(m: &Manipulator) -> Manipulator {
    let mut out = *m;
    out.arms[0].load_correction.degree = 3;
    out.arms[3].load_correction.degree = 2;
    out.arms[5].load_correction = LoadCorrection::NONE;
    out
}

/// Every zero pivot-shift coefficient written as −0 (which the structure test counts as
/// zero).
fn negative_zeros(m: &Manipulator) -> Manipulator {
    let mut out = *m;
    for arm in &mut out.arms {
        for c in arm
            .hinges
            .iter_mut()
            .flat_map(|h| h.coefficients.iter_mut().flatten())
        {
            if *c == 0.0 {
                *c = -0.0;
            }
        }
    }
    out
}

#[test]
fn prepared_inverse_is_the_manipulators_bit_for_bit() {
    let base = reference();
    let mut rng = Rng::new(11);
    let poses: Vec<Pose> = (0..100)
        .map(|_| workspace_pose(core::array::from_fn(|_| rng.sym())))
        .chain([
            Pose::NEUTRAL,
            Pose::new(1.0, 0.0, 0.0, 0.0, 0.0, 0.0),
            Pose::new(f64::NAN, 0.0, 0.0, 0.0, 0.0, 0.0),
            Pose::new(0.0, 0.0, 0.0, 0.0, f64::INFINITY, 0.0),
            Pose::new(0.0, 0.0, 0.0, 0.0, 0.0, 1e300),
        ])
        .collect();
    for m in [
        base,
        with_parity(&base),
        mixed(&base),
        mixed(&with_parity(&base)),
        distinct(&base),
        distinct(&with_parity(&base)),
        mixed_load(&distinct(&with_parity(&base))),
        mixed(&distinct(&with_parity(&base))),
        negative_zeros(&distinct(&with_parity(&base))),
    ] {
        let p = Prepared::new(&m);
        assert!(p.is_consistent());
        for pose in &poses {
            for model in [Model::FirstOrder, Model::BasicDh, Model::ImprovedDh] {
                let a = m.inverse_with_stats(model, pose);
                let b = p.inverse_with_stats(model, pose);
                match (a, b) {
                    (Ok(a), Ok(b)) => {
                        assert_eq!(
                            a.actuators.map(f64::to_bits),
                            b.actuators.map(f64::to_bits),
                            "{model:?} {pose:?}"
                        );
                        assert_eq!(a.iterations, b.iterations);
                    }
                    (a, b) => assert_eq!(a.err(), b.err(), "{model:?} {pose:?}"),
                }
                // `inverse` (set-points only) is its own instantiation of the solver
                match (p.inverse(model, pose), m.inverse(model, pose)) {
                    (Ok(a), Ok(b)) => assert_eq!(a.map(f64::to_bits), b.map(f64::to_bits)),
                    (a, b) => assert_eq!(a.err(), b.err(), "{model:?} {pose:?}"),
                }
            }
        }
    }
}

#[test]
fn prepared_f32_inverse_is_the_manipulators_bit_for_bit() {
    let m = manipulator_f32(&distinct(&with_parity(&reference())));
    let p = Prepared::new(&m);
    assert!(p.is_consistent());
    let mut rng = Rng::new(5);
    let mut solved = 0;
    for _ in 0..50 {
        let q = workspace_pose(core::array::from_fn(|_| rng.sym())).to_array();
        let pose = Pose::<f32>::from_array(q.map(|v| v as f32));
        for model in [Model::BasicDh, Model::ImprovedDh] {
            match (p.inverse(model, &pose), m.inverse(model, &pose)) {
                (Ok(a), Ok(b)) => {
                    assert_eq!(a.map(f32::to_bits), b.map(f32::to_bits));
                    solved += 1;
                }
                (a, b) => assert_eq!(a.err(), b.err(), "{model:?} {pose:?}"),
            }
        }
    }
    assert_eq!(solved, 100, "every workspace pose is solved in f32");
}

#[test]
fn constants_of_other_parameters_are_not_consistent() {
    let m = reference();
    let mut p = Prepared::new(&m);
    p.manipulator.arms[3].lengths[2] += 1e-6;
    assert!(!p.is_consistent());
    let mut p = Prepared::new(&with_parity(&m));
    p.manipulator.arms[0].hinges[0].coefficients[2][1] = 1e-9;
    assert!(!p.is_consistent(), "a hinge that lost its parity");
}
