//! Inverse kinematics: mirror pose → actuator set-points.

use crate::chain::{self, Angles, ArmSolver, Block, Goal, Links, Shift};
use crate::hinge::{PARITY_TERMS, eval_parity, parity_slot};
use crate::lanes::{Num, P2};
use crate::linalg::{M3, V3, add, dot, mul_mv, sub};
use crate::load_correction::{correction_pair, correction_pair_interleaved};
use crate::pose::rotation_minus_identity;
use crate::prepared::{ArmConstants, PairConstants, Prepared};
use crate::{Actuators, ArmParams, Error, Joints, Manipulator, Model, Pose, Real};
use crate::{HingeShift, MAX_TERMS};

/// Iteration cap of the per-arm Newton–Raphson (a workspace pose needs 2).
pub const INVERSE_MAX_ITERATIONS: u8 = 8;

/// The inverse kinematics with what it took to get there.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct InverseSolution<T = f64> {
    /// Set-point r of each arm, m (zero in the neutral pose).
    pub actuators: Actuators<T>,
    /// Joint vector (r \[m\], θ1 … θ5 \[rad\]) of each arm; the first-order model
    /// has no joint angles and reports them as 0.
    pub joints: [Joints<T>; 6],
    /// Newton iterations (Jacobian solves) each arm needed; 0 for the
    /// first-order model, or when the closed-form start already met the
    /// tolerance.
    pub iterations: [u8; 6],
}

impl<T: Real> Manipulator<T> {
    /// Actuator set-points \[m\] that put the mirror at `pose`, by `model`.
    ///
    /// The same as [`inverse_with_stats`](Self::inverse_with_stats) without
    /// the extra information.
    pub fn inverse(&self, model: Model, pose: &Pose<T>) -> Result<Actuators<T>, Error> {
        let mut actuators = [T::ZERO; 6];
        if !self.takes_specialised_path(model) {
            self.inverse_general(model, pose, &mut actuators, None)?;
            return Ok(actuators);
        }
        self.inverse_into(model, pose, None, &mut actuators, None)?;
        Ok(actuators)
    }

    /// Inverse kinematics with the joint vectors and iteration counts.
    ///
    /// D–H models: per arm, Newton–Raphson on the six chain equations
    /// (position \[m\], orientation \[rad\]) with the analytic Jacobian, started
    /// from a closed-form ideal-hinge estimate (the general path of other
    /// arm sequences: from the neutral joints); converged when the position
    /// residual is below [`Real::TOLERANCE`] × arm length and the orientation
    /// residual below [`Real::TOLERANCE`] rad, at most
    /// [`INVERSE_MAX_ITERATIONS`] iterations.
    pub fn inverse_with_stats(
        &self,
        model: Model,
        pose: &Pose<T>,
    ) -> Result<InverseSolution<T>, Error> {
        let mut out = InverseSolution::ZERO;
        let InverseSolution {
            actuators,
            joints,
            iterations,
        } = &mut out;
        let details = Some((joints, iterations));
        if !self.takes_specialised_path(model) {
            self.inverse_general(model, pose, actuators, details)?;
            return Ok(out);
        }
        self.inverse_into(model, pose, None, actuators, details)?;
        Ok(out)
    }

    /// [`inverse_with_stats`](Self::inverse_with_stats) by the general path,
    /// for a manipulator with an arm of another sequence than
    /// [`ArmSequence::REFERENCE`](crate::ArmSequence::REFERENCE); out of
    /// line, so that the specialised path's code is what it is without it.
    #[inline(never)]
    #[cold]
    pub(crate) fn inverse_general(
        &self,
        model: Model,
        pose: &Pose<T>,
        actuators: &mut Actuators<T>,
        details: Option<Details<'_, T>>,
    ) -> Result<(), Error> {
        pose.check_finite()?;
        let lambda = pose.lambda()?;
        let rm1 = rotation_minus_identity(&lambda.q);
        let t = pose.translation();
        if model == Model::FirstOrder {
            return crate::general::first_order(self, t, &rm1, actuators, details);
        }
        let shift = model.pivot_shift();
        crate::general::inverse(self, shift, t, &rm1, &lambda.q, actuators, details)
    }

