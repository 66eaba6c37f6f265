//! The uncertainty of a calibration's estimate, from the set-up's noise model.
//!
//! # Noise model
//! Per pose i the residual ε_i (m coordinates: x, y, a, b and with PSD 3 z, c) carries
//! the PSD reading noise, propagated through the reconstruction (J_r, from the readings
//! to the measured coordinates, with the `[measurement]` noise σ per axis), and the
//! encoders' quantisation, propagated through the model (J_q, from the set-points to
//! the predicted coordinates, uniform with the encoder resolution: variance res² / 12):
//!
//! C_i = J_r diag(σ²) J_rᵀ + J_q (res² / 12) J_qᵀ,
//!
//! both Jacobians by central differences. A measurement averaged from N readings at
//! rest ([`Identification::with_samples`]) has the PSD term divided by N: its readings'
//! noise is independent, while the encoders read the same N times, so their
//! quantisation is one error, not averaged. The real noise is taken to be s² C_i with an
//! unknown scale s² (a real set-up's sensors are rarely what their data sheet says),
//! estimated from the residual. The four (six) rows of a pose are correlated through
//! C_i (x and b share the readings x1, x2: about −0.8 for the reference set-up).
//!
//! # Estimator
//! An update is linear in ε: Δθ = A ε with A = D V_k S_k⁻¹ U_kᵀ √R W (the kept singular
//! triplets of √R W Φ D, R the robust row weights, 1 without reweighting). Its
//! covariance is the sandwich s² A C Aᵀ, exact for any A. The residual r = (I − Φ A) ε
//! has E[rᵀ √R C⁻¹ √R r] = s² ν with
//!
//! ν = tr(√R C⁻¹ √R C) − 2 tr(A C √R C⁻¹ √R Φ) + tr(Φᵀ √R C⁻¹ √R Φ · A C Aᵀ),
//!
//! so ŝ² = rᵀ √R C⁻¹ √R r / ν is unbiased, and ν (mN − k for the generalised least
//! squares A) are the degrees of freedom of Student's t for the intervals. Every trace
//! is a sum over the poses of d × d or m × m products, so nothing of size mN × mN is
//! formed.

use super::setup::Setup;
use super::{CalibrationError, Decomposition, GeometricErrors, Identification, Weights};
use faer::linalg::solvers::Solve;
use faer::{Mat, Side};

/// Step of the central differences on a PSD reading or a set-point, m: 1e-8 of the
/// millimetre-sized readings keeps the truncation (h²) and the rounding (1e-16 / h)
/// below 1e-8 of the covariance.
const STEP: f64 = 1e-8;

/// The uncertainty of an estimate.
#[derive(Debug, Clone)]
pub struct Uncertainty {
    /// Covariance of the selected parameters (selection order), SI units squared.
    pub covariance: Mat<f64>,
    /// The noise scale ŝ: the residual's size in units of the set-up's noise model (1 when
    /// the sensors are as the geometry's `[measurement]` says).
    pub scale: f64,
    /// Degrees of freedom ν of the residual.
    pub dof: f64,
}

impl Identification<'_> {
    /// Per pose, the residual's covariance C_i of the set-up's noise model (module
    /// docs), m × m in the residual's coordinates and units, at the errors `p`.
    pub fn noise_covariance(&self, p: &GeometricErrors) -> Result<Vec<Mat<f64>>, CalibrationError> {
        let m = self.rows_per_pose();
        let setup: &Setup = &self.setup;
        let sigma = {
            let third = setup.third.map_or(0.0, |t| t.noise);
            [
                setup.noise[0],
                setup.noise[0],
                setup.noise[1],
                setup.noise[1],
                third,
                third,
            ]
        };
        let readings = if setup.third.is_some() { 6 } else { 4 };
        let res = setup.encoder_resolution;
        let model = self.model_with(p);
        self.measurements
            .iter()
            .enumerate()
            .map(|(i, meas)| {
                let row = i + 1;
                let mut c = Mat::<f64>::zeros(m, m);
                let r0 = meas.all_readings();
                let averaged = self.samples(i) as f64;
                for k in 0..readings {
                    let (mut up, mut down) = (r0, r0);
                    up[k] += STEP;
                    down[k] -= STEP;
                    let (a, b) = (
                        setup
                            .measure(&up)
                            .map_err(|source| CalibrationError::Measure { row, source })?,
                        setup
                            .measure(&down)
                            .map_err(|source| CalibrationError::Measure { row, source })?,
                    );
                    let g: Vec<f64> = (0..m).map(|j| (a[j] - b[j]) / (2.0 * STEP)).collect();
                    add_outer(&mut c, &g, sigma[k] * sigma[k] / averaged);
                }
                if res > 0.0 {
                    for k in 0..6 {
                        let (mut up, mut down) = (meas.setpoints, meas.setpoints);
                        up[k] += STEP;
                        down[k] -= STEP;
                        let dir = &self.directions()[i];
                        let (a, b) = (
                            model.predict(row, &up, dir)?,
                            model.predict(row, &down, dir)?,
                        );
                        let g: Vec<f64> = (0..m).map(|j| (a[j] - b[j]) / (2.0 * STEP)).collect();
                        add_outer(&mut c, &g, res * res / 12.0);
                    }
                }
                Ok(c)
            })
            .collect()
    }
}

