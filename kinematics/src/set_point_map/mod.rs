//! The set-point map: the set-points of a pose inside a box of poses without
//! any iteration, fitted by the generator to the improved D–H model.
//!
//! r_i(pose) = the first-order strut's length change of arm i (exact, closed
//! form) + a polynomial correction c_i(u) in the pose's coordinates scaled to
//! the box, u = (x, y, z, a, b, c) ⊙ `inv_half_range` ∈ [−1, 1]⁶. The
//! polynomial carries everything the chain, its pivot shifts and the load
//! correction add to the rigid strut; the generator fits it by least squares
//! to the model's Newton solution and measures its worst error over the box
//! (`max_error`). Outside the box the map says so (`None`) and the caller
//! falls back on the model itself. [`SetPointMap::forward`] inverts the same
//! map by Newton's method, so forward(inverse(p)) = p to round-off.

mod forward;
mod horner;

pub use horner::{Dual, Pairs, Six, for_each_exponent, term_count};
pub(crate) use horner::{lane, slices, value, value_and_gradient};

use crate::error::check_finite;
use crate::general::strut_points;
use crate::inverse::strut_setpoint;
use crate::pose::rotation_minus_identity;
use crate::{Actuators, Error, Manipulator, Pose, Real};

/// How far beyond the box [`SetPointMap::curvature`] holds: for every
/// |u_k| ≤ `CURVATURE_BOX` (a start just outside the box, at its corners).
pub const CURVATURE_BOX: f64 = 1.01;

/// Largest weighted degree of a set-point map's polynomial.
pub const SET_POINT_MAP_MAX_DEGREE: u8 = 10;

/// The start of [`SetPointMap::forward`]'s Newton iteration: the pose of
/// set-points r as a polynomial fitted by the generator, u ≈ q(v) with
/// v = `matrix` · r, so that one Newton step and two chord steps reach
/// round-off anywhere in the box (from the first-order start, the box's
/// corners needed four chord steps); `M` coefficients per pose coordinate.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PoseStart<T, const M: usize> {
    /// The map's linearisation at the neutral pose inverted, in box units:
    /// v = `matrix` · r ≈ u near the neutral pose, 1/m.
    pub matrix: [[T; 6]; 6],
    /// Total degree of q (every variable of weight 1).
    pub degree: u8,
    /// q's coefficients in the order of [`for_each_exponent`] (weights all
    /// 1), pair-major like [`SetPointMap::coefficients`]: lane k belongs to
    /// u_k, dimensionless.
    pub coefficients: Pairs<T, M>,
    /// The worst |q(v) − u| over the generator's check poses (box units), a
    /// measure of how many steps the iteration needs, not of its accuracy.
    pub max_error: T,
}

impl<T: Real, const M: usize> PoseStart<T, M> {
    /// The variables v of the set-points `r`.
    #[inline(always)]
    pub fn variables(&self, r: &Actuators<T>) -> [T; 6] {
        core::array::from_fn(|k| {
            let mut v = T::ZERO;
            for (a, b) in self.matrix[k].iter().zip(r) {
                v += *a * *b;
            }
            v
        })
    }
}

/// A fitted map pose → set-points over a box of poses (see the module docs),
/// `N` coefficients per arm, and the start of its inverse, `M` per pose
/// coordinate.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SetPointMap<T, const N: usize, const M: usize> {
    /// 1 / the box's half-range in x, y, z \[1/m\] and a, b, c \[1/rad\]: the
    /// map holds where every |coordinate × inv_half_range| ≤ 1.
    pub inv_half_range: [T; 6],
    /// Weight of each variable in the polynomial's degree (1 or more): a
    /// variable of weight 2 enters with half the power of one of weight 1.
    pub weights: [u8; 6],
    /// Weighted degree D of the polynomial: the exponent vectors e with
    /// Σ weights_k e_k ≤ D ([`term_count`] of them, which is `N`).
    pub degree: u8,
    /// The coefficients of the six arms' corrections, m, in the order of
    /// [`for_each_exponent`], pair-major ([`Pairs`]): entry `.0[p][j].0[l]` is
    /// coefficient j of arm 2p + l + 1.
    pub coefficients: Pairs<T, N>,
    /// The worst error of the map against the model it was fitted to, over
    /// the generator's check poses in the box, m.
    pub max_error: T,
    /// A bound K on the correction's curvature, m: for u, u′ with every
    /// coordinate within ±[`CURVATURE_BOX`], |c_i(u′) − c_i(u) − ∇c_i(u) ·
    /// (u′ − u)| ≤ K ‖u′ − u‖∞² for every arm (K = max_i ½ Σ_e |c_{i,e}| |e|
    /// (|e| − 1) CURVATURE_BOX^(|e| − 2), |e| the exponents' sum, rounded up). [`forward`](Self::forward) uses it to accept a Newton
    /// step without evaluating the correction again where that bound alone
    /// meets the tolerance (f32).
    pub curvature: T,
    /// The start of [`forward`](Self::forward).
    pub start: PoseStart<T, M>,
}

impl<T: Real, const N: usize, const M: usize> SetPointMap<T, N, M> {
    /// Whether `N` is the term count of the weights and degree and every
    /// weight is positive (a map that fails this evaluates to nonsense, not
    /// to a panic).
    pub fn is_valid(&self) -> bool {
        self.weights.iter().all(|&w| w > 0)
            && self.degree <= SET_POINT_MAP_MAX_DEGREE
            && term_count(self.weights, self.degree) == N
            && self.curvature >= T::ZERO
            && self.curvature.is_finite()
            && self.start.degree <= SET_POINT_MAP_MAX_DEGREE
            && term_count([1; 6], self.start.degree) == M
    }