    /// [`inverse_with_stats`](Self::inverse_with_stats) by the specialised
    /// path of the reference sequence: the set-points into
    /// `actuators`, the joints and iteration counts into `details` if wanted
    /// (which must then be zero), with the arms' constants and the
    /// pairs' interleaved coefficients from `prepared` (whose parameters are
    /// `self`) or, when `None`, worked out now and read from the parameters
    /// (only the D–H models need them).
    #[inline(always)]
    pub(crate) fn inverse_into(
        &self,
        model: Model,
        pose: &Pose<T>,
        prepared: Option<&Prepared<T>>,
        actuators: &mut Actuators<T>,
        mut details: Option<Details<'_, T>>,
    ) -> Result<(), Error> {
        pose.check_finite()?;
        let lambda = pose.lambda()?;
        let rm1 = rotation_minus_identity(&lambda.q);
        let t = pose.translation();
        match model {
            Model::FirstOrder => {
                for (i, arm) in self.arms.iter().enumerate() {
                    let r = first_order_setpoint(arm, t, &rm1);
                    if !r.is_finite() {
                        return Err(Error::Overflow {
                            arm: Some(i as u8 + 1),
                        });
                    }
                    actuators[i] = r;
                    if let Some((joints, _)) = details.as_mut() {
                        joints[i][0] = r;
                    }
                }
            }
            Model::BasicDh | Model::ImprovedDh => {
                let shift = model.pivot_shift();
                // Filled in place: building the array with `array::from_fn`
                // costs more in copies than the whole first-order model.
                let mut pairs = [PairNewton::<T>::EMPTY; 3];
                let interleaved = prepared.map(|c| &c.pairs);
                for (p, s) in pairs.iter_mut().enumerate() {
                    let (a, b) = (&self.arms[2 * p], &self.arms[2 * p + 1]);
                    let consts = match prepared {
                        Some(c) => [c.arms[2 * p], c.arms[2 * p + 1]],
                        None => [
                            ArmConstants::for_model(a, shift),
                            ArmConstants::for_model(b, shift),
                        ],
                    };
                    let pair = interleaved.map(|pc| &pc[p]);
                    s.start([a, b], consts, pair, shift, t, &rm1, &lambda.q);
                }
                solve_pairs(&self.arms, interleaved, &mut pairs)?;
                for (i, arm) in self.arms.iter().enumerate() {
                    let (s, l) = (&pairs[i / 2], i % 2);
                    let a = s.angles.th.map(|v| v.0[l]);
                    let r = s.r.0[l];
                    if shift {
                        check_range(arm, &a, i as u8 + 1)?;
                    }
                    actuators[i] = r;
                    if let Some((joints, iterations)) = details.as_mut() {
                        joints[i] = [r, a[0], a[1], a[2], a[3], a[4]];
                        iterations[i] = s.iterations[l];
                    }
                }
                if shift {
                    // the chain's r plus what the hinges' load-dependent
                    // deflection adds (skipped without a correction, so that
                    // ε ≡ 0 stays bit for bit the basic model)
                    for (p, s) in pairs.iter().enumerate() {
                        let arms = [&self.arms[2 * p], &self.arms[2 * p + 1]];
                        if arms[0].load_correction.degree == 0
                            && arms[1].load_correction.degree == 0
                        {
                            continue;
                        }
                        let shifts = [&arms[0].load_correction, &arms[1].load_correction];
                        let dr = match interleaved {
                            Some(pc) => {
                                correction_pair_interleaved(shifts, &pc[p], &s.angles.th, s.r)
                            }
                            None => correction_pair(shifts, &s.angles.th, s.r),
                        };
                        for l in 0..2 {
                            let i = 2 * p + l;
                            if arms[l].load_correction.degree == 0 {
                                continue;
                            }
                            actuators[i] += dr.0[l];
                            if let Some((joints, _)) = details.as_mut() {
                                joints[i][0] = actuators[i];
                            }
                            if !actuators[i].is_finite() {
                                return Err(Error::Overflow {
                                    arm: Some(i as u8 + 1),
                                });
                            }
                        }
                    }
                }
            }
        }
        Ok(())
    }
}

