//! The calibration procedure of `flexfit calibrate`, from an identification problem to
//! the reported estimate: weights, the identifiability check, the rank choice
//! (cross-validated, or as asked), optional robust reweighting, the estimate's
//! statistics and the checks on held-out poses.

use super::{
    Calibration, CalibrationError, Combination, Decomposition, ErrorStats, GeometricErrors,
    Identification, Observability, Options, RankPoint, Robust, Weights, choose_rank, median_abs,
    observability, only_set_up_aliases, optimal_weights, t_quantile_95,
};

/// Huber's tuning constant (95 % efficiency for Gaussian errors).
pub const HUBER_K: f64 = 1.345;

/// A pose is flagged as an outlier when one of its equations is beyond this many robust
/// standard deviations (with `--robust`).
pub const OUTLIER_SIGMAS: f64 = 4.0;

/// Without robust reweighting, a pose whose residual is beyond this many robust standard
/// deviations is reported as a warning.
pub const WARNING_SIGMAS: f64 = 5.0;

/// Smallest singular value of W Φ D that the poses determine: an error of its expected
/// size (the columns' unit) changing the weighted measurements by less than 1 nrad, a
/// thousandth of the PSDs' resolution, is not seen by them.
pub const MIN_SENSITIVITY: f64 = 1e-9;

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
    /// Not at all: leaving out a pose would leave fewer equations than parameters, so
    /// the numerical rank is used.
    None,
}

/// The 95 % interval of every selected parameter's true value: estimate ± t(ν) · std
/// of a fit at the numerical rank (SI units); `None` when the residual leaves no degree
/// of freedom to estimate the noise.
#[derive(Debug, Clone, PartialEq)]
pub struct Interval {
    /// Lower bounds.
    pub low: GeometricErrors,
    /// Upper bounds.
    pub high: GeometricErrors,
    /// Degrees of freedom of the fit it comes from.
    pub dof: f64,
    /// Its Student-t quantile.
    pub t: f64,
    /// The rank of the fit it comes from.
    pub rank: usize,
}

