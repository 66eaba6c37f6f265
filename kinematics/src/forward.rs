//! Forward kinematics: actuator set-points → mirror pose.
//!
//! Newton on the six pose coordinates. For the D–H models the unknowns are
//! the pose and every arm's θ1 … θ5 together (the arms' r are given): each
//! iteration linearises every chain, eliminates its angles through the arm
//! Jacobian (dr/dpose is the first row of J_arm⁻¹ times the goal's
//! derivative), solves the 6×6 pose system and then updates each arm's
//! angles from the same linearisation. So the arms are never solved to full
//! accuracy at an intermediate pose, and the iteration is a true Newton method
//! on the whole system (quadratic convergence from the neutral pose). It
//! starts one rigid-rod (first-order) Newton step away from the neutral pose,
//! which saves a whole chain iteration over the workspace.

use crate::chain::{self, Angles, ArmSolver, Neutral, Shift};
use crate::error::{check_finite, element_names};
use crate::general::strut_points;
use crate::inverse::{check_range, estimate, step_limit, strut_setpoint};
use crate::linalg::{
    Lu, M3, V3, add, cross, dot, max_abs3, max_nan, mul_cols, mul_cols_t, mul_mv, scale, sub,
};
use crate::pose::{Lambda, rotation_minus_identity};
use crate::{Actuators, ArmParams, Error, Joints, Manipulator, Model, Pose, Real};

/// Iteration cap of the forward Newton iteration (the workspace needs 3 or 4).
pub const FORWARD_MAX_ITERATIONS: u8 = 12;

/// The forward kinematics with what it took to get there.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ForwardSolution<T = f64> {
    /// The mirror pose, m and rad.
    pub pose: Pose<T>,
    /// Joint vector (r \[m\], θ1 … θ5 \[rad\]) of each arm at that pose (angles 0
    /// for the first-order model).
    pub joints: [Joints<T>; 6],
    /// Newton iterations (pose-system solves) done.
    pub iterations: u8,
}

impl<T: Real> Manipulator<T> {
    /// The mirror pose reached with the set-points `actuators` \[m\], by
    /// `model`.
    ///
    /// The same as [`forward_with_stats`](Self::forward_with_stats) without
    /// the extra information.
    pub fn forward(&self, model: Model, actuators: &Actuators<T>) -> Result<Pose<T>, Error> {
        self.forward_with_stats(model, actuators).map(|s| s.pose)
    }

    /// Forward kinematics with the joint vectors and the iteration count.
    ///
    /// Starts from the neutral pose (D–H models: one Newton step of the
    /// first-order model off it, with every arm's closed-form joint estimate
    /// there; that step is not counted in the iterations); converged when
    /// every arm's chain reaches the pose to within the tolerance of the
    /// inverse kinematics (first-order model: every set-point is matched to
    /// [`Real::TOLERANCE`] × arm length); at most [`FORWARD_MAX_ITERATIONS`]
    /// iterations.
    pub fn forward_with_stats(
        &self,
        model: Model,
        actuators: &Actuators<T>,
    ) -> Result<ForwardSolution<T>, Error> {
        check_finite(actuators, &element_names!("actuators"))?;
        match model {
            Model::FirstOrder => forward_first_order(self, actuators),
            Model::BasicDh | Model::ImprovedDh if !self.takes_specialised_path(model) => {
                crate::general::forward(self, model.pivot_shift(), actuators)
            }
            Model::BasicDh => forward_dh(self, false, actuators),
            Model::ImprovedDh => forward_dh(self, true, actuators),
        }
    }
}

/// ω = E · d(a, b, c)/dt: the global angular velocity of the pose's rotation
/// for a change of its parameters. From λ̇ = ½ (λ0 I − [λ]×) ω (spatial ω) and
/// λ̇_k = ½ cos(a_k/2) ȧ_k; (λ0 I − [λ]×)⁻¹ = (λλᵀ + λ0² I + λ0 [λ]×) / λ0 for a
/// unit quaternion.
#[inline(always)]
pub(crate) fn omega_map<T: Real>(l: &Lambda<T>) -> M3<T> {
    let [l0, v0, v1, v2] = l.q;
    let v = [v0, v1, v2];
    let skew = [[T::ZERO, -v2, v1], [v2, T::ZERO, -v0], [-v1, v0, T::ZERO]];
    let inv0 = T::ONE / l0;
    let mut e = [[T::ZERO; 3]; 3];
    for i in 0..3 {
        for j in 0..3 {
            let id = if i == j { l0 * l0 } else { T::ZERO };
            e[i][j] = (v[i] * v[j] + id + l0 * skew[i][j]) * l.half_cos[j] * inv0;
        }
    }
    e
}