/// Where [`Manipulator::inverse_into`] puts the joint vectors and iteration
/// counts of [`InverseSolution`].
pub(crate) type Details<'a, T> = (&'a mut [Joints<T>; 6], &'a mut [u8; 6]);

impl<T: Real> InverseSolution<T> {
    /// All zeros: what [`Manipulator::inverse_into`] fills in.
    pub(crate) const ZERO: Self = InverseSolution {
        actuators: [T::ZERO; 6],
        joints: [[T::ZERO; 6]; 6],
        iterations: [0; 6],
    };
}

/// The change of the strut's length |p' − b| − |p − b| (for an arm of the
/// reference sequence, b and p; the general path's strut:
/// [`crate::ArmSequence::strut`]), with p' = p + Δ, Δ = t + (R − I) p,
/// written as
/// Δ·(Δ + 2(p − b)) / (|p' − b| + |p − b|) so that it has no cancellation
/// and is exactly 0 at the neutral pose.
#[inline(always)]
pub(crate) fn first_order_setpoint<T: Real>(arm: &ArmParams<T>, t: V3<T>, rm1: &[[T; 3]; 3]) -> T {
    strut_setpoint(arm.base, arm.attach, t, rm1)
}

/// [`first_order_setpoint`] of the strut from `base` to `attach` (its
/// neutral end points, m).
#[inline(always)]
pub(crate) fn strut_setpoint<T: Real>(
    base: V3<T>,
    attach: V3<T>,
    t: V3<T>,
    rm1: &[[T; 3]; 3],
) -> T {
    let delta = add(t, mul_mv(rm1, attach));
    let d0 = sub(attach, base);
    let d1 = add(d0, delta);
    let two = T::ONE + T::ONE;
    let num = dot(delta, add(delta, [d0[0] * two, d0[1] * two, d0[2] * two]));
    num / (dot(d1, d1).sqrt() + dot(d0, d0).sqrt())
}

/// Two arms' Newton–Raphson state, side by side (see [`crate::lanes`]).
#[derive(Clone, Copy)]
pub(crate) struct PairNewton<T> {
    /// l1 … l6 of each arm, m.
    pub lengths: [P2<T>; 6],
    /// Arm length L and 1/L.
    pub length: P2<T>,
    pub inv_length: P2<T>,
    pub goal: Goal<P2<T>>,
    pub r: P2<T>,
    pub angles: Angles<P2<T>>,
    /// Whether each hinge's pivot shift is evaluated ([`Shift::Full`]) or not
    /// ([`Shift::None`]: ideal in both arms, or the basic model).
    pub shifts: [Shift; 4],
    /// Whether both arms' hinge has the structure of
    /// [`HingeShift::off_structure`].
    pub parity: [bool; 4],
    pub iterations: [u8; 2],
    pub done: [bool; 2],
}

impl<T: Real> PairNewton<T> {
    const EMPTY: Self = {
        let z = P2([T::ZERO; 2]);
        let z3 = [z; 3];
        PairNewton {
            lengths: [z; 6],
            length: z,
            inv_length: z,
            goal: Goal {
                disp: z3,
                k: [z3; 3],
            },
            r: z,
            angles: Angles {
                th: [z; 5],
                s: [z; 5],
                c: [z; 5],
            },
            shifts: [Shift::None; 4],
            parity: [false; 4],
            iterations: [0; 2],
            done: [false; 2],
        }
    };

