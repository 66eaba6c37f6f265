#![no_std]
#![forbid(unsafe_code)]
#![warn(missing_docs)]
// `!(x >= limit)` is deliberate throughout: it is also true for NaN, so a NaN
// can never pass a convergence or singularity test.
#![allow(clippy::neg_cmp_op_on_partial_ord)]
// Index loops over parallel fixed-size arrays (angles, sines, cosines, steps)
// read more plainly than zipped iterators.
#![allow(clippy::needless_range_loop)]
//! no_std, allocation-free kinematics of the six-arm flexure manipulator.
//!
//! Three models of the paper (section 2), all over the same plain-data
//! parameters ([`Manipulator`], `const`-constructible so that a generated
//! crate can bake them in and calibration can perturb them at run time):
//!
//! * [`Model::FirstOrder`]: rigid links between spherical joints.
//! * [`Model::BasicDh`]: each arm a serial chain with ideal hinges.
//! * [`Model::ImprovedDh`]: the chain with pivot-shifting hinges, and
//!   optionally the set-point correction for the hinges' load-dependent
//!   deflection ([`LoadCorrection`]).
//!
//! [`Manipulator::inverse`] maps a [`Pose`] to [`Actuators`] set-points,
//! [`Manipulator::forward`] the other way. Every call is bounded (fixed
//! iteration caps), allocates nothing, and returns an [`Error`] instead of
//! panicking, whatever the input. Units are SI: m and rad.
//!
//! The arithmetic is generic over [`Real`] (`f64`, and `f32` for
//! single-precision FPUs); transcendental functions come from `libm`, so a
//! firmware build computes the host's results bit for bit.

mod chain;
mod error;
mod forward;
mod free_mirror;
mod general;
mod hinge;
mod inverse;
mod lanes;
mod linalg;
mod load_correction;
mod manipulator;
mod model;
mod monomials;
mod pose;
mod prepared;
mod real;
mod sequence;
mod set_point_map;
mod set_point_polynomial;

pub use error::Error;
pub use forward::{FORWARD_MAX_ITERATIONS, ForwardSolution};
pub use free_mirror::{
    FREE_MIRROR_MAX_DEGREE, FREE_MIRROR_MAX_ITERATIONS, FREE_MIRROR_TERMS, FreeMirror,
    free_mirror_terms,
};
pub use hinge::{HingeShift, MAX_TERMS, ParasiticRotation};
pub use inverse::{INVERSE_MAX_ITERATIONS, InverseSolution};
pub use lanes::P2;
pub use load_correction::{
    LOAD_CORRECTION_MAX_DEGREE, LOAD_CORRECTION_MAX_DEGREE_SET_POINT, LOAD_CORRECTION_SET_POINT,
    LOAD_CORRECTION_TERMS, LoadCorrection, load_correction_terms,
};
pub use manipulator::{ArmParams, Manipulator};
pub use model::Model;
pub use pose::Pose;
pub use prepared::{ArmConstants, PairConstants, Prepared};
pub use real::Real;
pub use sequence::{ArmSequence, Joint};
pub use set_point_map::{
    CURVATURE_BOX, Dual, Pairs, PoseStart, SET_POINT_MAP_MAX_DEGREE, SetPointMap, Six,
    for_each_exponent as set_point_map_exponents, in_box as set_point_map_in_box,
    term_count as set_point_map_terms,
};

/// Actuator set-points r of arms 1 … 6, m; all zero in the neutral pose.
pub type Actuators<T = f64> = [T; 6];

/// One arm's joint vector q = (r \[m\], θ1 … θ5 \[rad\]).
pub type Joints<T = f64> = [T; 6];
