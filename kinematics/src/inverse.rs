//! Inverse kinematics: mirror pose → actuator set-points.

use crate::chain::{self, Angles, ArmSolver, Goal, Neutral, Shift};
use crate::linalg::{V3, add, dot, mul_mv, sub};
use crate::pose::rotation_minus_identity;
use crate::{Actuators, ArmParams, Error, Joints, Manipulator, Model, Pose, Real};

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
        // The solver inlined here rather than called: its joints and counts
        // are then dead stores instead of a copied-out `InverseSolution`.
        let mut out = InverseSolution::ZERO;
        self.inverse_into(model, pose, &mut out)?;
        Ok(out.actuators)
    }

    /// Inverse kinematics with the joint vectors and iteration counts.
    ///
    /// D–H models: per arm, Newton–Raphson on the six chain equations
    /// (position \[m\], orientation \[rad\]) with the analytic Jacobian, started
    /// from a closed-form ideal-hinge estimate; converged when the position
    /// residual is below [`Real::TOLERANCE`] × arm length and the orientation
    /// residual below [`Real::TOLERANCE`] rad, at most
    /// [`INVERSE_MAX_ITERATIONS`] iterations.
    pub fn inverse_with_stats(
        &self,
        model: Model,
        pose: &Pose<T>,
    ) -> Result<InverseSolution<T>, Error> {
        let mut out = InverseSolution::ZERO;
        self.inverse_into(model, pose, &mut out)?;
        Ok(out)
    }

    /// [`inverse_with_stats`](Self::inverse_with_stats) into `out` (which
    /// must be [`InverseSolution::ZERO`]).
    #[inline(always)]
    fn inverse_into(
        &self,
        model: Model,
        pose: &Pose<T>,
        out: &mut InverseSolution<T>,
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
                    out.actuators[i] = r;
                    out.joints[i][0] = r;
                }
            }
            Model::BasicDh | Model::ImprovedDh => {
                let shift = model.pivot_shift();
                // Filled in place: building the array with `array::from_fn`
                // costs more in copies than the whole first-order model.
                let mut arms = [ArmNewton::<T>::EMPTY; 6];
                for (s, arm) in arms.iter_mut().zip(&self.arms) {
                    s.start(arm, shift, t, &rm1);
                }
                solve_arms(&self.arms, &mut arms)?;
                for (i, (s, arm)) in arms.iter().zip(&self.arms).enumerate() {
                    let a = &s.angles.th;
                    if shift {
                        check_range(arm, a, i as u8 + 1)?;
                    }
                    out.actuators[i] = s.r;
                    out.joints[i] = [s.r, a[0], a[1], a[2], a[3], a[4]];
                    out.iterations[i] = s.iterations;
                }
            }
        }
        Ok(())
    }
}

impl<T: Real> InverseSolution<T> {
    /// All zeros, the start of [`Manipulator::inverse_into`].
    const ZERO: Self = InverseSolution {
        actuators: [T::ZERO; 6],
        joints: [[T::ZERO; 6]; 6],
        iterations: [0; 6],
    };
}

/// |p' − b| − |p − b| with p' = p + Δ, Δ = t + (R − I) p, written as
/// Δ·(Δ + 2(p − b)) / (|p' − b| + |p − b|) so that it has no cancellation
/// and is exactly 0 at the neutral pose.
#[inline(always)]
pub(crate) fn first_order_setpoint<T: Real>(arm: &ArmParams<T>, t: V3<T>, rm1: &[[T; 3]; 3]) -> T {
    let delta = add(t, mul_mv(rm1, arm.attach));
    let d0 = sub(arm.attach, arm.base);
    let d1 = add(d0, delta);
    let two = T::ONE + T::ONE;
    let num = dot(delta, add(delta, [d0[0] * two, d0[1] * two, d0[2] * two]));
    num / (dot(d1, d1).sqrt() + dot(d0, d0).sqrt())
}

/// One arm's Newton–Raphson state.
#[derive(Clone, Copy)]
pub(crate) struct ArmNewton<T> {
    pub neutral: Neutral<T>,
    pub goal: Goal<T>,
    pub r: T,
    pub angles: Angles<T>,
    /// How each hinge's pivot shift is evaluated ([`chain::hinge_shifts`]).
    pub shifts: [Shift; 4],
    pub iterations: u8,
    pub done: bool,
}

impl<T: Real> ArmNewton<T> {
    const EMPTY: Self = {
        let z3 = [T::ZERO; 3];
        ArmNewton {
            neutral: Neutral {
                length: T::ONE,
                inv_length: T::ONE,
                offset: z3,
                rot: [z3; 3],
            },
            goal: Goal {
                disp: z3,
                k: [z3; 3],
            },
            r: T::ZERO,
            angles: Angles {
                th: [T::ZERO; 5],
                s: [T::ZERO; 5],
                c: [T::ONE; 5],
            },
            shifts: [Shift::None; 4],
            iterations: 0,
            done: false,
        }
    };

