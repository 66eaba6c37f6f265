//! The tangent stiffness of a solved structure at a material point of one free body, by
//! static condensation of the assembled tangent.
//!
//! A generalised force (F, M) added to the body's equilibrium equations moves the
//! solution by δx = −J⁻¹ E (F, M); the body's part of δx is the compliance C, and its
//! inverse the stiffness K. Every other unknown (the other bodies, the member forces, the
//! multipliers of held rotations and sliders) is condensed out exactly: the result is
//! the stiffness the body feels with the rest of the structure free to follow and the
//! supports and prescribed DOF held.
//!
//! The tangent used here is the solver's own with each member's block by fourth-order
//! central differences of the exact shooting map (the Newton tangent uses forward ones,
//! which only need to converge): truncation about 1e-12, round-off up to about 1e-7 in
//! a slender leaf's axial response (docs/validation.md gives the measured figures). Sliders'
//! blocks keep the Newton tangent's forward differences (about 1e-7). Loads on the body enter with their load stiffness (a dead load
//! at an offset turns with the body). Under load the matrix need not be symmetric and
//! is not symmetrised.

use faer::Mat;
use faer::linalg::solvers::Solve;
use faer::sparse::linalg::solvers::{Lu, SymbolicLu};
use faer::sparse::{SparseColMat, Triplet};
use nalgebra::{Matrix6, Vector3};

use super::layout::{BodyLayout, RotationDofs};
use super::{BodyPose, Solver, State};
use crate::rod::{Shot, shoot_lanes};
use crate::rotation;
use crate::structure::BodyId;

/// Names of the six components of a tangent stiffness, in order: the translations of
/// the point (m) and the spatial rotation increments δφ (R ← exp(δφ) R, rad), global
/// axes; the conjugate loads are the force (N) and the moment about the point (N m).
pub const STIFFNESS_ORDER: [&str; 6] = ["ux", "uy", "uz", "rx", "ry", "rz"];

/// Scaled step of the fourth-order central differences. The member terms vary on the
/// scale of one scaled unit (a load of EI/L² bends a member by its length), so the
/// truncation error is about step⁴ = 1e-12; a large step keeps the round-off of the
/// stiff responses small (a leaf's axial extension under a step of the force scale is
/// only EI/(EA L²) ≈ 5e-6 of its length), about ε / (step · 5e-6) ≈ 4e-8 there
/// (measured: 1.2e-7 on the axial stiffness of a 0.1 mm × 20 mm leaf, 2.5e-10 on every
/// entry of a 1 mm × 20 mm strip).
const CENTRAL_STEP: f64 = 1e-3;

/// The fourth-order central difference from the terms at −2h, −h, +h, +2h.
fn derivative(m2: f64, m1: f64, p1: f64, p2: f64, h: f64) -> f64 {
    (8.0 * (p1 - m1) - (p2 - m2)) / (12.0 * h)
}

/// Why a tangent stiffness cannot be computed.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum StiffnessError {
    /// The body index is not one of the structure's bodies.
    #[error("body {0} does not exist")]
    NoBody(usize),
    /// Some DOF of the body are held: its stiffness in those is that of the support.
    #[error(
        "body '{0}' has held DOF (a support or prescribed motion); the tangent stiffness is defined at a point whose six DOF are free"
    )]
    Held(String),
    /// The tangent at the solution is singular: the structure is at a limit point.
    #[error(
        "the tangent at the solution is singular (a limit point: buckling or a free motion), so the stiffness at body '{0}' is not defined"
    )]
    Singular(String),
}

