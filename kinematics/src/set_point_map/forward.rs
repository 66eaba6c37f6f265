//! The set-point map inverted: Newton's method on r(pose) = set-points.
//!
//! From the map's fitted start ([`PoseStart`](super::PoseStart): ~1e-3 of the
//! box off the solution for the reference design, where the first-order start
//! of the chain models is ~0.3 off at the box's corners), one Newton step
//! with the map's exact Jacobian (the struts' rows plus the correction's
//! gradient, forward mode through the Horner schemes), then chord steps that
//! keep the factorised Jacobian: the correction's gradient costs about twice
//! its value, and after the Newton step the chord steps contract the error by
//! ~1e-3 each, so cheap steps beat further Newton steps (measured: one Newton
//! step then two chord steps from the fitted start; four from the first-order
//! start at the corners). Converged
//! when every set-point is matched to [`Real::TOLERANCE`] × the mean strut
//! length, or (f64) when a chord step's a-posteriori bound says the pose it
//! leads to is that close: a linearly converging iteration with the observed
//! contraction ρ = |δ_k| / |δ_{k−1}| < ½ is within ρ / (1 − ρ) · |δ_k| of its
//! limit after step k, which saves the verifying evaluation (f32 verifies
//! every iterate, as the inverse kinematics does). After the Newton step the
//! correction at the new pose is known to within the map's `curvature` bound
//! K ‖Δu‖² from its value and gradient at the old one, so where the
//! set-points that linearisation gives meet the tolerance with that margin
//! the pose is accepted without evaluating the correction again: f32 from the
//! fitted start (K ‖Δu‖² ≈ 1e-9 m for the reference design, its tolerance
//! 2e-8 m), never f64 (5e-15 m).

use super::{CURVATURE_BOX, Dual, SetPointMap, Six, lane};
use crate::forward::{advance, first_order_start, omega_map, strut_row};
use crate::general::strut_points;
use crate::inverse::strut_setpoint;
use crate::linalg::{Lu, dot, max_nan, sub};
use crate::pose::rotation_minus_identity;
use crate::{Actuators, FORWARD_MAX_ITERATIONS, Manipulator, Pose, Real};

/// Newton steps (with a fresh Jacobian) before the chord steps.
const NEWTON_STEPS: u8 = 1;

/// max(|translation| / `mean`, |rotation|) of a pose step.
#[inline(always)]
fn step_norm<T: Real>(d: &[T; 6], mean: T) -> T {
    let mut t = T::ZERO;
    let mut r = T::ZERO;
    for k in 0..3 {
        t = max_nan(t, d[k].abs());
        r = max_nan(r, d[k + 3].abs());
    }
    max_nan(t / mean, r)
}

/// The box coordinates u, the correction c(u) and its gradient ∂c/∂u_k there.
type Linearisation<T> = ([T; 6], Six<T>, [Six<T>; 6]);

/// Every |u_k| ≤ [`CURVATURE_BOX`] (NaN is not), where the map's curvature bound holds.
#[inline(always)]
fn within_curvature_box<T: Real>(u: &[T; 6]) -> bool {
    let limit = T::from_f64(CURVATURE_BOX);
    u.iter().all(|u| u.abs() <= limit)
}

