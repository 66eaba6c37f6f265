//! Newton–Raphson on the full tangent of a [`Structure`], with load stepping, automatic step
//! cutting and automatic refinement of the member discretisation.
//!
//! Unknowns: per free body its position and a spatial rotation increment (R ← exp(δφ) R),
//! per member the internal force and moment at its start in the start frame, per partly
//! held rotation a Lagrange multiplier. Equations: equilibrium of every free body DOF,
//! compatibility of every member's shot end with the body it is clamped to, and the held
//! rotation components. The tangent is assembled member by member (each member's 18×18
//! block by finite differences of its exact shooting map) and factorised by faer's sparse
//! LU, whose symbolic analysis is reused across iterations. The numeric factorisation is
//! reused too (modified Newton) across iterations, load steps and solves while the steps
//! it gives contract the residual fast enough; otherwise it is recomputed.

mod diagnose;
mod error;
mod layout;
mod newton;
mod options;
mod residual;
mod slider;
mod stability;
mod state;
mod stepping;
mod stiffness;
mod tangent;

pub use error::{Buckling, SolveError};
pub use options::SolverOptions;
pub use state::{BodyPose, Report, State};
pub use stepping::RETRY_STEPS;
pub use stiffness::{STIFFNESS_ORDER, StiffnessError};

use faer::sparse::linalg::solvers::{Lu, SymbolicLu};
use layout::{Layout, layout};
use nalgebra::{Rotation3, UnitQuaternion};

use crate::structure::Structure;

/// Solves one structure repeatedly, continuing from the last solution.
pub struct Solver {
    structure: Structure,
    options: SolverOptions,
    layout: Layout,
    frames: Vec<UnitQuaternion<f64>>,
    state: State,
    symbolic: Option<SymbolicLu<usize>>,
    /// The last factorised tangent: Newton keeps using it while it contracts well (a
    /// modified Newton), across iterations, load steps and solves.
    factor: Option<Lu<usize, f64>>,
}

const FD_STEP: f64 = 1e-7;

/// Members shot side by side (see [`shoot_lanes`]).
const LANES: usize = 4;

/// Structures with at least this many members shoot and differentiate them in parallel;
/// smaller ones (an arm of the inverse analysis, itself solved in parallel with the
/// others) do not gain from it.
const PARALLEL_MEMBERS: usize = 32;

/// Largest ratio of a member's stiffnesses, max(EA·L², EIy, EIz, GJ) / min(EIy, EIz, GJ),
/// that the finite-difference tangent resolves in f64 (dimensionless). The reference
/// leaves (100 µm) have about 2e5, 1 µm leaves about 2e9; 0.1 µm leaves (2e11) make the
/// tangent singular. A solve of a restrained structure whose tangent turns out singular
/// is reported as [`SolveError::IllConditioned`] when a member exceeds this.
pub const MAX_STIFFNESS_RATIO: f64 = 1e10;

/// How far beyond the structure's scale a target may lie (dimensionless): a held
/// translation at most this times [`Structure::extent`], a load's force components at
/// most this times the largest member axial stiffness EA, its moment components at most
/// this times EA times the extent. Beyond these the numbers overflow or no solve could
/// follow; [`Solver::solve`] refuses them at once with [`SolveError::TargetOutOfRange`].
pub const MAX_TARGET_RATIO: f64 = 1e6;

impl Solver {
    /// Prepares `structure`; the initial state is the undeformed structure under zero actions.
    pub fn new(structure: Structure, options: SolverOptions) -> Result<Self, SolveError> {
        let layout = layout(&structure)?;
        let frames = structure
            .members
            .iter()
            .map(|m| {
                UnitQuaternion::from_rotation_matrix(&Rotation3::from_matrix_unchecked(m.frame))
            })
            .collect();
        let state = State {
            bodies: structure
                .bodies
                .iter()
                .map(|b| BodyPose {
                    position: b.origin,
                    rotation: UnitQuaternion::identity(),
                })
                .collect(),
            member_forces: vec![[0.0; 6]; structure.members.len()],
            segments: structure
                .members
                .iter()
                .map(|m| m.segments.unwrap_or(options.initial_segments).max(1))
                .collect(),
            multipliers: vec![0.0; layout.multipliers.len()],
            slider_forces: vec![[0.0; 6]; structure.sliders.len()],
            actions: structure.zero_actions(),
        };
        Ok(Solver {
            structure,
            options,
            layout,
            frames,
            state,
            symbolic: None,
            factor: None,
        })
    }

    /// The structure being solved.
    pub fn structure(&self) -> &Structure {
        &self.structure
    }

    /// The options.
    pub fn options(&self) -> &SolverOptions {
        &self.options
    }

    /// The last converged state.
    pub fn state(&self) -> &State {
        &self.state
    }

    /// Replaces the state continuation starts from (e.g. a stored solution).
    pub fn set_state(&mut self, state: State) {
        self.state = state;
    }

    /// Number of unknowns of the Newton system.
    pub fn unknowns(&self) -> usize {
        self.layout.size
    }
}
