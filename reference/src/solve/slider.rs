//! Prismatic joints between two bodies ([`Slider`](crate::structure::Slider)): their six
//! equations (two lateral relative translations, three relative rotations, and the
//! travel when held or a zero axial force when free) and the reactions of their six
//! multipliers on both bodies.
//!
//! With n_k = R_a e_k the joint axes turned with body a and d = p_b − p_a − R_a o the
//! sliding body's reference point relative to its zero-travel place, the translation
//! equations are n_k · d = (0, 0, travel); their gradients give the reaction: a force
//! f_k n_k on b, −f_k n_k on a and the moment f_k n_k × (p_b − p_a) on a (virtual work of
//! δ(n_k · d) = δp_b·n_k − δp_a·n_k + δφ_a·(n_k × (p_b − p_a))). The rotation equations
//! are ψ = log(R_b R_aᵀ) = 0; at the solution their gradient is (I, −I), so the moment μ
//! acts on b and −μ on a (exact where the equations hold, which is all a solution needs;
//! away from it the tangent is only approximate and Newton corrects it).

use faer::sparse::Triplet;
use nalgebra::Vector3;

use super::layout::{BodyLayout, RotationDofs};
use super::{BodyPose, FD_STEP, Solver, State};
use crate::rotation;

impl Solver {
    /// Force and length scales of slider `k`: its sliding body's.
    fn slider_scales(&self, k: usize) -> (f64, f64) {
        let bl = &self.layout.bodies[self.structure.sliders[k].b.0];
        (bl.force_scale, bl.length_scale)
    }

    /// Scaled equations (6) and the generalised forces on bodies a and b (N, N m about
    /// their reference points, 6 + 6) of slider `k` at poses `pa`, `pb` with multipliers
    /// `f` (forces N, moment N m) and travel `travel` (m).
    pub(super) fn slider_terms(
        &self,
        k: usize,
        pa: &BodyPose,
        pb: &BodyPose,
        f: &[f64; 6],
        travel: f64,
    ) -> [f64; 18] {
        let slider = &self.structure.sliders[k];
        let (fs, ls) = self.slider_scales(k);
        let ra = pa.rotation.to_rotation_matrix();
        let n = ra.matrix() * slider.axes;
        let d = pb.position - pa.position - ra * slider.offset;
        let ab = pb.position - pa.position;
        let mut out = [0.0; 18];
        let target = [0.0, 0.0, travel];
        let mut force = Vector3::zeros();
        let mut moment_a = Vector3::zeros();
        for j in 0..3 {
            let nj = n.column(j).into_owned();
            out[j] = if j < 2 || slider.held {
                (nj.dot(&d) - target[j]) / ls
            } else {
                f[j] / fs
            };
            // a free slider's axial multiplier is zero by its equation; it still enters
            // the reactions so that its column is the same either way
            force += nj * f[j];
            moment_a += nj.cross(&ab) * f[j];
        }
        let psi = rotation::log(&(pb.rotation * pa.rotation.inverse()));
        let mu = Vector3::new(f[3], f[4], f[5]);
        for j in 0..3 {
            out[3 + j] = psi[j];
            out[6 + j] = -force[j];
            out[9 + j] = moment_a[j] - mu[j];
            out[12 + j] = force[j];
            out[15 + j] = mu[j];
        }
        out
    }

    /// Adds the sliders' equations to `r` and their reactions to `generalised`.
    pub(super) fn add_sliders(&self, state: &State, r: &mut [f64], generalised: &mut [[f64; 6]]) {
        for (k, slider) in self.structure.sliders.iter().enumerate() {
            let (a, b) = (slider.a.0, slider.b.0);
            let out = self.slider_terms(
                k,
                &state.bodies[a],
                &state.bodies[b],
                &state.slider_forces[k],
                state.actions.sliders[k],
            );
            let start = self.layout.sliders[k];
            r[start..start + 6].copy_from_slice(&out[0..6]);
            for j in 0..6 {
                generalised[a][j] += out[6 + j];
                generalised[b][j] += out[12 + j];
            }
        }
    }