    /// Goals of the pose (translation `t` \[m\], `rm1` = R − I, Euler
    /// parameters `q`) and the closed-form starts; `pair` is the pair's
    /// interleaved constants if prepared.
    #[inline(always)]
    #[allow(clippy::too_many_arguments)]
    pub fn start(
        &mut self,
        arms: [&ArmParams<T>; 2],
        consts: [ArmConstants<T>; 2],
        pair: Option<&PairConstants<T>>,
        pivot_shift: bool,
        t: V3<T>,
        rm1: &M3<T>,
        q: &[T; 4],
    ) {
        let n = consts.map(|c| c.neutral());
        let s3 = |x: V3<T>| x.map(P2::splat);
        let (t, rm1, q) = (s3(t), &rm1.map(s3), &q.map(P2::splat));
        let (frame, attach) = match pair {
            Some(pc) => (pc.base_frame, pc.attach),
            None => chain::pack_frames(arms),
        };
        self.goal = chain::goal_pair(&frame, attach, [&n[0], &n[1]], t, rm1, q);
        self.length = P2([n[0].length, n[1].length]);
        self.inv_length = P2([n[0].inv_length, n[1].inv_length]);
        self.lengths = match pair {
            Some(pc) => pc.lengths,
            None => core::array::from_fn(|k| P2([arms[0].lengths[k], arms[1].lengths[k]])),
        };
        let mut parity = [true; 4];
        for c in consts {
            // Each hinge of the pair is evaluated unless it is ideal in both
            // arms (as `chain::hinge_shifts` decides). An ideal hinge of one
            // arm is then evaluated too, so it takes part in the structure
            // test (which fails if it has ignored coefficients θ^1 … θ^6
            // above degree 0: the general path masks them).
            if pivot_shift {
                for k in 0..4 {
                    if c.shifting[k] {
                        self.shifts[k] = Shift::Full;
                    }
                    parity[k] &= c.parity[k];
                }
            }
        }
        self.parity = parity;
        let (r, th) = estimate(&self.lengths, &self.goal);
        self.r = r;
        self.angles = Angles::from_angles(th);
    }
}

/// The [`Links`] of two arms.
struct PairLinks<'a, T> {
    arms: [&'a ArmParams<T>; 2],
    /// Their coefficients interleaved, if prepared.
    interleaved: Option<&'a PairConstants<T>>,
    lengths: [P2<T>; 6],
    shifts: [Shift; 4],
    parity: [bool; 4],
}

/// Highest power of `h` evaluated.
#[inline(always)]
fn degree<T>(h: &HingeShift<T>) -> usize {
    if h.degree < MAX_TERMS {
        h.degree
    } else {
        MAX_TERMS - 1
    }
}

