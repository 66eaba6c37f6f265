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

use clarabel::algebra::CscMatrix;
use clarabel::solver::{
    DefaultSettings, DefaultSettingsBuilder, DefaultSolver, IPSolver, SolverStatus, SupportedConeT,
};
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
const RANK_TOL: f64 = 1e-10;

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

/// Samples mapped to the well-conditioned internal problem.
struct Scaled {
    /// t_k = (θ_k − theta_shift) / theta_scale ∈ [−1, 1].
    t: Vec<f64>,
    /// u_k = ε_k / value_scale ∈ [−1, 1].
    u: Vec<f64>,
    /// Centre of the θ interval [rad]; 0 under a parity, which needs θ = 0 ↔ t = 0.
    theta_shift: f64,
    /// Half-width of the θ interval [rad] (1 if all θ coincide, which the
    /// rank check then rejects).
    theta_scale: f64,
    /// Power of two ≥ max|ε_k| [m] (1 if all values are 0).
    value_scale: f64,
}

impl Scaled {
    fn new(theta: &[f64], values: &[f64], parity: Parity) -> Self {
        let (lo, hi) = theta
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), &v| {
                (lo.min(v), hi.max(v))
            });
        // Map the sampled interval onto [−1, 1], where the Chebyshev basis is
        // well conditioned. For the usual symmetric sweep the shift is exactly
        // 0; a one-sided range would otherwise use only half of [−1, 1] and
        // the sample matrix would be as ill-conditioned as monomials. Parity
        // is about θ = 0, so with Odd/Even the map must not shift.
        let (shift, half) = match parity {
            Parity::Any if !theta.is_empty() => (0.5 * (lo + hi), 0.5 * (hi - lo)),
            _ => (0.0, theta.iter().fold(0.0_f64, |m, v| m.max(v.abs()))),
        };
        let theta_scale = if half > 0.0 { half } else { 1.0 };
        let vmax = values.iter().fold(0.0_f64, |m, v| m.max(v.abs()));
        let value_scale = if vmax > 0.0 { pow2_at_least(vmax) } else { 1.0 };
        Self {
            t: theta
                .iter()
                .map(|&v| ((v - shift) / theta_scale).clamp(-1.0, 1.0))
                .collect(),
            u: values.iter().map(|&v| v / value_scale).collect(),
            theta_shift: shift,
            theta_scale,
            value_scale,
        }
    }
}

/// Smallest power of two ≥ `x` (x > 0, finite), so that dividing by it is exact.
fn pow2_at_least(x: f64) -> f64 {
    let mut s = 2.0_f64.powi(x.log2().floor() as i32);
    while s < x {
        s *= 2.0;
    }
    while s / 2.0 >= x {
        s /= 2.0;
    }
    s
}

/// Chebyshev polynomials T_0 … T_degree at `t`.
fn chebyshev_values(t: f64, degree: usize) -> Vec<f64> {
    let mut v = Vec::with_capacity(degree + 1);
    v.push(1.0);
    if degree >= 1 {
        v.push(t);
    }
    for j in 2..=degree {
        v.push(2.0 * t * v[j - 1] - v[j - 2]);
    }
    v
}

/// Σ_j a_j T_j(t) by Clenshaw's recurrence (stable for |t| ≤ 1).
fn clenshaw(a: &[f64], t: f64) -> f64 {
    let (mut b1, mut b2) = (0.0, 0.0);
    for &aj in a.iter().skip(1).rev() {
        let b0 = aj + 2.0 * t * b1 - b2;
        b2 = b1;
        b1 = b0;
    }
    a.first().copied().unwrap_or(0.0) + t * b1 - b2
}