/// c += w g gᵀ.
fn add_outer(c: &mut Mat<f64>, g: &[f64], w: f64) {
    for a in 0..g.len() {
        for b in 0..g.len() {
            c[(a, b)] += w * g[a] * g[b];
        }
    }
}

/// C⁻¹ of a pose's covariance, or `None` when it is not positive definite (a noise model
/// of zeros).
fn inverse(c: &Mat<f64>) -> Option<Mat<f64>> {
    let llt = c.llt(Side::Lower).ok()?;
    let inv = llt.solve(Mat::<f64>::identity(c.nrows(), c.nrows()));
    let finite = inv.col_iter().all(|col| col.iter().all(|v| v.is_finite()));
    finite.then_some(inv)
}

/// The uncertainty of the update of `problem` that keeps `kept` singular triplets of
/// `dec` = SVD(√R W Φ D) (module docs): `phi` the raw Jacobian Φ, `eps` the raw
/// residual at the estimate, `covs` the poses' noise covariances, `row_weights` R.
/// Where the noise model is not positive definite (zero noise in `[measurement]`),
/// the rows are taken as independent with the weights' scales (C_i = W_i⁻²).
#[allow(clippy::too_many_arguments)]
pub(crate) fn uncertainty(
    problem: &Identification,
    phi: &Mat<f64>,
    dec: &Decomposition,
    kept: usize,
    weights: &Weights,
    row_weights: Option<&[f64]>,
    eps: &[f64],
    covs: &[Mat<f64>],
) -> Uncertainty {
    let m = problem.rows_per_pose();
    let d = problem.selection.len();
    let kind = problem.kind();
    // the row weights of W, with the pose weights of averaged readings
    let w_row = |r: usize| {
        let w = if kind.is_translation(r % m) {
            weights.translation
        } else {
            1.0
        };
        w * problem.row_scale(r)
    };
    let rw = |r: usize| {
        row_weights
            .and_then(|v| v.get(r))
            .copied()
            .unwrap_or(1.0)
            .sqrt()
    };
    let col: Vec<f64> = problem
        .selection
        .0
        .iter()
        .map(|id| weights.column(*id))
        .collect();
    let mut big_m = Mat::<f64>::zeros(d, d);
    let mut g_w = Mat::<f64>::zeros(d, d);
    let (mut t1, mut t2, mut q) = (0.0, 0.0, 0.0);
    for (i, c_model) in covs.iter().enumerate() {
        let rows: Vec<usize> = (m * i..m * i + m).collect();
        // C_i, or the independent fallback
        let (c, c_inv) = match inverse(c_model) {
            Some(inv) => (c_model.clone(), inv),
            None => {
                let c = Mat::from_fn(
                    m,
                    m,
                    |a, b| if a == b { w_row(rows[a]).powi(-2) } else { 0.0 },
                );
                let inv = Mat::from_fn(
                    m,
                    m,
                    |a, b| if a == b { w_row(rows[a]).powi(2) } else { 0.0 },
                );
                (c, inv)
            }
        };
        // A_i (d × m): column a is D V_k S_k⁻¹ U_k[row a]ᵀ √R_a W_a
        let a_i = Mat::from_fn(d, m, |r, a| {
            let row = rows[a];
            let mut v = 0.0;
            for j in 0..kept {
                v += dec.v[(r, j)] / dec.s[j] * dec.u[(row, j)];
            }
            col[r] * v * rw(row) * w_row(row)
        });
        let phi_i = Mat::from_fn(m, d, |a, r| phi[(rows[a], r)]);
        let sr = Mat::from_fn(m, m, |a, b| if a == b { rw(rows[a]) } else { 0.0 });
        let w_inv = &sr * &c_inv * &sr;
        big_m += &a_i * &c * a_i.transpose();
        g_w += phi_i.transpose() * &w_inv * &phi_i;
        t1 += trace(&(&w_inv * &c));
        t2 += trace(&(&a_i * &c * &w_inv * &phi_i));
        let e = Mat::from_fn(m, 1, |a, _| eps[rows[a]]);
        q += (e.transpose() * &w_inv * &e)[(0, 0)];
    }
    let dof = t1 - 2.0 * t2 + trace(&(&g_w * &big_m));
    let scale2 = if dof > 0.0 { q / dof } else { f64::NAN };
    Uncertainty {
        covariance: big_m * scale2,
        scale: scale2.sqrt(),
        dof,
    }
}

fn trace(a: &Mat<f64>) -> f64 {
    (0..a.nrows().min(a.ncols())).map(|i| a[(i, i)]).sum()
}
