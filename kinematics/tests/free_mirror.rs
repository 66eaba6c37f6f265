#![allow(clippy::needless_range_loop)]
//! The free mirror's pose shift: its monomials against an independent enumeration, exact
//! zeros where the shift must vanish, the held-pose inversion, and errors for bad
//! coefficients.

mod common;

use common::assert_near;
use flexfit_kinematics::{
    Error, FREE_MIRROR_MAX_DEGREE, FREE_MIRROR_TERMS, FreeMirror, Pose, free_mirror_terms,
};

/// Exponent vectors of the monomials of degree 1 … `degree` in six variables, depth
/// first over non-decreasing index sequences (the documented order), built from index
/// lists rather than by the crate's nested loops.
fn exponents(degree: usize) -> Vec<[i32; 6]> {
    fn walk(seq: &mut Vec<usize>, degree: usize, out: &mut Vec<[i32; 6]>) {
        let start = seq.last().copied().unwrap_or(0);
        for i in start..6 {
            seq.push(i);
            let mut e = [0; 6];
            for &k in seq.iter() {
                e[k] += 1;
            }
            out.push(e);
            if seq.len() < degree {
                walk(seq, degree, out);
            }
            seq.pop();
        }
    }
    let mut out = vec![];
    walk(&mut vec![], degree, &mut out);
    out
}

/// A shift of the reference design's size (its 209 coefficients sum to ~0.5 µm and
/// ~100 µrad at the scaled unit pose), every coefficient non-zero.
fn synthetic() -> FreeMirror {
    let mut f = FreeMirror {
        degree: 4,
        inverse_scale: [
            1.0 / 2.75e-3,
            1.0 / 2.75e-3,
            1.0 / 5.5e-4,
            20.0,
            20.0,
            1.0 / 1.1e-2,
        ],
        ..FreeMirror::NONE
    };
    for (k, c) in f.coefficients.iter_mut().enumerate() {
        let size = if k < 3 { 4e-9 } else { 8e-7 };
        for (n, v) in c.iter_mut().enumerate() {
            *v = size * ((1.3 * n as f64 + 0.7 * k as f64 + 0.1).sin());
        }
    }
    f
}

#[test]
fn term_counts_are_the_binomial_numbers() {
    // C(d + 6, 6) − 1
    assert_eq!(
        (0..=4).map(free_mirror_terms).collect::<Vec<_>>(),
        [0, 6, 27, 83, 209]
    );
    assert_eq!(free_mirror_terms(FREE_MIRROR_MAX_DEGREE), FREE_MIRROR_TERMS);
    for d in 1..=4 {
        assert_eq!(exponents(d).len(), free_mirror_terms(d));
    }
}

#[test]
fn monomials_are_the_products_of_the_scaled_coordinates_in_order() {
    let f = synthetic();
    let p = [1.1e-3, -2.0e-3, 3.0e-4, 0.031, -0.017, 0.004];
    let u: Vec<f64> = (0..6).map(|k| p[k] * f.inverse_scale[k]).collect();
    for degree in 1..=4 {
        let g = FreeMirror { degree, ..f };
        let mut m = [0.0; FREE_MIRROR_TERMS];
        assert_eq!(g.monomials(&p, &mut m), g.terms());
        for (n, e) in exponents(degree).iter().enumerate() {
            let expect: f64 = (0..6).map(|k| u[k].powi(e[k])).product();
            let case = format_args!("degree {degree}, monomial {n} {e:?}");
            assert_near(m[n], expect, 1e-15, 1e-300, case);
        }
    }
}

#[test]
fn the_shift_vanishes_at_the_neutral_pose_and_without_coefficients() {
    assert_eq!(synthetic().shift(&Pose::NEUTRAL), Ok([0.0; 6]));
    let p = Pose::new(1e-3, 2e-3, 0.0, 0.03, -0.03, 0.0);
    assert_eq!(FreeMirror::NONE.shift(&p), Ok([0.0; 6]));
    assert_eq!(FreeMirror::NONE.free_pose(&p), Ok(p));
    assert_eq!(FreeMirror::NONE.held_pose(&p), Ok(p));
}

#[test]
fn the_shift_is_the_coefficient_weighted_sum_of_the_monomials() {
    let f = synthetic();
    let p = [-2.2e-3, 1.4e-3, -1e-4, -0.04, 0.02, -0.008];
    let u: Vec<f64> = (0..6).map(|k| p[k] * f.inverse_scale[k]).collect();
    let d = f.shift(&Pose::from_array(p)).unwrap();
    for k in 0..6 {
        let expect: f64 = exponents(4)
            .iter()
            .zip(&f.coefficients[k])
            .map(|(e, c)| c * (0..6).map(|j| u[j].powi(e[j])).product::<f64>())
            .sum();
        let size = f.coefficients[k].iter().map(|c| c.abs()).sum::<f64>();
        assert!(
            (d[k] - expect).abs() < 1e-14 * size,
            "{k}: {} vs {expect}",
            d[k]
        );
    }
}

#[test]
fn held_pose_inverts_the_free_pose() {
    let f = synthetic();
    for p in [
        [2.5e-3, 2.5e-3, 5e-4, 0.045, 0.045, 0.01],
        [-2.5e-3, 1e-3, -5e-4, -0.045, 0.02, -0.01],
        [0.0, 0.0, 0.0, 0.03, 0.0, 0.0],
    ] {
        let target = Pose::from_array(p);
        let held = f.held_pose(&target).unwrap();
        let back = f.free_pose(&held).unwrap().to_array();
        for k in 0..6 {
            assert!((back[k] - p[k]).abs() < 1e-14, "{p:?} {k}: {}", back[k]);
        }
        // and the held pose really differs: by the shift, at least 1e-9
        let moved = (0..6).any(|k| (held.to_array()[k] - p[k]).abs() > 1e-9);
        assert!(moved, "{p:?}");
    }
}

#[test]
fn bad_coefficients_and_inputs_are_errors() {
    let mut f = synthetic();
    assert!(f.is_valid());
    f.coefficients[4][100] = f64::NAN;
    assert!(!f.is_valid());
    let p = Pose::new(1e-3, 0.0, 0.0, 0.01, 0.0, 0.0);
    assert_eq!(f.shift(&p), Err(Error::Overflow { arm: None }));
    assert!(f.held_pose(&p).is_err());
    let g = synthetic();
    assert!(
        g.shift(&Pose::new(f64::NAN, 0.0, 0.0, 0.0, 0.0, 0.0))
            .is_err()
    );
    assert!(
        g.free_pose(&Pose::new(0.0, f64::INFINITY, 0.0, 0.0, 0.0, 0.0))
            .is_err()
    );
    // far outside any fit the polynomial overflows: an error, not a number
    assert!(g.shift(&Pose::new(1e300, 0.0, 0.0, 0.0, 0.0, 0.0)).is_err());
}

#[test]
fn a_shift_that_is_no_contraction_is_an_error_naming_the_free_mirror() {
    // δa = 2a: the fixed point p = free − 2p exists (free / 3) but the iteration
    // p ← free − 2p moves away from it; it must stop with an error, not a number.
    let mut f = FreeMirror {
        degree: 1,
        ..FreeMirror::NONE
    };
    f.coefficients[3][3] = 2.0;
    let e = f
        .held_pose(&Pose::new(0.0, 0.0, 0.0, 0.01, 0.0, 0.0))
        .unwrap_err();
    assert!(
        matches!(e, Error::FreeMirrorNotConverged { iterations: 8, .. }),
        "{e:?}"
    );
    assert!(e.to_string().contains("free mirror"), "{e}");
}