/// Monomial coefficients in t of Σ_j a_j T_j(t).
///
/// The coefficients of T_j are integers built by the three-term recurrence,
/// so they are exact and those of the wrong parity are exactly zero.
fn chebyshev_to_monomial(a: &[f64]) -> Vec<f64> {
    let n = a.len();
    let mut out = vec![0.0; n];
    let mut prev: Vec<f64> = Vec::new(); // T_{j-1}
    let mut cur: Vec<f64> = vec![1.0]; // T_j
    for (j, &aj) in a.iter().enumerate() {
        if j > 0 {
            // T_j = 2 t T_{j-1} − T_{j-2}, with T_1 = t.
            let mut next = vec![0.0; j + 1];
            for (k, &c) in cur.iter().enumerate() {
                next[k + 1] += if j == 1 { c } else { 2.0 * c };
            }
            for (k, &c) in prev.iter().enumerate() {
                next[k] -= c;
            }
            prev = std::mem::replace(&mut cur, next);
        }
        if aj != 0.0 {
            for (k, &c) in cur.iter().enumerate() {
                out[k] += aj * c;
            }
        }
    }
    out
}

fn fit_scaled(
    s: &Scaled,
    theta: &[f64],
    values: &[f64],
    degree: usize,
    opts: &FitOptions,
) -> Result<PolyFit, FitError> {
    // Free basis functions: the powers the parity allows.
    let basis: Vec<usize> = (0..=degree).filter(|&j| opts.parity.allows(j)).collect();
    let p = basis.len();
    let n = s.t.len();
    if p == 0 {
        return Err(FitError::InvalidOptions(format!(
            "degree {degree} with {:?} parity leaves no free coefficient; use degree ≥ 1",
            opts.parity
        )));
    }
    if n < p {
        return Err(FitError::TooFewPoints {
            points: n,
            required: p,
            degree,
        });
    }
    // Column-major sample matrix B[k][j] = T_basis[j](t_k).
    let mut cols = vec![vec![0.0; n]; p];
    for (k, &t) in s.t.iter().enumerate() {
        let tv = chebyshev_values(t, degree);
        for (col, &j) in cols.iter_mut().zip(&basis) {
            col[k] = tv[j];
        }
    }
    // ε(0) = 0 row: T_j(t0) at t0, the image of θ = 0. For the symmetric map
    // t0 = 0 and T_j(0) = cos(jπ/2) ∈ {0, ±1} exactly. With Odd parity the row
    // is identically zero (the basis already satisfies ε(0) = 0), and a zero
    // equality row would only make the KKT system singular, so it is dropped.
    let origin_row: Option<Vec<f64>> = if opts.zero_at_origin {
        let t0 = -s.theta_shift / s.theta_scale;
        let tv = chebyshev_values(t0, degree);
        let mut row: Vec<f64> = basis.iter().map(|&j| tv[j]).collect();
        // θ = 0 outside the sampled range gives |T_j(t0)| ≫ 1; an equality
        // row can be scaled freely, so keep it O(1) for the KKT system.
        let big = row.iter().fold(0.0_f64, |m, v| m.max(v.abs()));
        if big > 1.0 {
            row.iter_mut().for_each(|v| *v /= big);
        }
        (big > 0.0).then_some(row)
    } else {
        None
    };

    let (r, qtu) = householder_qr(cols.clone(), s.u.clone());
    let rmax = (0..p).fold(0.0_f64, |m, i| m.max(r[i][i].abs()));
    if (0..p).any(|i| r[i][i].abs() <= RANK_TOL * rmax) {
        return Err(FitError::RankDeficient { degree });
    }

    // L2 in all cases: it is the answer for Objective::L2 and the starting
    // point of the minimax correction below.
    let (x, mut iterations) =
        l2_problem(&r, &qtu, origin_row.as_deref()).solve(Objective::L2, degree)?;
    let mut a_free = x[..p].to_vec();
    if opts.objective == Objective::Linf {
        // Solve for the correction δ to the L2 solution, with the L2 residual
        // scaled to unit max. The LP then has an O(1) optimum instead of one
        // that can be 1e-10 of the data (smooth data at high degree), where
        // clarabel's feasibility tolerance is relative to the data, not to
        // the optimum, and it stalls at AlmostSolved.
        let resid: Vec<f64> = (0..n)
            .map(|k| s.u[k] - cols.iter().zip(&a_free).map(|(c, a)| c[k] * a).sum::<f64>())
            .collect();
        let rho = resid.iter().fold(0.0_f64, |m, v| m.max(v.abs()));
        if rho > 0.0 {
            let scaled: Vec<f64> = resid.iter().map(|v| v / rho).collect();
            // e·δ = 0 keeps ε(0) = 0, since the L2 solution already satisfies it.
            let (x, it) = linf_problem(&cols, &scaled, origin_row.as_deref())
                .solve(Objective::Linf, degree)?;
            iterations += it;
            for (a, d) in a_free.iter_mut().zip(&x) {
                *a += rho * d;
            }
        }
    }

    // Full Chebyshev coefficient vector (scaled units), zeros where the parity excludes.
    let mut a = vec![0.0; degree + 1];
    for (&j, &v) in basis.iter().zip(&a_free) {
        a[j] = v;
    }
    let ct = chebyshev_to_monomial(&a);
    // Undo the scalings: ε = value_scale · Σ ct_i ((θ − shift)/scale)^i,
    // expanded by Horner's scheme on polynomials in θ (exact for shift = 0
    // up to the rounding of the powers of 1/scale).
    let (alpha, beta) = (1.0 / s.theta_scale, -s.theta_shift / s.theta_scale);
    let mut coefficients = vec![0.0; degree + 1];
    for (k, &c) in ct.iter().enumerate().rev() {
        // coefficients ← coefficients · (αθ + β) + c; degree so far is degree − k − 1.
        for i in (0..degree - k + 1).rev() {
            let lower = if i > 0 { coefficients[i - 1] } else { 0.0 };
            coefficients[i] = coefficients[i] * beta + lower * alpha;
        }
        coefficients[0] += c;
    }
    for c in &mut coefficients {
        *c *= s.value_scale;
    }
    if opts.zero_at_origin {
        // The equality holds to clarabel's feasibility tolerance (and the
        // conversion adds rounding); the firmware constant must be exactly 0.
        // The effect of this snap is included in `conversion_error`.
        coefficients[0] = 0.0;
    }

    let mut fit = PolyFit {
        coefficients,
        degree,
        range: theta
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), &v| {
                (lo.min(v), hi.max(v))
            }),
        rms_error: 0.0,
        max_error: 0.0,
        objective: opts.objective,
        parity: opts.parity,
        zero_at_origin: opts.zero_at_origin,
        samples: n,
        conversion_error: 0.0,
        solver_iterations: iterations,
    };
    let (mut sum2, mut emax, mut cmax) = (0.0, 0.0_f64, 0.0_f64);
    for ((&th, &v), &t) in theta.iter().zip(values).zip(&s.t) {
        let pv = fit.eval(th);
        let e = pv - v;
        sum2 += e * e;
        emax = emax.max(e.abs());
        cmax = cmax.max((pv - s.value_scale * clenshaw(&a, t)).abs());
    }
    fit.rms_error = (sum2 / n as f64).sqrt();
    fit.max_error = emax;
    fit.conversion_error = cmax;
    Ok(fit)
}