/// Eᵀ w.
#[inline(always)]
pub(crate) fn mul_t<T: Real>(m: &M3<T>, w: V3<T>) -> V3<T> {
    [
        m[0][0] * w[0] + m[1][0] * w[1] + m[2][0] * w[2],
        m[0][1] * w[0] + m[1][1] * w[1] + m[2][1] * w[2],
        m[0][2] * w[0] + m[1][2] * w[1] + m[2][2] * w[2],
    ]
}

/// The first-order strut's row of the pose Jacobian: d r / d(x, y, z, a, b, c) of
/// the strut from `base` to `attach` at the pose (translation `t`, `rm1` = R − I,
/// `e` = [`omega_map`]): dr = n · (dt + ω × P') = n · dt + (P' × n) · ω.
#[inline(always)]
pub(crate) fn strut_row<T: Real>(
    base: V3<T>,
    attach: V3<T>,
    t: V3<T>,
    rm1: &M3<T>,
    e: &M3<T>,
) -> [T; 6] {
    let moved = add(attach, mul_mv(rm1, attach));
    let w = sub(add(t, moved), base);
    let n = scale(w, T::ONE / dot(w, w).sqrt());
    let rot = mul_t(e, cross(moved, n));
    [n[0], n[1], n[2], rot[0], rot[1], rot[2]]
}

/// Pose + step, the step in (x, y, z, a, b, c).
#[inline(always)]
pub(crate) fn advance<T: Real>(p: &mut Pose<T>, d: &[T; 6]) {
    p.x += d[0];
    p.y += d[1];
    p.z += d[2];
    p.a += d[3];
    p.b += d[4];
    p.c += d[5];
}

/// Pose parameters at an iterate; a step that leaves the parameterisation
/// means the iteration diverged.
#[inline(always)]
pub(crate) fn lambda_at<T: Real>(p: &Pose<T>, it: u8) -> Result<Lambda<T>, Error> {
    p.lambda().map_err(|_| Error::NotConverged {
        arm: None,
        iterations: it,
        residual: f64::INFINITY,
    })
}

/// `Err` when the iteration cannot go on from the not yet converged residual
/// `res` after `it` iterations: an overflow when `res` is not finite,
/// non-convergence at the iteration cap.
#[inline(always)]
pub(crate) fn check_progress<T: Real>(res: T, it: u8) -> Result<(), Error> {
    if !res.is_finite() {
        return Err(Error::Overflow { arm: None });
    }
    if it >= FORWARD_MAX_ITERATIONS {
        return Err(Error::NotConverged {
            arm: None,
            iterations: it,
            residual: res.to_f64(),
        });
    }
    Ok(())
}

/// The chain models' solution: `pose` after `it` iterations with every arm's
/// set-point and `angles`; the improved model (`pivot_shift`) also checks that
/// each hinge angle lies in its fitted range with `check` (the specialised
/// path's hinges at the reference sequence's places, or the general path's in
/// sequence order).
#[inline(always)]
pub(crate) fn chain_solution<T: Real>(
    m: &Manipulator<T>,
    pivot_shift: bool,
    act: &Actuators<T>,
    angles: &[Angles<T>; 6],
    pose: Pose<T>,
    it: u8,
    check: impl Fn(&ArmParams<T>, &[T; 5], u8) -> Result<(), Error>,
) -> Result<ForwardSolution<T>, Error> {
    let mut joints = [[T::ZERO; 6]; 6];
    for i in 0..6 {
        let a = &angles[i].th;
        if pivot_shift {
            check(&m.arms[i], a, i as u8 + 1)?;
        }
        joints[i] = [act[i], a[0], a[1], a[2], a[3], a[4]];
    }
    Ok(ForwardSolution {
        pose,
        joints,
        iterations: it,
    })
}

pub(crate) fn pose_system_singular<T: Real>(det: T) -> Error {
    Error::SingularJacobian {
        arm: None,
        determinant: det.abs().to_f64(),
        threshold: T::SINGULAR_DET.to_f64(),
    }
}

