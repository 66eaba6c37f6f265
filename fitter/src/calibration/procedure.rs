//! The calibration procedure of `flexfit calibrate`, from an identification problem to
//! the reported estimate: weights, the identifiability check, the rank choice
//! (cross-validated, or as asked), optional robust reweighting, the estimate's
//! statistics and the checks on held-out poses.

use super::{
    Calibration, CalibrationError, Combination, Decomposition, ErrorStats, GeometricErrors,
    Identification, Observability, Options, RankPoint, Robust, Weights, choose_rank, median_abs,
    observability, optimal_weights, t_quantile_95,
};

/// Huber's tuning constant (95 % efficiency for Gaussian errors).
pub const HUBER_K: f64 = 1.345;

/// A pose is flagged as an outlier when one of its equations is beyond this many robust
/// standard deviations (with `--robust`).
pub const OUTLIER_SIGMAS: f64 = 4.0;

/// Without robust reweighting, a pose whose residual is beyond this many robust standard
/// deviations is reported as a warning.
pub const WARNING_SIGMAS: f64 = 5.0;

/// What is asked of the procedure.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct Request {
    /// Keep this many singular values instead of the cross-validated choice.
    pub rank: Option<usize>,
    /// Reweight the equations (Huber, iteratively) and flag outlier poses.
    pub robust: bool,
}

/// Where a failure happened: the calibration poses or the held-out ones.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Poses {
    /// The calibration poses.
    Calibration,
    /// The held-out poses of the validation set.
    HeldOut,
}

/// Why the procedure failed.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ProcedureError {
    /// The poses cannot identify the parameters: the combinations of the singular values
    /// below the numerical rank are not determined.
    #[error(
        "the poses cannot identify the parameters: the identification Jacobian has rank {numerical_rank}"
    )]
    Undetermined {
        /// The numerical rank.
        numerical_rank: usize,
        /// The undetermined combinations.
        combinations: Vec<Combination>,
    },
    /// A calibration step failed on the calibration or the held-out poses.
    #[error("{source}")]
    Calibration {
        /// Which poses.
        poses: Poses,
        /// The cause.
        source: CalibrationError,
    },
}

fn on(poses: Poses) -> impl Fn(CalibrationError) -> ProcedureError {
    move |source| ProcedureError::Calibration { poses, source }
}

/// How the rank was checked.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum HeldOut {
    /// On the poses of a validation set.
    Validation,
    /// By leave-one-out over the calibration poses.
    LeaveOneOut,
}

/// A rank of the scan whose calibration failed (it is left out of the choice).
#[derive(Debug, Clone, PartialEq)]
pub struct SkippedRank {
    /// Singular values kept.
    pub kept: usize,
    /// Why it failed.
    pub error: CalibrationError,
}

/// A pose whose residual stands out.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Outlier {
    /// The pose (0-based, in the measurement order).
    pub pose: usize,
    /// Its largest |W ε| / robust σ over its equations.
    pub standardized: f64,
    /// Its smallest Huber weight (1 without `--robust`).
    pub weight: f64,
}

/// Everything `flexfit calibrate` reports.
#[derive(Debug, Clone)]
pub struct Outcome {
    /// The reported calibration (the robust one with `--robust`).
    pub calibration: Calibration,
    /// The robust reweighting, with `--robust`.
    pub robust: Option<Robust>,
    /// The numerical rank of W Φ D at the initial estimate.
    pub numerical_rank: usize,
    /// The rank scan (one point with `--rank`).
    pub points: Vec<RankPoint>,
    /// Ranks of the scan that failed and were skipped.
    pub skipped: Vec<SkippedRank>,
    /// The rank used.
    pub chosen: usize,
    /// How the rank was checked.
    pub held_out: HeldOut,
    /// Errors of the reported estimate on the held-out poses.
    pub held_stats: ErrorStats,
    /// Its errors on the calibration poses.
    pub fit_stats: ErrorStats,
    /// On the validation set: its errors before and after calibration.
    pub validation: Option<(ErrorStats, ErrorStats)>,
    /// The SVD of W Φ D at the final estimate.
    pub decomposition: Decomposition,
    /// The small or dropped combinations at the final estimate.
    pub small: Vec<Combination>,
    /// Observability indices of the final W Φ D.
    pub observability: Observability,
    /// Degrees of freedom of the residual.
    pub dof: usize,
    /// The two-sided 95 % quantile of Student's t with `dof`.
    pub t: f64,
    /// Poses beyond [`OUTLIER_SIGMAS`] (with `--robust`) or [`WARNING_SIGMAS`]
    /// (without) robust standard deviations.
    pub outliers: Vec<Outlier>,
    /// The time of the calibration itself (weights to statistics), s.
    pub seconds: f64,
}

