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

use crate::rod::{Shot, shoot_lanes};
use crate::rotation;
use crate::structure::{Actions, BodyId, Structure};
use faer::Mat;
use faer::linalg::solvers::Solve;
use faer::sparse::linalg::solvers::{Lu, SymbolicLu};
use faer::sparse::{SparseColMat, Triplet};
use nalgebra::{Matrix3, Rotation3, UnitQuaternion, Vector3};
use rayon::prelude::*;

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

#[derive(Debug, Clone, Copy)]
enum RotationDofs {
    Free([usize; 3]),
    Held,
    Partial([usize; 3]),
}

#[derive(Debug, Clone)]
struct BodyLayout {
    translation: [Option<usize>; 3],
    rotation: RotationDofs,
    /// Constraint index and component holding translation k / rotation k.
    held_by: [Option<usize>; 6],
    force_scale: f64,
    length_scale: f64,
    /// Axes of the translation unknowns and equations (columns, global).
    axes: Matrix3<f64>,
}

#[derive(Debug, Clone, Copy)]
struct Multiplier {
    body: usize,
    component: usize,
    constraint: usize,
    index: usize,
}

/// The index map of unknowns and equations (they share indices: equation i belongs to
/// unknown i, which keeps the pattern structurally symmetric).
#[derive(Debug, Clone)]
struct Layout {
    bodies: Vec<BodyLayout>,
    members: Vec<usize>,
    multipliers: Vec<Multiplier>,
    size: usize,
}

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

/// What a converged Newton solve returns: iterations, tangents factorised, the final
/// scaled residual and the shots of the converged state.
struct Converged {
    iterations: usize,
    tangents: usize,
    residual: f64,
    shots: Vec<Shot>,
}

/// A step taken with a stale tangent must reduce the residual at least by this factor, or
/// the tangent is recomputed at the new iterate.
const CONTRACTION: f64 = 0.25;

/// A solve converged with stale-tangent steps is polished to this fraction of the
/// tolerance; when those steps stop contracting first, one step with a fresh tangent
/// finishes it (a Newton step from a converged iterate lands at round-off).
const POLISH: f64 = 1e-3;

const FD_STEP: f64 = 1e-7;

/// Members shot side by side (see [`shoot_lanes`]).
const LANES: usize = 4;

