//! The `[mirror]` table's checks: a mass and an inertia a rigid body can have.

use nalgebra::{Matrix3, SymmetricEigen};

use super::keypath::Seg;
use super::spec::MirrorSpec;
use super::validate::{Issue, coordinate3, issue, keys, positive, sub};

/// Relative asymmetry an inertia tensor may have (its entries written to about 12 digits).
const SYMMETRY_TOLERANCE: f64 = 1e-9;

/// Mass positive, centre of mass a coordinate, inertia symmetric and positive definite
/// with principal moments obeying the triangle inequality (I₁ ≤ I₂ + I₃, true of every
/// rigid body).
pub(super) fn check_mirror(m: &MirrorSpec) -> Result<(), Issue> {
    let at = keys(&["mirror"]);
    positive(&sub(&at, "mass"), m.mass, "mirror mass (kg)")?;
    coordinate3(
        &sub(&at, "centre_of_mass"),
        &m.centre_of_mass,
        "centre of mass (m)",
    )?;
    let path = sub(&at, "inertia");
    let entry = |i: usize, j: usize| {
        let mut p = path.clone();
        p.push(Seg::Index(i));
        p.push(Seg::Index(j));
        p
    };
    for i in 0..3 {
        for j in 0..3 {
            let v = m.inertia[i][j];
            if !v.is_finite() {
                return Err(issue(
                    &entry(i, j),
                    format!("inertia entries must be finite (kg m^2), got {v:?}"),
                ));
            }
        }
    }
    let scale = (0..3).map(|i| m.inertia[i][i].abs()).fold(0.0, f64::max);
    for i in 0..3 {
        for j in 0..i {
            let (a, b) = (m.inertia[i][j], m.inertia[j][i]);
            if (a - b).abs() > SYMMETRY_TOLERANCE * scale.max(a.abs()).max(b.abs()) {
                return Err(issue(
                    &entry(i, j),
                    format!(
                        "the inertia tensor must be symmetric: inertia[{i}][{j}] = {a:?} but inertia[{j}][{i}] = {b:?} (kg m^2)"
                    ),
                ));
            }
        }
    }
    let tensor = Matrix3::from_fn(|i, j| m.inertia[i][j]);
    let principal = SymmetricEigen::new(tensor).eigenvalues;
    let mut p = [principal[0], principal[1], principal[2]];
    p.sort_by(f64::total_cmp);
    if p[0].is_nan() || p[0] <= 0.0 {
        return Err(issue(
            &path,
            format!(
                "the inertia tensor must be positive definite (kg m^2), its principal moments are {p:?}"
            ),
        ));
    }
    if p[2] > (p[0] + p[1]) * (1.0 + SYMMETRY_TOLERANCE) {
        return Err(issue(
            &path,
            format!(
                "the principal moments {p:?} (kg m^2) violate the triangle inequality (the largest exceeds the sum of the others), which no rigid body does"
            ),
        ));
    }
    Ok(())
}
