//! Why a solve failed: the public error and the Newton iteration's own failures.

/// Why a solve failed.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SolveError {
    /// The tangent is singular: the structure can move without resistance.
    #[error(
        "the structure is not restrained (singular stiffness): body '{body}' can move freely; add supports"
    )]
    Singular {
        /// The body with the largest free motion.
        body: String,
    },
    /// Newton still failed after cutting the step `cuts` times.
    #[error(
        "the solver cannot follow the load: Newton failed at load factor {load_factor:.6} after {cuts} step cuts (last scaled residual {residual:.3e})"
    )]
    NotConverged {
        /// Fraction of the way from the previous actions to the new ones that was reached.
        load_factor: f64,
        /// Cuts made.
        cuts: usize,
        /// Last residual.
        residual: f64,
    },
    /// The structure is malformed.
    #[error("invalid structure: {0}")]
    InvalidStructure(String),
    /// The actions do not match the structure.
    #[error("actions do not match the structure: {0}")]
    BadActions(String),
}

/// How one Newton solve failed; the load stepping decides what that means for the solve.
pub(super) enum Failure {
    /// The tangent cannot be factorised or gives a non-finite step (body index).
    Singular(usize),
    /// Newton did not converge (last residual).
    Diverged(f64),
    /// Newton asked for an enormous step (body index, residual).
    Huge(usize, f64),
}