    /// Updates the sliders' multipliers by the (scaled) Newton step `delta`.
    pub(super) fn update_sliders(&self, state: &mut State, delta: &[f64]) {
        for k in 0..self.structure.sliders.len() {
            let (fs, ls) = self.slider_scales(k);
            let start = self.layout.sliders[k];
            for j in 0..3 {
                state.slider_forces[k][j] += delta[start + j] * fs;
                state.slider_forces[k][3 + j] += delta[start + 3 + j] * fs * ls;
            }
        }
    }

    /// The sliders' blocks of the scaled tangent, by forward differences of
    /// [`Solver::slider_terms`].
    pub(super) fn slider_blocks(&self, state: &State) -> Vec<Triplet<usize, usize, f64>> {
        let mut out = Vec::new();
        for (k, slider) in self.structure.sliders.iter().enumerate() {
            let (a, b) = (slider.a.0, slider.b.0);
            let la = &self.layout.bodies[a];
            let lb = &self.layout.bodies[b];
            let (fs, ls) = self.slider_scales(k);
            let f = state.slider_forces[k];
            let travel = state.actions.sliders[k];
            // translation equilibrium is taken along each body's axes
            let terms = |pa: &BodyPose, pb: &BodyPose, f: &[f64; 6]| {
                let mut t = self.slider_terms(k, pa, pb, f, travel);
                for (offset, axes) in [(6, &la.axes), (12, &lb.axes)] {
                    let v =
                        axes.transpose() * Vector3::new(t[offset], t[offset + 1], t[offset + 2]);
                    t[offset..offset + 3].copy_from_slice(v.as_slice());
                }
                t
            };
            let base = terms(&state.bodies[a], &state.bodies[b], &f);
            let start = self.layout.sliders[k];
            let mut rows: [Option<(usize, f64)>; 18] = [None; 18];
            for j in 0..6 {
                rows[j] = Some((start + j, 1.0));
            }
            let body_rows = |bl: &BodyLayout, j: usize| -> Option<(usize, f64)> {
                if j < 3 {
                    bl.translation[j].map(|i| (i, 1.0 / bl.force_scale))
                } else {
                    match bl.rotation {
                        RotationDofs::Free(r) | RotationDofs::Partial(r) => {
                            Some((r[j - 3], 1.0 / (bl.force_scale * bl.length_scale)))
                        }
                        RotationDofs::Held => None,
                    }
                }
            };
            for j in 0..6 {
                rows[6 + j] = body_rows(la, j);
                rows[12 + j] = body_rows(lb, j);
            }
            let mut push_column = |col: usize, plus: &[f64; 18], h: f64| {
                for (r, row) in rows.iter().enumerate() {
                    if let Some((i, scale)) = row {
                        // zeros too: the pattern must not change between tangents (the
                        // symbolic factorisation is reused)
                        out.push(Triplet::new(*i, col, (plus[r] - base[r]) / h * scale));
                    }
                }
            };
            let h = FD_STEP;
            for (bl, is_a) in [(la, true), (lb, false)] {
                for j in 0..3 {
                    if let Some(col) = bl.translation[j] {
                        let mut pa = state.bodies[a];
                        let mut pb = state.bodies[b];
                        let target = if is_a { &mut pa } else { &mut pb };
                        target.position += bl.axes.column(j) * (h * bl.length_scale);
                        push_column(col, &terms(&pa, &pb, &f), h);
                    }
                }
                if let RotationDofs::Free(r) | RotationDofs::Partial(r) = bl.rotation {
                    for j in 0..3 {
                        let mut d = Vector3::zeros();
                        d[j] = h;
                        let mut pa = state.bodies[a];
                        let mut pb = state.bodies[b];
                        let target = if is_a { &mut pa } else { &mut pb };
                        target.rotation = rotation::exp(&d) * target.rotation;
                        push_column(r[j], &terms(&pa, &pb, &f), h);
                    }
                }
            }
            // the terms are linear in the multipliers: a unit step is exact
            for j in 0..6 {
                let mut fp = f;
                fp[j] += if j < 3 { fs } else { fs * ls };
                push_column(
                    start + j,
                    &terms(&state.bodies[a], &state.bodies[b], &fp),
                    1.0,
                );
            }
        }
        out
    }
}
