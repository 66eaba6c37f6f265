//! Which kinematic model to evaluate.

/// The kinematic models; all read their parameters from a
/// [`Manipulator`](crate::Manipulator) at run time.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Model {
    /// Rigid links with spherical joints at b and p (paper section 2.3):
    /// set-point = |p' − b| − |p − b| with p' = t + R p. Uses `base` and
    /// `attach` only; there are no joint angles (reported as 0).
    FirstOrder,
    /// The D–H chain with ideal hinges, ε ≡ 0 (paper section 2.6).
    BasicDh,
    /// The D–H chain with pivot-shifting hinges `Trans(ε(θ)) · Rot(θ)` (paper
    /// section 2.7), times `R_par(φ(θ))` for a hinge with a
    /// [`ParasiticRotation`](crate::ParasiticRotation), plus each arm's load-dependent set-point correction
    /// ([`LoadCorrection`](crate::LoadCorrection), beyond the paper) when its parameters
    /// carry one. Solutions whose hinge angles leave a hinge's fitted range
    /// are rejected.
    ImprovedDh,
}

impl Model {
    /// Whether the model uses the hinges' pivot shifts.
    pub const fn pivot_shift(self) -> bool {
        matches!(self, Model::ImprovedDh)
    }
}
