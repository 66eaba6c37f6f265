//! The iterated truncated-SVD least-squares calibration and its outcome.

use super::uncertainty::uncertainty;
use super::{
    CalibrationError, Combination, Decomposition, GeometricErrors, Identification, Selection,
    Weights, ZcStats, optimal_weights,
};
use faer::Mat;
use serde::Serialize;

/// The state of the error after one iteration's linearisation point.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Iteration {
    /// Mean |ε| of x, y (m), a, b (rad) over the poses, before this update.
    pub mean: [f64; 4],
    /// Max |ε| of x, y, a, b before this update.
    pub max: [f64; 4],
    /// Mean and max |ε| of z (m) and c (rad) before this update (six-DOF set-up).
    pub zc: Option<ZcStats>,
    /// The update Δθ.
    pub update: GeometricErrors,
    /// max_j |Δθ_j| / expected error_j.
    pub scaled_update: f64,
}

/// Options of [`Identification::calibrate`].
#[derive(Debug, Clone, PartialEq)]
pub struct Options {
    /// Singular values kept; `None`: the numerical rank.
    pub rank: Option<usize>,
    /// Relative threshold σ/σ_max of the numerical rank.
    pub rank_rtol: f64,
    /// Stop when max_j |Δθ_j| / expected_j is below this.
    pub tolerance: f64,
    /// Iteration cap.
    pub max_iterations: usize,
    /// Finite-difference step as a multiple of the expected error.
    pub step_factor: f64,
    /// Fixed weights; `None`: [`optimal_weights`] at the initial estimate.
    pub weights: Option<Weights>,
    /// Extra weight per equation (4N, per pose x, y, a, b), e.g. from
    /// [`Identification::calibrate_robust`]; each row of W Φ D and W ε is scaled by its square
    /// root. `None`: all 1.
    pub row_weights: Option<Vec<f64>>,
}

impl Default for Options {
    fn default() -> Self {
        Options {
            rank: None,
            rank_rtol: 1e-8,
            tolerance: 1e-10,
            max_iterations: 10,
            step_factor: 0.01,
            weights: None,
            row_weights: None,
        }
    }
}

/// The outcome of [`Identification::calibrate`].
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Calibration {
    /// The estimated parameters (initial + all updates).
    pub estimate: GeometricErrors,
    /// Standard deviations of the selected parameters from the set-up's noise model at
    /// the residual's scale (0 for the others; NaN when no degree of freedom is left).
    pub std: GeometricErrors,
    /// The weights used.
    pub weights: Weights,
    /// Singular values of W Φ D at the final linearisation point.
    pub singular_values: Vec<f64>,
    /// Their ratio max / min.
    pub condition_number: f64,
    /// Numerical rank (relative threshold [`Options::rank_rtol`]).
    pub rank: usize,
    /// Singular values kept in the updates.
    pub kept: usize,
    /// The combinations of the dropped singular values (rank deficiency).
    pub dropped: Vec<Combination>,
    /// Per iteration the error before its update, and the update.
    pub iterations: Vec<Iteration>,
    /// Mean and max |ε| of x, y, a, b after the last update.
    pub final_mean: [f64; 4],
    /// See `final_mean`.
    pub final_max: [f64; 4],
    /// The same of z, c (six-DOF set-up).
    pub final_zc: Option<ZcStats>,
    /// Whether the last update was below the tolerance.
    pub converged: bool,
    /// σ̂ = ‖W ε‖ / √(4N − k) of the final residual (rad, the x, y rows weighted).
    pub sigma: f64,
    /// The residual's size in units of the set-up's noise model (1: the sensors are as
    /// `[measurement]` says; NaN when no degree of freedom is left to tell), see
    /// [`crate::calibration::uncertainty`].
    pub noise_scale: f64,
    /// Degrees of freedom of the residual, for Student's t (mN − k for generalised
    /// least squares; a little less with the condition-number weights).
    pub dof: f64,
    /// The parameter combinations of the kept singular values with their estimates.
    pub identified: Vec<Identified>,
}

/// An identifiable parameter combination: the coordinate of the estimate along one kept
/// right singular vector, v_jᵀ D⁻¹ θ, which the measurements determine with standard
/// deviation σ̂ / σ_j whatever the other (e.g. unobservable) combinations are.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Identified {
    /// 1-based index of the singular value.
    pub index: usize,
    /// The singular value σ_j of W Φ D.
    pub singular_value: f64,
    /// (parameter, coefficient c_r = v_rj / D_r): the combination is Σ c_r θ_r with θ_r
    /// in SI units; c_r is in 1 / (the parameter's unit).
    pub coefficients: Vec<(String, f64)>,
    /// Σ c_r θ̂_r of the estimate (dimensionless: weighted units).
    pub estimate: f64,
    /// Its standard deviation σ̂ / σ_j.
    pub std: f64,
}

impl Identified {
    /// Σ c_r θ_r for the parameters `p` (e.g. the injected errors).
    pub fn value_of(&self, selection: &Selection, p: &GeometricErrors) -> f64 {
        selection
            .0
            .iter()
            .zip(&self.coefficients)
            .map(|(id, (_, c))| c * id.get(p))
            .sum()
    }
}