/// Householder QR of the column-major N × p matrix `cols`, applied to `u`.
///
/// Returns R (p × p, row-major, upper triangular) and the first p entries of Qᵀu.
fn householder_qr(mut cols: Vec<Vec<f64>>, mut u: Vec<f64>) -> (Vec<Vec<f64>>, Vec<f64>) {
    let p = cols.len();
    let n = u.len();
    let apply = |v: &[f64], vv: f64, x: &mut [f64]| {
        let s = 2.0 * v.iter().zip(x.iter()).map(|(a, b)| a * b).sum::<f64>() / vv;
        for (xi, vi) in x.iter_mut().zip(v) {
            *xi -= s * vi;
        }
    };
    for j in 0..p.min(n) {
        let x = &cols[j][j..];
        let norm = x.iter().map(|v| v * v).sum::<f64>().sqrt();
        if norm == 0.0 {
            continue;
        }
        // Reflect onto −sign(x0)·‖x‖ e1 to avoid cancellation in v0.
        let alpha = if x[0] > 0.0 { -norm } else { norm };
        let mut v = x.to_vec();
        v[0] -= alpha;
        let vv = v.iter().map(|a| a * a).sum::<f64>();
        if vv == 0.0 {
            continue;
        }
        for col in cols.iter_mut().skip(j) {
            apply(&v, vv, &mut col[j..]);
        }
        apply(&v, vv, &mut u[j..]);
    }
    let r = (0..p)
        .map(|i| {
            (0..p)
                .map(|k| if k >= i && i < n { cols[k][i] } else { 0.0 })
                .collect()
        })
        .collect();
    u.truncate(p);
    (r, u)
}