/// Structures with at least this many members shoot and differentiate them in parallel;
/// smaller ones (an arm of the inverse analysis, itself solved in parallel with the
/// others) do not gain from it.
const PARALLEL_MEMBERS: usize = 32;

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

    /// Moves from the current state's actions to `target` in load steps, cutting steps
    /// where Newton fails, then refines the discretisation until it meets the tolerance.
    pub fn solve(&mut self, target: &Actions) -> Result<Report, SolveError> {
        self.check_actions(target)?;
        let from = self.state.actions.clone();
        let mut report = Report {
            iterations: 0,
            tangents: 0,
            load_steps: 0,
            cuts: 0,
            segments: vec![],
            discretisation_error: 0.0,
            residual: 0.0,
        };
        let mut lambda = 0.0;
        let mut step = 1.0 / self.options.initial_steps.max(1) as f64;
        let min_step =
            0.5f64.powi(self.options.max_cuts as i32) / self.options.initial_steps.max(1) as f64;
        let mut previous: Option<(State, f64)> = None;
        let mut last_shots: Option<Vec<Shot>> = None;
        while lambda < 1.0 {
            let next = (lambda + step).min(1.0);
            let actions = interpolate(&from, target, next);
            let mut trial = self.state.clone();
            // secant predictor from the last two converged states
            if let Some((prev, prev_lambda)) = &previous {
                let ratio = (next - lambda) / (lambda - prev_lambda);
                extrapolate(&mut trial, prev, ratio);
            }
            trial.actions = actions;
            match self.newton(&mut trial) {
                Ok(done) if self.refine_if_coarse(&mut trial, &done.shots) => {
                    // converged on a discretisation far too coarse for this shape: such a
                    // solution may be an artefact, so redo the step on the refined members
                    report.iterations += done.iterations;
                    report.tangents += done.tangents;
                    self.state.segments = trial.segments;
                }
                Ok(done) => {
                    report.iterations += done.iterations;
                    report.tangents += done.tangents;
                    report.load_steps += 1;
                    report.residual = done.residual;
                    previous = Some((std::mem::replace(&mut self.state, trial), lambda));
                    last_shots = Some(done.shots);
                    lambda = next;
                    if done.iterations <= 4 || done.tangents <= 1 {
                        step *= 2.0;
                    }
                }
                Err(failure) => {
                    report.cuts += 1;
                    step *= 0.5;
                    previous = None;
                    if step < min_step {
                        return Err(match failure {
                            // still a huge step at a tiny load increment: nothing resists
                            Failure::Huge(body, _) | Failure::Singular(body) => {
                                SolveError::Singular {
                                    body: self.structure.bodies[body].name.clone(),
                                }
                            }
                            Failure::Diverged(residual) => SolveError::NotConverged {
                                load_factor: lambda,
                                cuts: report.cuts,
                                residual,
                            },
                        });
                    }
                }
            }
        }
        // refine members whose estimated discretisation error is too large
        loop {
            let shots = match last_shots.take() {
                Some(shots) => shots,
                None => self.shots(&self.state),
            };
            let mut refined = false;
            let mut worst: f64 = 0.0;
            for (i, shot) in shots.iter().enumerate() {
                worst = worst.max(shot.error);
                if self.structure.members[i].segments.is_none()
                    && shot.error > self.options.discretisation_tolerance
                    && self.state.segments[i] < self.options.max_segments
                {
                    self.state.segments[i] *= 2;
                    refined = true;
                }
            }
            report.discretisation_error = worst;
            if !refined {
                break;
            }
            let mut trial = self.state.clone();
            match self.newton(&mut trial) {
                Ok(done) => {
                    report.iterations += done.iterations;
                    report.tangents += done.tangents;
                    report.residual = done.residual;
                    self.state = trial;
                    last_shots = Some(done.shots);
                }
                Err(Failure::Singular(body)) => {
                    return Err(SolveError::Singular {
                        body: self.structure.bodies[body].name.clone(),
                    });
                }
                Err(Failure::Diverged(residual) | Failure::Huge(_, residual)) => {
                    return Err(SolveError::NotConverged {
                        load_factor: 1.0,
                        cuts: report.cuts,
                        residual,
                    });
                }
            }
        }
        report.segments = self.state.segments.clone();
        Ok(report)
    }

    /// Doubles the segments of every automatically discretised member of `state` whose
    /// estimated error exceeds a coarse bound (1e4 × the target); true when any was.
    fn refine_if_coarse(&self, state: &mut State, shots: &[Shot]) -> bool {
        let bound = 1e4 * self.options.discretisation_tolerance;
        let mut refined = false;
        for (i, shot) in shots.iter().enumerate() {
            if self.structure.members[i].segments.is_none()
                && shot.error > bound
                && state.segments[i] < self.options.max_segments
            {
                state.segments[i] *= 2;
                refined = true;
            }
        }
        refined
    }

    fn check_actions(&self, a: &Actions) -> Result<(), SolveError> {
        if a.loads.len() != self.structure.loads.len()
            || a.prescribed.len() != self.structure.constraints.len()
        {
            return Err(SolveError::BadActions(format!(
                "{} loads and {} prescribed entries given, the structure has {} and {}",
                a.loads.len(),
                a.prescribed.len(),
                self.structure.loads.len(),
                self.structure.constraints.len()
            )));
        }
        let finite = a
            .loads
            .iter()
            .all(|(f, m)| f.iter().chain(m.iter()).all(|v| v.is_finite()))
            && a.prescribed.iter().all(|p| p.iter().all(|v| v.is_finite()));
        if !finite {
            return Err(SolveError::BadActions(
                "a load or prescribed value is not finite".into(),
            ));
        }
        Ok(())
    }

    /// Shoots every member of `state`.
    pub fn shots(&self, state: &State) -> Vec<Shot> {
        // runs of up to LANES consecutive members with the same segment count, shot side
        // by side (a short run repeats its last member in the spare lanes)
        let count = self.structure.members.len();
        let mut runs = Vec::with_capacity(count.div_ceil(LANES));
        let mut i = 0;
        while i < count {
            let mut j = i + 1;
            while j < count && j - i < LANES && state.segments[j] == state.segments[i] {
                j += 1;
            }
            runs.push((i, j));
            i = j;
        }
        let run = |&(i, j): &(usize, usize)| {
            let pick = |l: usize| (i + l).min(j - 1);
            let rods = std::array::from_fn(|l| &self.structure.members[pick(l)].rod);
            let w = std::array::from_fn(|l| state.member_forces[pick(l)]);
            let shots: [Shot; LANES] = shoot_lanes(rods, state.segments[i], &w);
            shots[..j - i].to_vec()
        };
        if count >= PARALLEL_MEMBERS {
            runs.par_iter().flat_map_iter(run).collect()
        } else {
            runs.iter().flat_map(run).collect()
        }
    }

    /// Sets the held DOF of every body to the values of `state.actions`.
    fn apply_prescribed(&self, state: &mut State) {
        for (b, bl) in self.layout.bodies.iter().enumerate() {
            // translation components along the body's axes: held ones take their values
            let origin = self.structure.bodies[b].origin;
            let mut local = bl.axes.transpose() * (state.bodies[b].position - origin);
            for k in 0..3 {
                if let Some(c) = bl.held_by[k] {
                    local[k] = state.actions.prescribed[c][k];
                }
            }
            state.bodies[b].position = origin + bl.axes * local;
            if let RotationDofs::Held = bl.rotation {
                let mut psi = Vector3::zeros();
                for k in 0..3 {
                    if let Some(c) = bl.held_by[3 + k] {
                        psi[k] = state.actions.prescribed[c][3 + k];
                    }
                }
                state.bodies[b].rotation = rotation::exp(&psi);
            }
        }
    }

    /// Newton on `state` (its actions set) with a modified-Newton strategy: the last
    /// factorised tangent is kept while the steps it gives contract the residual by
    /// [`CONTRACTION`]; otherwise, or when a stale step fails, the tangent is recomputed
    /// (from the last good iterate). Convergence is judged on the true residual only.
    fn newton(&mut self, state: &mut State) -> Result<Converged, Failure> {
        self.apply_prescribed(state);
        let n = self.layout.size;
        let max_norm = |r: &[f64]| r.iter().fold(0.0f64, |a, r| a.max(r.abs()));
        let mut shots = self.shots(state);
        let mut residual = self.residual(state, &shots);
        let mut norm = max_norm(&residual);
        let mut iteration = 0;
        let mut tangents = 0;
        let mut refresh = self.factor.is_none();
        // whether the step to the current iterate used a tangent computed at its start
        let mut last_fresh = true;
        loop {
            if !norm.is_finite() {
                return Err(Failure::Diverged(norm));
            }
            // a Newton step lands near round-off once within tolerance; a stale-tangent
            // step converges only linearly, so polish (cheaply, with the same tangent) to
            // the accuracy a Newton step would have reached
            if norm <= self.options.tolerance
                && (last_fresh
                    || norm <= POLISH * self.options.tolerance
                    || iteration >= self.options.max_iterations)
            {
                return Ok(Converged {
                    iterations: iteration,
                    tangents,
                    residual: norm,
                    shots,
                });
            }
            if iteration >= self.options.max_iterations {
                return Err(Failure::Diverged(norm));
            }
            if refresh {
                let triplets = self.tangent(state, &shots);
                let matrix = SparseColMat::<usize, f64>::try_new_from_triplets(n, n, &triplets)
                    .map_err(|_| Failure::Diverged(norm))?;
                if self.symbolic.is_none() {
                    self.symbolic = Some(
                        SymbolicLu::try_new(matrix.symbolic())
                            .map_err(|_| Failure::Diverged(norm))?,
                    );
                }
                let symbolic = self.symbolic.clone().expect("symbolic LU set above");
                self.factor = None;
                let lu = Lu::try_new_with_symbolic(symbolic, matrix.as_ref())
                    .map_err(|_| Failure::Singular(self.loosest_body(None)))?;
                self.factor = Some(lu);
                tangents += 1;
            }
            let lu = self.factor.as_ref().expect("a tangent is factorised above");
            let mut rhs = Mat::<f64>::from_fn(n, 1, |i, _| -residual[i]);
            lu.solve_in_place(rhs.as_mut());
            let delta: Vec<f64> = (0..n).map(|i| rhs[(i, 0)]).collect();
            let big = delta.iter().fold(0.0f64, |a, d| {
                a.max(if d.is_finite() {
                    d.abs()
                } else {
                    f64::INFINITY
                })
            });
            if !big.is_finite() || big > 1e8 {
                if !refresh {
                    // a stale tangent: judge the step with a fresh one
                    refresh = true;
                    continue;
                }
                if !big.is_finite() {
                    return Err(Failure::Singular(self.loosest_body(Some(&delta))));
                }
                // a step this large is either a load step that is too big or a free
                // mechanism; cutting the step tells them apart
                return Err(Failure::Huge(self.loosest_body(Some(&delta)), norm));
            }
            let fresh = refresh;
            let converged = norm <= self.options.tolerance;
            let saved = (!fresh || converged).then(|| state.clone());
            self.update(state, &delta);
            iteration += 1;
            let next_shots = self.shots(state);
            let next_residual = self.residual(state, &next_shots);
            let next_norm = max_norm(&next_residual);
            last_fresh = fresh;
            if fresh && converged && (next_norm > norm || next_norm.is_nan()) {
                // the finishing Newton step found the round-off floor: keep the
                // converged iterate it started from
                *state = saved.expect("saved before a finishing step");
                return Ok(Converged {
                    iterations: iteration,
                    tangents,
                    residual: norm,
                    shots,
                });
            }
            if fresh {
                if iteration > 3 && next_norm > 1e3 * norm.max(1e-6) {
                    return Err(Failure::Diverged(next_norm));
                }
                refresh = false;
            } else if !(next_norm.is_finite() && next_norm < norm) {
                // the stale tangent made things worse: step again from the last iterate
                // with a fresh one (when polishing too: one Newton step from a converged
                // iterate lands at round-off, which the symmetry of a sweep relies on)
                *state = saved.expect("saved before a stale step");
                refresh = true;
                continue;
            } else if next_norm > CONTRACTION * norm {
                refresh = true;
            }
            shots = next_shots;
            residual = next_residual;
            norm = next_norm;
        }
    }

    /// The body with the largest motion in a (near) null vector of the tangent.
    fn loosest_body(&self, delta: Option<&[f64]>) -> usize {
        let Some(delta) = delta else { return 0 };
        let mut best = (0, -1.0);
        for (b, bl) in self.layout.bodies.iter().enumerate() {
            let mut v: f64 = 0.0;
            for idx in bl.translation.iter().flatten() {
                let d = delta[*idx];
                v = v.max(if d.is_finite() {
                    d.abs()
                } else {
                    f64::INFINITY
                });
            }
            if let RotationDofs::Free(r) | RotationDofs::Partial(r) = bl.rotation {
                for idx in r {
                    let d = delta[idx];
                    v = v.max(if d.is_finite() {
                        d.abs()
                    } else {
                        f64::INFINITY
                    });
                }
            }
            if v > best.1 {
                best = (b, v);
            }
        }
        best.0
    }

    fn update(&self, state: &mut State, delta: &[f64]) {
        for (b, bl) in self.layout.bodies.iter().enumerate() {
            for k in 0..3 {
                if let Some(i) = bl.translation[k] {
                    state.bodies[b].position += bl.axes.column(k) * (delta[i] * bl.length_scale);
                }
            }
            if let RotationDofs::Free(r) | RotationDofs::Partial(r) = bl.rotation {
                let dphi = Vector3::new(delta[r[0]], delta[r[1]], delta[r[2]]);
                let q = rotation::exp(&dphi) * state.bodies[b].rotation;
                state.bodies[b].rotation = UnitQuaternion::new_normalize(q.into_inner());
            }
        }
        for (m, &start) in self.layout.members.iter().enumerate() {
            let (fs, ls) = self.member_scales(m);
            for k in 0..3 {
                state.member_forces[m][k] += delta[start + k] * fs;
                state.member_forces[m][3 + k] += delta[start + 3 + k] * fs * ls;
            }
        }
        for (j, mult) in self.layout.multipliers.iter().enumerate() {
            let bl = &self.layout.bodies[mult.body];
            state.multipliers[j] += delta[mult.index] * bl.force_scale * bl.length_scale;
        }
    }

    fn member_scales(&self, m: usize) -> (f64, f64) {
        let member = &self.structure.members[m];
        let l = member.rod.length;
        (member.stiffness.min_bending() / (l * l), l)
    }

    /// The scaled residual of all equations.
    fn residual(&self, state: &State, shots: &[Shot]) -> Vec<f64> {
        let mut r = vec![0.0; self.layout.size];
        let mut generalised = vec![[0.0f64; 6]; self.structure.bodies.len()];
        for (m, member) in self.structure.members.iter().enumerate() {
            let a = member.start.body.0;
            let b = member.end.body.0;
            let out = self.member_terms(
                m,
                &state.bodies[a],
                &state.bodies[b],
                &state.member_forces[m],
                &shots[m],
            );
            let start = self.layout.members[m];
            r[start..start + 6].copy_from_slice(&out[0..6]);
            for k in 0..6 {
                generalised[a][k] += out[6 + k];
                generalised[b][k] += out[12 + k];
            }
        }
        self.add_loads(state, &mut generalised);
        for (j, mult) in self.layout.multipliers.iter().enumerate() {
            let (row, reaction) =
                self.multiplier_terms(mult, &state.bodies[mult.body].rotation, state);
            r[mult.index] = row;
            for k in 0..3 {
                generalised[mult.body][3 + k] += reaction[k] * state.multipliers[j];
            }
        }
        for (b, bl) in self.layout.bodies.iter().enumerate() {
            let force = bl.axes.transpose()
                * Vector3::new(generalised[b][0], generalised[b][1], generalised[b][2]);
            for k in 0..3 {
                if let Some(i) = bl.translation[k] {
                    r[i] = force[k] / bl.force_scale;
                }
            }
            if let RotationDofs::Free(idx) | RotationDofs::Partial(idx) = bl.rotation {
                for k in 0..3 {
                    r[idx[k]] = generalised[b][3 + k] / (bl.force_scale * bl.length_scale);
                }
            }
        }
        r
    }

    /// Generalised forces (force, moment about the reference point) on every body from the
    /// constraints: the reactions the supports supply, N and N m.
    pub fn reactions(&self) -> Vec<(BodyId, [f64; 6])> {
        let state = &self.state;
        let shots = self.shots(state);
        let mut generalised = vec![[0.0f64; 6]; self.structure.bodies.len()];
        for (m, member) in self.structure.members.iter().enumerate() {
            let a = member.start.body.0;
            let b = member.end.body.0;
            let out = self.member_terms(
                m,
                &state.bodies[a],
                &state.bodies[b],
                &state.member_forces[m],
                &shots[m],
            );
            for k in 0..6 {
                // member_terms returns the body terms unscaled, in N and N m
                generalised[a][k] += out[6 + k];
                generalised[b][k] += out[12 + k];
            }
        }
        self.add_loads(state, &mut generalised);
        let mut out = vec![];
        for (b, bl) in self.layout.bodies.iter().enumerate() {
            if bl.held_by.iter().any(|h| h.is_some()) {
                let mut g = generalised[b];
                for v in g.iter_mut() {
                    *v = -*v;
                }
                out.push((BodyId(b), g));
            }
        }
        out
    }

    fn add_loads(&self, state: &State, generalised: &mut [[f64; 6]]) {
        for (l, load) in self.structure.loads.iter().enumerate() {
            let (f, mo) = state.actions.loads[l];
            let b = load.body.0;
            let arm = state.bodies[b].rotation * load.offset;
            let moment = mo + arm.cross(&f);
            for k in 0..3 {
                generalised[b][k] += f[k];
                generalised[b][3 + k] += moment[k];
            }
        }
    }

    /// Constraint row ψ_k(R) − target and the reaction direction (∂ψ_k/∂δφ)ᵀ.
    fn multiplier_terms(
        &self,
        mult: &Multiplier,
        rot: &UnitQuaternion<f64>,
        state: &State,
    ) -> (f64, Vector3<f64>) {
        let psi = rotation::log(rot);
        let target = state.actions.prescribed[mult.constraint][3 + mult.component];
        let row = psi[mult.component] - target;
        let mut grad = Vector3::zeros();
        let h = FD_STEP;
        for k in 0..3 {
            let mut d = Vector3::zeros();
            d[k] = h;
            let plus = rotation::log(&(rotation::exp(&d) * rot))[mult.component];
            d[k] = -h;
            let minus = rotation::log(&(rotation::exp(&d) * rot))[mult.component];
            grad[k] = (plus - minus) / (2.0 * h);
        }
        (row, grad)
    }

    /// Compatibility (scaled, 6) and the generalised forces on the start and end bodies
    /// (N, N m about their reference points, 6 + 6) of member `m`.
    fn member_terms(
        &self,
        m: usize,
        pa: &BodyPose,
        pb: &BodyPose,
        w: &[f64; 6],
        shot: &Shot,
    ) -> [f64; 18] {
        let member = &self.structure.members[m];
        let qe = self.frames[m];
        let qs = pa.rotation * qe;
        let s: Matrix3<f64> = *qs.to_rotation_matrix().matrix();
        let xa = pa.position + pa.rotation * member.start.offset;
        let xb = pb.position + pb.rotation * member.end.offset;
        let pos = (s.transpose() * (xb - xa) - shot.position) / member.rod.length;
        let mis = rotation::log(&(shot.rotation.inverse() * qs.inverse() * (pb.rotation * qe)));
        let n = s * Vector3::new(w[0], w[1], w[2]);
        let m0 = s * Vector3::new(w[3], w[4], w[5]);
        let ml = s * shot.moment_end;
        let ma = m0 + (xa - pa.position).cross(&n);
        let mb = -ml - (xb - pb.position).cross(&n);
        [
            pos.x, pos.y, pos.z, mis.x, mis.y, mis.z, n.x, n.y, n.z, ma.x, ma.y, ma.z, -n.x, -n.y,
            -n.z, mb.x, mb.y, mb.z,
        ]
    }

    /// Triplets of the scaled tangent.
    fn tangent(&self, state: &State, shots: &[Shot]) -> Vec<Triplet<usize, usize, f64>> {
        let blocks: Vec<Vec<Triplet<usize, usize, f64>>> =
            if self.structure.members.len() >= PARALLEL_MEMBERS {
                (0..self.structure.members.len())
                    .into_par_iter()
                    .map(|m| self.member_block(m, state, &shots[m]))
                    .collect()
            } else {
                (0..self.structure.members.len())
                    .map(|m| self.member_block(m, state, &shots[m]))
                    .collect()
            };
        let mut triplets: Vec<Triplet<usize, usize, f64>> = blocks.into_iter().flatten().collect();
        // dead loads at an offset: ∂(R a × f)/∂δφ = hat(f) hat(R a)
        for (l, load) in self.structure.loads.iter().enumerate() {
            let b = load.body.0;
            let bl = &self.layout.bodies[b];
            if let RotationDofs::Free(r) | RotationDofs::Partial(r) = bl.rotation {
                let (f, _) = state.actions.loads[l];
                let arm = state.bodies[b].rotation * load.offset;
                let d = rotation::hat(&f) * rotation::hat(&arm);
                for i in 0..3 {
                    for j in 0..3 {
                        triplets.push(Triplet::new(
                            r[i],
                            r[j],
                            d[(i, j)] / (bl.force_scale * bl.length_scale),
                        ));
                    }
                }
            }
        }
        for mult in &self.layout.multipliers {
            let bl = &self.layout.bodies[mult.body];
            let RotationDofs::Partial(r) = bl.rotation else {
                continue;
            };
            let rot = state.bodies[mult.body].rotation;
            let (_, grad) = self.multiplier_terms(mult, &rot, state);
            for k in 0..3 {
                // constraint row w.r.t. the rotation increment
                triplets.push(Triplet::new(mult.index, r[k], grad[k]));
                // reaction in the moment equations w.r.t. the multiplier (scaled unknown)
                triplets.push(Triplet::new(r[k], mult.index, grad[k]));
            }
        }
        triplets
    }

    /// The member's 18×18 block by forward differences, scattered to the free unknowns.
    fn member_block(
        &self,
        m: usize,
        state: &State,
        shot: &Shot,
    ) -> Vec<Triplet<usize, usize, f64>> {
        let member = &self.structure.members[m];
        let a = member.start.body.0;
        let b = member.end.body.0;
        let la = &self.layout.bodies[a];
        let lb = &self.layout.bodies[b];
        let (fs, ls) = self.member_scales(m);
        let w = state.member_forces[m];
        // translation equations are taken along each body's axes
        let terms = |pa: &BodyPose, pb: &BodyPose, w: &[f64; 6], shot: &Shot| {
            let mut out = self.member_terms(m, pa, pb, w, shot);
            for (offset, axes) in [(6, &la.axes), (12, &lb.axes)] {
                let f =
                    axes.transpose() * Vector3::new(out[offset], out[offset + 1], out[offset + 2]);
                out[offset..offset + 3].copy_from_slice(f.as_slice());
            }
            out
        };
        let base = terms(&state.bodies[a], &state.bodies[b], &w, shot);
        // rows: compat (already scaled), then body a and body b equilibrium (scale here)
        let mut rows: [Option<(usize, f64)>; 18] = [None; 18];
        let start = self.layout.members[m];
        for k in 0..6 {
            rows[k] = Some((start + k, 1.0));
        }
        let body_rows = |bl: &BodyLayout, k: usize| -> Option<(usize, f64)> {
            if k < 3 {
                bl.translation[k].map(|i| (i, 1.0 / bl.force_scale))
            } else {
                match bl.rotation {
                    RotationDofs::Free(r) | RotationDofs::Partial(r) => {
                        Some((r[k - 3], 1.0 / (bl.force_scale * bl.length_scale)))
                    }
                    RotationDofs::Held => None,
                }
            }
        };
        for k in 0..6 {
            rows[6 + k] = body_rows(la, k);
            rows[12 + k] = body_rows(lb, k);
        }
        let mut out = Vec::with_capacity(18 * 18);
        let mut push_column = |col: usize, plus: &[f64; 18], h: f64| {
            for (r, row) in rows.iter().enumerate() {
                if let Some((i, scale)) = row {
                    out.push(Triplet::new(*i, col, (plus[r] - base[r]) / h * scale));
                }
            }
        };
        // body pose columns (no new shot needed: the map is independent of rigid motion)
        for (bl, is_start) in [(la, true), (lb, false)] {
            for k in 0..3 {
                if let Some(col) = bl.translation[k] {
                    let h = FD_STEP;
                    let mut pa = state.bodies[a];
                    let mut pb = state.bodies[b];
                    let target = if is_start { &mut pa } else { &mut pb };
                    target.position += bl.axes.column(k) * (h * bl.length_scale);
                    // same body at both ends: move both
                    if a == b {
                        pa.position =
                            state.bodies[a].position + bl.axes.column(k) * (h * bl.length_scale);
                        pb = pa;
                    }
                    let plus = terms(&pa, &pb, &w, shot);
                    push_column(col, &plus, h);
                }
            }
            if let RotationDofs::Free(r) | RotationDofs::Partial(r) = bl.rotation {
                for k in 0..3 {
                    let h = FD_STEP;
                    let mut d = Vector3::zeros();
                    d[k] = h;
                    let mut pa = state.bodies[a];
                    let mut pb = state.bodies[b];
                    let target = if is_start { &mut pa } else { &mut pb };
                    target.rotation = rotation::exp(&d) * target.rotation;
                    if a == b {
                        pa.rotation = rotation::exp(&d) * state.bodies[a].rotation;
                        pb = pa;
                    }
                    let plus = terms(&pa, &pb, &w, shot);
                    push_column(r[k], &plus, h);
                }
            }
        }
        // member force columns: reshoot, the six perturbations side by side
        let h = FD_STEP;
        let perturbed: [[f64; 6]; 6] = std::array::from_fn(|k| {
            let scale = if k < 3 { fs } else { fs * ls };
            let mut wp = w;
            wp[k] += h * scale;
            wp
        });
        let shots = shoot_lanes([&member.rod; 6], state.segments[m], &perturbed);
        for k in 0..6 {
            let plus = terms(&state.bodies[a], &state.bodies[b], &perturbed[k], &shots[k]);
            push_column(start + k, &plus, h);
        }
        out
    }
}

