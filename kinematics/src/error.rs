//! Why a kinematics call failed.

use core::fmt;

use crate::Real;

/// Why a kinematics call failed. Every public function returns it instead of
/// panicking.
///
/// Arm numbers are 1-based (1 ..= 6, the paper's numbering); joint numbers
/// name the chain angle θ1 … θ5 (the hinges are θ1, θ2, θ4, θ5, the torsion
/// link is θ3). Numbers are reported as `f64` whatever the computation type.
#[derive(Clone, Copy, Debug, PartialEq)]
#[non_exhaustive]
pub enum Error {
    /// An input is NaN or ±∞.
    NotFinite {
        /// Which input, e.g. `"pose.x"` or `"actuators[2]"` (0-based index).
        what: &'static str,
    },
    /// The rotation cannot be written in the paper's parameterisation:
    /// λ1² + λ2² + λ3² > 1 with λ1 = sin(a/2), λ2 = sin(b/2), λ3 = sin(c/2).
    NotRepresentable {
        /// λ1² + λ2² + λ3², dimensionless.
        sum_of_squares: f64,
    },
    /// A quaternion of zero norm, or a matrix that is not a proper rotation
    /// (not orthonormal or a reflection), was given to a pose constructor.
    NotARotation,
    /// The free mirror's pose shift could not be inverted
    /// ([`FreeMirror::held_pose`](crate::FreeMirror::held_pose)): the
    /// fixed-point iteration stopped at its cap still moving.
    FreeMirrorNotConverged {
        /// Iterations done.
        iterations: u8,
        /// The last change of the pose, m or rad.
        change: f64,
    },
    /// Newton–Raphson stopped at its iteration cap with the residual still
    /// above the tolerance.
    NotConverged {
        /// Arm (1 ..= 6) whose inverse kinematics failed; `None` for the
        /// forward kinematics of the whole manipulator.
        arm: Option<u8>,
        /// Iterations done.
        iterations: u8,
        /// Largest residual left, non-dimensionalised (position / arm length,
        /// rotation in rad; forward: set-point / arm length).
        residual: f64,
    },
    /// A Jacobian's |determinant|, non-dimensionalised, is below
    /// [`Real::SINGULAR_DET`](crate::Real::SINGULAR_DET).
    SingularJacobian {
        /// Arm (1 ..= 6) whose chain Jacobian is singular; `None` for the
        /// pose Jacobian of the forward kinematics.
        arm: Option<u8>,
        /// |det| of the non-dimensionalised Jacobian.
        determinant: f64,
        /// Threshold it fell below.
        threshold: f64,
    },
    /// A solved hinge angle lies outside the range its pivot-shift polynomial
    /// was fitted over (improved D–H model only).
    OutsideFittedRange {
        /// Arm, 1 ..= 6.
        arm: u8,
        /// Joint: 1, 2, 4 or 5 (θ1, θ2, θ4, θ5).
        joint: u8,
        /// The solved angle, rad.
        angle: f64,
        /// Fitted range [min, max], rad.
        range: [f64; 2],
    },
    /// A non-finite number appeared inside the computation although the
    /// inputs were finite: an input far too large for the model (e.g. 1e300 m)
    /// or parameters that are not finite.
    Overflow {
        /// Arm (1 ..= 6) where it happened; `None` for the pose itself.
        arm: Option<u8>,
    },
    /// A parameter of the [`Manipulator`](crate::Manipulator) is invalid
    /// (reported by [`Manipulator::validate`](crate::Manipulator::validate)).
    InvalidParameter {
        /// Arm, 1 ..= 6.
        arm: u8,
        /// Which parameter and what is wrong with it.
        what: &'static str,
    },
}

impl fmt::Display for Error {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match *self {
            Error::NotFinite { what } => write!(
                f,
                "{what} is NaN or infinite; pass finite numbers in SI units (m, rad)"
            ),
            Error::NotRepresentable { sum_of_squares } => write!(
                f,
                "rotation not representable: sin²(a/2) + sin²(b/2) + sin²(c/2) = {sum_of_squares} > 1; \
                 reduce the rotation angles a, b, c"
            ),
            Error::NotARotation => write!(
                f,
                "not a rotation: the quaternion has zero norm or the matrix is not orthonormal with \
                 determinant +1; pass a proper rotation"
            ),
            Error::FreeMirrorNotConverged { iterations, change } => write!(
                f,
                "the free mirror's pose shift could not be inverted in {iterations} fixed-point \
                 iterations (last change {change:e}); the pose is probably far outside the box \
                 the shift was fitted on"
            ),
            Error::NotConverged {
                arm: Some(arm),
                iterations,
                residual,
            } => write!(
                f,
                "inverse kinematics of arm {arm} did not converge in {iterations} Newton iterations \
                 (residual {residual:e}); the pose is probably outside the reachable workspace"
            ),
            Error::NotConverged {
                arm: None,
                iterations,
                residual,
            } => write!(
                f,
                "forward kinematics did not converge in {iterations} Newton iterations \
                 (residual {residual:e}); the set-points probably belong to no pose in the workspace"
            ),
            Error::SingularJacobian {
                arm: Some(arm),
                determinant,
                threshold,
            } => write!(
                f,
                "arm {arm}: chain Jacobian is singular (non-dimensional |det| = {determinant:e} < \
                 {threshold:e}); the pose puts the arm at or near a singular configuration, \
                 command a pose closer to the neutral pose"
            ),
            Error::SingularJacobian {
                arm: None,
                determinant,
                threshold,
            } => write!(
                f,
                "forward kinematics: pose Jacobian is singular (non-dimensional |det| = \
                 {determinant:e} < {threshold:e}); the set-points do not determine the pose there"
            ),
            Error::OutsideFittedRange {
                arm,
                joint,
                angle,
                range,
            } => write!(
                f,
                "arm {arm}: hinge angle θ{joint} = {angle} rad is outside the range \
                 [{}, {}] rad its pivot shift was fitted over; command a pose nearer the neutral \
                 pose or refit the hinge over a wider range",
                range[0], range[1]
            ),
            Error::Overflow { arm: Some(arm) } => write!(
                f,
                "arm {arm}: a non-finite value appeared inside the computation; the input is far \
                 too large for the model or a parameter is not finite (see Manipulator::validate)"
            ),
            Error::Overflow { arm: None } => write!(
                f,
                "a non-finite value appeared inside the computation; the input is far too large \
                 for the model or a parameter is not finite (see Manipulator::validate)"
            ),
            Error::InvalidParameter { arm, what } => {
                write!(f, "arm {arm}: invalid parameter: {what}")
            }
        }
    }
}

impl core::error::Error for Error {}

/// `Err(NotFinite)` naming, by `names`, the first of `values` that is NaN or ±∞.
#[inline(always)]
pub(crate) fn check_finite<T: Real>(
    values: &[T; 6],
    names: &'static [&'static str; 6],
) -> Result<(), Error> {
    for (v, &what) in values.iter().zip(names) {
        if !v.is_finite() {
            return Err(Error::NotFinite { what });
        }
    }
    Ok(())
}

/// `["name[0]", …, "name[5]"]`: the names of a six-vector's elements for
/// [`check_finite`], written out at compile time (the error holds a
/// `&'static str`).
macro_rules! element_names {
    ($name:literal) => {
        [
            concat!($name, "[0]"),
            concat!($name, "[1]"),
            concat!($name, "[2]"),
            concat!($name, "[3]"),
            concat!($name, "[4]"),
            concat!($name, "[5]"),
        ]
    };
}
pub(crate) use element_names;