    /// Goal of the pose (t, R − I) and the closed-form start.
    #[inline(always)]
    pub fn start(&mut self, arm: &ArmParams<T>, pivot_shift: bool, t: V3<T>, rm1: &[[T; 3]; 3]) {
        self.neutral = Neutral::of(arm);
        // Two evaluations per arm do not repay the scan for zero components.
        self.shifts = chain::hinge_shifts(arm, pivot_shift, false);
        self.goal = chain::goal(arm, &self.neutral, t, rm1);
        let (r, th) = estimate(&arm.lengths, &self.goal);
        self.r = r;
        self.angles = Angles::from_angles(th);
    }
}

/// max(|position| / L, |orientation|), or NaN if any component is not finite
/// (a plain max would drop a NaN).
#[inline(always)]
fn residual_norm<T: Real>(d: &[T; 6], inv_len: T) -> T {
    let m = |a: T, b: T| if a > b { a } else { b };
    let p = m(m(d[0].abs(), d[1].abs()), d[2].abs()) * inv_len;
    let o = m(m(d[3].abs(), d[4].abs()), d[5].abs());
    let sum = d[0] + d[1] + d[2] + d[3] + d[4] + d[5];
    if sum.is_finite() {
        m(p, o)
    } else {
        T::INFINITY
    }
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
#[inline(always)]
pub(crate) fn newton_step_converged<T: Real>(dth: &[T; 5], dr: T) -> bool {
    let limit = step_limit::<T>();
    dth.iter().all(|d| d.abs() <= limit) && dr.abs() <= limit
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
pub(crate) fn estimate<T: Real>(l: &[T; 6], g: &Goal<T>) -> (T, [T; 5]) {
    let k = &g.k;
    let h = T::from_f64(0.5);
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
    let inv_x = T::ONE / (lm + l[4]);
    let inv_y = T::ONE / (l[1] + lm);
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

/// Newton–Raphson on every arm's chain.
///
/// The arms are independent; the iteration loop runs outside the arm loop so
/// that consecutive loop bodies are independent and the processor can
/// overlap one arm's latency-bound solve with the next arm's evaluation.
#[inline(always)]
pub(crate) fn solve_arms<T: Real>(
    params: &[ArmParams<T>; 6],
    arms: &mut [ArmNewton<T>; 6],
) -> Result<(), Error> {
    for it in 0..=INVERSE_MAX_ITERATIONS {
        let mut all_done = true;
        for (i, (s, arm)) in arms.iter_mut().zip(params).enumerate() {
            if s.done {
                continue;
            }
            let no = i as u8 + 1;
            let ch = chain::eval::<_, false>(arm, &s.shifts, s.neutral.length, s.r, &s.angles);
            let d = chain::residual(&ch, &s.goal);
            let inv_len = s.neutral.inv_length;
            let res = residual_norm(&d, inv_len);
            if res <= T::TOLERANCE {
                s.done = true;
                s.iterations = it;
                continue;
            }
            all_done = false;
            if !res.is_finite() {
                return Err(Error::Overflow { arm: Some(no) });
            }
            if it >= INVERSE_MAX_ITERATIONS {
                return Err(Error::NotConverged {
                    arm: Some(no),
                    iterations: it,
                    residual: res.to_f64(),
                });
            }
            let (a, vz) = chain::reduced_jacobian(&ch, inv_len);
            let lu = ArmSolver::new(&a);
            if !(lu.det().abs() >= T::SINGULAR_DET) {
                return Err(Error::SingularJacobian {
                    arm: Some(no),
                    determinant: lu.det().abs().to_f64(),
                    threshold: T::SINGULAR_DET.to_f64(),
                });
            }
            let dth = lu.solve(&[-d[0] * inv_len, -d[1] * inv_len, -d[3], -d[4], -d[5]]);
            let mut dr = -d[2];
            for k in 0..5 {
                dr -= vz[k] * dth[k];
            }
            s.r += dr;
            // The residual after a Newton step is of second order in the
            // step: a step this small has put it far below the tolerance, so
            // the verifying chain evaluation is skipped (see `newton_step_converged`),
            // and so are the sines and cosines of the final angles.
            if newton_step_converged(&dth, dr * inv_len) {
                s.angles.step_angles_only(&dth);
                s.done = true;
                s.iterations = it + 1;
            } else {
                s.angles.step(&dth);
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
