//! Constrained polynomial fits of the hinge pivot shift ε(θ), solved with clarabel.
//!
//! A fit maps samples `(θ_k [rad], ε_k [m])` to a polynomial
//! `ε(θ) ≈ Σ c_i θ^i` whose monomial coefficients `c_i` (SI: m / rad^i) become
//! constants in the firmware crate.
//!
//! # Conditioning
//!
//! The data span θ ∈ ±0.35 rad and ε ~ 1e-6 … 1e-4 m, and the fit must be good
//! to 1e-9 m, i.e. 1e-5 … 1e-6 of the data scale. A monomial Vandermonde matrix
//! in raw θ at degree 12 has a condition number beyond 1e10, so the solver
//! never sees it. Internally:
//!
//! * θ is mapped to `t = (θ − m) / h` ∈ [−1, 1]. With [`Parity::Any`] the map
//!   is the affine one onto the sampled interval (m = 0 exactly for a
//!   symmetric sweep); with [`Parity::Odd`]/[`Parity::Even`] it is `t = θ / max|θ_k|`
//!   so that θ = 0 stays at t = 0 and parity is preserved.
//! * values are scaled by a power of two `≥ max|ε_k|`, which is exact in
//!   binary floating point (no rounding is introduced by the scaling).
//! * the basis is Chebyshev `T_j(t)`, whose sample matrix has a condition
//!   number of order one on [−1, 1].
//!
//! The Chebyshev coefficients are converted to monomials in θ at the end.
//! [`PolyFit::conversion_error`] reports how far the returned monomial
//! polynomial is from the solver's Chebyshev solution on the samples, and
//! [`PolyFit::max_error`] / [`PolyFit::rms_error`] are measured with the
//! monomial form itself, i.e. with what the firmware will evaluate.
//!
//! # Solver formulation (clarabel: min ½xᵀPx + qᵀx s.t. Ax + s = b, s ∈ K)
//!
//! * [`Objective::L2`]: the sample matrix `B` (N × p) is reduced by a
//!   Householder QR, `B = QR`, so `‖B a − u‖² = ‖R a − Qᵀu‖² + const`.
//!   Variables `x = [a; r]` (2p), `P = diag(0, I)`, `q = 0`, equalities
//!   `R a − r = Qᵀu` and the origin constraint, all in one `ZeroConeT`.
//!   The solver therefore sees an identity Hessian and a p × p constraint
//!   block with the (small) condition number of `R`, never `BᵀB`.
//! * [`Objective::Linf`]: first the L2 fit `a₂`, residual `ρ·ŵ = u − B a₂`
//!   with `max|ŵ_k| = 1`; then the LP in `x = [δ; τ]`: minimise τ subject to
//!   `−τ ≤ (B δ − ŵ)_k ≤ τ` for every sample (`NonnegativeConeT(2N)`) and the
//!   origin constraint on δ (`ZeroConeT(1)`); `a = a₂ + ρ δ`. Solving for the
//!   correction makes the LP optimum O(1) even when the fit error is 1e-10 of
//!   the data, so clarabel's tolerances are relative to the achieved error.
//!
//! The origin constraint ε(0) = 0 is the explicit equality
//! `Σ_j a_j T_j(t₀) = 0`, t₀ the image of θ = 0 (normally t₀ = 0). Parity is
//! imposed by leaving the basis functions of the wrong parity out, which makes
//! the corresponding monomial coefficients exactly zero.
//!
//! Only clarabel's `Solved` status is accepted; `AlmostSolved` (reduced
//! tolerances ~1e-5) and every other status is a [`FitError::SolverFailed`].

mod chebyshev;
mod conic;
mod solve;

use chebyshev::Scaled;
use solve::fit_scaled;

use clarabel::solver::SolverStatus;
use serde::{Deserialize, Serialize};

/// clarabel gap and feasibility tolerance for the L2 problem (scaled units,
/// data O(1)).
///
/// The L2 problem has only equality constraints, so clarabel solves it with
/// its initial KKT solve (0 interior-point iterations) and meets this easily;
/// 1e-13 of a 1e-4 m data scale is 1e-17 m.
pub const SOLVER_TOL_L2: f64 = 1e-13;

