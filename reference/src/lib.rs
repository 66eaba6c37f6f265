//! Exact large-deflection statics of spatial frames of slender beams.
//!
//! Each member is an extensible Kirchhoff rod whose shape is integrated exactly (to a
//! stated discretisation error) by [`rod`]; rigid bodies and nodes join members into a
//! [`Structure`] with its constraints and loads; [`solve`] runs Newton on the full
//! system. [`problem`] reads standalone problem files, [`geometry`] the manipulator's
//! geometry file, and [`hinge`] and [`mechanism`] build its structures.

// Index loops over small fixed-size arrays read like the equations they implement.
#![allow(clippy::needless_range_loop)]

pub mod geometry;
pub mod hinge;
pub mod input;
pub mod mechanism;
pub mod pose;
pub mod problem;
pub mod rod;
pub mod rotation;
pub mod section;
pub mod solve;
pub mod structure;

pub use section::{Material, Section, Stiffness};
pub use solve::{Report, SolveError, Solver, SolverOptions, State};
pub use structure::{Actions, BodyId, Structure};