    /// The pose's coordinates scaled to the box.
    #[inline(always)]
    pub fn variables(&self, pose: &Pose<T>) -> [T; 6] {
        let p = pose.to_array();
        core::array::from_fn(|k| p[k] * self.inv_half_range[k])
    }

    /// Whether `pose` lies in the map's box (false for a non-finite pose); a
    /// coordinate on the box's face, which its scaling or the forward
    /// kinematics' convergence may put just above 1, is in (see `in_box`).
    #[inline(always)]
    pub fn contains(&self, pose: &Pose<T>) -> bool {
        in_box(&self.variables(pose))
    }

    /// The six corrections c_i(u) at the scaled coordinates `u`, m.
    pub fn correction(&self, u: &[T; 6]) -> Actuators<T> {
        let c = value(slices(&self.coefficients), u, &self.weights, self.degree);
        core::array::from_fn(|i| lane(&c, i))
    }

    /// The set-points \[m\] of `pose` by the map, `None` outside its box
    /// (the caller then solves the model); `m` is the manipulator whose
    /// struts the map corrects.
    ///
    /// # Errors
    /// A non-finite pose, one the rotation parameters cannot represent, or a
    /// set-point that overflows.
    #[inline(always)]
    pub fn inverse(
        &self,
        m: &Manipulator<T>,
        pose: &Pose<T>,
    ) -> Result<Option<Actuators<T>>, Error> {
        self.inverse_with(m, pose, |u| {
            value(slices(&self.coefficients), u, &self.weights, self.degree)
        })
    }

    /// [`inverse`](Self::inverse) with the correction evaluated by
    /// `correction` (u ↦ the six c_i(u)): the generated crate's straight-line
    /// code for its own map, which computes the same numbers.
    ///
    /// # Errors
    /// As [`inverse`](Self::inverse).
    #[inline(always)]
    pub fn inverse_with(
        &self,
        m: &Manipulator<T>,
        pose: &Pose<T>,
        correction: impl Fn(&[T; 6]) -> Six<T>,
    ) -> Result<Option<Actuators<T>>, Error> {
        pose.check_finite()?;
        let u = self.variables(pose);
        if !in_box(&u) {
            return Ok(None);
        }
        let lambda = pose.lambda()?;
        let rm1 = rotation_minus_identity(&lambda.q);
        let t = pose.translation();
        let c = correction(&u);
        let mut r = [T::ZERO; 6];
        for (i, arm) in m.arms.iter().enumerate() {
            let (base, attach) = strut_points(arm);
            r[i] = strut_setpoint(base, attach, t, &rm1) + lane(&c, i);
            if !r[i].is_finite() {
                return Err(Error::Overflow {
                    arm: Some(i as u8 + 1),
                });
            }
        }
        Ok(Some(r))
    }

    /// The pose \[m, rad\] of the set-points `actuators` \[m\] by the map:
    /// the pose in the box whose [`inverse`](Self::inverse) they are, `None`
    /// when there is none (the caller then solves the model).
    ///
    /// # Errors
    /// Non-finite set-points, or a singular system.
    pub fn forward(
        &self,
        m: &Manipulator<T>,
        actuators: &Actuators<T>,
    ) -> Result<Option<Pose<T>>, Error> {
        self.forward_with(
            m,
            actuators,
            |v| {
                value(
                    slices(&self.start.coefficients),
                    v,
                    &[1; 6],
                    self.start.degree,
                )
            },
            |u| value(slices(&self.coefficients), u, &self.weights, self.degree),
            |u| value_and_gradient(slices(&self.coefficients), u, &self.weights, self.degree),
        )
    }

    /// [`forward`](Self::forward) with the start's polynomial, the correction
    /// and its gradient evaluated by `start`, `correction` and `gradient` (see
    /// [`inverse_with`](Self::inverse_with)).
    ///
    /// # Errors
    /// As [`forward`](Self::forward).
    #[inline(always)]
    pub fn forward_with(
        &self,
        m: &Manipulator<T>,
        actuators: &Actuators<T>,
        start: impl Fn(&[T; 6]) -> Six<T>,
        correction: impl Fn(&[T; 6]) -> Six<T>,
        gradient: impl Fn(&[T; 6]) -> Dual<T>,
    ) -> Result<Option<Pose<T>>, Error> {
        check_finite(actuators, &crate::error::element_names!("actuators"))?;
        Ok(forward::solve(
            self, m, actuators, start, correction, gradient,
        ))
    }
}

/// Every |u_k| ≤ 1 + max(8 ε, 1e-9) (NaN is not): a pose on the box's face, given or
/// found by [`SetPointMap::forward`] (to ~1e-13 m, i.e. 1e-10 of a half-range), is
/// in; the polynomial is smooth, so a billionth of the box beyond its face changes
/// nothing.
#[inline(always)]
/// Whether the box coordinates `u` lie in the map's box, [−1, 1]⁶ widened by
/// max(8ε, 1e-9) so that a pose on the box's face, scaled in floating point, counts as
/// inside.
pub fn in_box<T: Real>(u: &[T; 6]) -> bool {
    let eps = T::from_f64(8.0) * T::EPSILON;
    let floor = T::from_f64(1e-9);
    let limit = T::ONE + if eps > floor { eps } else { floor };
    u.iter().all(|u| u.abs() <= limit)
}

#[cfg(test)]
mod tests;