fn forward_first_order<T: Real>(
    m: &Manipulator<T>,
    act: &Actuators<T>,
) -> Result<ForwardSolution<T>, Error> {
    let mut len = [T::ZERO; 6];
    let mut mean = T::ZERO;
    for (l, arm) in len.iter_mut().zip(&m.arms) {
        let (base, attach) = strut_points(arm);
        let d0 = sub(attach, base);
        *l = dot(d0, d0).sqrt();
        mean += *l;
    }
    mean *= T::from_f64(1.0 / 6.0);
    let mut pose = Pose::NEUTRAL;
    let mut it = 0u8;
    loop {
        let lam = lambda_at(&pose, it)?;
        let rm1 = rotation_minus_identity(&lam.q);
        let t = pose.translation();
        let mut f = [T::ZERO; 6];
        let mut res = T::ZERO;
        for i in 0..6 {
            let (base, attach) = strut_points(&m.arms[i]);
            let r = strut_setpoint(base, attach, t, &rm1);
            f[i] = r - act[i];
            res = max_nan(res, f[i].abs() / len[i]);
        }
        if res <= T::TOLERANCE {
            let mut joints = [[T::ZERO; 6]; 6];
            for (j, &a) in joints.iter_mut().zip(act) {
                j[0] = a;
            }
            return Ok(ForwardSolution {
                pose,
                joints,
                iterations: it,
            });
        }
        check_progress(res, it)?;
        let e = omega_map(&lam);
        let mut jac = [[T::ZERO; 6]; 6];
        let mut rhs = [T::ZERO; 6];
        for i in 0..6 {
            let (base, attach) = strut_points(&m.arms[i]);
            jac[i] = strut_row(base, attach, t, &rm1, &e);
            rhs[i] = -f[i];
        }
        let lu = Lu::new(jac);
        if !(lu.det.abs() / (mean * mean * mean) >= T::SINGULAR_DET) {
            return Err(pose_system_singular(lu.det / (mean * mean * mean)));
        }
        advance(&mut pose, &lu.solve(&rhs));
        it += 1;
    }
}

/// [`FIRST_ORDER_START_STEPS`] Newton steps of the first-order model (the
/// struts between `points` of each arm: b and p for the reference sequence,
/// [`strut_points`] for the general path) from the neutral pose, as the start of the chain models' iteration, with its
/// Euler parameters. `None` when the set-points are all zero (the neutral
/// pose is then exact), or a step fails (singular, non-finite) or goes
/// further than [`FIRST_ORDER_START_MAX`] (far outside any workspace): the
/// chain iteration then starts from the neutral pose, as without this start.
#[inline(always)]
pub(crate) fn first_order_start<T: Real>(
    m: &Manipulator<T>,
    act: &Actuators<T>,
    mean_length: T,
    points: impl Fn(&ArmParams<T>) -> (V3<T>, V3<T>),
) -> Option<(Pose<T>, Lambda<T>)> {
    if act.iter().all(|&a| a == T::ZERO) {
        return None;
    }
    let mut pose = Pose::NEUTRAL;
    let inv_mean = T::ONE / mean_length;
    let max = T::from_f64(FIRST_ORDER_START_MAX);
    for _ in 0..FIRST_ORDER_START_STEPS {
        let lam = pose.lambda().ok()?;
        let rm1 = rotation_minus_identity(&lam.q);
        let t = pose.translation();
        let e = omega_map(&lam);
        let mut jac = [[T::ZERO; 6]; 6];
        let mut rhs = [T::ZERO; 6];
        for i in 0..6 {
            let (base, attach) = points(&m.arms[i]);
            rhs[i] = act[i] - strut_setpoint(base, attach, t, &rm1);
            jac[i] = strut_row(base, attach, t, &rm1, &e);
        }
        let lu = Lu::new(jac);
        if !(lu.det.abs() > T::ZERO) {
            return None;
        }
        let dp = lu.solve(&rhs);
        let step = max_nan(
            max_abs3([dp[0], dp[1], dp[2]]) * inv_mean,
            max_abs3([dp[3], dp[4], dp[5]]),
        );
        if !(step <= max) {
            return None;
        }
        advance(&mut pose, &dp);
    }
    let lam = pose.lambda().ok()?;
    Some((pose, lam))
}

