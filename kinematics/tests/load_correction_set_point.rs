#![allow(clippy::needless_range_loop)]
//! The load correction with the set-point as a variable, Δr(θ1 … θ5, r) (arms with the
//! actuator inside the strut): its monomials and value against polynomials written out
//! here, and the kinematics using it consistently (inverse adds it at the chain's r,
//! forward inverts that) on the specialised and the general path.

mod common;

use common::*;
use flexfit_kinematics::{
    LOAD_CORRECTION_MAX_DEGREE_SET_POINT, LOAD_CORRECTION_SET_POINT, LOAD_CORRECTION_TERMS,
    LoadCorrection, Manipulator, Model, load_correction_terms,
};

/// The monomials of degree 1 … 3 in six variables as exponent lists, in the documented
/// order: depth first over i ≤ j ≤ k.
fn documented_order() -> Vec<Vec<usize>> {
    let mut out = vec![];
    for i in 0..6 {
        out.push(vec![i]);
        for j in i..6 {
            out.push(vec![i, j]);
            for k in j..6 {
                out.push(vec![i, j, k]);
            }
        }
    }
    out
}

fn index_of(order: &[Vec<usize>], vars: &[usize]) -> usize {
    order
        .iter()
        .position(|m| m == vars)
        .unwrap_or_else(|| panic!("no monomial {vars:?}"))
}

const S: f64 = 0.02;

fn shape() -> LoadCorrection {
    LoadCorrection {
        degree: LOAD_CORRECTION_SET_POINT + 3,
        inverse_scale: 1.0 / S,
        ..LoadCorrection::NONE
    }
}

#[test]
fn the_counts_and_the_flag() {
    assert_eq!(LOAD_CORRECTION_MAX_DEGREE_SET_POINT, 3);
    assert_eq!(load_correction_terms(LOAD_CORRECTION_SET_POINT + 1), 6);
    assert_eq!(load_correction_terms(LOAD_CORRECTION_SET_POINT + 2), 27);
    assert_eq!(load_correction_terms(LOAD_CORRECTION_SET_POINT + 3), 83);
    // the angles alone: as before
    assert_eq!(load_correction_terms(4), LOAD_CORRECTION_TERMS);
    assert_eq!(shape().terms(), documented_order().len());
    assert!(shape().has_set_point());
    assert!(!LoadCorrection::<f64>::NONE.has_set_point());
}

#[test]
fn the_monomials_are_the_documented_products() {
    // x = (θ, r) / s = (2, 3, 5, 7, 11, 13): every monomial an exact integer
    let x = [2.0, 3.0, 5.0, 7.0, 11.0, 13.0];
    let angles: [f64; 5] = core::array::from_fn(|i| x[i] * S);
    let r = x[5] * S;
    let order = documented_order();
    let mut m = [f64::NAN; LOAD_CORRECTION_TERMS];
    shape().monomials_at(&angles, r, &mut m);
    for (n, vars) in order.iter().enumerate() {
        let want: f64 = vars.iter().map(|&v| x[v]).product();
        // θ·(1/s) is not exactly x in binary: compare to a relative 1e-14
        assert!(
            (m[n] - want).abs() <= 1e-14 * want,
            "monomial {n} {vars:?}: {} vs {want}",
            m[n]
        );
    }
    // the slots beyond the 83 in use are left alone
    assert!(m[order.len()..].iter().all(|v| v.is_nan()));
    // a lower degree is the prefix of the same order with the higher terms left out
    let mut low = [f64::NAN; LOAD_CORRECTION_TERMS];
    LoadCorrection {
        degree: LOAD_CORRECTION_SET_POINT + 2,
        ..shape()
    }
    .monomials_at(&angles, r, &mut low);
    let quadratic: Vec<&Vec<usize>> = order.iter().filter(|v| v.len() <= 2).collect();
    for (n, vars) in quadratic.iter().enumerate() {
        let want: f64 = vars.iter().map(|&v| x[v]).product();
        assert!((low[n] - want).abs() <= 1e-14 * want, "degree 2, {vars:?}");
    }
}

/// Δr (m), ∂Δr/∂θ (m/rad) and ∂Δr/∂r at (θ \[rad\], r \[m\]).
type Explicit = fn(&[f64; 5], f64) -> (f64, [f64; 5], f64);

