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
use crate::measure::{Gaussian, MeasureError, Setup, SetupKind};
use faer::Mat;
use flexfit_kinematics::{FreeMirror, Manipulator, Model, Pose};
use serde::{Deserialize, Serialize};

/// Expected error of an actuator offset Δz, m (paper section 4.4).
pub const EXPECTED_DZ: f64 = 1e-4;
/// Expected error of a set-up length Δl, m.
pub const EXPECTED_DL: f64 = 1e-3;
/// Expected error of a PSD rotation Δφ, rad.
pub const EXPECTED_DPHI: f64 = 8.5e-3;
/// Expected error of a mounting rotation, rad.
pub const EXPECTED_MOUNT: f64 = 1e-3;

/// One identifiable parameter; arm indices are 0-based (arm `i + 1`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum ParamId {
    /// Offset of arm i's frame along its actuation direction z_i, m.
    Dz(usize),
    /// Error of the optical path length to PSD 1, m.
    Dl1,
    /// Error of the optical path length to PSD 2, m.
    Dl2,
    /// Error of PSD 1's rotation about the beam, rad.
    Dphiz1,
    /// Error of PSD 2's rotation about the beam, rad.
    Dphiz2,
    /// Rotation of arm i's actuator mounting about its local x, rad.
    MountRx(usize),
    /// Rotation of arm i's actuator mounting about its local y, rad.
    MountRy(usize),
}

/// Kinds of parameters sharing one column weight.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize)]
pub enum Kind {
    /// Actuator offsets (column weight fixed at 1).
    Dz,
    /// Set-up lengths.
    Length,
    /// PSD rotations.
    Angle,
    /// Mounting rotations.
    Mount,
}

impl ParamId {
    /// The key as in ERRORS.toml, with the arm number (1-based) for arrays: `dz[2]`.
    pub fn name(&self) -> String {
        match self {
            ParamId::Dz(i) => format!("dz[{}]", i + 1),
            ParamId::Dl1 => "dl1".into(),
            ParamId::Dl2 => "dl2".into(),
            ParamId::Dphiz1 => "dphiz1".into(),
            ParamId::Dphiz2 => "dphiz2".into(),
            ParamId::MountRx(i) => format!("mount_rx[{}]", i + 1),
            ParamId::MountRy(i) => format!("mount_ry[{}]", i + 1),
        }
    }

    /// The expected error (paper section 4.2/4.4), SI units.
    pub fn expected(&self) -> f64 {
        match self.kind() {
            Kind::Dz => EXPECTED_DZ,
            Kind::Length => EXPECTED_DL,
            Kind::Angle => EXPECTED_DPHI,
            Kind::Mount => EXPECTED_MOUNT,
        }
    }

    /// Which column weight it shares.
    pub fn kind(&self) -> Kind {
        match self {
            ParamId::Dz(_) => Kind::Dz,
            ParamId::Dl1 | ParamId::Dl2 => Kind::Length,
            ParamId::Dphiz1 | ParamId::Dphiz2 => Kind::Angle,
            ParamId::MountRx(_) | ParamId::MountRy(_) => Kind::Mount,
        }
    }

    /// Its value in `p`.
    pub fn get(&self, p: &Parameters) -> f64 {
        match *self {
            ParamId::Dz(i) => p.dz[i],
            ParamId::Dl1 => p.dl1,
            ParamId::Dl2 => p.dl2,
            ParamId::Dphiz1 => p.dphiz1,
            ParamId::Dphiz2 => p.dphiz2,
            ParamId::MountRx(i) => p.mount_rx[i],
            ParamId::MountRy(i) => p.mount_ry[i],
        }
    }

    /// A mutable reference to its value in `p`.
    pub fn get_mut<'a>(&self, p: &'a mut Parameters) -> &'a mut f64 {
        match *self {
            ParamId::Dz(i) => &mut p.dz[i],
            ParamId::Dl1 => &mut p.dl1,
            ParamId::Dl2 => &mut p.dl2,
            ParamId::Dphiz1 => &mut p.dphiz1,
            ParamId::Dphiz2 => &mut p.dphiz2,
            ParamId::MountRx(i) => &mut p.mount_rx[i],
            ParamId::MountRy(i) => &mut p.mount_ry[i],
        }
    }
}

/// The geometric errors, SI units, keys as in ERRORS.toml (all optional there).
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Parameters {
    /// Actuator frame offsets along z_i (third column of `base_frame`), m.
    pub dz: [f64; 6],
    /// Error of l1, m.
    pub dl1: f64,
    /// Error of l2, m.
    pub dl2: f64,
    /// Error of φz1, rad.
    pub dphiz1: f64,
    /// Error of φz2, rad.
    pub dphiz2: f64,
    /// Mounting rotations about each arm's local x, rad.
    pub mount_rx: [f64; 6],
    /// Mounting rotations about each arm's local y, rad.
    pub mount_ry: [f64; 6],
}

fn rx(t: f64) -> [[f64; 3]; 3] {
    let (s, c) = t.sin_cos();
    [[1.0, 0.0, 0.0], [0.0, c, -s], [0.0, s, c]]
}

fn ry(t: f64) -> [[f64; 3]; 3] {
    let (s, c) = t.sin_cos();
    [[c, 0.0, s], [0.0, 1.0, 0.0], [-s, 0.0, c]]
}