impl<T: Real> Links<P2<T>> for PairLinks<'_, T> {
    #[inline(always)]
    fn lengths(&self) -> [P2<T>; 6] {
        self.lengths
    }

    /// [`HingeShift::eval`] of both arms' hinge `k`, or [`eval_parity`]
    /// if both have that structure; a lane of lower degree (or an ideal hinge)
    /// gets leading zero coefficients, which add exact zeros to Horner's
    /// scheme.
    #[inline(always)]
    fn shift(&self, k: usize, theta: P2<T>) -> Option<(V3<P2<T>>, V3<P2<T>>, bool)> {
        if self.shifts[k] == Shift::None {
            return None;
        }
        let h = [&self.arms[0].hinges[k], &self.arms[1].hinges[k]];
        let (c0, c1) = (&h[0].coefficients, &h[1].coefficients);
        if self.parity[k] {
            // x-hinges (θ1, θ4) have their own axis x, y-hinges y
            let (e, de) = match self.interleaved {
                // the same numbers (PairConstants::of), laid out for the lanes
                Some(pc) => eval_parity(k & 1, theta, |c, i| {
                    pc.hinges[k][parity_slot(c == 2, i) % PARITY_TERMS]
                }),
                None => eval_parity(k & 1, theta, |c, i| {
                    P2([c0[c % 3][i % MAX_TERMS], c1[c % 3][i % MAX_TERMS]])
                }),
            };
            return Some((e, de, true));
        }
        let deg = [degree(h[0]), degree(h[1])];
        let n = if deg[1] > deg[0] { deg[1] } else { deg[0] };
        let zero = P2::splat(T::ZERO);
        let horner = |coef: &dyn Fn(usize, usize) -> P2<T>| {
            let mut v = [coef(0, n), coef(1, n), coef(2, n)];
            let mut d = [zero; 3];
            for i in (0..n).rev() {
                for c in 0..3 {
                    d[c] = d[c] * theta + v[c];
                    v[c] = v[c] * theta + coef(c, i);
                }
            }
            Some((v, d, false))
        };
        if deg[0] == deg[1] {
            horner(&|c, i| P2([c0[c][i], c1[c][i]]))
        } else {
            horner(&|c, i| {
                P2(core::array::from_fn(|l| {
                    if i <= deg[l] {
                        h[l].coefficients[c][i]
                    } else {
                        T::ZERO
                    }
                }))
            })
        }
    }
}

/// max(|position| / L, |orientation|) of each lane, or ∞ if any component is
/// not finite (a plain max would drop a NaN).
#[inline(always)]
fn residual_norms<T: Real>(d: &[P2<T>; 6], inv_len: P2<T>) -> [T; 2] {
    let p = d[0].abs().max(d[1].abs()).max(d[2].abs()) * inv_len;
    let o = d[3].abs().max(d[4].abs()).max(d[5].abs());
    let sum = d[0] + d[1] + d[2] + d[3] + d[4] + d[5];
    let m = p.max(o);
    core::array::from_fn(|l| {
        if sum.0[l].is_finite() {
            m.0[l]
        } else {
            T::INFINITY
        }
    })
}

/// Whether a Newton step (angle components \[rad\] and the non-dimensional
/// `dr / L`) was small enough to stop without evaluating the residual it
/// leaves.
///
/// The chain is smooth with second derivatives of order 1 in these units
/// (lever arms ≤ L, r enters linearly), so the residual after a step δ from
/// a point where the linearisation was exact to round-off is ≲ 12 |δ|²: with
/// |δ| ≤ 1e-8 that is ≤ 1.2e-15, eighty times below [`Real::TOLERANCE`] (f64).
/// A NaN never passes. f32 keeps verifying every iterate (its residual is at
/// the round-off level of the tolerance, so a small step proves nothing).
/// Both lanes at once.
#[inline(always)]
fn newton_step_converged<T: Real>(dth: &[P2<T>; 5], dr: P2<T>) -> [bool; 2] {
    let limit = step_limit::<T>();
    let mut m = dr.abs();
    let mut sum = dr;
    for d in dth {
        m = m.max(d.abs());
        sum += *d;
    }
    // max drops a NaN, the sum keeps it: all |δ| ≤ limit ⇔ max ≤ limit with
    // a finite sum
    core::array::from_fn(|l| m.0[l] <= limit && sum.0[l].is_finite())
}

/// The step below which [`newton_step_converged`] holds: 1e-8 in f64, −1
/// (never) in f32.
#[inline(always)]
pub(crate) fn step_limit<T: Real>() -> T {
    T::from_f64(if T::EPSILON.to_f64() < 1e-10 {
        1e-8
    } else {
        -1.0
    })
}