enum Failure {
    /// The tangent cannot be factorised or gives a non-finite step (body index).
    Singular(usize),
    /// Newton did not converge (last residual).
    Diverged(f64),
    /// Newton asked for an enormous step (body index, residual).
    Huge(usize, f64),
}

fn interpolate(from: &Actions, to: &Actions, t: f64) -> Actions {
    Actions {
        loads: from
            .loads
            .iter()
            .zip(&to.loads)
            .map(|((f0, m0), (f1, m1))| (f0 + (f1 - f0) * t, m0 + (m1 - m0) * t))
            .collect(),
        prescribed: from
            .prescribed
            .iter()
            .zip(&to.prescribed)
            .map(|(p0, p1)| {
                let mut p = [0.0; 6];
                for k in 0..6 {
                    p[k] = p0[k] + (p1[k] - p0[k]) * t;
                }
                p
            })
            .collect(),
    }
}

/// state ← state + ratio · (state − previous), on positions, rotations and forces.
fn extrapolate(state: &mut State, previous: &State, ratio: f64) {
    for (s, p) in state.bodies.iter_mut().zip(&previous.bodies) {
        s.position += (s.position - p.position) * ratio;
        let step = rotation::log(&(s.rotation * p.rotation.inverse()));
        s.rotation = rotation::exp(&(step * ratio)) * s.rotation;
    }
    for (s, p) in state.member_forces.iter_mut().zip(&previous.member_forces) {
        for k in 0..6 {
            s[k] += (s[k] - p[k]) * ratio;
        }
    }
    for (s, p) in state.multipliers.iter_mut().zip(&previous.multipliers) {
        *s += (*s - *p) * ratio;
    }
}