impl Parameters {
    /// `m` with the manipulator errors applied: b_i += Δz_i z_i (z_i the nominal third
    /// column of `base_frame`), then base_frame ← base_frame · Rx(rx_i) · Ry(ry_i).
    pub fn apply(&self, m: &Manipulator) -> Manipulator {
        let mut out = *m;
        for (i, arm) in out.arms.iter_mut().enumerate() {
            let z = arm.base_frame[2];
            for k in 0..3 {
                arm.base[k] += self.dz[i] * z[k];
            }
            if self.mount_rx[i] != 0.0 || self.mount_ry[i] != 0.0 {
                // Columns: B[:, j] → Σ_k B[:, k] M[k][j] with M = Rx · Ry (row-major).
                let (a, b) = (rx(self.mount_rx[i]), ry(self.mount_ry[i]));
                let mut mm = [[0.0; 3]; 3];
                for r in 0..3 {
                    for c in 0..3 {
                        mm[r][c] = (0..3).map(|k| a[r][k] * b[k][c]).sum();
                    }
                }
                let old = arm.base_frame;
                for j in 0..3 {
                    for row in 0..3 {
                        arm.base_frame[j][row] = (0..3).map(|k| old[k][row] * mm[k][j]).sum();
                    }
                }
            }
        }
        out
    }

    /// `setup` with the set-up errors applied.
    pub fn apply_setup(&self, setup: &Setup) -> Setup {
        setup.with_errors([self.dl1, self.dl2], [self.dphiz1, self.dphiz2])
    }
}

/// Which parameters are estimated, in column order of Φ.
#[derive(Debug, Clone, PartialEq)]
pub struct Selection(pub Vec<ParamId>);

impl Selection {
    /// The paper's eight: Δz1 … Δz6, Δl1, Δφz2.
    pub fn paper() -> Selection {
        let mut v: Vec<ParamId> = (0..6).map(ParamId::Dz).collect();
        v.extend([ParamId::Dl1, ParamId::Dphiz2]);
        Selection(v)
    }

    /// From ERRORS.toml keys (`dz`, `dl1`, `dl2`, `dphiz1`, `dphiz2`, `mount_rx`,
    /// `mount_ry`; an array key selects all six arms).
    pub fn from_keys<S: AsRef<str>>(keys: &[S]) -> Result<Selection, CalibrationError> {
        let mut v = Vec::new();
        for k in keys {
            match k.as_ref().trim() {
                "dz" => v.extend((0..6).map(ParamId::Dz)),
                "dl1" => v.push(ParamId::Dl1),
                "dl2" => v.push(ParamId::Dl2),
                "dphiz1" => v.push(ParamId::Dphiz1),
                "dphiz2" => v.push(ParamId::Dphiz2),
                "mount_rx" => v.extend((0..6).map(ParamId::MountRx)),
                "mount_ry" => v.extend((0..6).map(ParamId::MountRy)),
                other => {
                    return Err(CalibrationError::UnknownParameter(other.to_string()));
                }
            }
        }
        let mut seen = std::collections::HashSet::new();
        v.retain(|p| seen.insert(*p));
        if v.is_empty() {
            return Err(CalibrationError::EmptySelection);
        }
        Ok(Selection(v))
    }

    /// Number of parameters d.
    pub fn len(&self) -> usize {
        self.0.len()
    }

    /// Whether nothing is selected.
    pub fn is_empty(&self) -> bool {
        self.0.is_empty()
    }

    /// The selected values of `p`.
    pub fn values(&self, p: &Parameters) -> Vec<f64> {
        self.0.iter().map(|id| id.get(p)).collect()
    }

    /// `p` with `delta` added to the selected parameters.
    pub fn add(&self, p: &Parameters, delta: &[f64]) -> Parameters {
        let mut out = *p;
        for (id, d) in self.0.iter().zip(delta) {
            *id.get_mut(&mut out) += d;
        }
        out
    }

    /// A [`Parameters`] holding `values` for the selected parameters, zero elsewhere.
    pub fn to_parameters(&self, values: &[f64]) -> Parameters {
        self.add(&Parameters::default(), values)
    }
}

/// Why a simulation or calibration failed.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum CalibrationError {
    /// The kinematics failed at a pose (row numbers are 1-based).
    #[error("pose {row}: {what}: {message}")]
    Kinematics {
        /// 1-based pose / measurement row.
        row: usize,
        /// What was being computed.
        what: String,
        /// The kinematics error.
        message: String,
    },
    /// The set-up model failed at a pose.
    #[error("pose {row}: {source}")]
    Measure {
        /// 1-based pose / measurement row.
        row: usize,
        /// The set-up error.
        source: MeasureError,
    },
    /// A parameter key is not known.
    #[error("unknown parameter '{0}' (known: dz, dl1, dl2, dphiz1, dphiz2, mount_rx, mount_ry)")]
    UnknownParameter(String),
    /// No parameters selected.
    #[error("no parameters selected")]
    EmptySelection,
    /// Fewer equations than unknowns.
    #[error(
        "{rows} equations (4 per pose, 6 with the six-DOF set-up) for {params} parameters: give more poses"
    )]
    TooFewRows {
        /// 4N (6N).
        rows: usize,
        /// d.
        params: usize,
    },
    /// The requested rank is impossible.
    #[error("rank {requested} requested but only {available} singular values exist")]
    BadRank {
        /// Requested.
        requested: usize,
        /// Available.
        available: usize,
    },
    /// The SVD failed or produced non-finite numbers.
    #[error("the SVD of the weighted regression matrix failed: {0}")]
    Svd(String),
    /// The six-DOF set-up needs PSD 3's readings, which a measurement lacks.
    #[error("pose {row}: no PSD 3 readings (y3, z3), which the six-DOF set-up needs")]
    MissingThird {
        /// 1-based pose / measurement row.
        row: usize,
    },
}