impl Solver {
    /// The 6 × 6 tangent compliance at the material point of body `body` that was at
    /// `point` (global, initial configuration, m), at the last converged state: the
    /// displacement (m) and spatial rotation increment (rad) of that point per unit
    /// force (N) and moment about it (N m), in the order of [`STIFFNESS_ORDER`].
    ///
    /// # Errors
    /// [`StiffnessError::NoBody`], [`StiffnessError::Held`] when a DOF of the body is held,
    /// [`StiffnessError::Singular`] when the tangent cannot be factorised.
    pub fn compliance_at(
        &self,
        body: BodyId,
        point: Vector3<f64>,
    ) -> Result<Matrix6<f64>, StiffnessError> {
        let b = body.0;
        let bl = self.layout.bodies.get(b).ok_or(StiffnessError::NoBody(b))?;
        let name = || self.structure.bodies[b].name.clone();
        let (Some(t), RotationDofs::Free(r)) = (free_translation(bl), bl.rotation) else {
            return Err(StiffnessError::Held(name()));
        };
        let state = &self.state;
        let shots = self.shots(state);
        let n = self.layout.size;
        let triplets = self.central_tangent(state, &shots);
        let singular = || StiffnessError::Singular(name());
        let matrix = SparseColMat::<usize, f64>::try_new_from_triplets(n, n, &triplets)
            .map_err(|_| singular())?;
        let symbolic = SymbolicLu::try_new(matrix.symbolic()).map_err(|_| singular())?;
        let lu = Lu::try_new_with_symbolic(symbolic, matrix.as_ref()).map_err(|_| singular())?;
        // a unit force along global k enters translation equation k scaled by 1/fs, a
        // unit moment the rotation equation k by 1/(fs ls)
        let (fs, ls) = (bl.force_scale, bl.length_scale);
        let mut rhs = Mat::<f64>::zeros(n, 6);
        for k in 0..3 {
            rhs[(t[k], k)] = 1.0 / fs;
            rhs[(r[k], 3 + k)] = 1.0 / (fs * ls);
        }
        lu.solve_in_place(rhs.as_mut());
        let mut reference = Matrix6::zeros();
        for j in 0..6 {
            for k in 0..3 {
                reference[(k, j)] = -rhs[(t[k], j)] * ls;
                reference[(3 + k, j)] = -rhs[(r[k], j)];
            }
        }
        if reference.iter().any(|c| !c.is_finite()) {
            return Err(singular());
        }
        // from the reference point to the point: δu_p = δu − a × δφ, M_ref = M_p + a × F
        let pose = state.bodies[b];
        let a = pose.rotation * (point - self.structure.bodies[b].origin);
        let mut shift = Matrix6::identity();
        shift
            .fixed_view_mut::<3, 3>(0, 3)
            .copy_from(&(-rotation::hat(&a)));
        Ok(shift * reference * shift.transpose())
    }

    /// The 6 × 6 tangent stiffness at the material point of body `body` that was at
    /// `point` (global, initial, m): the inverse of [`Solver::compliance_at`], force (N)
    /// and moment about the point (N m) per displacement (m) and spatial rotation
    /// increment (rad), rows and columns in the order of [`STIFFNESS_ORDER`]. Not
    /// symmetrised.
    ///
    /// # Errors
    /// Those of [`Solver::compliance_at`]; [`StiffnessError::Singular`] when the
    /// compliance cannot be inverted.
    pub fn stiffness_at(
        &self,
        body: BodyId,
        point: Vector3<f64>,
    ) -> Result<Matrix6<f64>, StiffnessError> {
        let compliance = self.compliance_at(body, point)?;
        compliance
            .try_inverse()
            .filter(|k| k.iter().all(|c| c.is_finite()))
            .ok_or_else(|| StiffnessError::Singular(self.structure.bodies[body.0].name.clone()))
    }

