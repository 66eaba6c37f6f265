//! Parasitic-rotation fits: the rotation of a hinge's moving clamp about the two axes
//! other than its own, as constrained polynomials in θ (the pivot shift's machinery,
//! [`crate::hinge::polynomial`]).
//!
//! The sweep holds the rotation-vector component ψ_k of the moving clamp's rotation
//! R = exp([ψ]) about the hinge axis k at θ and records the other two components. The
//! kinematics writes the joint as `Trans(ε(θ)) · Rot_k(θ) · Rot_a(φ_a(θ)) ·
//! Rot_b(φ_b(θ))`, (a, b) the other two axes in increasing order
//! ([`flexfit_kinematics::ParasiticRotation`]), so φ_a, φ_b are the Cardan angles of
//! Rot_k(θ)ᵀ · R = Rot_k(δ) · Rot_a(φ_a) · Rot_b(φ_b). The remainder δ about the hinge
//! axis is exactly a shift of the joint angle (Rot_k(θ) · Rot_k(δ) = Rot_k(θ + δ)), which
//! the chain absorbs: it only evaluates ε and φ at θ + δ instead of θ, an error of
//! |dε/dθ| δ, and δ is a few nrad ([`ParasiticFit::axis_remainder`]).

use crate::hinge::polynomial::{FitError, FitOptions, Objective, Parity, PolyFit, fit_auto};
use crate::hinge::sweep::Sweep;
use flexfit_reference::rotation;
use nalgebra::{Rotation3, Vector3};
use serde::{Deserialize, Serialize};

/// Lever arm that turns a rotation into a displacement for the fits' tolerance, m: a
/// rotation error δφ moves a point this far from the pivot by δφ · lever, about an arm's
/// length (74 mm for the reference mount) rounded up. The parasitic rotation is fitted
/// to `max_error / PARASITIC_LEVER` rad, and a hinge whose parasitic rotation stays
/// below that over the whole sweep gets none.
pub const PARASITIC_LEVER: f64 = 0.1;

/// The parasitic rotation of one hinge, SI units.
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
pub struct ParasiticFit {
    /// The arm axes of φ_a and φ_b: "y", "z" for an x-hinge, "x", "z" for a y-hinge.
    pub axes: [String; 2],
    /// φ_a(θ), φ_b(θ), rad: the Cardan angles of Rot_k(θ)ᵀ R (see the module docs).
    pub components: [PolyFit; 2],
    /// Largest fit error over the two components, rad.
    pub max_error: f64,
    /// Largest |φ_a|, |φ_b| over the sweep, rad.
    pub max_rotation: f64,
    /// Largest |δ| over the sweep, rad: the Cardan decomposition's remainder about the
    /// hinge axis, which the joint angle absorbs.
    pub axis_remainder: f64,
}

/// (φ_a, φ_b, δ) of every sample of `sweep` (rad), see the module docs.
pub fn cardan_angles(sweep: &Sweep) -> Vec<[f64; 3]> {
    let k = if sweep.axis == "x" { 0 } else { 1 };
    let others: Vec<usize> = (0..3).filter(|&i| i != k).collect();
    sweep
        .samples
        .iter()
        .map(|s| {
            let mut psi = Vector3::zeros();
            psi[k] = s.theta;
            psi[others[0]] = s.parasitic[0];
            psi[others[1]] = s.parasitic[1];
            let r = rotation::exp(&psi).to_rotation_matrix();
            let axis = if k == 0 {
                Vector3::x_axis()
            } else {
                Vector3::y_axis()
            };
            let m = (Rotation3::from_axis_angle(&axis, -s.theta) * r).into_inner();
            if k == 0 {
                // Rx(δ) Ry(a) Rz(b): row 0 is (ca cb, −ca sb, sa), and
                // (m12, m22) = ca (−sin δ, cos δ)
                [
                    m[(0, 2)].clamp(-1.0, 1.0).asin(),
                    (-m[(0, 1)]).atan2(m[(0, 0)]),
                    (-m[(1, 2)]).atan2(m[(2, 2)]),
                ]
            } else {
                // Ry(δ) Rx(a) Rz(b): row 1 is (ca sb, ca cb, −sa), and
                // (m02, m22) = ca (sin δ, cos δ)
                [
                    (-m[(1, 2)]).clamp(-1.0, 1.0).asin(),
                    m[(1, 0)].atan2(m[(1, 1)]),
                    m[(0, 2)].atan2(m[(2, 2)]),
                ]
            }
        })
        .collect()
}

/// The parity the samples `values` at the angles `theta` show: even or odd when their
/// mirror images across θ = 0 agree to `tolerance`, else none. Only a grid that is
/// exactly antisymmetric (the sweep's) is judged; any other gets [`Parity::Any`].
pub fn data_parity(theta: &[f64], values: &[f64], tolerance: f64) -> Parity {
    let n = theta.len();
    if (0..n).any(|i| theta[i] != -theta[n - 1 - i]) {
        return Parity::Any;
    }
    let defect = |sign: f64| {
        (0..n).fold(0.0f64, |a, i| {
            a.max((values[i] - sign * values[n - 1 - i]).abs())
        })
    };
    if defect(1.0) <= tolerance {
        Parity::Even
    } else if defect(-1.0) <= tolerance {
        Parity::Odd
    } else {
        Parity::Any
    }
}

/// Fits the parasitic rotation of `sweep` to `tolerance` rad (with the degree cap
/// `max_degree`), or `None` when it stays within `tolerance` over the whole sweep (a
/// symmetric hinge's is zero). `parity_from_data` imposes the parity the samples show
/// ([`data_parity`], to a hundredth of the tolerance); without it none is imposed.
/// `Err` carries the component (0: φ_a, 1: φ_b) whose fit failed.
pub fn fit_parasitic(
    sweep: &Sweep,
    objective: Objective,
    parity_from_data: bool,
    tolerance: f64,
    max_degree: usize,
) -> Result<Option<ParasiticFit>, (usize, FitError)> {
    let largest = sweep
        .samples
        .iter()
        .flat_map(|s| s.parasitic)
        .fold(0.0f64, |a, v| a.max(v.abs()));
    if largest <= tolerance {
        return Ok(None);
    }
    let theta: Vec<f64> = sweep.samples.iter().map(|s| s.theta).collect();
    let angles = cardan_angles(sweep);
    let mut components = Vec::with_capacity(2);
    for j in 0..2 {
        let values: Vec<f64> = angles.iter().map(|a| a[j]).collect();
        let parity = if parity_from_data {
            data_parity(&theta, &values, 0.01 * tolerance)
        } else {
            Parity::Any
        };
        let opts = FitOptions {
            objective,
            parity,
            max_error: tolerance,
            max_degree,
            zero_at_origin: true,
        };
        components.push(fit_auto(&theta, &values, &opts).map_err(|e| (j, e))?);
    }
    let components: [PolyFit; 2] = components.try_into().expect("two components");
    let axes = if sweep.axis == "x" {
        ["y", "z"]
    } else {
        ["x", "z"]
    };
    Ok(Some(ParasiticFit {
        axes: axes.map(String::from),
        max_error: components.iter().fold(0.0f64, |a, c| a.max(c.max_error)),
        components,
        max_rotation: angles
            .iter()
            .fold(0.0f64, |a, v| a.max(v[0].abs()).max(v[1].abs())),
        axis_remainder: angles.iter().fold(0.0f64, |a, v| a.max(v[2].abs())),
    }))
}