/// One measurement: the set-points sent and what the PSDs read.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Measurement {
    /// The commanded pose.
    pub commanded: Pose,
    /// Actuator set-points (encoder readings), m.
    pub setpoints: [f64; 6],
    /// PSD readings [x1, y1, x2, y2], m.
    pub readings: [f64; 4],
    /// PSD 3's readings [y3, z3] (m) of the six-DOF set-up, if it was used.
    pub readings3: Option<[f64; 2]>,
}

impl Measurement {
    /// The readings as [`Setup::all_readings`] lays them out (y3, z3 zero if absent).
    pub fn all_readings(&self) -> [f64; 6] {
        let r = self.readings;
        let r3 = self.readings3.unwrap_or([0.0; 2]);
        [r[0], r[1], r[2], r[3], r3[0], r3[1]]
    }
}

/// Noise of a simulation.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Noise {
    /// Seed of the Gaussian generator.
    pub seed: u64,
    /// Multiplies the set-up's PSD noise; encoders are quantised when > 0.
    pub scale: f64,
}

/// The paper trajectory (section 4.4): the four corners (±`half`, ±`half`) of the task
/// space, at each the neutral orientation and ±`angle` about x and about y (20 poses).
pub fn paper_trajectory(half: f64, angle: f64) -> Vec<Pose> {
    let mut out = Vec::with_capacity(20);
    for (sx, sy) in [(1.0, 1.0), (-1.0, 1.0), (-1.0, -1.0), (1.0, -1.0)] {
        let (x, y) = (sx * half, sy * half);
        for (a, b) in [
            (0.0, 0.0),
            (angle, 0.0),
            (-angle, 0.0),
            (0.0, angle),
            (0.0, -angle),
        ] {
            out.push(Pose::new(x, y, 0.0, a, b, 0.0));
        }
    }
    out
}

fn kin_err(row: usize, what: &str, e: impl std::fmt::Display) -> CalibrationError {
    CalibrationError::Kinematics {
        row,
        what: what.to_string(),
        message: e.to_string(),
    }
}

/// The nominal model that commands the set-points of a simulation.
#[derive(Debug, Clone, Copy)]
pub struct Commanding<'a> {
    /// The nominal manipulator.
    pub manipulator: &'a Manipulator,
    /// Its model.
    pub model: Model,
    /// The free mirror's pose shift, for a model of the free mirror.
    pub free_mirror: Option<&'a FreeMirror>,
}

/// Simulated measurements: set-points from `nominal`'s inverse (`model`) of each
/// commanded pose (of its held pose when `nominal` has a free mirror's shift), the attained pose from `truth` at those set-points (e.g. the forward
/// kinematics of a manipulator with injected errors), readings from `setup` with
/// `errors`' set-up errors plus Gaussian noise. With noise on, the recorded set-points
/// are the encoder readings: the commanded ones quantised to the encoder resolution.
/// With a third sensor in `setup` PSD 3's readings are recorded too; its noise comes
/// from a second generator (seed `seed` XOR a constant), so that x1 … y2 are the same as
/// the two-PSD simulation's with the same seed.
pub fn simulate(
    nominal: Commanding<'_>,
    truth: &dyn Fn(&[f64; 6]) -> Result<Pose, String>,
    setup: &Setup,
    errors: &Parameters,
    poses: &[Pose],
    noise: Option<Noise>,
) -> Result<Vec<Measurement>, CalibrationError> {
    let true_setup = errors.apply_setup(setup);
    let mut rng = noise.map(|n| Gaussian::new(n.seed));
    let mut rng3 = noise.map(|n| Gaussian::new(n.seed ^ 0x5053_4433_5053_4433));
    let scale = noise.map_or(0.0, |n| n.scale);
    let mut out = Vec::with_capacity(poses.len());
    for (i, pose) in poses.iter().enumerate() {
        let row = i + 1;
        // with a free-mirror shift the nominal model is told the held pose whose
        // release lands the mirror at `pose`
        let target = match nominal.free_mirror {
            Some(f) => f
                .held_pose(pose)
                .map_err(|e| kin_err(row, "free-mirror pose shift", e))?,
            None => *pose,
        };
        let q = nominal
            .manipulator
            .inverse(nominal.model, &target)
            .map_err(|e| kin_err(row, "nominal inverse kinematics", e))?;
        // The actuators reach the commanded set-points; their encoders report them
        // quantised, which is what the measurement records (a uniform error of ±res/2).
        let mut recorded = q;
        if scale > 0.0 && setup.encoder_resolution > 0.0 {
            for v in &mut recorded {
                *v = (*v / setup.encoder_resolution).round() * setup.encoder_resolution;
            }
        }
        let attained = truth(&q).map_err(|e| kin_err(row, "true forward kinematics", e))?;
        let mut readings = true_setup
            .readings(&attained)
            .map_err(|source| CalibrationError::Measure { row, source })?;
        if let Some(rng) = rng.as_mut() {
            for (k, r) in readings.iter_mut().enumerate() {
                *r += scale * setup.noise[k / 2] * rng.normal();
            }
        }
        let readings3 = match true_setup.third {
            Some(t) => {
                let mut r3 = true_setup
                    .readings3(&attained)
                    .map_err(|source| CalibrationError::Measure { row, source })?;
                if let Some(rng) = rng3.as_mut() {
                    for r in &mut r3 {
                        *r += scale * t.noise * rng.normal();
                    }
                }
                Some(r3)
            }
            None => None,
        };
        out.push(Measurement {
            commanded: *pose,
            setpoints: recorded,
            readings,
            readings3,
        });
    }
    Ok(out)
}

/// Row weights (x, y vs a, b) and per-column weights of Φ.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Weights {
    /// Weight of the x, y rows (the a, b rows have weight 1), rad/m.
    pub translation: f64,
    /// Column weight per parameter kind (Δz is 1).
    pub kinds: Vec<(Kind, f64)>,
}