/// Runs the procedure on `problem`, checking the rank on `check` when given (else by
/// leave-one-out).
pub fn run(
    problem: &Identification,
    check: Option<&Identification>,
    request: &Request,
) -> Result<Outcome, ProcedureError> {
    let started = std::time::Instant::now();
    let d = problem.selection.len();
    let initial = GeometricErrors::default();
    let defaults = Options::default();
    let phi0 = problem
        .jacobian(&initial, defaults.step_factor)
        .map_err(on(Poses::Calibration))?;
    let weights = optimal_weights(&phi0, problem.kind(), &problem.selection);
    let dec0 =
        Decomposition::of(&problem.weighted(&phi0, &weights)).map_err(on(Poses::Calibration))?;
    let numerical_rank = dec0.rank(defaults.rank_rtol);
    if numerical_rank < d {
        return Err(ProcedureError::Undetermined {
            numerical_rank,
            combinations: (numerical_rank..d)
                .map(|j| problem.combination(&dec0, j, &weights, &initial))
                .collect(),
        });
    }
    let options = Options {
        weights: Some(weights.clone()),
        ..defaults.clone()
    };
    let ranks: Vec<usize> = match request.rank {
        Some(k) => vec![k],
        None => (1..=d).collect(),
    };
    let (points, skipped) = scan(problem, check, &initial, &options, &ranks)?;
    let chosen = match request.rank {
        Some(k) => k,
        None => choose_rank(&points).unwrap_or(numerical_rank),
    };
    let point = points.iter().find(|p| p.kept == chosen).ok_or_else(|| {
        let error = skipped
            .iter()
            .find(|s| s.kept == chosen)
            .map(|s| s.error.clone())
            .unwrap_or(CalibrationError::BadRank {
                requested: chosen,
                available: d,
            });
        on(Poses::Calibration)(error)
    })?;
    let robust = if request.robust {
        let opts = Options {
            rank: Some(chosen),
            ..options.clone()
        };
        Some(
            problem
                .calibrate_robust(&initial, &opts, HUBER_K)
                .map_err(on(Poses::Calibration))?,
        )
    } else {
        None
    };
    let cal = robust
        .as_ref()
        .map_or(&point.calibration, |r| &r.calibration)
        .clone();
    // Held-out errors of the reported estimate (recomputed when reweighted).
    let held_stats = match (&robust, check) {
        (None, _) => point.check,
        (Some(_), Some(c)) => {
            c.error_stats(&c.residual(&cal.estimate).map_err(on(Poses::HeldOut))?)
        }
        (Some(_), None) => problem.error_stats(
            &problem
                .leave_one_out(&cal.estimate, &cal.weights, defaults.step_factor, chosen)
                .map_err(on(Poses::Calibration))?,
        ),
    };
    let fit_eps = problem
        .residual(&cal.estimate)
        .map_err(on(Poses::Calibration))?;
    let fit_stats = problem.error_stats(&fit_eps);
    let outliers = match &robust {
        Some(r) => r
            .standardized
            .iter()
            .enumerate()
            .filter(|(_, u)| **u > OUTLIER_SIGMAS)
            .map(|(i, u)| Outlier {
                pose: i,
                standardized: *u,
                weight: r.row_weights
                    [problem.rows_per_pose() * i..problem.rows_per_pose() * (i + 1)]
                    .iter()
                    .copied()
                    .fold(1.0, f64::min),
            })
            .collect(),
        None => standout(problem, &fit_eps, &cal.weights, WARNING_SIGMAS),
    };
    let validation = match check {
        Some(c) => {
            let before = c.residual(&initial).map_err(on(Poses::HeldOut))?;
            let after = c.residual(&cal.estimate).map_err(on(Poses::HeldOut))?;
            Some((c.error_stats(&before), c.error_stats(&after)))
        }
        None => None,
    };
    // Singular values and small combinations at the final estimate.
    let phi = problem
        .jacobian(&cal.estimate, defaults.step_factor)
        .map_err(on(Poses::Calibration))?;
    let decomposition =
        Decomposition::of(&problem.weighted(&phi, &cal.weights)).map_err(on(Poses::Calibration))?;
    let small: Vec<_> = (0..d)
        .filter(|&j| j + 1 == d || j >= chosen || decomposition.s[j] < 0.1 * decomposition.s[0])
        .map(|j| problem.combination(&decomposition, j, &cal.weights, &cal.estimate))
        .collect();
    let observability = observability(&decomposition.s, problem.measurements.len());
    let equations = problem.rows_per_pose() * problem.measurements.len();
    let dof = equations - chosen.min(equations - 1);
    Ok(Outcome {
        calibration: cal,
        robust,
        numerical_rank,
        points,
        skipped,
        chosen,
        held_out: if check.is_some() {
            HeldOut::Validation
        } else {
            HeldOut::LeaveOneOut
        },
        held_stats,
        fit_stats,
        validation,
        decomposition,
        small,
        observability,
        dof,
        t: t_quantile_95(dof),
        outliers,
        seconds: started.elapsed().as_secs_f64(),
    })
}

/// Calibrations keeping each of `ranks` singular values, each checked on `check` (or
/// by leave-one-out); a rank whose calibration fails is skipped and returned apart.
fn scan(
    problem: &Identification,
    check: Option<&Identification>,
    initial: &GeometricErrors,
    options: &Options,
    ranks: &[usize],
) -> Result<(Vec<RankPoint>, Vec<SkippedRank>), ProcedureError> {
    let mut points = Vec::new();
    let mut skipped = Vec::new();
    for &k in ranks {
        match problem.rank_point(initial, options, k, check) {
            Ok(p) => points.push(p),
            Err(error) => skipped.push(SkippedRank { kept: k, error }),
        }
    }
    if points.is_empty()
        && let Some(s) = skipped.first()
    {
        return Err(on(Poses::Calibration)(s.error.clone()));
    }
    Ok((points, skipped))
}

/// The poses of `problem` whose residual `eps` has an equation beyond `sigmas` robust
/// standard deviations (1.4826 × the median |W ε|, which one outlier does not inflate).
fn standout(problem: &Identification, eps: &[f64], weights: &Weights, sigmas: f64) -> Vec<Outlier> {
    let w = problem.weighted_rows(eps, weights);
    let scale = 1.4826 * median_abs(&w);
    // a zero scale (exact data) or NaN flags nothing
    if scale.is_nan() || scale <= 0.0 {
        return Vec::new();
    }
    w.chunks(problem.rows_per_pose())
        .enumerate()
        .map(|(pose, e)| Outlier {
            pose,
            standardized: e.iter().fold(0.0f64, |a, v| a.max(v.abs())) / scale,
            weight: 1.0,
        })
        .filter(|o| o.standardized > sigmas)
        .collect()
}
