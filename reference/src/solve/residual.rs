//! The scaled residual: member compatibility, body equilibrium and the held rotation
//! components; and the support reactions from the same terms.

use nalgebra::{Matrix3, UnitQuaternion, Vector3};
use rayon::prelude::*;

use super::layout::{Multiplier, RotationDofs};
use super::{BodyPose, FD_STEP, LANES, PARALLEL_MEMBERS, Solver, State};
use crate::rod::{Shot, shoot_lanes};
use crate::rotation;
use crate::structure::BodyId;

impl Solver {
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

    pub(super) fn member_scales(&self, m: usize) -> (f64, f64) {
        let member = &self.structure.members[m];
        let l = member.rod.length;
        (member.stiffness.min_bending() / (l * l), l)
    }

    /// The scaled residual of all equations.
    pub(super) fn residual(&self, state: &State, shots: &[Shot]) -> Vec<f64> {
        let mut r = vec![0.0; self.layout.size];
        let mut generalised = self.body_forces(state, shots, |m, rows| {
            let start = self.layout.members[m];
            r[start..start + 6].copy_from_slice(rows);
        });
        self.add_sliders(state, &mut r, &mut generalised);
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
        let generalised = self.body_forces(state, &shots, |_, _| {});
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

    /// The generalised forces of the members and loads on every body, unscaled (N and
    /// N m); each member's own (scaled) compatibility equations go to `member_rows`.
    fn body_forces(
        &self,
        state: &State,
        shots: &[Shot],
        mut member_rows: impl FnMut(usize, &[f64]),
    ) -> Vec<[f64; 6]> {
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
            member_rows(m, &out[0..6]);
            for k in 0..6 {
                generalised[a][k] += out[6 + k];
                generalised[b][k] += out[12 + k];
            }
        }
        self.add_loads(state, &mut generalised);
        generalised
    }

    pub(super) fn add_loads(&self, state: &State, generalised: &mut [[f64; 6]]) {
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
    pub(super) fn multiplier_terms(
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
    pub(super) fn member_terms(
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
}