impl Weights {
    /// All ones.
    pub fn unit(selection: &Selection) -> Weights {
        Weights::with(selection, |_| 1.0)
    }

    /// Translation weight 1, column weights expected error / expected Δz (Φ D is then
    /// the sensitivity to an error of the expected size, per 100 µm).
    pub fn expected(selection: &Selection) -> Weights {
        Weights::with(selection, |id| id.expected() / EXPECTED_DZ)
    }

    fn with(selection: &Selection, f: impl Fn(ParamId) -> f64) -> Weights {
        let mut kinds: Vec<(Kind, f64)> = Vec::new();
        for id in &selection.0 {
            if !kinds.iter().any(|(k, _)| *k == id.kind()) {
                kinds.push((id.kind(), f(*id)));
            }
        }
        Weights {
            translation: 1.0,
            kinds,
        }
    }

    /// The column weight of `id`.
    pub fn column(&self, id: ParamId) -> f64 {
        self.kinds
            .iter()
            .find(|(k, _)| *k == id.kind())
            .map_or(1.0, |(_, w)| *w)
    }
}

/// Singular value decomposition of a weighted Φ.
#[derive(Debug, Clone)]
pub struct Decomposition {
    /// U (4N × d).
    pub u: Mat<f64>,
    /// Singular values, descending.
    pub s: Vec<f64>,
    /// V (d × d), columns = right singular vectors in weighted units.
    pub v: Mat<f64>,
}

impl Decomposition {
    /// The SVD of `a`.
    pub fn of(a: &Mat<f64>) -> Result<Decomposition, CalibrationError> {
        let svd = a
            .thin_svd()
            .map_err(|e| CalibrationError::Svd(format!("{e:?}")))?;
        let s: Vec<f64> = svd.S().column_vector().iter().copied().collect();
        if !s.iter().all(|v| v.is_finite()) {
            return Err(CalibrationError::Svd("non-finite singular values".into()));
        }
        Ok(Decomposition {
            u: svd.U().to_owned(),
            s,
            v: svd.V().to_owned(),
        })
    }

    /// σ_max / σ_min (∞ if σ_min = 0).
    pub fn condition_number(&self) -> f64 {
        let (max, min) = (self.s[0], *self.s.last().unwrap_or(&0.0));
        if min > 0.0 { max / min } else { f64::INFINITY }
    }

    /// Number of singular values above `rtol` × σ_max.
    pub fn rank(&self, rtol: f64) -> usize {
        self.s.iter().filter(|&&v| v > rtol * self.s[0]).count()
    }

    /// V_k S_k⁻¹ U_kᵀ b with the `k` largest singular values.
    pub fn solve(&self, b: &[f64], k: usize) -> Vec<f64> {
        let d = self.v.nrows();
        let mut out = vec![0.0; d];
        for j in 0..k {
            let c: f64 = (0..b.len()).map(|i| self.u[(i, j)] * b[i]).sum::<f64>() / self.s[j];
            for (r, o) in out.iter_mut().enumerate() {
                *o += self.v[(r, j)] * c;
            }
        }
        out
    }
}

/// Condition number of W Φ D for the given weights (rows laid out as `kind`'s).
pub fn weighted_condition(
    phi: &Mat<f64>,
    kind: SetupKind,
    selection: &Selection,
    weights: &Weights,
) -> f64 {
    match Decomposition::of(&weighted(phi, kind, selection, weights)) {
        Ok(d) => d.condition_number(),
        Err(_) => f64::INFINITY,
    }
}

/// W Φ D, the rows of Φ laid out per pose as `kind`'s coordinates (x, y, a, b for two
/// PSDs; x, y, a, b, z, c for six-DOF; the translation rows get w_t).
pub fn weighted(
    phi: &Mat<f64>,
    kind: SetupKind,
    selection: &Selection,
    weights: &Weights,
) -> Mat<f64> {
    let m = kind.rows();
    Mat::from_fn(phi.nrows(), phi.ncols(), |i, j| {
        let w = if kind.is_translation(i % m) {
            weights.translation
        } else {
            1.0
        };
        w * phi[(i, j)] * weights.column(selection.0[j])
    })
}

/// Weights minimising cond(W Φ D): coordinate descent (4 sweeps) over the translation
/// row weight and each non-Δz column weight, each by a scan over powers of 2 then a
/// golden-section refinement of log₂ w within ±1. The translation weight is searched
/// over 2⁻²⁰ … 2²⁰; a column weight only within 2⁻⁸ … 2⁸ times its
/// [`Weights::expected`] value, so that a column with no effect (a rank deficiency) is
/// not blown up to hide it.
pub fn optimal_weights(phi: &Mat<f64>, kind: SetupKind, selection: &Selection) -> Weights {
    let start = Weights::expected(selection);
    let mut w = start.clone();
    let n = 1 + w.kinds.len();
    let get = |w: &Weights, c: usize| {
        if c == 0 {
            w.translation
        } else {
            w.kinds[c - 1].1
        }
    };
    let set = |w: &mut Weights, c: usize, v: f64| {
        if c == 0 {
            w.translation = v
        } else {
            w.kinds[c - 1].1 = v
        }
    };
    for _sweep in 0..4 {
        for c in 0..n {
            if c > 0 && w.kinds[c - 1].0 == Kind::Dz {
                continue;
            }
            let cond_at = |w: &Weights, e: f64| {
                let mut t = w.clone();
                set(&mut t, c, e.exp2());
                weighted_condition(phi, kind, selection, &t)
            };
            let (e0, span) = if c == 0 {
                (0.0, 20)
            } else {
                (start.kinds[c - 1].1.log2(), 8)
            };
            let cur = get(&w, c).log2();
            let mut best = (cur, cond_at(&w, cur));
            for k in -span..=span {
                let e = e0 + k as f64;
                let v = cond_at(&w, e);
                if v < best.1 {
                    best = (e, v);
                }
            }
            let (lo0, hi0) = (e0 - span as f64, e0 + span as f64);
            let (mut lo, mut hi) = ((best.0 - 1.0).max(lo0), (best.0 + 1.0).min(hi0));
            let g = 0.5 * (5f64.sqrt() - 1.0);
            for _ in 0..30 {
                let m1 = hi - g * (hi - lo);
                let m2 = lo + g * (hi - lo);
                if cond_at(&w, m1) < cond_at(&w, m2) {
                    hi = m2;
                } else {
                    lo = m1;
                }
            }
            let e = 0.5 * (lo + hi);
            let e = if cond_at(&w, e) < best.1 { e } else { best.0 };
            set(&mut w, c, e.exp2());
        }
    }
    w
}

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
    pub update: Parameters,
    /// max_j |Δθ_j| / expected error_j.
    pub scaled_update: f64,
}

