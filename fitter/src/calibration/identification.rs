//! The identification problem: nominal model, set-up, selection and measurements; its
//! prediction, residual and Jacobian.

use super::backlash::{Direction, approach_directions, output_positions};
use super::setup::{Setup, SetupKind};
use super::{
    CalibrationError, Decomposition, ErrorStats, GeometricErrors, Measurement, Selection, Weights,
    error_stats, kin_err, weighted,
};
use crate::nominal::Nominal;
use faer::Mat;
use flexfit_kinematics::{Manipulator, Pose};
use serde::Serialize;

/// A parameter combination of one singular value (a column of D V).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Combination {
    /// 1-based index of the singular value.
    pub index: usize,
    /// The singular value.
    pub singular_value: f64,
    /// σ / σ_max.
    pub relative: f64,
    /// (parameter, component), SI units, scaled so the largest |component| /
    /// expected error is 1; sorted by decreasing |component| / expected error.
    pub parameters: Vec<(String, f64)>,
    /// The pose change [x, y, z, a, b, c] (m, rad) at the neutral commanded pose when
    /// the combination is applied with its largest component at 10 × its expected
    /// error (the paper's eq. 16 used 1000 µm); `None` if the kinematics failed.
    pub motion: Option<[f64; 6]>,
}

/// A calibration problem: nominal model, set-up, selection and measurements.
pub struct Identification<'a> {
    /// The nominal model (the errors are applied to its parameters; a free mirror's
    /// pose shift is added to its poses).
    pub nominal: &'a Nominal,
    /// The nominal set-up (used for reconstruction).
    pub setup: Setup,
    /// The estimated parameters.
    pub selection: Selection,
    /// The measurements.
    pub measurements: &'a [Measurement],
    measured: Vec<[f64; 6]>,
    /// Readings averaged into each measurement (empty: one each).
    samples: Vec<usize>,
    /// Relative weight of each pose's equations (empty: 1 each).
    pose_weights: Vec<f64>,
    directions: Vec<[Direction; 6]>,
}