/// A correction with eight terms, and the same polynomial written out.
fn sparse() -> (LoadCorrection, Explicit) {
    let order = documented_order();
    let mut c = shape();
    let terms: [(&[usize], f64); 8] = [
        (&[0], 2e-7),
        (&[5], -3e-7),
        (&[0, 5], 4e-7),
        (&[5, 5], 5e-7),
        (&[1, 2, 5], 6e-7),
        (&[5, 5, 5], -7e-7),
        (&[3, 3, 4], 8e-7),
        (&[2], 9e-7),
    ];
    for (vars, v) in terms {
        c.coefficients[index_of(&order, vars)] = v;
    }
    // Δr = 2e-7 u0 − 3e-7 ρ + 4e-7 u0 ρ + 5e-7 ρ² + 6e-7 u1 u2 ρ − 7e-7 ρ³
    //      + 8e-7 u3² u4 + 9e-7 u2,   u = θ/s, ρ = r/s
    let explicit = |th: &[f64; 5], r: f64| {
        let u: [f64; 5] = core::array::from_fn(|i| th[i] / S);
        let p = r / S;
        let v = 2e-7 * u[0] - 3e-7 * p + 4e-7 * u[0] * p + 5e-7 * p * p + 6e-7 * u[1] * u[2] * p
            - 7e-7 * p * p * p
            + 8e-7 * u[3] * u[3] * u[4]
            + 9e-7 * u[2];
        let du = [
            2e-7 + 4e-7 * p,
            6e-7 * u[2] * p,
            6e-7 * u[1] * p + 9e-7,
            16e-7 * u[3] * u[4],
            8e-7 * u[3] * u[3],
        ];
        let dp = -3e-7 + 4e-7 * u[0] + 10e-7 * p + 6e-7 * u[1] * u[2] - 21e-7 * p * p;
        (v, du.map(|d| d / S), dp / S)
    };
    (c, explicit)
}

#[test]
fn the_value_and_gradient_are_the_polynomial_written_out() {
    let (c, explicit) = sparse();
    let mut rng = Rng::new(31);
    for _ in 0..50 {
        let th: [f64; 5] = core::array::from_fn(|_| 0.03 * rng.sym());
        let r = 1.5e-3 * rng.sym();
        let (v, du, dp) = explicit(&th, r);
        let got = c.correction_at(&th, r);
        assert!((got - v).abs() <= 1e-20 + 1e-13 * v.abs(), "{got} vs {v}");
        let (gv, gth, gr) = c.correction_and_gradient_at(&th, r);
        assert_eq!(
            gv.to_bits(),
            got.to_bits(),
            "the same bits with the gradient"
        );
        for i in 0..5 {
            assert!(
                (gth[i] - du[i]).abs() <= 1e-18 + 1e-12 * du[i].abs(),
                "∂/∂θ{}: {} vs {}",
                i + 1,
                gth[i],
                du[i]
            );
        }
        assert!(
            (gr - dp).abs() <= 1e-18 + 1e-12 * dp.abs(),
            "∂/∂r {gr} vs {dp}"
        );
    }
    // no constant term: exactly zero at θ = 0, r = 0
    assert_eq!(c.correction_at(&[0.0; 5], 0.0), 0.0);
}

#[test]
fn the_forward_direction_inverts_the_inverse_direction() {
    let (c, explicit) = sparse();
    let mut rng = Rng::new(32);
    for _ in 0..50 {
        let th: [f64; 5] = core::array::from_fn(|_| 0.03 * rng.sym());
        let chain = 1.5e-3 * rng.sym();
        // the inverse: set-point = chain's r + Δr(θ, chain's r)
        let dr = explicit(&th, chain).0;
        let set = chain + dr;
        let got = c.set_point_correction(&th, set);
        assert!((got - dr).abs() < 1e-18, "{got:e} vs {dr:e}");
        let (g, grad) = c.set_point_correction_and_gradient(&th, set);
        assert_eq!(g.to_bits(), got.to_bits());
        // ∂Δr/∂θ at a fixed set-point, by implicit differentiation written out:
        // Δr = f(θ, set − Δr) ⇒ dΔr/dθ = f_θ / (1 + f_r)
        let (_, du, dp) = explicit(&th, chain);
        for i in 0..5 {
            let want = du[i] / (1.0 + dp);
            assert!(
                (grad[i] - want).abs() <= 1e-17 + 1e-9 * want.abs(),
                "θ{}: {} vs {want}",
                i + 1,
                grad[i]
            );
        }
    }
}

#[test]
fn a_correction_in_the_angles_alone_is_unchanged_bit_for_bit() {
    let m = with_load_correction(&reference());
    let c = m.arms[0].load_correction;
    let mut rng = Rng::new(33);
    for _ in 0..20 {
        let th: [f64; 5] = core::array::from_fn(|_| 0.2 * rng.sym());
        let r = 1e-3 * rng.sym();
        let v = c.correction(&th);
        assert_eq!(c.correction_at(&th, r).to_bits(), v.to_bits());
        assert_eq!(c.set_point_correction(&th, r).to_bits(), v.to_bits());
        let (a, ga) = c.correction_and_gradient(&th);
        let (b, gb) = c.set_point_correction_and_gradient(&th, r);
        assert_eq!(
            (a.to_bits(), ga.map(f64::to_bits)),
            (b.to_bits(), gb.map(f64::to_bits))
        );
        let (d, gd, dr) = c.correction_and_gradient_at(&th, r);
        assert_eq!(
            (d.to_bits(), gd.map(f64::to_bits)),
            (a.to_bits(), ga.map(f64::to_bits))
        );
        assert_eq!(dr, 0.0);
    }
}