/// clarabel gap and feasibility tolerance for the minimax LP, in units of the
/// maximum L2 residual (the LP solves for the correction to the L2 fit).
///
/// Relative to the achieved fit error this is 1e-11, i.e. ~1e-20 m for a
/// 1 nm fit. In the robustness sweep of the tests (10 800 LPs, degrees 1…12)
/// it always ends `Solved`; 1e-12 stalled at `AlmostSolved` in 4 of them.
pub const SOLVER_TOL_LINF: f64 = 1e-11;

/// Static KKT regularisation passed to clarabel (its default is 1e-8).
///
/// With the default the minimax LP stalled at `AlmostSolved` in ~1.5 % of the
/// robustness sweep (mostly degree 8…12); 1e-7 gives a better conditioned
/// factorisation, and iterative refinement removes the bias it introduces.
pub const SOLVER_STATIC_REG: f64 = 1e-7;

/// Iteration limit passed to clarabel; these problems need 0 … ~25 iterations.
pub const SOLVER_MAX_ITER: u32 = 200;

/// Relative threshold on the diagonal of `R` below which the sample matrix is
/// considered rank-deficient (the data do not determine the coefficients).
pub(crate) const RANK_TOL: f64 = 1e-10;

/// What the fit minimises.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Objective {
    /// Least squares: minimise Σ_k (p(θ_k) − ε_k)² [m²].
    #[default]
    L2,
    /// Minimax: minimise max_k |p(θ_k) − ε_k| [m], which bounds the worst-case
    /// error over the samples directly.
    Linf,
}

/// Parity of ε(θ) implied by the hinge geometry.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Parity {
    /// No symmetry: all powers θ^0 … θ^degree are free.
    #[default]
    Any,
    /// ε(−θ) = −ε(θ): only odd powers; even coefficients are exactly 0.
    Odd,
    /// ε(−θ) = ε(θ): only even powers; odd coefficients are exactly 0.
    Even,
}

impl Parity {
    /// Whether the power θ^j is allowed by this parity.
    fn allows(self, j: usize) -> bool {
        match self {
            Parity::Any => true,
            Parity::Odd => j & 1 == 1,
            Parity::Even => j & 1 == 0,
        }
    }
}

/// Options of [`fit_degree`] and [`fit_auto`].
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct FitOptions {
    /// Least squares or minimax. Default [`Objective::L2`].
    pub objective: Objective,
    /// Parity of the polynomial. Default [`Parity::Any`].
    pub parity: Parity,
    /// Largest acceptable |p(θ_k) − ε_k| over the samples [m], used by
    /// [`fit_auto`] to choose the degree. Default 1e-9 m (1 nm).
    pub max_error: f64,
    /// Highest degree [`fit_auto`] tries. Default 12. Ignored by
    /// [`fit_degree`], which fits the degree it is given.
    pub max_degree: usize,
    /// Impose ε(0) = 0 (c0 = 0 exactly) as an equality constraint. Default true.
    pub zero_at_origin: bool,
}

impl Default for FitOptions {
    fn default() -> Self {
        Self {
            objective: Objective::L2,
            parity: Parity::Any,
            max_error: 1e-9,
            max_degree: 12,
            zero_at_origin: true,
        }
    }
}

