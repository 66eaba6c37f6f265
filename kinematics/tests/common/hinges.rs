//! The test hinges of the reference design, one copy for every kind of test:
//! `common` (integration tests, the bench and the example) re-exports them, and
//! the crate's own unit tests include this file with `#[path]`, which is why it
//! names `HingeShift` and `MAX_TERMS` through `super` (the including module
//! imports them from wherever it sees them) and needs nothing but `core`.
#![allow(dead_code)]

use super::{HingeShift, MAX_TERMS};

/// Pivot shift of an x-hinge (in the arm axes before the joint): ε_y, ε_z as
/// in the paper's fit (converted to m) plus a cubic and a quadratic term of a
/// cross-spring pivot's size.
pub fn x_hinge() -> HingeShift<f64> {
    let mut c = [[0.0; MAX_TERMS]; 3];
    c[1][1] = 7.005e-6;
    c[1][2] = -2.028e-7;
    c[1][3] = 3e-5;
    c[2][1] = -3.25e-9;
    c[2][2] = -1.6e-3;
    HingeShift {
        coefficients: c,
        degree: 3,
        range: [-0.35, 0.35],
        ..HingeShift::IDEAL
    }
}

/// An x-hinge with the generated crate's degree-6 fit (m / rad^i): the TFCH
/// shape, ε_x ≡ 0, ε_y odd and ε_z even in θ, that the inverse evaluates in θ².
pub fn tfch_x() -> HingeShift<f64> {
    let mut c = [[0.0; MAX_TERMS]; 3];
    c[1][1] = -1.85844187098e-9;
    c[1][3] = -0.00079148800887;
    c[1][5] = 0.000103135624841;
    c[2][2] = 0.00158324402966;
    c[2][4] = -0.000342922629825;
    c[2][6] = 3.85422278442e-5;
    HingeShift {
        coefficients: c,
        degree: 6,
        range: [-0.35, 0.35],
        ..HingeShift::IDEAL
    }
}

/// The x-hinge `x` turned by Rz(+90°) about the arm axis: a y-hinge,
/// ε_arm = (−ε_x,y, ε_x,x, ε_x,z).
pub fn y_of(x: HingeShift<f64>) -> HingeShift<f64> {
    let [ex, ey, ez] = x.coefficients;
    HingeShift {
        coefficients: [ey.map(|c| -c), ex, ez],
        ..x
    }
}

/// [`x_hinge`] turned into a y-hinge ([`y_of`]).
pub fn y_hinge() -> HingeShift<f64> {
    y_of(x_hinge())
}

/// [`tfch_x`] turned into a y-hinge ([`y_of`]).
pub fn tfch_y() -> HingeShift<f64> {
    y_of(tfch_x())
}