fn solver_settings(objective: Objective) -> Result<DefaultSettings<f64>, String> {
    let mut b = DefaultSettingsBuilder::default();
    b.verbose(false)
        .max_iter(SOLVER_MAX_ITER)
        .static_regularization_constant(SOLVER_STATIC_REG);
    match objective {
        Objective::L2 => b
            .tol_gap_abs(SOLVER_TOL_L2)
            .tol_gap_rel(SOLVER_TOL_L2)
            .tol_feas(SOLVER_TOL_L2)
            // The L2 answer is the one KKT solve: refine it to near machine
            // precision so the static regularisation leaves no bias (the
            // default 1e-13 leaves ~2e-14 of the data scale).
            .iterative_refinement_reltol(1e-15)
            .iterative_refinement_abstol(1e-16)
            .iterative_refinement_max_iter(20),
        // The LP's tolerance is relative to the L2 residual already, so the
        // default refinement suffices, and is ~3× faster than the tight one.
        Objective::Linf => b
            .tol_gap_abs(SOLVER_TOL_LINF)
            .tol_gap_rel(SOLVER_TOL_LINF)
            .tol_feas(SOLVER_TOL_LINF),
    };
    b.build().map_err(|e| e.to_string())
}

/// One clarabel problem: min ½xᵀPx + qᵀx s.t. Ax + s = b, s ∈ cones.
struct ConicProblem {
    p: CscMatrix<f64>,
    q: Vec<f64>,
    a: CscMatrix<f64>,
    b: Vec<f64>,
    cones: Vec<SupportedConeT<f64>>,
}

impl ConicProblem {
    /// Run clarabel and return (x, iterations), or the status as an error.
    fn solve(&self, objective: Objective, degree: usize) -> Result<(Vec<f64>, u32), FitError> {
        let settings = solver_settings(objective)
            .map_err(|message| FitError::SolverSetup { degree, message })?;
        let mut solver =
            DefaultSolver::new(&self.p, &self.q, &self.a, &self.b, &self.cones, settings).map_err(
                |e| FitError::SolverSetup {
                    degree,
                    message: e.to_string(),
                },
            )?;
        solver.solve();
        let sol = &solver.solution;
        if sol.status != SolverStatus::Solved || sol.x.iter().any(|v| !v.is_finite()) {
            return Err(FitError::SolverFailed {
                objective,
                degree,
                status: sol.status,
                iterations: sol.iterations,
            });
        }
        Ok((sol.x.clone(), sol.iterations))
    }
}

