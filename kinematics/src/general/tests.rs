//! The general path's chain with parasitic rotations against a rotation-matrix
//! chain product written out here, and its Jacobian against central
//! differences of the chain.

use super::{SequenceChain, eval, jacobian};
use crate::chain::Angles;
use crate::{ArmParams, ArmSequence, HingeShift, LoadCorrection, MAX_TERMS, ParasiticRotation};

type M3 = [[f64; 3]; 3];

fn mul(a: &M3, b: &M3) -> M3 {
    let mut c = [[0.0; 3]; 3];
    for i in 0..3 {
        for j in 0..3 {
            c[i][j] = a[i][0] * b[0][j] + a[i][1] * b[1][j] + a[i][2] * b[2][j];
        }
    }
    c
}

fn apply(a: &M3, v: [f64; 3]) -> [f64; 3] {
    core::array::from_fn(|i| a[i][0] * v[0] + a[i][1] * v[1] + a[i][2] * v[2])
}

/// Rotation about axis `k` (0: x, 1: y, 2: z) by `t`, as a row-major matrix.
fn rot(k: usize, t: f64) -> M3 {
    let (s, c) = (libm::sin(t), libm::cos(t));
    match k {
        0 => [[1.0, 0.0, 0.0], [0.0, c, -s], [0.0, s, c]],
        1 => [[c, 0.0, s], [0.0, 1.0, 0.0], [-s, 0.0, c]],
        _ => [[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]],
    }
}

/// Σ c_i t^i term by term (not Horner's scheme).
fn poly(c: &[f64], t: f64) -> f64 {
    c.iter()
        .enumerate()
        .map(|(i, v)| v * libm::pow(t, i as f64))
        .sum()
}

/// A cross-spring-like x-hinge: a pivot shift with all three components and
/// a parasitic rotation φ_y odd, φ_z even, of the sizes a sweep shows
/// (0.3 mrad about z at 15°).
fn x_hinge() -> HingeShift {
    let mut c = [[0.0; MAX_TERMS]; 3];
    c[0][3] = 6e-6;
    c[1][1] = 7.005e-6;
    c[1][3] = -8e-4;
    c[2][2] = 1.6e-3;
    c[2][4] = -3.4e-4;
    let mut p = [[0.0; MAX_TERMS]; 2];
    p[0][3] = -2.4e-3;
    p[0][5] = 1.1e-3;
    p[1][2] = -2.1e-3;
    p[1][4] = -6.5e-2;
    HingeShift {
        coefficients: c,
        degree: 5,
        range: [-0.35, 0.35],
        parasitic: ParasiticRotation {
            coefficients: p,
            degree: 5,
        },
    }
}

/// [`x_hinge`] with other numbers, about y.
fn y_hinge() -> HingeShift {
    let mut h = x_hinge();
    h.coefficients.swap(0, 1);
    h.coefficients[0][1] = -9e-6;
    h.parasitic.coefficients[0][3] = 3.1e-3;
    h.parasitic.coefficients[1][2] = 1.7e-3;
    h
}

fn arm() -> ArmParams {
    let id = [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]];
    ArmParams {
        base: [0.0, 0.0, -0.074],
        attach: [0.0; 3],
        frame: id,
        base_frame: id,
        lengths: [9.75e-3, 12.5e-3, 14.75e-3, 14.75e-3, 12.5e-3, 9.75e-3],
        hinges: [x_hinge(), y_hinge(), x_hinge(), y_hinge()],
        load_correction: LoadCorrection::NONE,
        sequence: ArmSequence::REFERENCE,
    }
}

/// The reference sequence's chain in the arm's base frame, product by
/// product: Tz(r + l1) · X(θ1) · Tz(l2) · Y(θ2) · Tz(l3) · Rz(θ3) · Tz(l4) ·
/// X(θ4) · Tz(l5) · Y(θ5) · Tz(l6) with each hinge
/// Trans(ε(θ)) · Rot_k(θ) · Rot_a(φ_a(θ)) · Rot_b(φ_b(θ)).
fn chain_product(arm: &ArmParams, r: f64, th: &[f64; 5]) -> ([f64; 3], M3) {
    let mut o = [0.0; 3];
    let mut f: M3 = [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]];
    let advance = |o: &mut [f64; 3], f: &M3, d: [f64; 3]| {
        let w = apply(f, d);
        for k in 0..3 {
            o[k] += w[k];
        }
    };
    let l = &arm.lengths;
    advance(&mut o, &f, [0.0, 0.0, r + l[0]]);
    // (angle index, hinge slot or torsion, axis, the length after it)
    let joints = [
        (0, Some(0), 0, l[1]),
        (1, Some(1), 1, l[2]),
        (2, None, 2, l[3]),
        (3, Some(2), 0, l[4]),
        (4, Some(3), 1, l[5]),
    ];
    for (n, slot, axis, after) in joints {
        let t = th[n];
        if let Some(s) = slot {
            let h = &arm.hinges[s];
            let e = core::array::from_fn(|k| poly(&h.coefficients[k][..=h.degree], t));
            advance(&mut o, &f, e);
            f = mul(&f, &rot(axis, t));
            let (a, b) = if axis == 0 { (1, 2) } else { (0, 2) };
            let p = &h.parasitic;
            f = mul(&f, &rot(a, poly(&p.coefficients[0][..=p.degree], t)));
            f = mul(&f, &rot(b, poly(&p.coefficients[1][..=p.degree], t)));
        } else {
            f = mul(&f, &rot(axis, t));
        }
        advance(&mut o, &f, [0.0, 0.0, after]);
    }
    (o, f)
}

