//! Solver settings.

/// Solver settings.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SolverOptions {
    /// Convergence tolerance on the scaled residual (max norm): positions relative to the
    /// member length, rotations in rad, forces relative to EI/L² of the attached members.
    pub tolerance: f64,
    /// Newton iterations allowed per load step before the step is cut.
    pub max_iterations: usize,
    /// Initial number of load steps from the previous actions to the new ones.
    pub initial_steps: usize,
    /// How many times a step may be halved before the solve is abandoned.
    pub max_cuts: usize,
    /// Target discretisation error per member (estimated end position error / length plus
    /// rotation error in rad); members without a fixed segment count are refined until met.
    pub discretisation_tolerance: f64,
    /// Segments a member starts with when the structure leaves the choice to the solver.
    pub initial_segments: usize,
    /// Upper bound of automatic refinement.
    pub max_segments: usize,
}

impl Default for SolverOptions {
    fn default() -> Self {
        SolverOptions {
            tolerance: 1e-12,
            max_iterations: 30,
            initial_steps: 1,
            max_cuts: 16,
            discretisation_tolerance: 1e-11,
            initial_segments: 2,
            max_segments: 512,
        }
    }
}
