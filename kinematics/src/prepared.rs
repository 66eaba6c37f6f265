//! A manipulator with the per-arm constants of its inverse kinematics worked
//! out once.
//!
//! Every call of [`Manipulator::inverse`] derives, per arm, constants that
//! depend on the parameters only: the arm length and its reciprocal, the
//! neutral offset and mounting rotation, and which hinges shift and have the
//! fitted shape (zero along the hinge axis, odd lateral, even axial). For
//! parameters that do not change — the generated crate's, or a calibrated set
//! in firmware — [`Prepared`] holds them, and its inverse kinematics is bit
//! for bit [`Manipulator::inverse`]'s without that set-up.

use crate::chain::Neutral;
use crate::{Actuators, ArmParams, Error, InverseSolution, Manipulator, Model, Pose, Real};

/// The constants of one arm's inverse kinematics (see the module docs).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ArmConstants<T = f64> {
    /// l1 + … + l6, m.
    pub length: T,
    /// 1 / length, 1/m.
    pub inv_length: T,
    /// R_bᵀ (p − b) − (0, 0, L): the neutral end point's offset from the
    /// chain's, m (zero, to 32 ulps, for a consistent geometry).
    pub offset: [T; 3],
    /// R_bᵀ R_a − I, row-major (zero unless the arm has a mounting rotation).
    pub rot: [[T; 3]; 3],
    /// Whether the arm has a mounting rotation (R_b ≠ R_a).
    pub mounted: bool,
    /// Per hinge θ1, θ2, θ4, θ5: whether its pivot shift is evaluated (it is
    /// not an ideal hinge).
    pub shifting: [bool; 4],
    /// Per hinge: whether its pivot shift has the fitted shape, evaluated in
    /// θ² (anything else takes the general, exact path).
    pub structured: [bool; 4],
}

impl<T: Real> ArmConstants<T> {
    /// The constants of `arm`.
    pub fn of(arm: &ArmParams<T>) -> Self {
        Self::for_model(arm, true)
    }

    /// The constants a model needs: without `pivot_shift` (the basic model,
    /// which never reads them) the hinge flags are left false instead of
    /// scanning the coefficients.
    #[inline(always)]
    pub(crate) fn for_model(arm: &ArmParams<T>, pivot_shift: bool) -> Self {
        let n = Neutral::of(arm);
        ArmConstants {
            length: n.length,
            inv_length: n.inv_length,
            offset: n.offset,
            rot: n.rot,
            mounted: n.mounted,
            shifting: core::array::from_fn(|k| pivot_shift && !arm.hinges[k].is_ideal()),
            structured: core::array::from_fn(|k| {
                pivot_shift && arm.hinges[k].off_structure(k & 1) == 0
            }),
        }
    }

    /// The chain's view of the constants.
    #[inline(always)]
    pub(crate) fn neutral(&self) -> Neutral<T> {
        Neutral {
            length: self.length,
            inv_length: self.inv_length,
            offset: self.offset,
            rot: self.rot,
            mounted: self.mounted,
        }
    }
}

/// A [`Manipulator`] with its [`ArmConstants`]. Build it with
/// [`Prepared::new`]; a `const` written by a code generator must hold exactly
/// what `new` computes ([`Prepared::is_consistent`] checks).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Prepared<T = f64> {
    /// The parameters.
    pub manipulator: Manipulator<T>,
    /// The constants of each arm, from `manipulator`.
    pub arms: [ArmConstants<T>; 6],
}

impl<T: Real> Prepared<T> {
    /// `manipulator` with its constants.
    pub fn new(manipulator: &Manipulator<T>) -> Self {
        Prepared {
            manipulator: *manipulator,
            arms: core::array::from_fn(|i| ArmConstants::of(&manipulator.arms[i])),
        }
    }

    /// Whether the constants are those of the parameters (a stale or
    /// hand-edited `const` is not).
    pub fn is_consistent(&self) -> bool {
        *self == Prepared::new(&self.manipulator)
    }

    /// [`Manipulator::inverse`] of the parameters, bit for bit.
    pub fn inverse(&self, model: Model, pose: &Pose<T>) -> Result<Actuators<T>, Error> {
        let mut out = InverseSolution::ZERO;
        self.manipulator
            .inverse_into(model, pose, Some(&self.arms), &mut out)?;
        Ok(out.actuators)
    }

    /// [`Manipulator::inverse_with_stats`] of the parameters, bit for bit.
    pub fn inverse_with_stats(
        &self,
        model: Model,
        pose: &Pose<T>,
    ) -> Result<InverseSolution<T>, Error> {
        let mut out = InverseSolution::ZERO;
        self.manipulator
            .inverse_into(model, pose, Some(&self.arms), &mut out)?;
        Ok(out)
    }
}