/// Options of [`Problem::calibrate`].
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
    /// [`Problem::calibrate_robust`]; each row of W Φ D and W ε is scaled by its square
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

/// The outcome of [`Problem::calibrate`].
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Calibration {
    /// The estimated parameters (initial + all updates).
    pub estimate: Parameters,
    /// Standard deviations of the selected parameters (0 for the others).
    pub std: Parameters,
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
    pub fn value_of(&self, selection: &Selection, p: &Parameters) -> f64 {
        selection
            .0
            .iter()
            .zip(&self.coefficients)
            .map(|(id, (_, c))| c * id.get(p))
            .sum()
    }
}

/// Mean, maximum and RMS of |ε| of x, y (m) and a, b (rad) over the poses.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct ErrorStats {
    /// Mean |ε| of x, y, a, b.
    pub mean: [f64; 4],
    /// Maximum |ε| of x, y, a, b.
    pub max: [f64; 4],
    /// RMS of ε of x, y, a, b.
    pub rms: [f64; 4],
    /// The same of z (m) and c (rad) (six-DOF set-up).
    pub zc: Option<ZcStats>,
}

/// Mean, maximum and RMS of |ε| of z (m) and c (rad), which only the six-DOF set-up
/// measures.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct ZcStats {
    /// Mean |ε| of z, c.
    pub mean: [f64; 2],
    /// Maximum |ε| of z, c.
    pub max: [f64; 2],
    /// RMS of ε of z, c.
    pub rms: [f64; 2],
}

/// The statistics of a residual laid out as [`Problem::residual`] (per pose x, y, a, b
/// and, for [`SetupKind::SixDof`], z, c).
pub fn error_stats(eps: &[f64], kind: SetupKind) -> ErrorStats {
    let m = kind.rows();
    let n = (eps.len() / m).max(1) as f64;
    let mut mean = [0.0; 6];
    let mut max = [0.0f64; 6];
    let mut rms = [0.0; 6];
    for row in eps.chunks(m) {
        for k in 0..row.len() {
            mean[k] += row[k].abs() / n;
            max[k] = max[k].max(row[k].abs());
            rms[k] += row[k] * row[k] / n;
        }
    }
    let rms = rms.map(f64::sqrt);
    ErrorStats {
        mean: [mean[0], mean[1], mean[2], mean[3]],
        max: [max[0], max[1], max[2], max[3]],
        rms: [rms[0], rms[1], rms[2], rms[3]],
        zc: (m == 6).then_some(ZcStats {
            mean: [mean[4], mean[5]],
            max: [max[4], max[5]],
            rms: [rms[4], rms[5]],
        }),
    }
}

/// Observability indices of a set of poses from the singular values σ_1 ≥ … ≥ σ_n of
/// the (weighted) identification Jacobian and the number of poses m.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Observability {
    /// O1 (Borm–Menq): (σ_1 ⋯ σ_n)^(1/n) / √m; larger is better.
    pub o1: f64,
    /// O3: σ_n / σ_1, the inverse condition number; larger is better.
    pub o3: f64,
    /// O4 (noise amplification, Nahvi–Hollerbach): σ_n² / σ_1; larger is better.
    pub o4: f64,
}

/// The indices of [`Observability`] of singular values `s` (descending) of `poses` poses.
pub fn observability(s: &[f64], poses: usize) -> Observability {
    let (max, min) = (
        s.first().copied().unwrap_or(0.0),
        s.last().copied().unwrap_or(0.0),
    );
    let o1 = if s.is_empty() || min <= 0.0 {
        0.0
    } else {
        (s.iter().map(|v| v.ln()).sum::<f64>() / s.len() as f64).exp()
            / (poses.max(1) as f64).sqrt()
    };
    Observability {
        o1,
        o3: if max > 0.0 { min / max } else { 0.0 },
        o4: if max > 0.0 { min * min / max } else { 0.0 },
    }
}

/// The two-sided 95 % quantile of Student's t with `dof` degrees of freedom
/// (Cornish–Fisher expansion about the normal 1.959964; within 1e-3 for dof ≥ 3).
pub fn t_quantile_95(dof: usize) -> f64 {
    let z: f64 = 1.959_963_984_540_054;
    let n = dof.max(1) as f64;
    z + (z.powi(3) + z) / (4.0 * n)
        + (5.0 * z.powi(5) + 16.0 * z.powi(3) + 3.0 * z) / (96.0 * n * n)
        + (3.0 * z.powi(7) + 19.0 * z.powi(5) + 17.0 * z.powi(3) - 15.0 * z) / (384.0 * n.powi(3))
}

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