/// A dense r-dependent correction of the size the fitter finds (0.1 … 1 µm over the
/// workspace, its angles scaled by `scale`, rad), with a strong dependence on r (its r
/// terms 10× the others).
fn with_set_point_correction(m: &Manipulator, scale: f64) -> Manipulator {
    let order = documented_order();
    let mut c = shape();
    c.inverse_scale = 1.0 / scale;
    for (k, vars) in order.iter().enumerate() {
        let size = if vars.contains(&5) { 3e-6 } else { 3e-7 };
        c.coefficients[k] = size * (1.7 * k as f64 + 0.3).sin();
    }
    let mut out = *m;
    for a in &mut out.arms {
        a.load_correction = c;
    }
    out
}

fn strip(m: &Manipulator) -> Manipulator {
    let mut out = *m;
    for a in &mut out.arms {
        a.load_correction = LoadCorrection::NONE;
    }
    out
}

/// Inverse adds Δr(θ, r_chain) to the chain's set-point exactly; forward inverts the
/// inverse to 1e-12 at the 64 workspace corners, on both paths.
#[test]
fn the_kinematics_uses_the_set_point_consistently() {
    let cases: [(&str, Manipulator, Vec<flexfit_kinematics::Pose>); 3] = [
        (
            "hexapod, actuator in the strut (general path)",
            with_set_point_correction(&hexapod(STRUT_XY), S),
            (0..64u32)
                .map(|c| {
                    hexapod_pose(core::array::from_fn(|k| {
                        if (c >> k) & 1 == 1 { 1.0 } else { -1.0 }
                    }))
                })
                .collect(),
        ),
        (
            "hexapod, hinge(y) first",
            with_set_point_correction(&hexapod(STRUT_YX), S),
            (0..64u32)
                .map(|c| {
                    hexapod_pose(core::array::from_fn(|k| {
                        if (c >> k) & 1 == 1 { 1.0 } else { -1.0 }
                    }))
                })
                .collect(),
        ),
        (
            "reference (specialised path)",
            with_set_point_correction(&reference(), 0.2),
            (0..64u32)
                .map(|c| {
                    workspace_pose(core::array::from_fn(|k| {
                        if (c >> k) & 1 == 1 { 1.0 } else { -1.0 }
                    }))
                })
                .collect(),
        ),
    ];
    for (name, m, poses) in cases {
        m.validate().unwrap();
        let plain = strip(&m);
        let mut largest_r_part: f64 = 0.0;
        for p in &poses {
            let a = plain.inverse_with_stats(Model::ImprovedDh, p).unwrap();
            let b = m.inverse_with_stats(Model::ImprovedDh, p).unwrap();
            for i in 0..6 {
                let th: [f64; 5] = core::array::from_fn(|k| a.joints[i][k + 1]);
                let r = a.actuators[i];
                let c = &m.arms[i].load_correction;
                assert_eq!(b.joints[i][1..], a.joints[i][1..], "{name}");
                assert_eq!(
                    b.actuators[i].to_bits(),
                    (r + c.correction_at(&th, r)).to_bits(),
                    "{name}: arm {}",
                    i + 1
                );
                largest_r_part =
                    largest_r_part.max((c.correction_at(&th, r) - c.correction_at(&th, 0.0)).abs());
            }
            let f = m
                .forward_with_stats(Model::ImprovedDh, &b.actuators)
                .unwrap();
            assert!(f.iterations <= 10, "{name}: {} iterations", f.iterations);
            let (pa, fa) = (p.to_array(), f.pose.to_array());
            for k in 0..6 {
                assert!((pa[k] - fa[k]).abs() < 1e-12, "{name}: {pa:?} vs {fa:?}");
            }
        }
        // the set-point's share is large enough to be seen
        assert!(largest_r_part > 1e-8, "{name}: {largest_r_part:e}");
    }
}

#[test]
fn validate_refuses_a_set_point_degree_above_three() {
    let mut m = with_set_point_correction(&hexapod(STRUT_XY), S);
    m.validate().unwrap();
    m.arms[3].load_correction.degree = LOAD_CORRECTION_SET_POINT + 4;
    assert!(m.validate().is_err());
    m.arms[3].load_correction.degree = LOAD_CORRECTION_SET_POINT;
    assert!(m.validate().is_err());
}