impl<'a> Identification<'a> {
    /// Reconstructs the measured x, y, a, b (and with a third sensor in `setup`, z, c)
    /// of every measurement. With the six-DOF set-up every measurement needs PSD 3's
    /// readings; with two PSDs they are ignored.
    pub fn new(
        nominal: &'a Nominal,
        setup: Setup,
        selection: Selection,
        measurements: &'a [Measurement],
    ) -> Result<Identification<'a>, CalibrationError> {
        if selection.is_empty() {
            return Err(CalibrationError::EmptySelection);
        }
        let measured = measurements
            .iter()
            .enumerate()
            .map(|(i, m)| {
                if setup.third.is_some() && m.readings3.is_none() {
                    return Err(CalibrationError::MissingThird { row: i + 1 });
                }
                setup
                    .measure(&m.all_readings())
                    .map_err(|source| CalibrationError::Measure { row: i + 1, source })
            })
            .collect::<Result<Vec<_>, _>>()?;
        Ok(Identification {
            nominal,
            setup,
            selection,
            measurements,
            measured,
            samples: Vec::new(),
            pose_weights: Vec::new(),
            directions: approach_directions(measurements.iter().map(|m| &m.setpoints)),
        })
    }

    /// The problem with `samples[i]` readings averaged into measurement i (its PSD
    /// readings are their mean): the PSD part of the pose's noise covariance is divided
    /// by N_i (the readings are independent; the encoders read the same N_i times, so
    /// their quantisation is not), and the pose's equations weigh N_i / N̄ (N̄ the mean
    /// of the N_i): the inverse of its PSD noise variance, relative, so that a file with
    /// the same N for every pose has the weights of one with single readings. Refuses
    /// counts of another length than the measurements or a count of 0.
    pub fn with_samples(mut self, samples: &[usize]) -> Result<Self, CalibrationError> {
        if samples.len() != self.measurements.len() || samples.contains(&0) {
            return Err(CalibrationError::Samples {
                counts: samples.len(),
                poses: self.measurements.len(),
            });
        }
        let mean = samples.iter().sum::<usize>() as f64 / samples.len().max(1) as f64;
        self.pose_weights = samples.iter().map(|&n| n as f64 / mean).collect();
        self.samples = samples.to_vec();
        Ok(self)
    }

    /// Readings averaged into measurement `i` (0-based; 1 unless [`Identification::with_samples`]).
    pub fn samples(&self, i: usize) -> usize {
        self.samples.get(i).copied().unwrap_or(1)
    }

    /// The relative weight of pose `i`'s equations (0-based; 1 unless
    /// [`Identification::with_samples`]): its rows of W Φ D and W ε are multiplied by
    /// its square root.
    pub fn pose_weight(&self, i: usize) -> f64 {
        self.pose_weights.get(i).copied().unwrap_or(1.0)
    }

    /// √(pose weight) of equation row `r` of this problem's layout.
    pub(crate) fn row_scale(&self, r: usize) -> f64 {
        if self.pose_weights.is_empty() {
            1.0
        } else {
            self.pose_weight(r / self.rows_per_pose()).sqrt()
        }
    }

    /// Each arm's approach direction at each measurement, from the order of the rows
    /// ([`approach_directions`] of the recorded set-points): what the lost motion
    /// (`backlash`) acts by.
    pub fn directions(&self) -> &[[Direction; 6]] {
        &self.directions
    }

    /// Which set-up: the layout of the equations.
    pub fn kind(&self) -> SetupKind {
        self.setup.kind()
    }

    /// Equations per pose, 4 or 6.
    pub fn rows_per_pose(&self) -> usize {
        self.kind().rows()
    }

    /// The measured [x, y, a, b, z, c] per pose, in [`SetupKind::coordinates`] order
    /// (z, c zero for two PSDs).
    pub fn measured(&self) -> &[[f64; 6]] {
        &self.measured
    }

    /// The predicted coordinates per pose with the errors `p`, laid out as
    /// [`Identification::measured`]. The PSDs are taken as unbounded here: a measured spot was
    /// on the sensor, and a model (or a finite-difference step) may place it a little
    /// beyond the edge.
    pub fn predict(&self, p: &GeometricErrors) -> Result<Vec<[f64; 6]>, CalibrationError> {
        let model = self.model_with(p);
        self.measurements
            .iter()
            .enumerate()
            .map(|(i, meas)| model.predict(i + 1, &meas.setpoints, &self.directions[i]))
            .collect()
    }

    /// The model with the errors `p` applied, ready to predict measurements.
    pub(crate) fn model_with(&self, p: &GeometricErrors) -> Predictor<'_> {
        let mut setup = p.apply_setup(&self.setup);
        setup.half_size = f64::INFINITY;
        if let Some(t) = setup.third.as_mut() {
            t.half_size = f64::INFINITY;
        }
        Predictor {
            backlash: p.backlash,
            manipulator: p.apply(&self.nominal.manipulator, &self.nominal.chain_offsets),
            nominal: self.nominal,
            true_setup: setup,
            setup: &self.setup,
        }
    }

    /// ε = measured − predicted, 4N (per pose x, y, a, b) or 6N (x, y, a, b, z, c).
    pub fn residual(&self, p: &GeometricErrors) -> Result<Vec<f64>, CalibrationError> {
        let pred = self.predict(p)?;
        let rows = self.rows_per_pose();
        Ok(self
            .measured
            .iter()
            .zip(&pred)
            .flat_map(|(m, q)| (0..rows).map(move |k| m[k] - q[k]))
            .collect())
    }

    /// [`error_stats`] of a residual of this problem's layout.
    pub fn error_stats(&self, eps: &[f64]) -> ErrorStats {
        error_stats(eps, self.kind())
    }

    /// Φ = ∂(predicted)/∂θ at `p` by central differences with steps `step_factor` ×
    /// expected error; 4N × d (6N × d), SI units.
    pub fn jacobian(
        &self,
        p: &GeometricErrors,
        step_factor: f64,
    ) -> Result<Mat<f64>, CalibrationError> {
        let m = self.rows_per_pose();
        let n = m * self.measurements.len();
        let d = self.selection.len();
        let mut phi = Mat::<f64>::zeros(n, d);
        for (j, id) in self.selection.0.iter().enumerate() {
            let h = step_factor * id.expected();
            let mut plus = *p;
            *id.get_mut(&mut plus) += h;
            let mut minus = *p;
            *id.get_mut(&mut minus) -= h;
            let (a, b) = (self.predict(&plus)?, self.predict(&minus)?);
            for i in 0..n {
                phi[(i, j)] = (a[i / m][i % m] - b[i / m][i % m]) / (2.0 * h);
            }
        }
        Ok(phi)
    }

    pub(crate) fn weighted_rows(&self, eps: &[f64], w: &Weights) -> Vec<f64> {
        let (kind, m) = (self.kind(), self.rows_per_pose());
        eps.iter()
            .enumerate()
            .map(|(i, e)| {
                let v = if kind.is_translation(i % m) {
                    w.translation * e
                } else {
                    *e
                };
                v * self.row_scale(i)
            })
            .collect()
    }

    /// W Φ D of this problem's layout, each pose's rows scaled by √(its weight)
    /// ([`Identification::pose_weight`]).
    pub fn weighted(&self, phi: &Mat<f64>, weights: &Weights) -> Mat<f64> {
        let mut out = weighted(phi, self.kind(), &self.selection, weights);
        if !self.pose_weights.is_empty() {
            for i in 0..out.nrows() {
                let f = self.row_scale(i);
                for j in 0..out.ncols() {
                    out[(i, j)] *= f;
                }
            }
        }
        out
    }

    pub(crate) fn unscale(&self, theta_w: &[f64], w: &Weights) -> Vec<f64> {
        theta_w
            .iter()
            .zip(&self.selection.0)
            .map(|(t, id)| t * w.column(*id))
            .collect()
    }

    /// The parameter combination of singular vector `j` of `dec` (weighted by `w`),
    /// with its pose motion at the neutral commanded pose about `p`.
    pub fn combination(
        &self,
        dec: &Decomposition,
        j: usize,
        w: &Weights,
        p: &GeometricErrors,
    ) -> Combination {
        let col: Vec<f64> = (0..dec.v.nrows()).map(|r| dec.v[(r, j)]).collect();
        let v = self.unscale(&col, w);
        let ids = &self.selection.0;
        let big = v
            .iter()
            .zip(ids)
            .map(|(c, id)| (c / id.expected()).abs())
            .fold(0.0, f64::max);
        let v: Vec<f64> = v.iter().map(|c| c / big).collect();
        let mut parameters: Vec<(String, f64, f64)> = v
            .iter()
            .zip(ids)
            .map(|(c, id)| (id.name(), *c, (c / id.expected()).abs()))
            .collect();
        parameters.sort_by(|a, b| b.2.total_cmp(&a.2));
        let motion = (|| {
            let (nominal, model) = (&self.nominal.manipulator, self.nominal.model());
            let offsets = &self.nominal.chain_offsets;
            let q = nominal.inverse(model, &Pose::NEUTRAL).map_err(|_| ())?;
            let base = p
                .apply(nominal, offsets)
                .forward(model, &q)
                .map_err(|_| ())?;
            let moved = self
                .selection
                .add(p, &v.iter().map(|c| 10.0 * c).collect::<Vec<_>>());
            let m = moved
                .apply(nominal, offsets)
                .forward(model, &q)
                .map_err(|_| ())?;
            let (a, b) = (m.to_array(), base.to_array());
            Ok::<_, ()>(std::array::from_fn(|k| a[k] - b[k]))
        })()
        .ok();
        Combination {
            index: j + 1,
            singular_value: dec.s[j],
            relative: dec.s[j] / dec.s[0],
            parameters: parameters.into_iter().map(|(n, c, _)| (n, c)).collect(),
            motion,
        }
    }

    /// The weighted residual norm ‖W ε‖ on `check` (or these measurements) after one
    /// truncated update from `p` keeping k = 0 … d singular values (the paper's Figure
    /// 8 when `check` holds held-out poses).
    pub fn error_norms(
        &self,
        p: &GeometricErrors,
        weights: &Weights,
        step_factor: f64,
        check: Option<&Identification>,
    ) -> Result<Vec<f64>, CalibrationError> {
        let check = check.unwrap_or(self);
        let phi = self.jacobian(p, step_factor)?;
        let dec = Decomposition::of(&self.weighted(&phi, weights))?;
        let eps = self.weighted_rows(&self.residual(p)?, weights);
        (0..=dec.s.len())
            .map(|k| {
                let q = self
                    .selection
                    .add(p, &self.unscale(&dec.solve(&eps, k), weights));
                let e = check.weighted_rows(&check.residual(&q)?, weights);
                Ok(e.iter().map(|v| v * v).sum::<f64>().sqrt())
            })
            .collect()
    }
}

