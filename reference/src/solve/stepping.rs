//! Load stepping from the current actions to the target ones, step cutting where Newton
//! fails, and refinement of the member discretisation.

use super::error::Failure;
use super::{Report, SolveError, Solver, State};
use crate::rod::Shot;
use crate::rotation;
use crate::structure::Actions;

/// Load steps (per initial step of the options) of the retry of a solve that ended on an
/// unstable equilibrium: small enough for the 60 µm designs of the reference family to
/// follow their post-buckled branch (`reference/tests/soft_design.rs`).
pub const RETRY_STEPS: usize = 32;

impl Solver {
    /// Moves from the current state's actions to `target` in load steps, cutting steps
    /// where Newton fails, then refines the discretisation until it meets the tolerance.
    ///
    /// A solve that ends on an unstable equilibrium (a large load step can jump past a
    /// bifurcation onto the unstable straight branch of buckled leaves) is redone once
    /// from where it started in [`RETRY_STEPS`] equal steps that do not grow, which
    /// follow the stable branch; its outcome is the answer.
    pub fn solve(&mut self, target: &Actions) -> Result<Report, SolveError> {
        self.check_actions(target)?;
        let start = self.state.clone();
        let steps = self.options.initial_steps.max(1);
        match self.solve_in_steps(target, steps, false) {
            Err(SolveError::Buckled(b)) if b.unstable_directions.is_some_and(|n| n > 0) => {
                self.state = start;
                self.solve_in_steps(target, steps * RETRY_STEPS, true)
            }
            outcome => outcome,
        }
    }

    /// [`Solver::solve`] starting with `initial_steps` load steps, which grow where Newton
    /// converges fast unless `fixed`.
    fn solve_in_steps(
        &mut self,
        target: &Actions,
        initial_steps: usize,
        fixed: bool,
    ) -> Result<Report, SolveError> {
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
        let max_step = 1.0 / initial_steps as f64;
        let mut step = max_step;
        let min_step = 0.5f64.powi(self.options.max_cuts as i32) * max_step;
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
                    if fixed {
                        step = step.min(max_step);
                    }
                }
                Err(failure) => {
                    report.cuts += 1;
                    step *= 0.5;
                    previous = None;
                    if step < min_step {
                        return Err(self.diagnose(failure, lambda, report.cuts));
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
                Err(failure @ Failure::Singular(_)) => {
                    return Err(self.diagnose(failure, 1.0, report.cuts));
                }
                Err(Failure::Diverged(residual) | Failure::Huge(_, residual)) => {
                    return Err(self.diagnose(Failure::Diverged(residual), 1.0, report.cuts));
                }
            }
        }
        // an unstable equilibrium is no answer (e.g. the straight branch of a buckled
        // leaf, which a large step can land on): report it
        if let Some(buckled) = self.buckling(1.0, true) {
            return Err(buckled);
        }
        report.segments = self.state.segments.clone();
        Ok(report)
    }

    /// Doubles the segments of every automatically discretised member of `state` whose
    /// estimated error exceeds a coarse bound (1e4 × the target); true when any was.
    pub(super) fn refine_if_coarse(&self, state: &mut State, shots: &[Shot]) -> bool {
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

    pub(super) fn check_actions(&self, a: &Actions) -> Result<(), SolveError> {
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
        if a.sliders.len() != self.structure.sliders.len() {
            return Err(SolveError::BadActions(format!(
                "{} slider travels given, the structure has {} sliders",
                a.sliders.len(),
                self.structure.sliders.len()
            )));
        }
        let finite = a
            .loads
            .iter()
            .all(|(f, m)| f.iter().chain(m.iter()).all(|v| v.is_finite()))
            && a.prescribed.iter().all(|p| p.iter().all(|v| v.is_finite()))
            && a.sliders.iter().all(|v| v.is_finite());
        if !finite {
            return Err(SolveError::BadActions(
                "a load or prescribed value is not finite".into(),
            ));
        }
        self.check_target_range(a)
    }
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
        sliders: from
            .sliders
            .iter()
            .zip(&to.sliders)
            .map(|(s0, s1)| s0 + (s1 - s0) * t)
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
    for (s, p) in state.slider_forces.iter_mut().zip(&previous.slider_forces) {
        for k in 0..6 {
            s[k] += (s[k] - p[k]) * ratio;
        }
    }
}