fn chain(arm: &ArmParams, r: f64, th: [f64; 5]) -> SequenceChain<f64> {
    eval(arm, true, arm.length(), r, &Angles::from_angles(th))
}

const ANGLES: [[f64; 5]; 4] = [
    [0.0; 5],
    [0.21, -0.17, 0.05, 0.3, -0.26],
    [-0.35, 0.35, -0.02, -0.12, 0.09],
    [0.004, 0.33, 0.11, -0.29, 0.18],
];

#[test]
fn joint_with_parasitic_rotation_is_the_rotation_matrix_product() {
    let arm = arm();
    for th in ANGLES {
        for r in [0.0, 1.3e-3, -0.9e-3] {
            let c = chain(&arm, r, th);
            let (o, f) = chain_product(&arm, r, &th);
            for k in 0..3 {
                assert!((c.chain.end[k] - o[k]).abs() <= 1e-15, "{th:?} end {k}");
                for i in 0..3 {
                    // column i of the chain's rotation is column i of f
                    let d = (c.chain.rot[i][k] - f[k][i]).abs();
                    assert!(d <= 1e-15, "{th:?} rot[{k}][{i}] off by {d:e}");
                }
            }
        }
    }
    // the parasitic rotation matters at this size: without it the end
    // frame is 0.1 mrad and more off at the second angle set
    let mut ideal = arm;
    for h in &mut ideal.hinges {
        h.parasitic = ParasiticRotation::NONE;
    }
    let (c, p) = (chain(&ideal, 0.0, ANGLES[1]), chain(&arm, 0.0, ANGLES[1]));
    let off = (0..3)
        .flat_map(|i| (0..3).map(move |k| (i, k)))
        .map(|(i, k)| (c.chain.rot[i][k] - p.chain.rot[i][k]).abs())
        .fold(0.0, f64::max);
    assert!(off > 1e-4, "{off:e}");
}

/// Column k of the chain's Jacobian, end velocity and angular velocity, by
/// central differences of the chain in θ_k (h = 1e-6 rad: the truncation
/// error is h² times the third derivative, ~1e-13 here).
fn central_difference(arm: &ArmParams, th: [f64; 5], k: usize) -> [f64; 6] {
    let h = 1e-6;
    let (mut a, mut b) = (th, th);
    a[k] += h;
    b[k] -= h;
    let (ca, cb) = (chain(arm, 0.0, a), chain(arm, 0.0, b));
    let c = chain(arm, 0.0, th);
    let v: [f64; 3] = core::array::from_fn(|i| (ca.chain.end[i] - cb.chain.end[i]) / (2.0 * h));
    // ω from dR/dθ Rᵀ, skew part
    let mut dr = [[0.0; 3]; 3];
    for i in 0..3 {
        for j in 0..3 {
            // row-major R[j][i] = rot[i][j]
            dr[j][i] = (ca.chain.rot[i][j] - cb.chain.rot[i][j]) / (2.0 * h);
        }
    }
    let r: M3 = core::array::from_fn(|j| core::array::from_fn(|i| c.chain.rot[i][j]));
    let rt: M3 = core::array::from_fn(|j| core::array::from_fn(|i| r[i][j]));
    let w = mul(&dr, &rt);
    [
        v[0],
        v[1],
        v[2],
        0.5 * (w[2][1] - w[1][2]),
        0.5 * (w[0][2] - w[2][0]),
        0.5 * (w[1][0] - w[0][1]),
    ]
}

#[test]
fn jacobian_carries_the_parasitic_rotation_rates() {
    let arm = arm();
    let len = arm.length();
    for th in ANGLES {
        let c = chain(&arm, 0.0, th);
        let j = jacobian(&c, 1.0 / len, None);
        for k in 0..5 {
            let fd = central_difference(&arm, th, k);
            for i in 0..3 {
                let d = (j[i][k + 1] * len - fd[i]).abs();
                assert!(d <= 1e-9 * len, "{th:?} θ{} row {i}: {d:e}", k + 1);
                let d = (j[i + 3][k + 1] - fd[i + 3]).abs();
                assert!(d <= 1e-9, "{th:?} θ{} row ω{i}: {d:e}", k + 1);
            }
        }
    }
}