/// The nominal model with a set of errors applied: what it predicts the set-up measures.
pub(crate) struct Predictor<'a> {
    manipulator: Manipulator,
    /// The actuators' lost motion, m.
    backlash: [f64; 6],
    nominal: &'a Nominal,
    /// The set-up with the errors, PSDs unbounded.
    true_setup: Setup,
    /// The nominal set-up, which reconstructs the measured coordinates.
    setup: &'a Setup,
}

impl Predictor<'_> {
    /// The measured coordinates (x, y, a, b, z, c) predicted for the set-points `q` (m)
    /// of measurement `row` (1-based, for messages), approached from `dir`.
    pub(crate) fn predict(
        &self,
        row: usize,
        q: &[f64; 6],
        dir: &[Direction; 6],
    ) -> Result<[f64; 6], CalibrationError> {
        let q = output_positions(q, dir, &self.backlash);
        let mut pose = self
            .manipulator
            .forward(self.nominal.model(), &q)
            .map_err(|e| kin_err(row, "model forward kinematics", e))?;
        if let Some(f) = &self.nominal.free_mirror {
            pose = f
                .free_pose(&pose)
                .map_err(|e| kin_err(row, "free-mirror pose shift", e))?;
        }
        let r = self
            .true_setup
            .all_readings(&pose)
            .map_err(|source| CalibrationError::Measure { row, source })?;
        self.setup
            .measure(&r)
            .map_err(|source| CalibrationError::Measure { row, source })
    }
}