/// L2 in QR-reduced form: x = [a; r], min ½‖r‖² s.t. R a − r = Qᵀu, origin row · a = 0.
fn l2_problem(r: &[Vec<f64>], qtu: &[f64], origin_row: Option<&[f64]>) -> ConicProblem {
    let p = qtu.len();
    let nx = 2 * p;
    // P = diag(0_p, I_p), upper triangular as clarabel expects.
    let p_mat =
        CscMatrix::new_from_triplets(nx, nx, (p..nx).collect(), (p..nx).collect(), vec![1.0; p]);
    let q = vec![0.0; nx];
    let (mut ri, mut ci, mut vi) = (Vec::new(), Vec::new(), Vec::new());
    let mut b = Vec::new();
    let mut row = 0;
    if let Some(e) = origin_row {
        for (j, &v) in e.iter().enumerate() {
            if v != 0.0 {
                ri.push(row);
                ci.push(j);
                vi.push(v);
            }
        }
        b.push(0.0);
        row += 1;
    }
    for (i, r_row) in r.iter().enumerate() {
        for (k, &v) in r_row.iter().enumerate().skip(i) {
            if v != 0.0 {
                ri.push(row);
                ci.push(k);
                vi.push(v);
            }
        }
        ri.push(row);
        ci.push(p + i);
        vi.push(-1.0);
        b.push(qtu[i]);
        row += 1;
    }
    ConicProblem {
        p: p_mat,
        q,
        a: CscMatrix::new_from_triplets(row, nx, ri, ci, vi),
        b,
        cones: vec![SupportedConeT::ZeroConeT(row)],
    }
}

/// L∞ as an LP: x = [a; τ], min τ s.t. B a − τ ≤ u, −B a − τ ≤ −u, origin row · a = 0
/// (called with the scaled L2 residual as `u`, so `a` is the correction δ).
fn linf_problem(cols: &[Vec<f64>], u: &[f64], origin_row: Option<&[f64]>) -> ConicProblem {
    let p = cols.len();
    let n = u.len();
    let nx = p + 1;
    let p_mat = CscMatrix::zeros((nx, nx));
    let mut q = vec![0.0; nx];
    q[p] = 1.0;
    let (mut ri, mut ci, mut vi) = (Vec::new(), Vec::new(), Vec::new());
    let mut b = Vec::with_capacity(2 * n + 1);
    let mut cones = Vec::new();
    let mut row0 = 0;
    if let Some(e) = origin_row {
        for (j, &v) in e.iter().enumerate() {
            if v != 0.0 {
                ri.push(0);
                ci.push(j);
                vi.push(v);
            }
        }
        b.push(0.0);
        cones.push(SupportedConeT::ZeroConeT(1));
        row0 = 1;
    }
    // Rows row0 + 2k: (B a)_k − τ + s = u_k; row0 + 2k + 1: −(B a)_k − τ + s = −u_k.
    for (k, &uk) in u.iter().enumerate() {
        let (up, lo) = (row0 + 2 * k, row0 + 2 * k + 1);
        for (j, col) in cols.iter().enumerate() {
            let v = col[k];
            if v != 0.0 {
                ri.extend([up, lo]);
                ci.extend([j, j]);
                vi.extend([v, -v]);
            }
        }
        ri.extend([up, lo]);
        ci.extend([p, p]);
        vi.extend([-1.0, -1.0]);
        b.extend([uk, -uk]);
    }
    cones.push(SupportedConeT::NonnegativeConeT(2 * n));
    ConicProblem {
        p: p_mat,
        q,
        a: CscMatrix::new_from_triplets(row0 + 2 * n, nx, ri, ci, vi),
        b,
        cones,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn chebyshev_conversion_matches_clenshaw() {
        let a = [0.3, -0.2, 0.7, 0.1, -0.05, 0.02, 0.4];
        let m = chebyshev_to_monomial(&a);
        for i in 0..=20 {
            let t = -1.0 + 0.1 * i as f64;
            let horner = m.iter().rev().fold(0.0, |acc, &c| acc * t + c);
            assert!((horner - clenshaw(&a, t)).abs() < 1e-14);
        }
        // T_4 = 8t^4 − 8t^2 + 1 exactly.
        assert_eq!(
            chebyshev_to_monomial(&[0.0, 0.0, 0.0, 0.0, 1.0]),
            [1.0, 0.0, -8.0, 0.0, 8.0]
        );
    }

    #[test]
    fn pow2_scale_is_tight() {
        assert_eq!(pow2_at_least(1.0), 1.0);
        assert_eq!(pow2_at_least(3.0), 4.0);
        assert_eq!(pow2_at_least(1.2e-4), 2.0_f64.powi(-13));
    }
}
