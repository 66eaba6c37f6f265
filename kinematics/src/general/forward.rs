//! Forward kinematics of arms of any sequence.

use super::inverse::residual_norm;
use super::{check_range, eval, factor, jacobian};
use crate::chain::{Angles, Neutral, goal, residual};
use crate::forward::{
    advance, chain_solution, check_progress, first_order_start, lambda_at, mul_t, omega_map,
    pose_system_singular,
};
use crate::linalg::{Lu, add, cross, dot, max_nan, mul_cols, mul_cols_t, mul_mv};
use crate::pose::rotation_minus_identity;
use crate::{Actuators, Error, ForwardSolution, Manipulator, Pose, Real};

/// The D–H forward kinematics for any arm sequences: Newton on the pose and
/// every arm's θ1 … θ5 together, as the specialised path, each arm's angles
/// eliminated through its full 6×6 chain Jacobian: the set-point is given,
/// so the actuator's unknown must vanish, which is one equation in the pose
/// step per arm (the first row of J⁻¹), and the angles' step follows from the
/// rest. Started one rigid-strut Newton step off the neutral pose with the
/// neutral joint angles. With a load correction the chain's r is the
/// set-point minus Δr(θ), and its gradient enters the linearisation.
// Out of line, so that the specialised path's code is what it is without it.
#[inline(never)]
#[cold]
pub(crate) fn forward<T: Real>(
    m: &Manipulator<T>,
    pivot_shift: bool,
    act: &Actuators<T>,
) -> Result<ForwardSolution<T>, Error> {
    let neutral: [Neutral<T>; 6] = core::array::from_fn(|i| Neutral::of(&m.arms[i]));
    let mut mean = T::ZERO;
    for n in &neutral {
        mean += n.length;
    }
    mean *= T::from_f64(1.0 / 6.0);
    let loaded = |i: usize| pivot_shift && m.arms[i].load_correction.degree > 0;
    let mut angles = [Angles::<T>::zero(); 6];
    let mut pose = Pose::NEUTRAL;
    if let Some((p, _)) = first_order_start(m, act, mean, super::strut_points) {
        pose = p;
    }
    let mut it = 0u8;
    loop {
        let lam = lambda_at(&pose, it)?;
        let rm1 = rotation_minus_identity(&lam.q);
        let t = pose.translation();
        let e = omega_map(&lam);
        let mut jac = [[T::ZERO; 6]; 6];
        let mut rhs = [T::ZERO; 6];
        let mut lus: [Option<Lu<T, 6>>; 6] = [const { None }; 6];
        let mut scaled = [[T::ZERO; 6]; 6];
        let mut moved_all = [[T::ZERO; 3]; 6];
        let mut res = T::ZERO;
        for i in 0..6 {
            let (arm, n) = (&m.arms[i], &neutral[i]);
            let g = goal(arm, n, t, &rm1, &lam.q);
            let (r, grad) = if loaded(i) {
                let (dr, grad) = arm
                    .load_correction
                    .set_point_correction_and_gradient(&angles[i].th, act[i]);
                (act[i] - dr, Some(grad))
            } else {
                (act[i], None)
            };
            let c = eval(arm, pivot_shift, n.length, r, &angles[i]);
            let d = residual(&c.chain, &g);
            res = max_nan(res, residual_norm(&d, n.inv_length));
            let lu = factor(jacobian(&c, n.inv_length, grad.as_ref()));
            // The actuator's unknown of J⁻¹ (goal change − residual) must be
            // zero: y · (goal change) = y · residual with y = J⁻ᵀ e_0.
            let il = n.inv_length;
            let dd = [d[0] * il, d[1] * il, d[2] * il, d[3], d[4], d[5]];
            let mut e0 = [T::ZERO; 6];
            e0[0] = T::ONE;
            let y = lu.solve_transposed(&e0);
            rhs[i] = dot([y[0], y[1], y[2]], [dd[0], dd[1], dd[2]])
                + dot([y[3], y[4], y[5]], [dd[3], dd[4], dd[5]]);
            // goal change: (R_bᵀ (dt + ω × P') / L, R_bᵀ ω)
            let hp = mul_cols(&arm.base_frame, [y[0] * il, y[1] * il, y[2] * il]);
            let hw = mul_cols(&arm.base_frame, [y[3], y[4], y[5]]);
            let moved = add(arm.attach, mul_mv(&rm1, arm.attach));
            let rot = mul_t(&e, add(cross(moved, hp), hw));
            jac[i] = [hp[0], hp[1], hp[2], rot[0], rot[1], rot[2]];
            moved_all[i] = moved;
            scaled[i] = dd;
            lus[i] = Some(lu);
        }
        if res <= T::TOLERANCE {
            return chain_solution(m, pivot_shift, act, &angles, pose, it, check_range);
        }
        check_progress(res, it)?;
        for (i, lu) in lus.iter().enumerate() {
            let det = lu.as_ref().map_or(T::ZERO, |l| l.det);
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
        for i in 0..6 {
            let (arm, n) = (&m.arms[i], &neutral[i]);
            let Some(lu) = &lus[i] else { continue };
            let dg = mul_cols_t(&arm.base_frame, add(dt, cross(w, moved_all[i])));
            let dw = mul_cols_t(&arm.base_frame, w);
            let d = &scaled[i];
            let il = n.inv_length;
            let x = lu.solve(&[
                dg[0] * il - d[0],
                dg[1] * il - d[1],
                dg[2] * il - d[2],
                dw[0] - d[3],
                dw[1] - d[4],
                dw[2] - d[5],
            ]);
            angles[i].step(&[x[1], x[2], x[3], x[4], x[5]]);
        }
        advance(&mut pose, &dp);
        it += 1;
    }
}
