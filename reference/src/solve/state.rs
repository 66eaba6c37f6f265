//! What a solve leaves behind: the state continuation starts from, and how it went.

use nalgebra::{UnitQuaternion, Vector3};

use crate::structure::Actions;

#[cfg(doc)]
use super::SolverOptions;

/// The pose of one body.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BodyPose {
    /// Position of the reference point, m.
    pub position: Vector3<f64>,
    /// Rotation from the initial orientation.
    pub rotation: UnitQuaternion<f64>,
}

/// Everything the solver knows about a solution; continuation starts from it.
#[derive(Debug, Clone)]
pub struct State {
    /// Per body.
    pub bodies: Vec<BodyPose>,
    /// Per member: internal force (N) and moment (N m) at the start, in the start frame.
    pub member_forces: Vec<[f64; 6]>,
    /// Per member: integration segments in use.
    pub segments: Vec<usize>,
    /// Lagrange multipliers of partly held rotations (reaction moments, N m).
    pub multipliers: Vec<f64>,
    /// Per slider: the multipliers of its held relative motions: forces along its
    /// three axes (N; the axial one zero when the slider is free) and the moment (N m),
    /// global components, on its sliding body.
    pub slider_forces: Vec<[f64; 6]>,
    /// The actions this state is in equilibrium with.
    pub actions: Actions,
}

/// How a solve went.
#[derive(Debug, Clone, PartialEq)]
pub struct Report {
    /// Newton iterations over all load steps and refinements.
    pub iterations: usize,
    /// Tangents computed and factorised (the rest of the iterations reuse one).
    pub tangents: usize,
    /// Load steps taken (accepted).
    pub load_steps: usize,
    /// Steps that had to be cut.
    pub cuts: usize,
    /// Segments per member at the end.
    pub segments: Vec<usize>,
    /// Largest estimated discretisation error over the members (see
    /// [`SolverOptions::discretisation_tolerance`]).
    pub discretisation_error: f64,
    /// Final scaled residual (max norm).
    pub residual: f64,
}