impl Interval {
    /// The interval of `cal` (estimate ± t(ν) std), `None` without degrees of freedom.
    fn of(cal: &Calibration, selection: &super::Selection) -> Option<Interval> {
        if !(cal.dof >= 0.5 && cal.noise_scale.is_finite()) {
            return None;
        }
        let t = t_quantile_95(cal.dof);
        let values = |sign: f64| {
            let v: Vec<f64> = selection
                .0
                .iter()
                .map(|id| id.get(&cal.estimate) + sign * t * id.get(&cal.std))
                .collect();
            selection.to_parameters(&v)
        };
        Some(Interval {
            low: values(-1.0),
            high: values(1.0),
            dof: cal.dof,
            t,
            rank: cal.kept,
        })
    }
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
    /// Degrees of freedom of the residual of the reported calibration.
    pub dof: f64,
    /// The two-sided 95 % quantile of Student's t with `dof`.
    pub t: f64,
    /// The 95 % intervals of the true values; `None` when the residual leaves no degree
    /// of freedom to estimate the noise (too few poses).
    pub interval: Option<Interval>,
    /// Poses beyond [`OUTLIER_SIGMAS`] (with `--robust`) or [`WARNING_SIGMAS`]
    /// (without) robust standard deviations.
    pub outliers: Vec<Outlier>,
    /// The time of the calibration itself (weights to statistics), s.
    pub seconds: f64,
    /// Combinations the poses cannot determine because parameters alias each other
    /// exactly (below the numerical rank): the estimate has no component along them.
    pub aliased: Vec<Combination>,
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
    // relative to the largest, and absolutely: a single parameter has a rank of 1 by
    // the relative test alone, however little the poses see of it
    let numerical_rank = dec0
        .s
        .iter()
        .filter(|&&v| v > defaults.rank_rtol * dec0.s[0] && v > MIN_SENSITIVITY)
        .count();
    let undetermined: Vec<Combination> = (numerical_rank..d)
        .map(|j| problem.combination(&dec0, j, &weights, &initial))
        .collect();
    // parameters aliasing each other exactly leave the rest identifiable: it is
    // estimated and the report names them; a pose set that cannot determine the
    // parameters is refused
    if !only_set_up_aliases(
        &problem.selection,
        &problem.weighted(&phi0, &weights),
        &undetermined,
        defaults.rank_rtol,
        MIN_SENSITIVITY,
    ) {
        return Err(ProcedureError::Undetermined {
            numerical_rank,
            combinations: undetermined,
        });
    }
    // With reweighting, the rank is chosen on the reweighted equations: the weights of
    // a robust fit at the numerical rank, so that an outlier moves neither the scan's
    // estimates nor its held-out norms.
    let robust_at = |rank: usize| -> Result<Robust, ProcedureError> {
        let opts = Options {
            rank: Some(rank),
            weights: Some(weights.clone()),
            ..defaults.clone()
        };
        problem
            .calibrate_robust(&initial, &opts, HUBER_K)
            .map_err(on(Poses::Calibration))
    };
    let prior = if request.robust {
        Some(robust_at(numerical_rank)?)
    } else {
        None
    };
    let options = Options {
        weights: Some(weights.clone()),
        row_weights: prior.as_ref().map(|r| r.row_weights.clone()),
        ..defaults.clone()
    };
    let m = problem.rows_per_pose();
    let n = problem.measurements.len();
    // leaving a pose out must leave enough equations for the parameters
    let held_out = match check {
        Some(_) => HeldOut::Validation,
        None if m * n.saturating_sub(1) >= d => HeldOut::LeaveOneOut,
        None => HeldOut::None,
    };
    let ranks: Vec<usize> = match (request.rank, held_out) {
        (Some(k), _) => vec![k],
        (None, HeldOut::None) => vec![numerical_rank],
        (None, _) => (1..=numerical_rank).collect(),
    };
    let (points, skipped) = scan(problem, check, held_out, &initial, &options, &ranks)?;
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
        Some(robust_at(chosen)?)
    } else {
        None
    };
    let cal = robust
        .as_ref()
        .map_or(&point.calibration, |r| &r.calibration)
        .clone();
    // Held-out errors of the reported estimate (recomputed when reweighted).
    let held_stats = match (&robust, check, held_out) {
        (None, _, _) => point.check,
        (Some(_), Some(c), _) => {
            c.error_stats(&c.residual(&cal.estimate).map_err(on(Poses::HeldOut))?)
        }
        (Some(r), None, HeldOut::LeaveOneOut) => problem.error_stats(
            &problem
                .leave_one_out(
                    &cal.estimate,
                    &cal.weights,
                    defaults.step_factor,
                    chosen,
                    Some(&r.row_weights),
                )
                .map_err(on(Poses::Calibration))?,
        ),
        (Some(_), None, _) => point.check,
    };
    // The interval of the true value: from the fit at the numerical rank, whose estimate
    // carries no truncation bias; at a smaller chosen rank the reported estimate does.
    let full = if chosen == numerical_rank {
        None
    } else {
        match (&prior, points.iter().find(|p| p.kept == numerical_rank)) {
            // reweighted: the robust fit at the numerical rank, which chose the weights
            (Some(r), _) => Some(r.calibration.clone()),
            (None, Some(p)) => Some(p.calibration.clone()),
            (None, None) => {
                let opts = Options {
                    rank: Some(numerical_rank),
                    ..options.clone()
                };
                Some(
                    problem
                        .calibrate(&initial, &opts)
                        .map_err(on(Poses::Calibration))?,
                )
            }
        }
    };
    let interval = Interval::of(full.as_ref().unwrap_or(&cal), &problem.selection);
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
    let (dof, t) = (cal.dof, t_quantile_95(cal.dof));
    Ok(Outcome {
        calibration: cal,
        robust,
        numerical_rank,
        points,
        skipped,
        chosen,
        held_out,
        held_stats,
        fit_stats,
        validation,
        decomposition,
        small,
        observability,
        dof,
        t,
        interval,
        outliers,
        seconds: started.elapsed().as_secs_f64(),
        aliased: undetermined,
    })
}

/// Calibrations keeping each of `ranks` singular values, each checked on `check` (or
/// by leave-one-out); a rank whose calibration fails is skipped and returned apart.
fn scan(
    problem: &Identification,
    check: Option<&Identification>,
    held_out: HeldOut,
    initial: &GeometricErrors,
    options: &Options,
    ranks: &[usize],
) -> Result<(Vec<RankPoint>, Vec<SkippedRank>), ProcedureError> {
    let mut points = Vec::new();
    let mut skipped = Vec::new();
    for &k in ranks {
        let point = match held_out {
            // too few poses to hold one out: the calibration alone, no check
            HeldOut::None => problem
                .calibrate(
                    initial,
                    &Options {
                        rank: Some(k),
                        ..options.clone()
                    },
                )
                .map(|cal| RankPoint {
                    kept: k,
                    fit_norm: f64::NAN,
                    check_norm: f64::NAN,
                    check: ErrorStats::none(problem.kind()),
                    calibration: cal,
                }),
            _ => problem.rank_point(initial, options, k, check),
        };
        match point {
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