/// A fitted polynomial ε(θ) = Σ_i `coefficients[i]` · θ^i.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PolyFit {
    /// Monomial coefficients c_0 … c_degree in θ [rad]; c_i has unit m / rad^i.
    /// Coefficients excluded by the parity (and c_0 when `zero_at_origin`) are exactly 0.
    pub coefficients: Vec<f64>,
    /// Degree of the polynomial (`coefficients.len() − 1`). With a parity the
    /// top coefficient may be structurally zero if [`fit_degree`] was asked for
    /// a degree of the other parity.
    pub degree: usize,
    /// (min θ, max θ) of the fitted samples [rad]; outside it the fit is an extrapolation.
    pub range: (f64, f64),
    /// Root-mean-square of p(θ_k) − ε_k over the samples [m], evaluated with `coefficients`.
    pub rms_error: f64,
    /// Maximum of |p(θ_k) − ε_k| over the samples [m], evaluated with `coefficients`.
    pub max_error: f64,
    /// Objective the fit minimised.
    pub objective: Objective,
    /// Parity imposed on the fit.
    pub parity: Parity,
    /// Whether c_0 = 0 was imposed.
    pub zero_at_origin: bool,
    /// Number of samples fitted.
    pub samples: usize,
    /// Maximum over the samples of |monomial form − internal Chebyshev form| [m]:
    /// the error introduced by converting the solver's solution to
    /// `coefficients` (including setting c_0 to exactly 0).
    pub conversion_error: f64,
    /// clarabel interior-point iterations used. The equality-constrained L2
    /// problem is solved by clarabel's initial KKT solve, so L2 fits report 0;
    /// minimax fits report the LP's iterations (typically 8 … 25).
    pub solver_iterations: u32,
}

impl PolyFit {
    /// ε(θ) [m] at `theta` [rad] (Horner's scheme on the monomial coefficients).
    pub fn eval(&self, theta: f64) -> f64 {
        self.coefficients
            .iter()
            .rev()
            .fold(0.0, |acc, &c| acc * theta + c)
    }

    /// dε/dθ [m/rad] at `theta` [rad].
    pub fn derivative(&self, theta: f64) -> f64 {
        self.coefficients
            .iter()
            .enumerate()
            .skip(1)
            .rev()
            .fold(0.0, |acc, (i, &c)| acc * theta + i as f64 * c)
    }
}

/// Why a fit failed.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum FitError {
    /// `theta` and `values` differ in length.
    #[error("theta has {theta} samples but values has {values}; pass exactly one value per angle")]
    LengthMismatch {
        /// Number of angles.
        theta: usize,
        /// Number of values.
        values: usize,
    },
    /// A sample is NaN or infinite.
    #[error(
        "{quantity}[{index}] = {value} is not finite; repair or drop sample {index} before fitting"
    )]
    NonFinite {
        /// `"theta"` or `"values"`.
        quantity: &'static str,
        /// Index of the offending sample.
        index: usize,
        /// The offending value.
        value: f64,
    },
    /// Fewer samples than free coefficients.
    #[error(
        "{points} samples cannot determine a degree-{degree} fit with {required} free coefficients; \
         supply at least {required} samples or lower the degree"
    )]
    TooFewPoints {
        /// Samples given.
        points: usize,
        /// Free coefficients at this degree and parity.
        required: usize,
        /// Degree requested.
        degree: usize,
    },
    /// The samples do not determine the coefficients (e.g. repeated angles,
    /// or samples at ±θ only under an Odd/Even parity, or all θ = 0).
    #[error(
        "the samples do not determine the degree-{degree} coefficients (sample matrix is \
         numerically rank-deficient); use more distinct angles (distinct |θ| for Odd/Even \
         parity) or a lower degree"
    )]
    RankDeficient {
        /// Degree requested.
        degree: usize,
    },
    /// An option is out of range.
    #[error("invalid fit option: {0}")]
    InvalidOptions(String),
    /// clarabel rejected the problem data or settings.
    #[error("clarabel rejected the degree-{degree} problem: {message}")]
    SolverSetup {
        /// Degree being fitted.
        degree: usize,
        /// clarabel's error message.
        message: String,
    },
    /// clarabel did not return `Solved` (`AlmostSolved` is treated as failure
    /// because its reduced accuracy, ~1e-5 relative, is the order of the fit requirement).
    #[error(
        "clarabel did not solve the {objective:?} fit at degree {degree}: status {status:?} after \
         {iterations} iterations; try the other objective, a lower degree, or check the data for outliers"
    )]
    SolverFailed {
        /// Objective being solved.
        objective: Objective,
        /// Degree being fitted.
        degree: usize,
        /// clarabel's termination status.
        status: SolverStatus,
        /// Iterations used.
        iterations: u32,
    },
    /// [`fit_auto`] found no degree ≤ the limit meeting `max_error`.
    #[error(
        "no degree ≤ {max_degree} reaches max error {target:e} m: best {best_error:e} m at degree \
         {best_degree}; raise max_degree, relax max_error, narrow the θ range or add samples"
    )]
    DegreeLimit {
        /// Highest degree tried (the option, or lower if the samples ran out).
        max_degree: usize,
        /// Requested max error [m].
        target: f64,
        /// Degree of the best fit found.
        best_degree: usize,
        /// Max error of the best fit found [m].
        best_error: f64,
        /// The best fit found, usable if a larger error is acceptable.
        best: Box<PolyFit>,
    },
}

