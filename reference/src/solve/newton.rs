//! The (modified) Newton iteration of one load step.

use faer::Mat;
use faer::linalg::solvers::Solve;
use faer::sparse::SparseColMat;
use faer::sparse::linalg::solvers::{Lu, SymbolicLu};
use nalgebra::{UnitQuaternion, Vector3};

use super::error::Failure;
use super::layout::RotationDofs;
use super::{Solver, State};
use crate::rod::Shot;
use crate::rotation;

/// What a converged Newton solve returns: iterations, tangents factorised, the final
/// scaled residual and the shots of the converged state.
pub(super) struct Converged {
    pub(super) iterations: usize,
    pub(super) tangents: usize,
    pub(super) residual: f64,
    pub(super) shots: Vec<Shot>,
}

/// A step taken with a stale tangent must reduce the residual at least by this factor, or
/// the tangent is recomputed at the new iterate.
pub(super) const CONTRACTION: f64 = 0.25;

/// A solve converged with stale-tangent steps is polished to this fraction of the
/// tolerance; when those steps stop contracting first, one step with a fresh tangent
/// finishes it (a Newton step from a converged iterate lands at round-off).
pub(super) const POLISH: f64 = 1e-3;

impl Solver {
    /// Sets the held DOF of every body to the values of `state.actions`.
    pub(super) fn apply_prescribed(&self, state: &mut State) {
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
    pub(super) fn newton(&mut self, state: &mut State) -> Result<Converged, Failure> {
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
    pub(super) fn loosest_body(&self, delta: Option<&[f64]>) -> usize {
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

    pub(super) fn update(&self, state: &mut State, delta: &[f64]) {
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
        self.update_sliders(state, delta);
    }
}