fn scale_rows(mut a: Mat<f64>, rw: Option<&[f64]>) -> Mat<f64> {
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

fn scale_vec(mut v: Vec<f64>, rw: Option<&[f64]>) -> Vec<f64> {
    if let Some(rw) = rw {
        for (x, w) in v.iter_mut().zip(rw) {
            *x *= w.sqrt();
        }
    }
    v
}

/// The outcome of [`Problem::calibrate_robust`].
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

/// A calibration problem: model, set-up, selection and measurements.
pub struct Problem<'a> {
    /// The nominal parameters (errors are applied on top).
    pub nominal: &'a Manipulator,
    /// The model evaluated.
    pub model: Model,
    /// The nominal set-up (used for reconstruction).
    pub setup: Setup,
    /// The estimated parameters.
    pub selection: Selection,
    /// The measurements.
    pub measurements: &'a [Measurement],
    /// The free mirror's pose shift added to the model's forward kinematics (a
    /// free-mirror truth, see [`crate::free_mirror`]); `None`: the model's pose as is.
    pub free_mirror: Option<FreeMirror>,
    measured: Vec<[f64; 6]>,
}

impl<'a> Problem<'a> {
    /// Reconstructs the measured x, y, a, b (and with a third sensor in `setup`, z, c)
    /// of every measurement. With the six-DOF set-up every measurement needs PSD 3's
    /// readings; with two PSDs they are ignored.
    pub fn new(
        nominal: &'a Manipulator,
        model: Model,
        setup: Setup,
        selection: Selection,
        measurements: &'a [Measurement],
    ) -> Result<Problem<'a>, CalibrationError> {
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
        Ok(Problem {
            nominal,
            model,
            setup,
            selection,
            measurements,
            free_mirror: None,
            measured,
        })
    }

    /// The problem with the model's poses shifted by `free_mirror` (when `Some`).
    pub fn with_free_mirror(mut self, free_mirror: Option<FreeMirror>) -> Self {
        self.free_mirror = free_mirror;
        self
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
    /// [`Problem::measured`]. The PSDs are taken as unbounded here: a measured spot was
    /// on the sensor, and a model (or a finite-difference step) may place it a little
    /// beyond the edge.
    pub fn predict(&self, p: &Parameters) -> Result<Vec<[f64; 6]>, CalibrationError> {
        let m = p.apply(self.nominal);
        let mut setup = p.apply_setup(&self.setup);
        setup.half_size = f64::INFINITY;
        if let Some(t) = setup.third.as_mut() {
            t.half_size = f64::INFINITY;
        }
        self.measurements
            .iter()
            .enumerate()
            .map(|(i, meas)| {
                let row = i + 1;
                let mut pose = m
                    .forward(self.model, &meas.setpoints)
                    .map_err(|e| kin_err(row, "model forward kinematics", e))?;
                if let Some(f) = &self.free_mirror {
                    pose = f
                        .free_pose(&pose)
                        .map_err(|e| kin_err(row, "free-mirror pose shift", e))?;
                }
                let r = setup
                    .all_readings(&pose)
                    .map_err(|source| CalibrationError::Measure { row, source })?;
                self.setup
                    .measure(&r)
                    .map_err(|source| CalibrationError::Measure { row, source })
            })
            .collect()
    }

    /// ε = measured − predicted, 4N (per pose x, y, a, b) or 6N (x, y, a, b, z, c).
    pub fn residual(&self, p: &Parameters) -> Result<Vec<f64>, CalibrationError> {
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
    pub fn jacobian(&self, p: &Parameters, step_factor: f64) -> Result<Mat<f64>, CalibrationError> {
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

    fn weighted_rows(&self, eps: &[f64], w: &Weights) -> Vec<f64> {
        let (kind, m) = (self.kind(), self.rows_per_pose());
        eps.iter()
            .enumerate()
            .map(|(i, e)| {
                if kind.is_translation(i % m) {
                    w.translation * e
                } else {
                    *e
                }
            })
            .collect()
    }

    /// W Φ D of this problem's layout.
    pub fn weighted(&self, phi: &Mat<f64>, weights: &Weights) -> Mat<f64> {
        weighted(phi, self.kind(), &self.selection, weights)
    }

    fn unscale(&self, theta_w: &[f64], w: &Weights) -> Vec<f64> {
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
        p: &Parameters,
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
            let q = self
                .nominal
                .inverse(self.model, &Pose::NEUTRAL)
                .map_err(|_| ())?;
            let base = p
                .apply(self.nominal)
                .forward(self.model, &q)
                .map_err(|_| ())?;
            let moved = self
                .selection
                .add(p, &v.iter().map(|c| 10.0 * c).collect::<Vec<_>>());
            let m = moved
                .apply(self.nominal)
                .forward(self.model, &q)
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
        p: &Parameters,
        weights: &Weights,
        step_factor: f64,
        check: Option<&Problem>,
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

    /// Iterated truncated-SVD least squares from `initial`.
    pub fn calibrate(
        &self,
        initial: &Parameters,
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
        let mut last: Option<(Decomposition, usize, usize)> = None;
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
            last = Some((dec, rank, kept));
            if scaled < options.tolerance {
                converged = true;
                break;
            }
        }
        let w = weights.unwrap_or_else(|| Weights::unit(&self.selection));
        let (dec, rank, kept) = last.expect("at least one iteration");
        let eps = self.residual(&p)?;
        let final_stats = self.error_stats(&eps);
        let ew = scale_vec(self.weighted_rows(&eps, &w), options.row_weights.as_deref());
        let dof = (rows - kept).max(1) as f64;
        let sigma2 = ew.iter().map(|v| v * v).sum::<f64>() / dof;
        // The four (six) rows of a pose share its PSD readings (x and b both come from
        // x1, x2), so their errors are correlated: pool the m × m covariance of the
        // weighted residual per pose (unbiased: trace = m σ̂²) and propagate it
        // (sandwich).
        let mut cov = [[0.0; 6]; 6];
        for e in ew.chunks(m) {
            for a in 0..m {
                for b in 0..m {
                    cov[a][b] += e[a] * e[b] * m as f64 / dof;
                }
            }
        }
        // var of g · (W ε) for a gradient g (mN) given per pose.
        let var_of = |g: &dyn Fn(usize) -> f64| -> f64 {
            let mut v = 0.0;
            for i in 0..rows / m {
                for a in 0..m {
                    for b in 0..m {
                        v += g(m * i + a) * cov[a][b] * g(m * i + b);
                    }
                }
            }
            v.max(0.0)
        };
        let std: Vec<f64> = self
            .selection
            .0
            .iter()
            .enumerate()
            .map(|(r, id)| {
                // θ′_r = Σ_j v_rj / σ_j u_jᵀ (W ε)
                let g = |row: usize| {
                    (0..kept)
                        .map(|j| dec.v[(r, j)] / dec.s[j] * dec.u[(row, j)])
                        .sum::<f64>()
                };
                w.column(*id) * var_of(&g).sqrt()
            })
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
                    std: var_of(&|row: usize| dec.u[(row, j)]).sqrt() / dec.s[j],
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
            identified,
        })
    }

    /// Iteratively reweighted (Huber) calibration: starting from `options`' calibration,
    /// each equation gets the weight min(1, k / u) with u = |W ε| / s, s = 1.4826 ×
    /// median |W ε| (a robust σ), and the calibration is repeated with these weights
    /// until they change by less than 1e-6 (at most 30 times). An outlier (e.g. a spot
    /// near a PSD edge read wrongly) then pulls the estimate little, and its
    /// standardised residual u stays large, flagging it. k = 1.345 gives 95 % efficiency
    /// for Gaussian errors.
    pub fn calibrate_robust(
        &self,
        initial: &Parameters,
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
            let mut abs: Vec<f64> = ew.iter().map(|v| v.abs()).collect();
            abs.sort_by(f64::total_cmp);
            let median = if abs.is_empty() {
                0.0
            } else if abs.len() % 2 == 1 {
                abs[abs.len() / 2]
            } else {
                0.5 * (abs[abs.len() / 2 - 1] + abs[abs.len() / 2])
            };
            scale = (1.4826 * median).max(f64::MIN_POSITIVE);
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

    /// Leave-one-out prediction errors at `p` keeping `kept` singular values: for each
    /// pose, one truncated Gauss–Newton step from `p` fitted to the other poses, and the
    /// held-out pose's residual after it, linearised (ε_i − Φ_i Δθ). With `p` the
    /// converged estimate of all poses this is the usual linearised cross-validation.
    /// Returns the 4N (6N) held-out residuals (per pose x, y, a, b (, z, c); m, rad).
    pub fn leave_one_out(
        &self,
        p: &Parameters,
        weights: &Weights,
        step_factor: f64,
        kept: usize,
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
        let phi_w = self.weighted(&phi, weights);
        let eps_w = self.weighted_rows(&eps, weights);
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

    /// RMS of W ε.
    pub fn weighted_rms(&self, eps: &[f64], weights: &Weights) -> f64 {
        let e = self.weighted_rows(eps, weights);
        (e.iter().map(|v| v * v).sum::<f64>() / e.len().max(1) as f64).sqrt()
    }

    /// Calibrations keeping k = 1 … `max_kept` singular values (each iterated to
    /// convergence from `initial` with `options`' other settings), each checked on the
    /// poses of `check` or, without it, by [`Problem::leave_one_out`] on these poses.
    pub fn rank_scan(
        &self,
        initial: &Parameters,
        options: &Options,
        max_kept: usize,
        check: Option<&Problem>,
    ) -> Result<Vec<RankPoint>, CalibrationError> {
        let mut out = Vec::with_capacity(max_kept);
        for k in 1..=max_kept.min(self.selection.len()) {
            let opts = Options {
                rank: Some(k),
                ..options.clone()
            };
            let cal = self.calibrate(initial, &opts)?;
            let fit = self.residual(&cal.estimate)?;
            let fit_norm = self.weighted_rms(&fit, &cal.weights);
            let held = match check {
                Some(c) => c.residual(&cal.estimate)?,
                None => self.leave_one_out(&cal.estimate, &cal.weights, options.step_factor, k)?,
            };
            let check_norm = match check {
                Some(c) => c.weighted_rms(&held, &cal.weights),
                None => self.weighted_rms(&held, &cal.weights),
            };
            out.push(RankPoint {
                kept: k,
                fit_norm,
                check_norm,
                check: error_stats(&held, self.kind()),
                calibration: cal,
            });
        }
        Ok(out)
    }
}

/// What [`plan_poses`] maximises.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
pub enum PlanCriterion {
    /// The smallest singular value of W Φ D (E-optimal: the worst-determined
    /// combination, the observability index O3's numerator).
    MinSingularValue,
    /// log det(Φᵀ W² Φ) (D-optimal: the volume of the confidence ellipsoid).
    LogDet,
}

/// The outcome of [`plan_poses`].
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Plan {
    /// Indices of the chosen candidates, in candidate order.
    pub chosen: Vec<usize>,
    /// Singular values of W Φ D over the chosen poses, descending.
    pub singular_values: Vec<f64>,
    /// Their ratio max / min.
    pub condition_number: f64,
    /// The criterion's value (σ_min, or log det).
    pub value: f64,
    /// Exchanges made after the greedy start.
    pub exchanges: usize,
}

fn gram(blocks: &[Mat<f64>], set: &[usize], d: usize) -> nalgebra::DMatrix<f64> {
    let mut g = nalgebra::DMatrix::<f64>::zeros(d, d);
    for &i in set {
        add_block(&mut g, &blocks[i], 1.0);
    }
    g
}

fn add_block(g: &mut nalgebra::DMatrix<f64>, b: &Mat<f64>, sign: f64) {
    let d = g.nrows();
    for r in 0..b.nrows() {
        for i in 0..d {
            let bi = b[(r, i)];
            for j in 0..d {
                g[(i, j)] += sign * bi * b[(r, j)];
            }
        }
    }
}

fn criterion_of(g: &nalgebra::DMatrix<f64>, c: PlanCriterion, ridge: f64) -> f64 {
    let mut g = g.clone();
    for i in 0..g.nrows() {
        g[(i, i)] += ridge;
    }
    let ev = g.symmetric_eigenvalues();
    match c {
        PlanCriterion::MinSingularValue if ridge == 0.0 => ev
            .iter()
            .copied()
            .fold(f64::INFINITY, f64::min)
            .max(0.0)
            .sqrt(),
        // With a ridge (the greedy start, fewer rows than parameters) both use log det.
        _ => ev
            .iter()
            .map(|&l| if l > 0.0 { l.ln() } else { f64::NEG_INFINITY })
            .sum(),
    }
}

/// Chooses `count` of the candidate poses, each given as its 4 × d block of the
/// weighted identification Jacobian W Φ D, maximising `criterion`: a greedy start
/// (adding the best candidate one at a time; log det with a small ridge while the set
/// cannot yet determine every parameter), then exchanges (Fedorov: replace a chosen pose
/// by a candidate while that improves the criterion by more than 1e-9 relative).
pub fn plan_poses(
    blocks: &[Mat<f64>],
    count: usize,
    criterion: PlanCriterion,
) -> Result<Plan, CalibrationError> {
    let d = blocks.first().map_or(0, |b| b.ncols());
    if d == 0 {
        return Err(CalibrationError::EmptySelection);
    }
    let per = blocks[0].nrows();
    if count > blocks.len() || per * count < d {
        return Err(CalibrationError::TooFewRows {
            rows: per * count.min(blocks.len()),
            params: d,
        });
    }
    let full = gram(blocks, &(0..blocks.len()).collect::<Vec<_>>(), d);
    let scale = (0..d).map(|i| full[(i, i)]).fold(0.0, f64::max) / blocks.len() as f64;
    let ridge = 1e-9 * scale.max(f64::MIN_POSITIVE);
    let mut chosen: Vec<usize> = Vec::with_capacity(count);
    let mut g = nalgebra::DMatrix::<f64>::zeros(d, d);
    while chosen.len() < count {
        let mut best: Option<(usize, f64)> = None;
        for c in 0..blocks.len() {
            if chosen.contains(&c) {
                continue;
            }
            let mut t = g.clone();
            add_block(&mut t, &blocks[c], 1.0);
            let v = criterion_of(&t, PlanCriterion::LogDet, ridge);
            if best.is_none_or(|(_, b)| v > b) {
                best = Some((c, v));
            }
        }
        let (c, _) = best.expect("count ≤ candidates");
        add_block(&mut g, &blocks[c], 1.0);
        chosen.push(c);
    }
    let mut current = criterion_of(&g, criterion, 0.0);
    let mut exchanges = 0;
    for _pass in 0..50 {
        let mut improved = false;
        for k in 0..chosen.len() {
            let mut base = g.clone();
            add_block(&mut base, &blocks[chosen[k]], -1.0);
            let mut best: Option<(usize, f64)> = None;
            for c in 0..blocks.len() {
                if chosen.contains(&c) {
                    continue;
                }
                let mut t = base.clone();
                add_block(&mut t, &blocks[c], 1.0);
                let v = criterion_of(&t, criterion, 0.0);
                if best.is_none_or(|(_, b)| v > b) {
                    best = Some((c, v));
                }
            }
            if let Some((c, v)) = best
                && v > current + 1e-9 * current.abs().max(1e-300)
            {
                chosen[k] = c;
                g = base;
                add_block(&mut g, &blocks[c], 1.0);
                current = v;
                exchanges += 1;
                improved = true;
            }
        }
        if !improved {
            break;
        }
    }
    chosen.sort_unstable();
    let n: usize = chosen.iter().map(|&i| blocks[i].nrows()).sum();
    let mut a = Mat::<f64>::zeros(n, d);
    let mut r0 = 0;
    for &i in &chosen {
        for r in 0..blocks[i].nrows() {
            for c in 0..d {
                a[(r0 + r, c)] = blocks[i][(r, c)];
            }
        }
        r0 += blocks[i].nrows();
    }
    let dec = Decomposition::of(&a)?;
    Ok(Plan {
        chosen,
        condition_number: dec.condition_number(),
        singular_values: dec.s,
        value: current,
        exchanges,
    })
}

impl Problem<'_> {
    /// The rows of W Φ D at `p` per pose (4 × d each, 6 × d with the six-DOF set-up).
    pub fn weighted_blocks(
        &self,
        p: &Parameters,
        weights: &Weights,
        step_factor: f64,
    ) -> Result<Vec<Mat<f64>>, CalibrationError> {
        let phi = self.weighted(&self.jacobian(p, step_factor)?, weights);
        let d = phi.ncols();
        let m = self.rows_per_pose();
        Ok((0..self.measurements.len())
            .map(|i| Mat::from_fn(m, d, |r, c| phi[(m * i + r, c)]))
            .collect())
    }
}