pub(crate) fn scale_rows(mut a: Mat<f64>, rw: Option<&[f64]>) -> Mat<f64> {
    if let Some(rw) = rw {
        for i in 0..a.nrows() {
            let f = rw.get(i).copied().unwrap_or(1.0).sqrt();
            for j in 0..a.ncols() {
                a[(i, j)] *= f;
            }
        }
    }
    a
}

pub(crate) fn scale_vec(mut v: Vec<f64>, rw: Option<&[f64]>) -> Vec<f64> {
    if let Some(rw) = rw {
        for (x, w) in v.iter_mut().zip(rw) {
            *x *= w.sqrt();
        }
    }
    v
}

impl Identification<'_> {
    /// Iterated truncated-SVD least squares from `initial`.
    pub fn calibrate(
        &self,
        initial: &GeometricErrors,
        options: &Options,
    ) -> Result<Calibration, CalibrationError> {
        let d = self.selection.len();
        let m = self.rows_per_pose();
        let rows = m * self.measurements.len();
        if rows < d {
            return Err(CalibrationError::TooFewRows { rows, params: d });
        }
        if let Some(k) = options.rank
            && (k == 0 || k > d)
        {
            return Err(CalibrationError::BadRank {
                requested: k,
                available: d,
            });
        }
        let mut p = *initial;
        let mut weights = options.weights.clone();
        let mut iterations = Vec::new();
        let mut converged = false;
        let mut last: Option<(Decomposition, Mat<f64>, usize, usize)> = None;
        for _ in 0..options.max_iterations {
            let eps = self.residual(&p)?;
            let phi = self.jacobian(&p, options.step_factor)?;
            let w = weights
                .get_or_insert_with(|| optimal_weights(&phi, self.kind(), &self.selection))
                .clone();
            let dec = Decomposition::of(&scale_rows(
                self.weighted(&phi, &w),
                options.row_weights.as_deref(),
            ))?;
            let rank = dec.rank(options.rank_rtol);
            let kept = options.rank.unwrap_or(rank).min(rank.max(1));
            let rhs = scale_vec(self.weighted_rows(&eps, &w), options.row_weights.as_deref());
            let delta = self.unscale(&dec.solve(&rhs, kept), &w);
            let scaled = delta
                .iter()
                .zip(&self.selection.0)
                .map(|(v, id)| (v / id.expected()).abs())
                .fold(0.0, f64::max);
            let st = self.error_stats(&eps);
            iterations.push(Iteration {
                mean: st.mean,
                max: st.max,
                zc: st.zc,
                update: self.selection.to_parameters(&delta),
                scaled_update: scaled,
            });
            p = self.selection.add(&p, &delta);
            last = Some((dec, phi, rank, kept));
            if scaled < options.tolerance {
                converged = true;
                break;
            }
        }
        let w = weights.unwrap_or_else(|| Weights::unit(&self.selection));
        let (dec, phi, rank, kept) = last.expect("at least one iteration");
        let eps = self.residual(&p)?;
        let final_stats = self.error_stats(&eps);
        let ew = scale_vec(self.weighted_rows(&eps, &w), options.row_weights.as_deref());
        let sigma2 = ew.iter().map(|v| v * v).sum::<f64>() / (rows - kept).max(1) as f64;
        let covs = self.noise_covariance(&p)?;
        let u = uncertainty(
            self,
            &phi,
            &dec,
            kept,
            &w,
            options.row_weights.as_deref(),
            &eps,
            &covs,
        );
        // the variance of a combination Σ c_r θ_r
        let var_of = |c: &dyn Fn(usize) -> f64| -> f64 {
            let mut v = 0.0;
            for a in 0..d {
                for b in 0..d {
                    v += c(a) * u.covariance[(a, b)] * c(b);
                }
            }
            v.max(0.0)
        };
        let std: Vec<f64> = (0..d)
            .map(|r| u.covariance[(r, r)].max(0.0).sqrt())
            .collect();
        let dropped = (kept..d)
            .map(|j| self.combination(&dec, j, &w, &p))
            .collect();
        let identified = (0..kept)
            .map(|j| {
                let coefficients: Vec<(String, f64)> = self
                    .selection
                    .0
                    .iter()
                    .enumerate()
                    .map(|(r, id)| (id.name(), dec.v[(r, j)] / w.column(*id)))
                    .collect();
                let estimate = self
                    .selection
                    .0
                    .iter()
                    .zip(&coefficients)
                    .map(|(id, (_, c))| c * id.get(&p))
                    .sum();
                Identified {
                    index: j + 1,
                    singular_value: dec.s[j],
                    coefficients,
                    estimate,
                    std: var_of(&|r: usize| dec.v[(r, j)] / w.column(self.selection.0[r])).sqrt(),
                }
            })
            .collect();
        Ok(Calibration {
            estimate: p,
            std: self.selection.to_parameters(&std),
            weights: w,
            condition_number: dec.condition_number(),
            singular_values: dec.s.clone(),
            rank,
            kept,
            dropped,
            iterations,
            final_mean: final_stats.mean,
            final_max: final_stats.max,
            final_zc: final_stats.zc,
            converged,
            sigma: sigma2.sqrt(),
            noise_scale: u.scale,
            dof: u.dof,
            identified,
        })
    }
}
