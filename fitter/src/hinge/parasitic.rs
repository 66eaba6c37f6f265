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

#[cfg(test)]
mod tests {
    use super::*;
    use flexfit_reference::hinge::HingeSample;

    fn sweep(axis: &str, parasitic: impl Fn(f64) -> [f64; 2]) -> Sweep {
        let thetas = crate::hinge::sweep::angles(0.26, 41);
        Sweep {
            name: "cs".into(),
            axis: axis.into(),
            leaf_length: 0.0134,
            samples: thetas
                .iter()
                .map(|&theta| HingeSample {
                    theta,
                    eps: [0.0; 3],
                    parasitic: parasitic(theta),
                    moment: 0.0,
                    stress: 0.0,
                })
                .collect(),
            discretisation_error: 0.0,
            segments: vec![],
        }
    }

    /// Rot_k(θ) Rot_k(δ) Rot_a(φ_a) Rot_b(φ_b), composed here with nalgebra's axis-angle
    /// rotations, is the sweep's exp(ψ) to round-off.
    #[test]
    fn the_cardan_angles_rebuild_the_swept_rotation() {
        for axis in ["x", "y"] {
            let s = sweep(axis, |t| [2e-4 * t, -4.8e-3 * t * t - 0.07 * t.powi(4)]);
            let (k, others) = if axis == "x" {
                (0, [1, 2])
            } else {
                (1, [0, 2])
            };
            let unit = |i: usize| Vector3::ith_axis(i);
            for (sample, [a, b, d]) in s.samples.iter().zip(cardan_angles(&s)) {
                let mut psi = Vector3::zeros();
                psi[k] = sample.theta;
                psi[others[0]] = sample.parasitic[0];
                psi[others[1]] = sample.parasitic[1];
                let truth = Rotation3::new(psi);
                let rebuilt = Rotation3::from_axis_angle(&unit(k), sample.theta + d)
                    * Rotation3::from_axis_angle(&unit(others[0]), a)
                    * Rotation3::from_axis_angle(&unit(others[1]), b);
                let off = (truth.matrix() - rebuilt.matrix()).amax();
                assert!(off < 1e-15, "{axis} θ = {}: {off:e}", sample.theta);
                // the remainder about the hinge axis is second order in the rotation
                assert!(d.abs() < 1e-7, "{d:e}");
            }
        }
    }

    #[test]
    fn a_symmetric_hinge_gets_none_and_a_skewed_one_is_fitted_with_its_parity() {
        let none = sweep("x", |_| [3e-13, -2e-12]);
        assert_eq!(
            fit_parasitic(&none, Objective::L2, true, 1e-8, 12).unwrap(),
            None
        );
        let s = sweep("x", |t| [0.0, -4.8e-3 * t * t - 0.07 * t.powi(4)]);
        let f = fit_parasitic(&s, Objective::L2, true, 1e-8, 12)
            .unwrap()
            .expect("fitted");
        assert_eq!(f.axes, ["y", "z"].map(String::from));
        // φ_y of Rx(θ)ᵀ exp(θ x + φ_z z) is odd (≈ θ φ_z / 2, from the first commutator
        // term of the BCH series), φ_z even
        assert_eq!(f.components[0].parity, Parity::Odd);
        assert_eq!(f.components[1].parity, Parity::Even);
        assert!(f.max_error <= 1e-8);
        let angles = cardan_angles(&s);
        for (sample, a) in s.samples.iter().zip(&angles) {
            for (c, v) in f.components.iter().zip(a) {
                let e = (c.eval(sample.theta) - v).abs();
                assert!(e <= 1e-8, "{e:e}");
            }
        }
        // at the end of the range φ_y is θ φ_z / 2 to a few per cent
        let (t, a) = (s.samples[40].theta, angles[40]);
        let phi_z = -4.8e-3 * t * t - 0.07 * t.powi(4);
        assert!((a[0] - 0.5 * t * phi_z).abs() < 0.05 * (0.5 * t * phi_z).abs());
    }

    #[test]
    fn parity_needs_a_mirrored_grid() {
        assert_eq!(
            data_parity(&[-1.0, 0.0, 1.0], &[2.0, 0.0, 2.0], 1e-12),
            Parity::Even
        );
        assert_eq!(
            data_parity(&[-1.0, 0.0, 1.0], &[-2.0, 0.0, 2.0], 1e-12),
            Parity::Odd
        );
        assert_eq!(
            data_parity(&[-1.0, 0.0, 1.0], &[1.0, 0.0, 2.0], 1e-12),
            Parity::Any
        );
        assert_eq!(
            data_parity(&[-1.0, 0.0, 0.9], &[2.0, 0.0, 2.0], 1e-12),
            Parity::Any
        );
    }
}
