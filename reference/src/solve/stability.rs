//! Whether an equilibrium is stable, and which member is closest to buckling.
//!
//! Why this exists: thin leaves under the torsion link's torque buckle. In a TFCH the
//! link's torque about the arm axis is carried as opposite axial forces in the outer
//! leaves; the compressed one's sidesway buckling load alone (one clamp translating
//! across the leaf without turning) is π²EI/L², 0.98 N for a 60 µm × 5 mm × 13.4 mm
//! leaf; in the hinge the other leaves hold the sway partly, so this is a lower bound.
//! With 60 µm leaves and twice the reference link's torsion constant the compression
//! levels off at 1.0 – 1.06 times it half way to a workspace corner: the straight
//! (primary) branch goes on as an unstable equilibrium, one negative stiffness per
//! hinge (four at once, so the determinant of the tangent keeps its sign), and the
//! stable branch is the post-buckled one, whose softest stiffness falls from 21 (scaled,
//! at rest) to 0.007 at 0.8 of the way and then to zero: a limit point, where the arm
//! would snap. Newton's region of convergence shrinks with that stiffness, and the step
//! cutting gave up there with a residual that was merely where its last iterate
//! wandered (converged steps on the same branch reach 1e-14, far below the tolerance:
//! there is no round-off floor). So a failed or unstable solve is checked for this,
//! and reported as buckling, naming the member.
//!
//! Stability is judged on the condensed stiffness of the free body DOF: the scaled
//! tangent with every member force eliminated (each member's compatibility block is its
//! exact flexibility), weighted per body by force scale × length scale so that it is
//! congruent to the physical stiffness, symmetrised. The residual is force minus
//! internal force, so a stable equilibrium has all its eigenvalues negative.

use nalgebra::{DMatrix, DVector};

use super::layout::RotationDofs;
use super::{FD_STEP, PARALLEL_MEMBERS, Solver, State};

/// The member nearest to sideways buckling: its index, its compressive force (N) and
/// its sidesway buckling load π² EI_min / L² (N).
#[derive(Debug, Clone, Copy)]
pub(super) struct Compression {
    pub(super) member: usize,
    pub(super) force: f64,
    pub(super) critical: f64,
}

/// Relative size below which an eigenvalue of the condensed stiffness is taken as zero:
/// ten times the forward-difference step, the relative accuracy of the Newton tangent.
const ZERO_EIGENVALUE: f64 = 10.0 * FD_STEP;

/// π²EI/(4L²) over π²EI/L²: a free cantilever's buckling load relative to the sidesway
/// load.
const QUARTER: f64 = 0.25;

impl Solver {
    /// The member with the largest ratio of axial compression to its sidesway buckling
    /// load π² EI_min / L² in `state` (none when no member is compressed).
    pub(super) fn most_compressed(&self, state: &State) -> Option<Compression> {
        let mut best: Option<(Compression, f64)> = None;
        for (m, member) in self.structure.members.iter().enumerate() {
            // the internal force at the start, in the start frame: its x is the axial
            // force, positive in tension
            let force = -state.member_forces[m][0];
            if force <= 0.0 {
                continue;
            }
            let l = member.rod.length;
            let critical = std::f64::consts::PI.powi(2) * member.stiffness.min_bending() / (l * l);
            let ratio = force / critical;
            if best.is_none_or(|(_, r)| ratio > r) {
                best = Some((
                    Compression {
                        member: m,
                        force,
                        critical,
                    },
                    ratio,
                ));
            }
        }
        best.map(|(c, _)| c)
    }

    /// The largest ratio of a member's axial compression to its sidesway buckling load
    /// π² EI_min / L² in the last solved state (0 when no member is compressed): near 1 a
    /// leaf is about to buckle, and past it the equilibrium depends on the load path.
    pub fn compression_ratio(&self) -> f64 {
        self.most_compressed(self.state())
            .map_or(0.0, |c| c.force / c.critical)
    }

    /// How many directions of the free body DOF have a negative physical stiffness in
    /// `state` (zero for a stable equilibrium). Only instabilities of compressed members
    /// are looked for: a state whose members all carry less than a quarter of their
    /// sidesway load counts as stable without computing the tangent (lateral–torsional
    /// buckling under bending, or instability under dead loads, is not detected). `None` where the check does not apply:
    /// a structure with held rotation components or sliders (their multipliers would
    /// need a projection onto the constraints) or one too large for a dense check
    /// ([`PARALLEL_MEMBERS`] members or more).
    pub(super) fn unstable_directions(&self, state: &State) -> Option<usize> {
        if !self.layout.multipliers.is_empty()
            || !self.layout.sliders.is_empty()
            || self.structure.members.len() >= PARALLEL_MEMBERS
        {
            return None;
        }
        // the check costs a tangent: skip it while no member carries a quarter of its
        // sidesway load, π²EI/(4L²), the buckling load of a member clamped at one end
        // and free at the other (the lowest of a leaf clamped to a body)
        if self
            .most_compressed(state)
            .is_none_or(|c| c.force < QUARTER * c.critical)
        {
            return Some(0);
        }
        let n = self.layout.size;
        let mut tangent = DMatrix::<f64>::zeros(n, n);
        let shots = self.shots(state);
        for t in self.tangent(state, &shots) {
            tangent[(t.row, t.col)] += t.val;
        }
        let mut body = Vec::new();
        let mut weight = Vec::new();
        for bl in &self.layout.bodies {
            let rotation = match bl.rotation {
                RotationDofs::Free(r) | RotationDofs::Partial(r) => r.map(Some),
                RotationDofs::Held => [None; 3],
            };
            for i in bl.translation.iter().chain(&rotation).flatten() {
                body.push(*i);
                weight.push(bl.force_scale * bl.length_scale);
            }
        }
        if body.is_empty() {
            return Some(0);
        }
        let mut is_body = vec![false; n];
        for &i in &body {
            is_body[i] = true;
        }
        let rest: Vec<usize> = (0..n).filter(|&i| !is_body[i]).collect();
        let pick = |rows: &[usize], cols: &[usize]| {
            DMatrix::from_fn(rows.len(), cols.len(), |i, j| tangent[(rows[i], cols[j])])
        };
        let condensed = if rest.is_empty() {
            pick(&body, &body)
        } else {
            let eliminated = pick(&rest, &rest).lu().solve(&pick(&rest, &body))?;
            pick(&body, &body) - pick(&body, &rest) * eliminated
        };
        let weighted = DMatrix::from_diagonal(&DVector::from_vec(weight)) * condensed;
        let symmetric = (&weighted + weighted.transpose()) * 0.5;
        let eigenvalues = symmetric.symmetric_eigen().eigenvalues;
        let scale = eigenvalues.amax();
        if !scale.is_finite() {
            return None;
        }
        Some(
            eigenvalues
                .iter()
                .filter(|&&e| e > ZERO_EIGENVALUE * scale)
                .count(),
        )
    }
}
