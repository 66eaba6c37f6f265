//! Why a solve failed: the public error and the Newton iteration's own failures.

#[cfg(doc)]
use super::{MAX_STIFFNESS_RATIO, MAX_TARGET_RATIO};

/// Why a solve failed.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SolveError {
    /// The supports and prescribed DOF leave a rigid motion free (judged from the
    /// structure alone, see [`Structure::free_motion`](crate::structure::Structure::free_motion)).
    #[error(
        "the structure is not restrained (singular stiffness): body '{body}' can {motion} without resistance; add supports or prescribed DOF that hold it"
    )]
    Singular {
        /// The body with the largest free motion.
        body: String,
        /// The free motion, e.g. "rotate about (0, 1, 0)".
        motion: String,
    },
    /// The supports restrain the structure but its tangent is singular because one
    /// member's stiffnesses are further apart than the finite-difference tangent resolves
    /// in f64 (more than [`MAX_STIFFNESS_RATIO`]).
    #[error(
        "the stiffness is singular although the supports restrain the structure: member {member} (from '{from}' to '{to}') has stiffnesses {ratio:.1e} times apart (max(EA L^2, EIy, EIz, GJ) / min(EIy, EIz, GJ)), more than the {limit:.0e} the solver's tangent resolves in f64; give it a less slender section (a thicker leaf) or a shorter length"
    )]
    IllConditioned {
        /// Index of the member.
        member: usize,
        /// Name of its start body.
        from: String,
        /// Name of its end body.
        to: String,
        /// Its stiffness ratio (dimensionless).
        ratio: f64,
        /// [`MAX_STIFFNESS_RATIO`].
        limit: f64,
    },
    /// The iteration produced NaN or infinity.
    #[error(
        "the solver cannot follow the load: the iteration produced non-finite numbers (NaN or infinity) at load factor {load_factor:.6}; the loads or prescribed motions are far beyond what the structure can follow"
    )]
    NonFinite {
        /// Fraction of the way from the previous actions to the new ones that was reached.
        load_factor: f64,
    },
    /// The structure is restrained and well conditioned, yet its tangent became singular
    /// on the way to the target.
    #[error(
        "the solver cannot follow the load: the structure is restrained, but its stiffness became singular at load factor {load_factor:.6} (body '{body}' moves without resistance there); the target lies beyond a limit point (buckling, snap-through) or outside what the structure can reach"
    )]
    LostPath {
        /// Fraction of the way from the previous actions to the new ones that was reached.
        load_factor: f64,
        /// The body with the largest motion in the singular direction.
        body: String,
    },
    /// A member is compressed to or beyond its sidesway buckling load, or the equilibrium
    /// reached is unstable: the target lies beyond the structure's stability limit (a
    /// thin leaf buckling under the torsion link's torque, see `solve/stability.rs`).
    #[error("{0}")]
    Buckled(Box<Buckling>),
    /// A load or prescribed value far outside anything the solver can follow.
    #[error(
        "{what} = {value:e} is far outside anything the solver can follow (at most {limit:.1e}: MAX_TARGET_RATIO times the structure's size or its members' axial stiffness)"
    )]
    TargetOutOfRange {
        /// Which value, naming the body.
        what: String,
        /// The value (m, N or N m).
        value: f64,
        /// The bound it exceeds, same unit; see [`MAX_TARGET_RATIO`].
        limit: f64,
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

/// What [`SolveError::Buckled`] reports: where and how far the structure is past its
/// stability limit.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error(
    "the structure buckles at load factor {load_factor:.6}: member {member} (from '{from}' to '{to}') carries a compression of {compression:.4e} N, {ratio:.3} times its sidesway buckling load pi^2 EI/L^2 = {critical:.4e} N{}; the target lies beyond the design's stability limit (thicker leaves or a torsionally softer link move it)",
    unstable_note(*.unstable_directions)
)]
pub struct Buckling {
    /// Fraction of the way from the previous actions to the new ones that was reached.
    pub load_factor: f64,
    /// Index of the most compressed member (relative to its buckling load).
    pub member: usize,
    /// Name of its start body.
    pub from: String,
    /// Name of its end body.
    pub to: String,
    /// Its axial compression, N.
    pub compression: f64,
    /// Its sidesway buckling load π² EI_min / L², N.
    pub critical: f64,
    /// compression / critical (dimensionless).
    pub ratio: f64,
    /// Directions of negative stiffness of the equilibrium reached (0: it is stable); `None` where the structure's stability is not checked.
    pub unstable_directions: Option<usize>,
}

fn unstable_note(directions: Option<usize>) -> String {
    match directions {
        Some(0) => {
            ", and the last equilibrium reached is still stable (the path folds or snaps beyond it)"
                .into()
        }
        Some(1) => ", and the equilibrium is unstable in 1 direction".into(),
        Some(n) => format!(", and the equilibrium is unstable in {n} directions"),
        None => String::new(),
    }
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
