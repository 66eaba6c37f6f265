//! The scaled tangent of the residual, member by member, by finite differences of the
//! exact shooting map.

use faer::sparse::Triplet;
use nalgebra::Vector3;
use rayon::prelude::*;

use super::layout::{BodyLayout, RotationDofs};
use super::{BodyPose, FD_STEP, PARALLEL_MEMBERS, Solver, State};
use crate::rod::{Shot, shoot_lanes};
use crate::rotation;

impl Solver {
    /// Triplets of the scaled tangent.
    pub(super) fn tangent(&self, state: &State, shots: &[Shot]) -> Vec<Triplet<usize, usize, f64>> {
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
        triplets.extend(self.slider_blocks(state));
        triplets
    }

    /// The member's 18×18 block by forward differences, scattered to the free unknowns.
    pub(super) fn member_block(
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
