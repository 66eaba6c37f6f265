//! The six modes of the rigid mirror on massless arms: K φ = ω² M φ with the mirror's
//! mass matrix about its centre, and the arms' mass against the mirror's.

use flexfit_reference::geometry::MirrorSpec;
use flexfit_reference::rotation::hat;
use nalgebra::{Matrix3, Matrix6, SymmetricEigen, Vector3};
use serde::Serialize;

/// One mode of the mirror.
#[derive(Debug, Clone, Serialize)]
pub struct Mode {
    /// Eigenfrequency, Hz.
    pub frequency: f64,
    /// The mode shape at the mirror centre: (ux, uy, uz) in m and (rx, ry, rz) in rad
    /// times the mirror's radius of gyration ρ = √(tr J / 3m) (so that all six are
    /// lengths and compare), scaled so that the largest is 1.
    pub shape: [f64; 6],
    /// The component (ux … rz) that dominates the shape.
    pub dominant: &'static str,
}

/// Why the modes cannot be computed.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ModesError {
    /// The mass matrix is not positive definite (a mirror that validation accepts has one).
    #[error("the mirror's mass matrix is not positive definite")]
    Mass,
    /// The stiffness has a negative or zero eigenvalue: the mirror is not stable there.
    #[error("the stiffness is not positive definite (lowest eigenvalue {0:e}): no vibration modes")]
    Unstable(f64),
}

/// The 6 × 6 mass matrix of the mirror about its centre (the global origin), for the
/// translation of the centre (m) and the spatial rotation (rad): kg and kg m.
pub fn mass_matrix(mirror: &MirrorSpec) -> Matrix6<f64> {
    let m = mirror.mass;
    let c = Vector3::from(mirror.centre_of_mass);
    let j = Matrix3::from_fn(|i, k| mirror.inertia[i][k]);
    // the centre of mass moves by u − c × φ: T = ½ m |u − hat(c) φ|² + ½ φᵀ J φ
    let h = hat(&c);
    let mut out = Matrix6::zeros();
    out.fixed_view_mut::<3, 3>(0, 0)
        .copy_from(&(Matrix3::identity() * m));
    out.fixed_view_mut::<3, 3>(0, 3).copy_from(&(-h * m));
    out.fixed_view_mut::<3, 3>(3, 0).copy_from(&(h * m));
    out.fixed_view_mut::<3, 3>(3, 3).copy_from(&(j - h * h * m));
    out
}

/// The modes of mass matrix `mass` on stiffness `stiffness` (its symmetric part; the
/// neutral pose's tangent is symmetric to round-off), lowest frequency first.
/// `gyration` is the length that makes rotations comparable with translations in the
/// shapes, m.
pub fn modes(
    stiffness: &Matrix6<f64>,
    mass: &Matrix6<f64>,
    gyration: f64,
) -> Result<Vec<Mode>, ModesError> {
    let k = (stiffness + stiffness.transpose()) * 0.5;
    let l = mass.cholesky().ok_or(ModesError::Mass)?;
    let l_inv = l.l().try_inverse().ok_or(ModesError::Mass)?;
    // L⁻¹ K L⁻ᵀ y = ω² y, φ = L⁻ᵀ y
    let a = l_inv * k * l_inv.transpose();
    let a = (a + a.transpose()) * 0.5;
    let eigen = SymmetricEigen::new(a);
    let mut order: Vec<usize> = (0..6).collect();
    order.sort_by(|&x, &y| eigen.eigenvalues[x].total_cmp(&eigen.eigenvalues[y]));
    let lowest = eigen.eigenvalues[order[0]];
    if lowest.is_nan() || lowest <= 0.0 {
        return Err(ModesError::Unstable(lowest));
    }
    const NAMES: [&str; 6] = ["ux", "uy", "uz", "rx", "ry", "rz"];
    Ok(order
        .into_iter()
        .map(|i| {
            let phi = l_inv.transpose() * eigen.eigenvectors.column(i);
            let weighted = |k: usize| if k < 3 { phi[k] } else { phi[k] * gyration };
            let big = (0..6)
                .max_by(|&a, &b| weighted(a).abs().total_cmp(&weighted(b).abs()))
                .unwrap_or(0);
            let s = 1.0 / weighted(big);
            Mode {
                frequency: eigen.eigenvalues[i].sqrt() / (2.0 * std::f64::consts::PI),
                shape: std::array::from_fn(|k| weighted(k) * s),
                dominant: NAMES[big],
            }
        })
        .collect())
}

/// The radius of gyration of the mirror about its centre of mass, √(tr J / 3m), m.
pub fn gyration(mirror: &MirrorSpec) -> f64 {
    let trace = mirror.inertia[0][0] + mirror.inertia[1][1] + mirror.inertia[2][2];
    (trace / (3.0 * mirror.mass)).sqrt()
}