fn layout(structure: &Structure) -> Result<Layout, SolveError> {
    let nb = structure.bodies.len();
    let mut held: Vec<[Option<usize>; 6]> = vec![[None; 6]; nb];
    for (c, constraint) in structure.constraints.iter().enumerate() {
        let b = constraint.body.0;
        if b >= nb {
            return Err(SolveError::InvalidStructure(format!(
                "constraint {c} names body {b}, which does not exist"
            )));
        }
        for k in 0..6 {
            if constraint.dofs[k] {
                if held[b][k].is_some() {
                    return Err(SolveError::InvalidStructure(format!(
                        "DOF {} of body '{}' is held by two constraints",
                        ["ux", "uy", "uz", "rx", "ry", "rz"][k],
                        structure.bodies[b].name
                    )));
                }
                held[b][k] = Some(c);
            }
        }
    }
    // scales from the attached members
    let mut force_scale = vec![f64::INFINITY; nb];
    let mut length_scale = vec![0.0f64; nb];
    for member in &structure.members {
        let l = member.rod.length;
        let f = member.stiffness.min_bending() / (l * l);
        for body in [member.start.body.0, member.end.body.0] {
            if body >= nb {
                return Err(SolveError::InvalidStructure(format!(
                    "a member names body {body}, which does not exist"
                )));
            }
            force_scale[body] = force_scale[body].min(f);
            length_scale[body] = length_scale[body].max(l);
        }
    }
    for load in &structure.loads {
        if load.body.0 >= nb {
            return Err(SolveError::InvalidStructure(format!(
                "a load names body {}, which does not exist",
                load.body.0
            )));
        }
    }
    let mut next = 0usize;
    let mut bodies = Vec::with_capacity(nb);
    for b in 0..nb {
        let fully_held = held[b].iter().all(|h| h.is_some());
        if !force_scale[b].is_finite() && !fully_held {
            return Err(SolveError::Singular {
                body: structure.bodies[b].name.clone(),
            });
        }
        let mut translation = [None; 3];
        for k in 0..3 {
            if held[b][k].is_none() {
                translation[k] = Some(next);
                next += 1;
            }
        }
        let held_rot = (0..3).filter(|k| held[b][3 + k].is_some()).count();
        let rotation = match held_rot {
            3 => RotationDofs::Held,
            0 => {
                let r = [next, next + 1, next + 2];
                next += 3;
                RotationDofs::Free(r)
            }
            _ => {
                let r = [next, next + 1, next + 2];
                next += 3;
                RotationDofs::Partial(r)
            }
        };
        // the translation axes of the constraint that holds a translation, if any
        let axes = (0..3)
            .find_map(|k| held[b][k])
            .map(|c| structure.constraints[c].axes)
            .unwrap_or_else(Matrix3::identity);
        bodies.push(BodyLayout {
            translation,
            rotation,
            axes,
            held_by: held[b],
            force_scale: if force_scale[b].is_finite() {
                force_scale[b]
            } else {
                1.0
            },
            length_scale: if length_scale[b] > 0.0 {
                length_scale[b]
            } else {
                1.0
            },
        });
    }
    let mut members = Vec::with_capacity(structure.members.len());
    for _ in &structure.members {
        members.push(next);
        next += 6;
    }
    let mut multipliers = vec![];
    for (b, bl) in bodies.iter().enumerate() {
        if let RotationDofs::Partial(_) = bl.rotation {
            for k in 0..3 {
                if let Some(c) = held[b][3 + k] {
                    multipliers.push(Multiplier {
                        body: b,
                        component: k,
                        constraint: c,
                        index: next,
                    });
                    next += 1;
                }
            }
        }
    }
    Ok(Layout {
        bodies,
        members,
        multipliers,
        size: next,
    })
}