/// Largest rigid-rod step accepted by [`first_order_start`]:
/// translation / mean arm length and rotation \[rad\]; the workspace needs
/// ≲ 0.15.
const FIRST_ORDER_START_MAX: f64 = 0.5;

/// Rigid-rod steps before the chain iteration (see [`first_order_start`]).
const FIRST_ORDER_START_STEPS: usize = 1;

fn forward_dh<T: Real>(
    m: &Manipulator<T>,
    pivot_shift: bool,
    act: &Actuators<T>,
) -> Result<ForwardSolution<T>, Error> {
    let mut neutral = [Neutral::of(&m.arms[0]); 6];
    let mut shifts = [[Shift::None; 4]; 6];
    let mut mean = T::ZERO;
    for ((n, sh), arm) in neutral.iter_mut().zip(&mut shifts).zip(&m.arms) {
        *n = Neutral::of(arm);
        *sh = chain::hinge_shifts(arm, pivot_shift, true);
        mean += n.length;
    }
    mean *= T::from_f64(1.0 / 6.0);
    // With a load correction the chain's r is the set-point minus
    // Δr(θ) at the current angles.
    let loaded = pivot_shift && m.arms.iter().any(|a| a.load_correction.degree > 0);
    let mut angles = [Angles::zero(); 6];
    let mut pose = Pose::NEUTRAL;
    // Start from the rigid-rod (first-order) model's pose, which differs from
    // the chain's by the arms' bending, second order in the motion (≈ 2e-3
    // over the workspace), with every arm's closed-form joint estimate there:
    // a cheap rigid-rod step saves a whole chain iteration. Exactly the
    // neutral start when the set-points are all zero; the neutral start if
    // the rigid-rod steps fail.
    if let Some((p, lam)) = first_order_start(m, act, mean, |a| (a.base, a.attach)) {
        let rm1 = rotation_minus_identity(&lam.q);
        let t = p.translation();
        for i in 0..6 {
            let g = chain::goal(&m.arms[i], &neutral[i], t, &rm1, &lam.q);
            angles[i] = Angles::from_angles(estimate(&m.arms[i].lengths, &g).1);
        }
        pose = p;
    }
    // Every arm's factored Jacobian is rewritten in place each iteration
    // (kept across iterations so that no large value is moved).
    let mut lus: [Option<ArmSolver<T>>; 6] = [const { None }; 6];
    let mut grads = [[T::ZERO; 5]; 6];
    let mut it = 0u8;
    loop {
        let lam = lambda_at(&pose, it)?;
        let rm1 = rotation_minus_identity(&lam.q);
        let t = pose.translation();
        let e = omega_map(&lam);

        // Each arm: J [0; dθ] = M dpose − d. Its z row (the only one with the
        // prismatic column) gives one equation in dpose after eliminating dθ
        // with the other five rows. The linearisation is formed for every arm
        // before the convergence test: that wastes it once, at the end, but
        // saves storing six chains per iteration.
        let mut jac = [[T::ZERO; 6]; 6];
        let mut rhs = [T::ZERO; 6];
        let mut resid = [[T::ZERO; 6]; 6];
        let mut moved_all = [[T::ZERO; 3]; 6];
        let mut res = T::ZERO;
        let mut corr = [T::ZERO; 6];
        if loaded {
            // exactly as the inverse computes them; the gradient enters the linearisation (the chain's r is the
            // set-point minus Δr(θ)), so the iteration stays a Newton method.
            // It is formed once, at the second iterate (angles within ~1e-6
            // rad of the solution, so it is exact to ~1e-9 relative there);
            // the first step goes without it (its share of the step is 1e-4).
            for (i, arm) in m.arms.iter().enumerate() {
                let s = &arm.load_correction;
                corr[i] = if it == 1 {
                    let (d, g) = s.set_point_correction_and_gradient(&angles[i].th, act[i]);
                    grads[i] = g;
                    d
                } else {
                    s.set_point_correction(&angles[i].th, act[i])
                };
            }
        }
        for i in 0..6 {
            let (arm, n) = (&m.arms[i], &neutral[i]);
            let g = chain::goal(arm, n, t, &rm1, &lam.q);
            let r = if loaded && arm.load_correction.degree > 0 {
                act[i] - corr[i]
            } else {
                act[i]
            };
            let ch = chain::eval::<_, true>(arm, &shifts[i], n.length, r, &angles[i]);
            let d = chain::residual(&ch, &g);
            res = max_nan(
                res,
                max_nan(
                    max_abs3([d[0], d[1], d[2]]) * n.inv_length,
                    max_abs3([d[3], d[4], d[5]]),
                ),
            );
            let (a, mut vz) = chain::reduced_jacobian(&ch, n.inv_length);
            if loaded {
                for (v, g) in vz.iter_mut().zip(&grads[i]) {
                    *v -= *g;
                }
            }
            let lu = lus[i].insert(ArmSolver::new(&a));
            // g = first row of J⁻¹ over (Δx, Δy, Δz, ωx, ωy, ωz).
            let y = lu.solve_transposed(&vz);
            let gp = [-y[0] * n.inv_length, -y[1] * n.inv_length, T::ONE];
            let gw = [-y[2], -y[3], -y[4]];
            rhs[i] = dot(gp, [d[0], d[1], d[2]]) + dot(gw, [d[3], d[4], d[5]]);
            // Goal derivative: dΔ = R_bᵀ (dt + ω × P'), dω_local = R_bᵀ ω.
            let hp = mul_cols(&arm.base_frame, gp);
            let hw = mul_cols(&arm.base_frame, gw);
            let moved = add(arm.attach, mul_mv(&rm1, arm.attach));
            let rot = mul_t(&e, add(cross(moved, hp), hw));
            jac[i] = [hp[0], hp[1], hp[2], rot[0], rot[1], rot[2]];
            moved_all[i] = moved;
            resid[i] = d;
        }
        if res <= T::TOLERANCE {
            return chain_solution(m, pivot_shift, act, &angles, pose, it, check_range);
        }
        check_progress(res, it)?;
        for (i, lu) in lus.iter().enumerate() {
            let det = lu.as_ref().map_or(T::ZERO, |l| l.det());
            if !(det.abs() >= T::SINGULAR_DET) {
                return Err(Error::SingularJacobian {
                    arm: Some(i as u8 + 1),
                    determinant: det.abs().to_f64(),
                    threshold: T::SINGULAR_DET.to_f64(),
                });
            }
        }
        let lu = Lu::new(jac);
        let scale3 = mean * mean * mean;
        if !(lu.det.abs() / scale3 >= T::SINGULAR_DET) {
            return Err(pose_system_singular(lu.det / scale3));
        }
        let dp = lu.solve(&rhs);
        let dt = [dp[0], dp[1], dp[2]];
        let w = mul_mv(&e, [dp[3], dp[4], dp[5]]);
        // Largest step component, non-dimensional (translation / mean arm
        // length, angles in rad); NaN-propagating.
        let inv_mean = T::ONE / mean;
        let mut step = max_nan(max_abs3(dt) * inv_mean, max_abs3([dp[3], dp[4], dp[5]]));
        let mut dths = [[T::ZERO; 5]; 6];
        for i in 0..6 {
            let (arm, n) = (&m.arms[i], &neutral[i]);
            let Some(lu) = &lus[i] else { continue };
            let dg = mul_cols_t(&arm.base_frame, add(dt, cross(w, moved_all[i])));
            let dw = mul_cols_t(&arm.base_frame, w);
            let d = &resid[i];
            let dth = lu.solve(&[
                (dg[0] - d[0]) * n.inv_length,
                (dg[1] - d[1]) * n.inv_length,
                dw[0] - d[3],
                dw[1] - d[4],
                dw[2] - d[5],
            ]);
            for d in dth {
                step = max_nan(step, d.abs());
            }
            dths[i] = dth;
        }
        advance(&mut pose, &dp);
        it += 1;
        // Newton on the whole system: the residual this step leaves is of
        // second order in it, so a step this small has converged without
        // another linearisation (as in the inverse kinematics; never in f32),
        // and the sines and cosines of the final angles are not needed.
        let converged = step <= step_limit::<T>();
        for (a, dth) in angles.iter_mut().zip(&dths) {
            if converged {
                a.step_angles_only(dth);
            } else {
                a.step(dth);
            }
        }
        if converged {
            lambda_at(&pose, it)?;
            return chain_solution(m, pivot_shift, act, &angles, pose, it, check_range);
        }
    }
}
