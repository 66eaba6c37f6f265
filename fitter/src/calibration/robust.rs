//! Iteratively reweighted (Huber) calibration, which flags outlier rows.

use super::{Calibration, CalibrationError, GeometricErrors, Identification, Options, median_abs};
use serde::Serialize;

/// The outcome of [`Identification::calibrate_robust`].
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Robust {
    /// The calibration with the final equation weights.
    pub calibration: Calibration,
    /// Final Huber weight per equation (4N, per pose x, y, a, b), in (0, 1].
    pub row_weights: Vec<f64>,
    /// The robust scale s of W ε (1.4826 × median |W ε|), rad.
    pub scale: f64,
    /// Per pose (0-based) the largest |W ε| / s of its four equations.
    pub standardized: Vec<f64>,
    /// Reweighting iterations.
    pub iterations: usize,
}

impl Identification<'_> {
    /// Iteratively reweighted (Huber) calibration: starting from `options`' calibration,
    /// each equation gets the weight min(1, k / u) with u = |W ε| / s, s = 1.4826 ×
    /// median |W ε| (a robust σ), and the calibration is repeated with these weights
    /// until they change by less than 1e-6 (at most 30 times). An outlier (e.g. a spot
    /// near a PSD edge read wrongly) then pulls the estimate little, and its
    /// standardised residual u stays large, flagging it. k = 1.345 gives 95 % efficiency
    /// for Gaussian errors.
    pub fn calibrate_robust(
        &self,
        initial: &GeometricErrors,
        options: &Options,
        k: f64,
    ) -> Result<Robust, CalibrationError> {
        let n = self.rows_per_pose() * self.measurements.len();
        let mut rw = vec![1.0; n];
        let mut opts = options.clone();
        opts.row_weights = None;
        let mut cal = self.calibrate(initial, &opts)?;
        let mut iterations = 0;
        let mut scale;
        let mut u;
        loop {
            let ew = self.weighted_rows(&self.residual(&cal.estimate)?, &cal.weights);
            scale = (1.4826 * median_abs(&ew)).max(f64::MIN_POSITIVE);
            u = ew.iter().map(|v| v.abs() / scale).collect::<Vec<_>>();
            let new: Vec<f64> = u
                .iter()
                .map(|&x| if x <= k { 1.0 } else { k / x })
                .collect();
            let change = new
                .iter()
                .zip(&rw)
                .map(|(a, b)| (a - b).abs())
                .fold(0.0, f64::max);
            rw = new;
            if change < 1e-6 || iterations >= 30 {
                break;
            }
            iterations += 1;
            opts.weights = Some(cal.weights.clone());
            opts.row_weights = Some(rw.clone());
            cal = self.calibrate(initial, &opts)?;
        }
        let standardized = u
            .chunks(self.rows_per_pose())
            .map(|c| c.iter().copied().fold(0.0, f64::max))
            .collect();
        Ok(Robust {
            calibration: cal,
            row_weights: rw,
            scale,
            standardized,
            iterations,
        })
    }
}
