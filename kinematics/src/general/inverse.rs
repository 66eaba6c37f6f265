//! Inverse kinematics of arms of any sequence, one arm at a time.

use super::{check_range, eval, factor, jacobian, strut_points};
use crate::chain::{Angles, Goal, Neutral, goal, residual};
use crate::inverse::{Details, INVERSE_MAX_ITERATIONS, strut_setpoint};
use crate::linalg::{M3, V3, max_abs3, max_nan};
use crate::{Actuators, ArmParams, Error, Manipulator, Real};

/// The D–H inverse kinematics of every arm of `m` by Newton–Raphson on its
/// full chain, started from the neutral joints (r = 0, θ = 0: the first step
/// is the linearised chain's solution); the improved model (`pivot_shift`)
/// adds each arm's load correction Δr(θ) and checks the fitted ranges, as
/// the specialised path does. Pose given as translation `t` \[m\], `rm1`
/// = R − I and Euler parameters `q`.
pub(crate) fn inverse<T: Real>(
    m: &Manipulator<T>,
    pivot_shift: bool,
    t: V3<T>,
    rm1: &M3<T>,
    q: &[T; 4],
    actuators: &mut Actuators<T>,
    mut details: Option<Details<'_, T>>,
) -> Result<(), Error> {
    for (i, arm) in m.arms.iter().enumerate() {
        let no = i as u8 + 1;
        let n = Neutral::of(arm);
        let g = goal(arm, &n, t, rm1, q);
        let (mut r, th, iterations) = solve_arm(arm, &n, pivot_shift, &g, no)?;
        if pivot_shift {
            check_range(arm, &th, no)?;
            if arm.load_correction.degree > 0 {
                r += arm.load_correction.correction_at(&th, r);
                if !r.is_finite() {
                    return Err(Error::Overflow { arm: Some(no) });
                }
            }
        }
        actuators[i] = r;
        if let Some((joints, its)) = details.as_mut() {
            joints[i] = [r, th[0], th[1], th[2], th[3], th[4]];
            its[i] = iterations;
        }
    }
    Ok(())
}

/// The first-order model of every arm of `m`: the change of its strut's
/// length ([`strut_points`]), pose as for [`inverse`].
pub(crate) fn first_order<T: Real>(
    m: &Manipulator<T>,
    t: V3<T>,
    rm1: &M3<T>,
    actuators: &mut Actuators<T>,
    mut details: Option<Details<'_, T>>,
) -> Result<(), Error> {
    for (i, arm) in m.arms.iter().enumerate() {
        let (base, attach) = strut_points(arm);
        let r = strut_setpoint(base, attach, t, rm1);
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
    Ok(())
}

/// max(|position| / L, |orientation|) of a residual, NaN-propagating.
#[inline(always)]
pub(super) fn residual_norm<T: Real>(d: &[T; 6], inv_len: T) -> T {
    max_nan(
        max_abs3([d[0], d[1], d[2]]) * inv_len,
        max_abs3([d[3], d[4], d[5]]),
    )
}

/// One arm's chain solved for the goal `g`: (r \[m\], θ \[rad\], iterations).
fn solve_arm<T: Real>(
    arm: &ArmParams<T>,
    n: &Neutral<T>,
    pivot_shift: bool,
    g: &Goal<T>,
    no: u8,
) -> Result<(T, [T; 5], u8), Error> {
    let mut r = T::ZERO;
    let mut a = Angles::<T>::zero();
    for it in 0..=INVERSE_MAX_ITERATIONS {
        let c = eval(arm, pivot_shift, n.length, r, &a);
        let d = residual(&c.chain, g);
        let res = residual_norm(&d, n.inv_length);
        if res <= T::TOLERANCE {
            return Ok((r, a.th, it));
        }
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
        let lu = factor(jacobian(&c, n.inv_length, None));
        if !(lu.det.abs() >= T::SINGULAR_DET) {
            return Err(Error::SingularJacobian {
                arm: Some(no),
                determinant: lu.det.abs().to_f64(),
                threshold: T::SINGULAR_DET.to_f64(),
            });
        }
        let il = n.inv_length;
        let x = lu.solve(&[-d[0] * il, -d[1] * il, -d[2] * il, -d[3], -d[4], -d[5]]);
        r += x[0] * n.length;
        a.step(&[x[1], x[2], x[3], x[4], x[5]]);
    }
    Err(Error::NotConverged {
        arm: Some(no),
        iterations: INVERSE_MAX_ITERATIONS,
        residual: f64::INFINITY,
    })
}