    /// The scaled tangent with every member block by central differences, the dead
    /// loads' terms analytic, and the held rotations' and the sliders' as in the Newton
    /// tangent (the sliders' pose columns by forward differences: relative error about
    /// 1e-7 where a structure has sliders).
    fn central_tangent(&self, state: &State, shots: &[Shot]) -> Vec<Triplet<usize, usize, f64>> {
        let mut triplets: Vec<Triplet<usize, usize, f64>> = (0..self.structure.members.len())
            .flat_map(|m| self.central_member_block(m, state, &shots[m]))
            .collect();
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
                triplets.push(Triplet::new(mult.index, r[k], grad[k]));
                triplets.push(Triplet::new(r[k], mult.index, grad[k]));
            }
        }
        triplets.extend(self.slider_blocks(state));
        triplets
    }

    /// One member's 18 × 18 block by fourth-order central differences, scattered to the free unknowns.
    fn central_member_block(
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
        let terms = |pa: &BodyPose, pb: &BodyPose, w: &[f64; 6], shot: &Shot| {
            let mut out = self.member_terms(m, pa, pb, w, shot);
            for (offset, axes) in [(6, &la.axes), (12, &lb.axes)] {
                let f =
                    axes.transpose() * Vector3::new(out[offset], out[offset + 1], out[offset + 2]);
                out[offset..offset + 3].copy_from_slice(f.as_slice());
            }
            out
        };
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
        let h = CENTRAL_STEP;
        let mut out = Vec::with_capacity(18 * 18);
        let mut push_column = |col: usize, at: [&[f64; 18]; 4]| {
            for (r, row) in rows.iter().enumerate() {
                if let Some((i, scale)) = row {
                    let d = derivative(at[0][r], at[1][r], at[2][r], at[3][r], h);
                    out.push(Triplet::new(*i, col, d * scale));
                }
            }
        };
        // a pose perturbed by `step` in translation k (or rotation k) of body a or b;
        // when both ends are on one body both move
        let moved = |is_start: bool, k: usize, step: f64| {
            let mut pa = state.bodies[a];
            let mut pb = state.bodies[b];
            let bl = if is_start { la } else { lb };
            let apply = |p: &mut BodyPose| {
                if k < 3 {
                    p.position += bl.axes.column(k) * (step * bl.length_scale);
                } else {
                    let mut d = Vector3::zeros();
                    d[k - 3] = step;
                    p.rotation = rotation::exp(&d) * p.rotation;
                }
            };
            if a == b {
                apply(&mut pa);
                pb = pa;
            } else if is_start {
                apply(&mut pa);
            } else {
                apply(&mut pb);
            }
            (pa, pb)
        };
        for (bl, is_start) in [(la, true), (lb, false)] {
            let mut columns: Vec<(usize, usize)> = (0..3)
                .filter_map(|k| bl.translation[k].map(|c| (c, k)))
                .collect();
            if let RotationDofs::Free(r) | RotationDofs::Partial(r) = bl.rotation {
                columns.extend((0..3).map(|k| (r[k], 3 + k)));
            }
            for (col, k) in columns {
                let at = [-2.0, -1.0, 1.0, 2.0].map(|f| {
                    let (pa, pb) = moved(is_start, k, f * h);
                    terms(&pa, &pb, &w, shot)
                });
                push_column(col, [&at[0], &at[1], &at[2], &at[3]]);
            }
        }
        // member force columns: reshoot, the four perturbations of each side by side
        for k in 0..6 {
            let scale = if k < 3 { fs } else { fs * ls };
            let perturbed: [[f64; 6]; 4] = [-2.0, -1.0, 1.0, 2.0].map(|f| {
                let mut wp = w;
                wp[k] += f * h * scale;
                wp
            });
            let shots = shoot_lanes([&member.rod; 4], state.segments[m], &perturbed);
            let at: [[f64; 18]; 4] = std::array::from_fn(|i| {
                terms(&state.bodies[a], &state.bodies[b], &perturbed[i], &shots[i])
            });
            push_column(start + k, [&at[0], &at[1], &at[2], &at[3]]);
        }
        out
    }
}

/// The translation unknowns of a body none of whose translations is held.
fn free_translation(bl: &BodyLayout) -> Option<[usize; 3]> {
    match bl.translation {
        [Some(x), Some(y), Some(z)] if bl.held_by.iter().all(|h| h.is_none()) => Some([x, y, z]),
        _ => None,
    }
}
