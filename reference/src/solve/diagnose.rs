//! What a failed solve means: a structure that is not restrained, a member whose
//! stiffnesses f64 cannot resolve together, numbers that overflowed, a target beyond a
//! limit point; and targets refused before solving because they are out of all scale.

use super::error::{Buckling, Failure};
use super::{MAX_STIFFNESS_RATIO, MAX_TARGET_RATIO, SolveError, Solver};
use crate::structure::Actions;

impl Solver {
    /// The error for a solve whose Newton iteration failed with `failure` at
    /// `load_factor` after `cuts` cuts. Judged from the structure, so it never changes
    /// the solver's state.
    pub(super) fn diagnose(&self, failure: Failure, load_factor: f64, cuts: usize) -> SolveError {
        let body = match failure {
            Failure::Diverged(residual) if residual.is_finite() => {
                if let Some(buckled) = self.buckling(load_factor, false) {
                    return buckled;
                }
                return SolveError::NotConverged {
                    load_factor,
                    cuts,
                    residual,
                };
            }
            Failure::Diverged(_) => return SolveError::NonFinite { load_factor },
            // still a huge step at a tiny load increment, or no step at all: something
            // moves without resistance, and the structure tells why
            Failure::Huge(body, _) | Failure::Singular(body) => body,
        };
        let name = |b: usize| self.structure.bodies[b].name.clone();
        if let Some(free) = self.structure.free_motion() {
            return SolveError::Singular {
                body: name(free.body.0),
                motion: self.structure.describe(&free),
            };
        }
        if let Some((member, ratio)) = self.structure.stiffness_ratio()
            && ratio > MAX_STIFFNESS_RATIO
        {
            let m = &self.structure.members[member.0];
            return SolveError::IllConditioned {
                member: member.0,
                from: name(m.start.body.0),
                to: name(m.end.body.0),
                ratio,
                limit: MAX_STIFFNESS_RATIO,
            };
        }
        if let Some(buckled) = self.buckling(load_factor, false) {
            return buckled;
        }
        SolveError::LostPath {
            load_factor,
            body: name(body),
        }
    }

    /// [`SolveError::Buckled`] when the last converged state has a member at or beyond
    /// its sidesway buckling load or is unstable (or, with `unstable_only`, only the
    /// latter); `None` otherwise.
    pub(super) fn buckling(&self, load_factor: f64, unstable_only: bool) -> Option<SolveError> {
        let unstable = self.unstable_directions(&self.state);
        let c = self.most_compressed(&self.state)?;
        let ratio = c.force / c.critical;
        let is_unstable = unstable.is_some_and(|n| n > 0);
        if !(is_unstable || (!unstable_only && ratio >= 1.0)) {
            return None;
        }
        let m = &self.structure.members[c.member];
        let name = |b: usize| self.structure.bodies[b].name.clone();
        Some(SolveError::Buckled(Box::new(Buckling {
            load_factor,
            member: c.member,
            from: name(m.start.body.0),
            to: name(m.end.body.0),
            compression: c.force,
            critical: c.critical,
            ratio,
            unstable_directions: unstable,
        })))
    }

    /// Refuses held translations and loads beyond [`MAX_TARGET_RATIO`] times the
    /// structure's size or stiffness.
    pub(super) fn check_target_range(&self, a: &Actions) -> Result<(), SolveError> {
        const DOF: [&str; 3] = ["ux", "uy", "uz"];
        let extent = self.structure.extent();
        let ea = self
            .structure
            .members
            .iter()
            .map(|m| m.stiffness.ea)
            .fold(0.0f64, f64::max);
        let out = |what: String, value: f64, limit: f64| {
            Err(SolveError::TargetOutOfRange { what, value, limit })
        };
        for (c, values) in self.structure.constraints.iter().zip(&a.prescribed) {
            let limit = MAX_TARGET_RATIO * extent;
            for k in 0..3 {
                if c.dofs[k] && values[k].abs() > limit {
                    let body = &self.structure.bodies[c.body.0].name;
                    return out(
                        format!("the prescribed {} of body '{body}' (m)", DOF[k]),
                        values[k],
                        limit,
                    );
                }
            }
        }
        if ea > 0.0 {
            for (load, (f, m)) in self.structure.loads.iter().zip(&a.loads) {
                let body = &self.structure.bodies[load.body.0].name;
                let limit = MAX_TARGET_RATIO * ea;
                if let Some(v) = f.iter().find(|v| v.abs() > limit) {
                    return out(format!("a force on body '{body}' (N)"), *v, limit);
                }
                let limit = MAX_TARGET_RATIO * ea * extent;
                if let Some(v) = m.iter().find(|v| v.abs() > limit) {
                    return out(format!("a moment on body '{body}' (N m)"), *v, limit);
                }
            }
        }
        Ok(())
    }
}