/// The iteration of the module docs; `None` when it does not converge to a
/// pose inside the map's box.
pub(super) fn solve<T: Real, const N: usize, const M: usize>(
    map: &SetPointMap<T, N, M>,
    m: &Manipulator<T>,
    act: &Actuators<T>,
    start: impl Fn(&[T; 6]) -> Six<T>,
    correction: impl Fn(&[T; 6]) -> Six<T>,
    gradient: impl Fn(&[T; 6]) -> Dual<T>,
) -> Option<Pose<T>> {
    let mut mean = T::ZERO;
    for arm in &m.arms {
        let (base, attach) = strut_points(arm);
        let d = sub(attach, base);
        mean += dot(d, d).sqrt();
    }
    mean *= T::from_f64(1.0 / 6.0);
    let q = start(&map.start.variables(act));
    let fitted: [T; 6] = core::array::from_fn(|k| lane(&q, k) / map.inv_half_range[k]);
    let mut pose = if fitted.iter().all(|x| x.is_finite()) {
        Pose::from_array(fitted)
    } else {
        // a map without a usable start (never written by the generator)
        match first_order_start(m, act, mean, strut_points) {
            Some((p, _)) => p,
            None => Pose::NEUTRAL,
        }
    };
    let tolerance = T::TOLERANCE * mean;
    let certify = T::EPSILON.to_f64() < 1e-10;
    let mut previous: Option<T> = None;
    let mut lu: Option<Lu<T, 6>> = None;
    // the correction's value and gradient where the last Newton step started
    let mut linear: Option<Linearisation<T>> = None;
    for it in 0..FORWARD_MAX_ITERATIONS {
        let lam = pose.lambda().ok()?;
        let rm1 = rotation_minus_identity(&lam.q);
        let t = pose.translation();
        let u = map.variables(&pose);
        if let Some((u0, c0, g)) = linear.take()
            && within_curvature_box(&u0)
            && within_curvature_box(&u)
        {
            let mut du = T::ZERO;
            for (a, b) in u.iter().zip(&u0) {
                du = max_nan(du, (*a - *b).abs());
            }
            // the remainder's bound alone decides whether the struts are worth
            // evaluating (in f64 it never meets the tolerance)
            let bound = map.curvature * du * du;
            if bound <= tolerance {
                let mut res = T::ZERO;
                for i in 0..6 {
                    let (base, attach) = strut_points(&m.arms[i]);
                    let mut c = lane(&c0, i);
                    for k in 0..6 {
                        c += lane(&g[k], i) * (u[k] - u0[k]);
                    }
                    let f = strut_setpoint(base, attach, t, &rm1) + c - act[i];
                    res = max_nan(res, f.abs());
                }
                if bound + res <= tolerance {
                    return map.contains(&pose).then_some(pose);
                }
            }
        }
        let newton = it < NEWTON_STEPS || lu.is_none();
        let (c, grad) = if newton {
            let d = gradient(&u);
            (d.v, Some(d.d))
        } else {
            (correction(&u), None)
        };
        let mut f = [T::ZERO; 6];
        let mut res = T::ZERO;
        for i in 0..6 {
            let (base, attach) = strut_points(&m.arms[i]);
            f[i] = strut_setpoint(base, attach, t, &rm1) + lane(&c, i) - act[i];
            res = max_nan(res, f[i].abs());
        }
        if res <= tolerance {
            return map.contains(&pose).then_some(pose);
        }
        if !res.is_finite() {
            return None;
        }
        if let Some(g) = grad {
            let e = omega_map(&lam);
            let mut jac = [[T::ZERO; 6]; 6];
            for i in 0..6 {
                let (base, attach) = strut_points(&m.arms[i]);
                // the strut's row plus the correction's ∂c/∂u_k · ∂u_k/∂pose_k
                let strut = strut_row(base, attach, t, &rm1, &e);
                for k in 0..6 {
                    jac[i][k] = strut[k] + lane(&g[k], i) * map.inv_half_range[k];
                }
            }
            let f = Lu::new(jac);
            if !(f.det.abs() / (mean * mean * mean) >= T::SINGULAR_DET) {
                return None;
            }
            lu = Some(f);
        }
        let step = lu.as_ref()?.solve(&f.map(|v| -v));
        advance(&mut pose, &step);
        if let Some(g) = grad {
            previous = None;
            linear = Some((u, c, g));
            continue;
        }
        let s = step_norm(&step, mean);
        if let Some(p) = previous {
            let rho = s / p;
            let half = T::from_f64(0.5);
            if certify && rho < half && s * rho / (T::ONE - rho) <= T::TOLERANCE {
                return map.contains(&pose).then_some(pose);
            }
        }
        previous = Some(s);
    }
    None
}
