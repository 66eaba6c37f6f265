//! The choice of the number of singular values kept: calibrations at every rank
//! checked on held-out poses or by leave-one-out.

use super::iteration::{scale_rows, scale_vec};
use super::{
    Calibration, CalibrationError, Decomposition, ErrorStats, GeometricErrors, Identification,
    Options, Weights, error_stats,
};
use faer::Mat;
use serde::Serialize;

/// One point of the rank choice (the paper's Figure 8): the calibration keeping `kept`
/// singular values and how well it predicts poses it was not fitted to.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct RankPoint {
    /// Singular values kept.
    pub kept: usize,
    /// RMS of W ε on the calibration poses after calibrating (rad; x, y rows weighted).
    pub fit_norm: f64,
    /// RMS of W ε on the held-out poses (leave-one-out predictions, or the check set).
    pub check_norm: f64,
    /// Statistics of the held-out errors (SI units).
    pub check: ErrorStats,
    /// The calibration at this rank.
    #[serde(skip)]
    pub calibration: Calibration,
}

/// The rank to use: the smallest `kept` whose held-out norm is within 1 % of the best
/// (fewer singular values amplify less noise when the data cannot tell them apart).
pub fn choose_rank(points: &[RankPoint]) -> Option<usize> {
    let best = points
        .iter()
        .map(|p| p.check_norm)
        .filter(|v| v.is_finite())
        .fold(f64::INFINITY, f64::min);
    points
        .iter()
        .find(|p| p.check_norm <= 1.01 * best)
        .map(|p| p.kept)
}

impl Identification<'_> {
    /// Leave-one-out prediction errors at `p` keeping `kept` singular values: for each
    /// pose, one truncated Gauss–Newton step from `p` fitted to the other poses, and the
    /// held-out pose's residual after it, linearised (ε_i − Φ_i Δθ). With `p` the
    /// converged estimate of all poses this is the usual linearised cross-validation.
    /// With `row_weights` (robust reweighting) every equation of the fit is scaled by
    /// the square root of its weight, so that an outlier does not pull the steps.
    /// Returns the 4N (6N) held-out residuals (per pose x, y, a, b (, z, c); m, rad).
    pub fn leave_one_out(
        &self,
        p: &GeometricErrors,
        weights: &Weights,
        step_factor: f64,
        kept: usize,
        row_weights: Option<&[f64]>,
    ) -> Result<Vec<f64>, CalibrationError> {
        let n = self.measurements.len();
        let d = self.selection.len();
        let m = self.rows_per_pose();
        if m * n.saturating_sub(1) < kept.max(d) {
            return Err(CalibrationError::TooFewRows {
                rows: m * n.saturating_sub(1),
                params: d,
            });
        }
        let phi = self.jacobian(p, step_factor)?;
        let eps = self.residual(p)?;
        let phi_w = scale_rows(self.weighted(&phi, weights), row_weights);
        let eps_w = scale_vec(self.weighted_rows(&eps, weights), row_weights);
        let mut out = Vec::with_capacity(m * n);
        for i in 0..n {
            let keep: Vec<usize> = (0..m * n).filter(|r| r / m != i).collect();
            let a = Mat::from_fn(keep.len(), d, |r, c| phi_w[(keep[r], c)]);
            let b: Vec<f64> = keep.iter().map(|&r| eps_w[r]).collect();
            let dec = Decomposition::of(&a)?;
            let k = kept.min(dec.rank(1e-12)).max(1);
            let delta = self.unscale(&dec.solve(&b, k), weights);
            for r in m * i..m * i + m {
                let pred: f64 = (0..d).map(|c| phi[(r, c)] * delta[c]).sum();
                out.push(eps[r] - pred);
            }
        }
        Ok(out)
    }

    /// RMS of W ε; with `row_weights` R the weighted RMS √(Σ R ε_w² / Σ R), which an
    /// outlier of small weight does not dominate.
    pub fn weighted_rms(&self, eps: &[f64], weights: &Weights, row_weights: Option<&[f64]>) -> f64 {
        let e = self.weighted_rows(eps, weights);
        let w = |i: usize| row_weights.and_then(|r| r.get(i)).copied().unwrap_or(1.0);
        let (sum, total) = e
            .iter()
            .enumerate()
            .fold((0.0, 0.0), |(s, t), (i, v)| (s + w(i) * v * v, t + w(i)));
        (sum / if total > 0.0 { total } else { 1.0 }).sqrt()
    }

    /// Calibrations keeping k = 1 … `max_kept` singular values (each iterated to
    /// convergence from `initial` with `options`' other settings), each checked on the
    /// poses of `check` or, without it, by [`Identification::leave_one_out`] on these poses.
    pub fn rank_scan(
        &self,
        initial: &GeometricErrors,
        options: &Options,
        max_kept: usize,
        check: Option<&Identification>,
    ) -> Result<Vec<RankPoint>, CalibrationError> {
        (1..=max_kept.min(self.selection.len()))
            .map(|k| self.rank_point(initial, options, k, check))
            .collect()
    }

    /// The calibration keeping `k` singular values (iterated to convergence from
    /// `initial` with `options`' other settings), checked on the poses of `check` or,
    /// without it, by [`Identification::leave_one_out`] on these poses.
    pub fn rank_point(
        &self,
        initial: &GeometricErrors,
        options: &Options,
        k: usize,
        check: Option<&Identification>,
    ) -> Result<RankPoint, CalibrationError> {
        let opts = Options {
            rank: Some(k),
            ..options.clone()
        };
        let cal = self.calibrate(initial, &opts)?;
        let fit = self.residual(&cal.estimate)?;
        let rw = options.row_weights.as_deref();
        let fit_norm = self.weighted_rms(&fit, &cal.weights, rw);
        let (held, check_norm) = match check {
            Some(c) => {
                let held = c.residual(&cal.estimate)?;
                let norm = c.weighted_rms(&held, &cal.weights, None);
                (held, norm)
            }
            None => {
                let held =
                    self.leave_one_out(&cal.estimate, &cal.weights, options.step_factor, k, rw)?;
                let norm = self.weighted_rms(&held, &cal.weights, rw);
                (held, norm)
            }
        };
        Ok(RankPoint {
            kept: k,
            fit_norm,
            check_norm,
            check: error_stats(&held, self.kind()),
            calibration: cal,
        })
    }
}
