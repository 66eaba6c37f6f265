//! Independent reference solutions ("oracle") for the flexfit beam solver.
//!
//! Test files include this module with `mod oracle;`. It shares no code with
//! the solver and deliberately uses different numerical methods:
//!
//! * the rod equations are integrated as ODEs in arc length with an
//!   adaptive explicit Runge–Kutta method of order 8 (Dormand–Prince
//!   DOP853, implemented here from the published tableau) at tolerances of
//!   about 1e-14 on a non-dimensionalised state;
//! * the boundary-value problems are solved by shooting: in the plane from
//!   the free end on the tip angle (Brent's method; the classical shooting
//!   on θ'(0) from the root is kept as a cross-check), in 3-D from the root
//!   on the root moment (Newton with a finite-difference Jacobian inside a
//!   load continuation);
//! * the inextensible planar elastica is additionally solved in closed form
//!   with Legendre elliptic integrals (Carlson's symmetric forms), giving a
//!   second oracle that shares only the 1-D root finder with the first.
//!
//! # Conventions (all SI units, `f64`)
//!
//! * The rod of length `l` [m] is clamped at `s = 0` at the origin with its
//!   material frame equal to the global frame: local x (tangent) = global x,
//!   local y = global y, local z = global z.
//! * Stiffnesses: `ea` [N] axial, `gj` [N·m²] torsion about local x,
//!   `eiy`/`eiz` [N·m²] bending about local y/z. `ea = f64::INFINITY` gives
//!   the inextensible rod.
//! * Loads at the tip `s = l` are *dead*: a force `f` [N] and a moment `m`
//!   [N·m] with fixed global directions.
//! * The internal force n(s) and moment m(s) are those that the part beyond
//!   `s` exerts on the part before `s`; so n ≡ f, m(l) = m and
//!   m(s) = m + (r(l) − r(s)) × f.
//! * Material curvature κ = diag(GJ, EIy, EIz)⁻¹ Rᵀ m, R' = R·hat(κ), and
//!   r' = (1 + N/EA)·R·e1 with N = (Rᵀ n)·e1 (Kirchhoff rod: extensible,
//!   unshearable, linear elastic).
//!
//! The public functions panic (with a message saying why) on invalid input
//! or if a solve fails; an oracle that silently returned a wrong number
//! would be worse than one that stops the test.
#![allow(dead_code)]

mod closed_form;
mod dop853;
mod elliptic;
mod planar;
mod planar_elliptic;
mod rod3d;
mod roots;

// Each test binary uses a different part of the oracle.
use roots::*;
#[allow(unused_imports)]
pub use {closed_form::*, dop853::*, elliptic::*, planar::*, planar_elliptic::*, rod3d::*};

pub use std::f64::consts::{FRAC_PI_2, FRAC_PI_4, PI};

// ---------------------------------------------------------------------------
// Tolerances
// ---------------------------------------------------------------------------

/// Relative tolerance of the ODE integrations. All states are
/// non-dimensionalised (lengths by L, moments by EI/L), so the absolute
/// tolerance is this value times each component's natural scale (1 for
/// the 3-D rod; load-dependent for the planar elastica, see
/// `planar_shoot_from_tip`). DOP853 with local extrapolation delivers
/// global errors of the order of this value on the problems below
/// (checked in the self-tests).
pub const ODE_TOL: f64 = 1e-14;

// ---------------------------------------------------------------------------
// Small vector helpers (plain arrays; no dependency on the solver's types)
// ---------------------------------------------------------------------------

fn dot3(a: [f64; 3], b: [f64; 3]) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

fn cross3(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}

fn scale3(a: [f64; 3], k: f64) -> [f64; 3] {
    [a[0] * k, a[1] * k, a[2] * k]
}

fn add3(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [a[0] + b[0], a[1] + b[1], a[2] + b[2]]
}

fn sub3(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}

fn norm3(a: [f64; 3]) -> f64 {
    dot3(a, a).sqrt()
}

fn max_abs3(a: [f64; 3]) -> f64 {
    a[0].abs().max(a[1].abs()).max(a[2].abs())
}

/// Product of 3×3 matrices stored row-major (`a[row][col]`).
pub fn mat3_mul(a: &[[f64; 3]; 3], b: &[[f64; 3]; 3]) -> [[f64; 3]; 3] {
    let mut c = [[0.0; 3]; 3];
    for (i, row) in c.iter_mut().enumerate() {
        for (j, cij) in row.iter_mut().enumerate() {
            *cij = (0..3).map(|k| a[i][k] * b[k][j]).sum();
        }
    }
    c
}

/// Largest absolute element-wise difference of two 3×3 matrices.
pub fn mat3_max_abs_diff(a: &[[f64; 3]; 3], b: &[[f64; 3]; 3]) -> f64 {
    let mut d: f64 = 0.0;
    for i in 0..3 {
        for j in 0..3 {
            d = d.max((a[i][j] - b[i][j]).abs());
        }
    }
    d
}

/// Rotation matrix of a right-handed rotation by `angle` [rad] about
/// `axis` (need not be normalised; a zero axis gives the identity).
/// Rodrigues' formula.
pub fn rotation_about(axis: [f64; 3], angle: f64) -> [[f64; 3]; 3] {
    let n = norm3(axis);
    if n == 0.0 {
        return [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]];
    }
    let [x, y, z] = scale3(axis, 1.0 / n);
    let (s, c) = angle.sin_cos();
    // 1 − cos written as 2 sin²(θ/2) so small angles keep full precision.
    let v = 2.0 * (0.5 * angle).sin().powi(2);
    [
        [c + x * x * v, x * y * v - z * s, x * z * v + y * s],
        [y * x * v + z * s, c + y * y * v, y * z * v - x * s],
        [z * x * v - y * s, z * y * v + x * s, c + z * z * v],
    ]
}

/// Rotation vector (axis × angle, angle in [0, π]) of a rotation matrix.
/// Accurate away from angle = π, which is all the self-tests need.
pub fn rotation_vector(r: &[[f64; 3]; 3]) -> [f64; 3] {
    let w = [r[2][1] - r[1][2], r[0][2] - r[2][0], r[1][0] - r[0][1]];
    let s = 0.5 * norm3(w); // sin θ
    let c = 0.5 * (r[0][0] + r[1][1] + r[2][2] - 1.0); // cos θ
    let theta = s.atan2(c);
    if s < 1e-300 {
        return [0.0; 3];
    }
    scale3(w, 0.5 * theta / s)
}

/// Rotation matrix of the quaternion `[w, x, y, z]`, which need not be
/// normalised (the formula divides by |q|², so R is exactly orthogonal for
/// exact arithmetic whatever the norm drift of the integrated quaternion).
fn quat_to_matrix(q: &[f64]) -> [[f64; 3]; 3] {
    let (w, x, y, z) = (q[0], q[1], q[2], q[3]);
    let n2 = w * w + x * x + y * y + z * z;
    let s = 2.0 / n2;
    [
        [
            1.0 - s * (y * y + z * z),
            s * (x * y - w * z),
            s * (x * z + w * y),
        ],
        [
            s * (x * y + w * z),
            1.0 - s * (x * x + z * z),
            s * (y * z - w * x),
        ],
        [
            s * (x * z - w * y),
            s * (y * z + w * x),
            1.0 - s * (x * x + y * y),
        ],
    ]
}