/// Fit a polynomial of exactly `degree` to `values` [m] at `theta` [rad].
///
/// `opts.max_degree` and `opts.max_error` are not used (the result reports its
/// error; compare it yourself or use [`fit_auto`]).
pub fn fit_degree(
    theta: &[f64],
    values: &[f64],
    degree: usize,
    opts: &FitOptions,
) -> Result<PolyFit, FitError> {
    validate(theta, values)?;
    let scaled = Scaled::new(theta, values, opts.parity);
    fit_scaled(&scaled, theta, values, degree, opts)
}

/// Fit the lowest degree ≤ `opts.max_degree` whose maximum error over the
/// samples is ≤ `opts.max_error` [m].
///
/// Degrees the parity makes redundant are skipped (Odd tries 1, 3, 5, …;
/// Even tries 0, 2, 4, …). If the samples cannot support a higher degree the
/// search stops there. Fails with [`FitError::DegreeLimit`], carrying the best
/// fit, if no degree meets the target.
pub fn fit_auto(theta: &[f64], values: &[f64], opts: &FitOptions) -> Result<PolyFit, FitError> {
    validate(theta, values)?;
    if !(opts.max_error.is_finite() && opts.max_error > 0.0) {
        return Err(FitError::InvalidOptions(format!(
            "max_error must be a positive number of metres, got {}",
            opts.max_error
        )));
    }
    let scaled = Scaled::new(theta, values, opts.parity);
    let mut best: Option<PolyFit> = None;
    let mut highest_tried = 0;
    let mut solver_failure: Option<FitError> = None;
    for degree in (0..=opts.max_degree).filter(|&d| opts.parity.allows(d)) {
        let fit = match fit_scaled(&scaled, theta, values, degree, opts) {
            Ok(fit) => fit,
            // The data ran out of information: higher degrees cannot help, so
            // report the degree limit rather than the lower-level reason,
            // unless not even the first degree could be fitted.
            Err(FitError::TooFewPoints { .. } | FitError::RankDeficient { .. })
                if best.is_some() =>
            {
                break;
            }
            // the interior-point solver can stall on a degree too low to meet the target
            // (a large, nearly flat optimum); a higher degree may still succeed
            Err(e @ FitError::SolverFailed { .. }) => {
                solver_failure = Some(e);
                continue;
            }
            Err(e) => return Err(e),
        };
        highest_tried = degree;
        if fit.max_error <= opts.max_error {
            return Ok(fit);
        }
        if best.as_ref().is_none_or(|b| fit.max_error < b.max_error) {
            best = Some(fit);
        }
    }
    if let (None, Some(e)) = (&best, solver_failure) {
        return Err(e);
    }
    match best {
        Some(best) => Err(FitError::DegreeLimit {
            max_degree: highest_tried,
            target: opts.max_error,
            best_degree: best.degree,
            best_error: best.max_error,
            best: Box::new(best),
        }),
        // Only reachable with Parity::Odd and max_degree 0: no degree was tried.
        None => Err(FitError::InvalidOptions(format!(
            "max_degree {} admits no polynomial of {:?} parity",
            opts.max_degree, opts.parity
        ))),
    }
}

fn validate(theta: &[f64], values: &[f64]) -> Result<(), FitError> {
    if theta.len() != values.len() {
        return Err(FitError::LengthMismatch {
            theta: theta.len(),
            values: values.len(),
        });
    }
    for (quantity, data) in [("theta", theta), ("values", values)] {
        if let Some((index, &value)) = data.iter().enumerate().find(|(_, v)| !v.is_finite()) {
            return Err(FitError::NonFinite {
                quantity,
                index,
                value,
            });
        }
    }
    Ok(())
}