/// Closed-form ideal-hinge estimate of (r, θ1 … θ5) for the goal `g`,
/// accurate to second order in the angles.
///
/// The end rotation fixes the Y5 pivot exactly: Q = P − l6 R e_z. To first
/// order the rotation vector φ of R is (θ1 + θ4, θ2 + θ5, θ3), and Q's lateral
/// offsets Q_x = (l3 + l4 + l5) θ2, Q_y = −(l2 + l3 + l4) θ1 − l5 (θ1 + θ4)
/// split those sums between the two universal joints. The second-order terms
/// (the Baker–Campbell–Hausdorff commutators ½ Σ ω_i × ω_j of the five joint
/// rotations, and l5 θ3 θ4 in Q_x; Q_y has none) are then evaluated at the
/// first-order angles and subtracted. That leaves an angle error of third order,
/// small enough that two Newton steps reach the tolerance everywhere in the
/// workspace (residual ≈ 1e-8 after the first, ≈ 1e-16 after the second).
#[inline(always)]
pub(crate) fn estimate<T: Num>(l: &[T; 6], g: &Goal<T>) -> (T, [T; 5]) {
    let k = &g.k;
    let h = T::cst(0.5);
    let phi = [
        (k[2][1] - k[1][2]) * h,
        (k[0][2] - k[2][0]) * h,
        (k[1][0] - k[0][1]) * h,
    ];
    let q = [
        g.disp[0] - l[5] * k[0][2],
        g.disp[1] - l[5] * k[1][2],
        g.disp[2] - l[5] * k[2][2],
    ];
    let lm = l[2] + l[3];
    let inv_x = T::cst(1.0) / (lm + l[4]);
    let inv_y = T::cst(1.0) / (l[1] + lm);
    // First order.
    let t2 = q[0] * inv_x;
    let t1 = -(q[1] + l[4] * phi[0]) * inv_y;
    let t3 = phi[2];
    let t4 = phi[0] - t1;
    let t5 = phi[1] - t2;
    // Second order.
    let th3 = phi[2] - h * (t1 * t2 + t1 * t5 - t2 * t4 + t4 * t5);
    let sum_x = phi[0] - h * t3 * (t2 - t5);
    let sum_y = phi[1] - h * t3 * (t4 - t1);
    let th2 = (q[0] - l[4] * t3 * t4) * inv_x;
    let th1 = -(q[1] + l[4] * sum_x) * inv_y;
    (q[2], [th1, th2, th3, sum_x - th1, sum_y - th2])
}

