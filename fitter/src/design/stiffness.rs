//! The mirror's stiffness read as a designer reads it: the translational and rotational
//! 3 × 3 blocks' principal stiffnesses and directions (a 6 × 6 decomposition would mix
//! N/m with N m/rad).

use nalgebra::{Matrix3, Matrix6, SymmetricEigen};
use serde::Serialize;

/// The principal stiffnesses of one 3 × 3 block, softest first.
#[derive(Debug, Clone, Serialize)]
pub struct Principal {
    /// Eigenvalues of the block's symmetric part, ascending: N/m for the translational
    /// block, N m/rad for the rotational one.
    pub values: [f64; 3],
    /// Unit eigenvectors (global axes), one per value, in the same order.
    pub directions: [[f64; 3]; 3],
    /// Largest entry of the block's antisymmetric part relative to its largest entry
    /// (0 for a symmetric block; under load the tangent need not be symmetric).
    pub asymmetry: f64,
}

/// The stiffness at one pose.
#[derive(Debug, Clone, Serialize)]
pub struct PoseStiffness {
    /// The commanded pose (x, y, z, a, b, c), m and rad.
    pub pose: [f64; 6],
    /// The 6 × 6 stiffness at the mirror centre with the actuators held, rows: force (N)
    /// and moment (N m) per (ux, uy, uz, rx, ry, rz) (m, rad; spatial rotation
    /// increments), not symmetrised.
    pub matrix: [[f64; 6]; 6],
    /// The translational block's principal stiffnesses, N/m.
    pub translational: Principal,
    /// The rotational block's principal stiffnesses, N m/rad.
    pub rotational: Principal,
}

/// The principal stiffnesses of the 3 × 3 block of `k` starting at (`at`, `at`).
pub fn principal(k: &Matrix6<f64>, at: usize) -> Principal {
    let block: Matrix3<f64> = k.fixed_view::<3, 3>(at, at).into_owned();
    let sym = (block + block.transpose()) * 0.5;
    let anti = (block - block.transpose()) * 0.5;
    let eigen = SymmetricEigen::new(sym);
    let mut order = [0usize, 1, 2];
    order.sort_by(|&a, &b| eigen.eigenvalues[a].total_cmp(&eigen.eigenvalues[b]));
    let values = order.map(|i| eigen.eigenvalues[i]);
    let directions = order.map(|i| {
        let v = eigen.eigenvectors.column(i);
        // a sign convention, so that runs compare: the largest component positive
        let big = (0..3)
            .max_by(|&a, &b| v[a].abs().total_cmp(&v[b].abs()))
            .unwrap_or(0);
        let s = if v[big] < 0.0 { -1.0 } else { 1.0 };
        [s * v[0], s * v[1], s * v[2]]
    });
    let top = block.abs().max();
    Principal {
        values,
        directions,
        asymmetry: if top > 0.0 {
            anti.abs().max() / top
        } else {
            0.0
        },
    }
}

/// The report of the stiffness `k` at `pose`.
pub fn at_pose(pose: [f64; 6], k: &Matrix6<f64>) -> PoseStiffness {
    PoseStiffness {
        pose,
        matrix: std::array::from_fn(|i| std::array::from_fn(|j| k[(i, j)])),
        translational: principal(k, 0),
        rotational: principal(k, 3),
    }
}
