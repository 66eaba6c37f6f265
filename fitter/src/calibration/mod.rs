//! Kinematic calibration (paper sections 4–5): the parameters to identify, simulated
//! measurements, the identification Jacobian Φ, its weighting and SVD, and the iterated
//! truncated-SVD least-squares update (eq. 13–15).
//!
//! # Linearisation
//! Per pose i the measurement is the commanded set-points q_i and the PSD readings; the
//! set-up model with the nominal l1, l2, φz1, φz2 turns the readings into the measured
//! m_i = (x, y, a, b) ([`Setup::reconstruct`]). The model predicts p_i(θ): forward
//! kinematics of the model with the parameter estimate θ applied, from q_i, then the
//! set-up with θ's set-up errors gives readings, reconstructed like the measurement.
//! The residual ε = m − p(θ) (4N, per pose x, y, a, b) is linearised as ε ≈ Φ Δθ.
//!
//! With the six-DOF set-up ([`SetupKind::SixDof`]: the third sensor, PSD 3) the
//! readings give the whole pose ([`Setup::reconstruct_pose`]) and each pose has six
//! equations, x, y, a, b, z, c (in that order: the paper's four first), so 6N in all;
//! the z row is a translation row (weight w_t), the c row a rotation row. Everything
//! below holds with 4 replaced by 6.
//!
//! Φ is formed by central differences, ∂p/∂θ_j ≈ (p(θ + h_j e_j) − p(θ − h_j e_j)) /
//! 2h_j, with h_j = [`Options::step_factor`] × the parameter's expected error (paper
//! section 4.2: Δz 100 µm, Δl 1 mm, Δφ 8.5 mrad; mounting 1 mrad). The default factor
//! is 0.01 (Δz: 1 µm): central differences cancel the second-order term, so the
//! truncation error is of order (h/L)² ≈ 1e-9 (L ≈ the arm length) and the rounding
//! error ≈ 1e-15 m / h ≈ 1e-9, relative. The paper's full step (factor 1, error ≈ 1e-5)
//! also works but can push a spot near a PSD edge off the sensor (the paper
//! trajectory's ±45 mrad poses are 25 µm from the edge). A Jacobian error only slows
//! Gauss–Newton's convergence, never changes its limit.
//!
//! # Weights and update
//! Φ_w = W Φ D with W = diag(w_t for x, y rows; 1 for a, b rows) and D = diag(c_j),
//! one column weight per parameter kind (Δz: 1, Δl, Δφ, mounting) chosen, like w_t, to
//! minimise cond(Φ_w) ([`optimal_weights`]). With Φ_w = U S Vᵀ and the k largest
//! singular values kept, the update is Δθ = D V_k S_k⁻¹ U_kᵀ W ε (eq. 15; θ = D θ′,
//! the paper's "divide by the weight factors"). Iterate until max_j |Δθ_j| / h_j is
//! below the tolerance.
//!
//! # Standard deviations
//! σ̂² = ‖W ε‖² / (4N − k) from the final residual. The four rows of a pose come from
//! the same four readings, so their errors are correlated (x and b share x1, x2: about
//! −0.8 for the reference set-up); with C the pooled 4 × 4 covariance of the weighted
//! residual per pose (scaled so that tr C = 4 σ̂²) the estimate's covariance is the
//! sandwich cov(θ) = D V_k S_k⁻¹ U_kᵀ (I ⊗ C) U_k S_k⁻¹ V_kᵀ D, which is
//! σ̂² D V_k S_k⁻² V_kᵀ D when C = σ̂² I.
// Index loops over small fixed-size arrays (3-vectors, matrix rows, the two PSDs)
// read more plainly than zipped iterators.
#![allow(clippy::needless_range_loop)]

mod aliasing;
pub mod backlash;
mod cross_validation;
mod error;
mod geometric_errors;
mod identification;
mod iteration;
mod planning;
pub mod procedure;
mod repeatability;
mod robust;
pub mod setup;
mod simulation;
mod statistics;
mod svd;
pub mod uncertainty;
mod weights;

pub use aliasing::*;
pub use cross_validation::*;
pub use error::*;
pub use geometric_errors::*;
pub use identification::*;
pub use iteration::*;
pub use planning::*;
pub use repeatability::*;
pub use robust::*;
pub use simulation::*;
pub use statistics::*;
pub use svd::*;
pub use weights::*;