/// Newton–Raphson on every arm's chain, two arms at a time.
///
/// The arms are independent; the iteration loop runs outside the arm loop so
/// that consecutive loop bodies are independent and the processor can
/// overlap one pair's latency-bound solve with the next pair's evaluation.
/// Errors are reported in the order of a loop over the arms.
#[inline(always)]
pub(crate) fn solve_pairs<T: Real>(
    params: &[ArmParams<T>; 6],
    interleaved: Option<&[PairConstants<T>; 3]>,
    pairs: &mut [PairNewton<T>; 3],
) -> Result<(), Error> {
    for it in 0..=INVERSE_MAX_ITERATIONS {
        let mut all_done = true;
        for (p, s) in pairs.iter_mut().enumerate() {
            if s.done[0] && s.done[1] {
                continue;
            }
            let links = PairLinks {
                arms: [&params[2 * p], &params[2 * p + 1]],
                interleaved: interleaved.map(|pc| &pc[p]),
                lengths: s.lengths,
                shifts: s.shifts,
                parity: s.parity,
            };
            let ch = chain::eval_links(&links, s.length, s.r, &s.angles);
            let d = chain::residual(&ch, &s.goal);
            let inv_len = s.inv_length;
            let mut pending = [false; 2];
            let res = residual_norms(&d, inv_len);
            for l in 0..2 {
                if s.done[l] {
                    continue;
                }
                if res[l] <= T::TOLERANCE {
                    s.done[l] = true;
                    s.iterations[l] = it;
                } else {
                    pending[l] = true;
                }
            }
            if !pending[0] && !pending[1] {
                continue;
            }
            all_done = false;
            let check = |l: usize, det: T| {
                let no = (2 * p + l) as u8 + 1;
                if !res[l].is_finite() {
                    return Err(Error::Overflow { arm: Some(no) });
                }
                if it >= INVERSE_MAX_ITERATIONS {
                    return Err(Error::NotConverged {
                        arm: Some(no),
                        iterations: it,
                        residual: res[l].to_f64(),
                    });
                }
                if !(det.abs() >= T::SINGULAR_DET) {
                    return Err(Error::SingularJacobian {
                        arm: Some(no),
                        determinant: det.abs().to_f64(),
                        threshold: T::SINGULAR_DET.to_f64(),
                    });
                }
                Ok(())
            };
            let (a, vz) = chain::reduced_jacobian(&ch, inv_len);
            let b = [-d[0] * inv_len, -d[1] * inv_len, -d[3], -d[4], -d[5]];
            let bd = chain::block_det(&a);
            let min = T::from_f64(chain::BLOCK_MIN_DET);
            let block = (0..2).all(|l| !pending[l] || bd.0[l].abs() >= min);
            let dth = if block {
                let f = Block::new(&a);
                for l in 0..2 {
                    if pending[l] {
                        check(l, f.det.0[l])?;
                    }
                }
                f.solve(&b)
            } else {
                // A lane near the block factorisation's singularity: each
                // arm by itself.
                let mut x = [[T::ZERO; 5]; 2];
                for l in 0..2 {
                    if pending[l] {
                        let lu = ArmSolver::new(&a.map(|row| row.map(|v| v.0[l])));
                        check(l, lu.det())?;
                        x[l] = lu.solve(&b.map(|v| v.0[l]));
                    }
                }
                core::array::from_fn(|k| P2([x[0][k], x[1][k]]))
            };
            let mut dr = -d[2];
            for k in 0..5 {
                dr -= vz[k] * dth[k];
            }
            // The residual after a Newton step is of second order in the
            // step: a step this small has put it far below the tolerance, so
            // the verifying chain evaluation is skipped (see `newton_step_converged`),
            // and so are the sines and cosines of the final angles.
            let small = newton_step_converged(&dth, dr * inv_len);
            let converged = [pending[0] && small[0], pending[1] && small[1]];
            if pending[0] && pending[1] {
                s.r += dr;
                if converged[0] && converged[1] {
                    s.angles.step_angles_only(&dth);
                } else {
                    s.angles.step(&dth);
                }
            } else {
                let l = if pending[0] { 0 } else { 1 };
                s.r.0[l] += dr.0[l];
                let a = &mut s.angles;
                for k in 0..5 {
                    let dk = dth[k].0[l];
                    let (sd, cd) = chain::sin_cos(dk);
                    let (sk, ck) = (a.s[k].0[l], a.c[k].0[l]);
                    a.s[k].0[l] = sk * cd + ck * sd;
                    a.c[k].0[l] = ck * cd - sk * sd;
                    a.th[k].0[l] += dk;
                }
            }
            for l in 0..2 {
                if converged[l] {
                    s.done[l] = true;
                    s.iterations[l] = it + 1;
                }
            }
        }
        if all_done {
            break;
        }
    }
    Ok(())
}

/// Err(OutsideFittedRange) for the first hinge angle outside its fitted range.
#[inline(always)]
pub(crate) fn check_range<T: Real>(arm: &ArmParams<T>, th: &[T; 5], no: u8) -> Result<(), Error> {
    const HINGE_JOINT: [(usize, u8); 4] = [(0, 1), (1, 2), (3, 4), (4, 5)];
    for (h, (idx, joint)) in arm.hinges.iter().zip(HINGE_JOINT) {
        let angle = th[idx];
        if !h.contains(angle) {
            return Err(Error::OutsideFittedRange {
                arm: no,
                joint,
                angle: angle.to_f64(),
                range: [h.range[0].to_f64(), h.range[1].to_f64()],
            });
        }
    }
    Ok(())
}
