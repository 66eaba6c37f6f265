//! Any arm sequence: the chain, its Jacobian and the first-order strut.
//!
//! The specialised path ([`crate::chain`], the arm pairs of
//! [`crate::inverse`]) has the paper's sequence ([`ArmSequence::REFERENCE`])
//! folded into its arithmetic. Every other sequence of one actuator and five
//! rotational joints is evaluated here, one arm at a time: the chain
//! `J1(q1) · Tz(l1) · … · J6(q6) · Tz(l6)` in the arm's base frame, walked
//! joint by joint, and its full 6×6 Jacobian (the actuator's column is the
//! local z where it sits, no longer the base z), factored by LU. It is exact
//! for the reference sequence too, only slower.

mod forward;
mod inverse;

pub(crate) use forward::forward;
pub(crate) use inverse::{first_order, inverse};

use crate::chain::{Angles, Chain};
use crate::linalg::{Lu, V3, add, axpy, cross, mul_cols, sub};
use crate::{ArmParams, ArmSequence, Joint, Real};

/// The chain of [`eval`] with the actuator's direction.
pub(crate) struct SequenceChain<T> {
    /// End pose, axes and pivots of θ1 … θ5 (in sequence order).
    pub chain: Chain<T>,
    /// Unit direction of the actuator (the local z where it sits).
    pub slide: V3<T>,
}

/// Rotates the frame `rot` (columns) about its own axis `axis` (0: x, 1: y,
/// 2: z) by the angle with sine `s` and cosine `c`: rot · Rot_axis(θ).
#[inline(always)]
fn turn<T: Real>(rot: &mut [V3<T>; 3], axis: usize, s: T, c: T) {
    // Rot_axis(θ) maps column i to c·i + s·j and column j to c·j − s·i, with
    // (i, j) the axes after `axis` in cyclic order.
    let (i, j) = match axis {
        0 => (1, 2),
        1 => (2, 0),
        _ => (0, 1),
    };
    let (ci, cj) = (rot[i], rot[j]);
    rot[i] = add(scale(ci, c), scale(cj, s));
    rot[j] = sub(scale(cj, c), scale(ci, s));
}

/// Turns the frame `rot` (just after a hinge's Rot_axis(θ)) by its
/// parasitic rotation Rot_a(φ_a) · Rot_b(φ_b), (a, b) the other two axes in
/// increasing order ([`crate::ParasiticRotation`]), and returns the joint's
/// angular velocity per unit θ: the hinge axis `w` (global) plus dφ_a/dθ
/// about the frame's a axis after Rot_axis(θ) and dφ_b/dθ about its b axis
/// after Rot_a(φ_a) (the derivative of the product R_0 · Rot_axis(θ) ·
/// Rot_a(φ_a(θ)) · Rot_b(φ_b(θ)), factor by factor).
#[inline(always)]
fn turn_parasitic<T: Real>(
    rot: &mut [V3<T>; 3],
    axis: usize,
    w: V3<T>,
    phi: [T; 2],
    dphi: [T; 2],
) -> V3<T> {
    let (a, b) = if axis == 0 { (1, 2) } else { (0, 2) };
    let w = axpy(w, rot[a], dphi[0]);
    turn(rot, a, phi[0].sin(), phi[0].cos());
    let w = axpy(w, rot[b], dphi[1]);
    turn(rot, b, phi[1].sin(), phi[1].cos());
    w
}

#[inline(always)]
fn scale<T: Real>(v: V3<T>, s: T) -> V3<T> {
    [v[0] * s, v[1] * s, v[2] * s]
}

/// Evaluates `arm`'s chain, whatever its sequence, at the set-point `r`
/// \[m\] and the angles `a` (θ1 … θ5 in sequence order), local base frame;
/// `pivot_shift` selects the improved D–H hinges `Trans(ε(θ)) · Rot(θ) ·
/// R_par(φ(θ))` (ε in the frame just before the hinge, R_par the parasitic
/// rotation of [`crate::ParasiticRotation`], about the shifted pivot).
/// `length` is L = l1 + … + l6. The chain's `axis` of a hinge with a
/// parasitic rotation is its angular velocity per unit θ, no longer a unit
/// vector (the axis plus the parasitic rates, [`turn_parasitic`]), which is
/// what the [`jacobian`] needs.
///
/// An invalid sequence (not one actuator and five rotational joints) is
/// evaluated as far as it goes: missing joints keep zero axes, which makes
/// the Jacobian singular.
pub(crate) fn eval<T: Real>(
    arm: &ArmParams<T>,
    pivot_shift: bool,
    length: T,
    r: T,
    a: &Angles<T>,
) -> SequenceChain<T> {
    let z0 = [T::ZERO; 3];
    let mut rot = [
        [T::ONE, T::ZERO, T::ZERO],
        [T::ZERO, T::ONE, T::ZERO],
        [T::ZERO, T::ZERO, T::ONE],
    ];
    let mut o = z0;
    let mut axis = [z0; 5];
    let mut pivot = [z0; 5];
    let mut dshift = [z0; 5];
    let mut slide = z0;
    let (mut n, mut h) = (0usize, 0usize);
    for (k, joint) in arm.sequence.joints.iter().enumerate() {
        match *joint {
            Joint::Actuator => {
                slide = rot[2];
                o = axpy(o, rot[2], r);
            }
            Joint::HingeX | Joint::HingeY | Joint::Torsion if n < 5 => {
                let ax = match *joint {
                    Joint::HingeX => 0,
                    Joint::HingeY => 1,
                    _ => 2,
                };
                let mut parasitic = None;
                if ax < 2 {
                    if let Some(hinge) = arm.hinges.get(h)
                        && pivot_shift
                    {
                        if !hinge.is_ideal() {
                            let (e, de) = hinge.eval(a.th[n]);
                            o = add(o, mul_cols(&rot, e));
                            dshift[n] = mul_cols(&rot, de);
                        }
                        if !hinge.parasitic.is_none() {
                            parasitic = Some(hinge.parasitic.eval(a.th[n]));
                        }
                    }
                    h += 1;
                }
                axis[n] = rot[ax];
                pivot[n] = o;
                turn(&mut rot, ax, a.s[n], a.c[n]);
                if let Some((phi, dphi)) = parasitic {
                    axis[n] = turn_parasitic(&mut rot, ax, axis[n], phi, dphi);
                }
                n += 1;
            }
            _ => {}
        }
        o = axpy(o, rot[2], arm.lengths[k]);
    }
    SequenceChain {
        chain: Chain {
            end: o,
            disp: [o[0], o[1], o[2] - length],
            rot,
            axis,
            pivot,
            dshift,
        },
        slide,
    }
}

/// The chain's 6×6 Jacobian: rows x/L, y/L, z/L, ωx, ωy, ωz; columns the
/// actuator (as r/L, so that the matrix is dimensionless and its determinant
/// compares with [`Real::SINGULAR_DET`] as the specialised path's) and
/// θ1 … θ5. With `grad` = ∂Δr/∂θ (m/rad) the chain's r is the set-point
/// minus the load correction Δr(θ), which moves the end along the actuator
/// by −∂Δr/∂θ_k per unit θ_k.
pub(crate) fn jacobian<T: Real>(
    c: &SequenceChain<T>,
    inv_len: T,
    grad: Option<&[T; 5]>,
) -> [[T; 6]; 6] {
    let ch = &c.chain;
    let mut j = [[T::ZERO; 6]; 6];
    for i in 0..3 {
        j[i][0] = c.slide[i];
    }
    for k in 0..5 {
        let mut v = add(cross(ch.axis[k], sub(ch.end, ch.pivot[k])), ch.dshift[k]);
        if let Some(g) = grad {
            v = axpy(v, c.slide, -g[k]);
        }
        for i in 0..3 {
            j[i][k + 1] = v[i] * inv_len;
            j[i + 3][k + 1] = ch.axis[k][i];
        }
    }
    j
}

/// The factored [`jacobian`].
pub(crate) fn factor<T: Real>(j: [[T; 6]; 6]) -> Lu<T, 6> {
    Lu::new(j)
}

/// The first-order model's two strut points of `arm` in the global frame
/// (lower, upper; see [`ArmSequence::strut`]): (b, p) exactly when the
/// actuator is at an end of the arm, otherwise the neutral pivots of the
/// hinges on either side of it, b + R_b (0, 0, l1 + … + l_k) for joint k + 1.
#[inline(always)]
pub(crate) fn strut_points<T: Real>(arm: &ArmParams<T>) -> (V3<T>, V3<T>) {
    let j = &arm.sequence.joints;
    if matches!(j[0], Joint::Actuator) || matches!(j[5], Joint::Actuator) {
        return (arm.base, arm.attach);
    }
    let (lower, upper) = ArmSequence::strut(&arm.sequence);
    let point = |place: usize| {
        if place >= 6 {
            return arm.attach;
        }
        let mut s = T::ZERO;
        for l in arm.lengths.iter().take(place) {
            s += *l;
        }
        axpy(arm.base, arm.base_frame[2], s)
    };
    (point(lower), point(upper))
}

/// Err(OutsideFittedRange) for the first hinge angle, in sequence order,
/// outside its fitted range.
pub(crate) fn check_range<T: Real>(
    arm: &ArmParams<T>,
    th: &[T; 5],
    no: u8,
) -> Result<(), crate::Error> {
    for (n, (_, slot)) in arm.sequence.rotational().iter().enumerate() {
        let Some(h) = slot.and_then(|s| arm.hinges.get(s)) else {
            continue;
        };
        if !h.contains(th[n]) {
            return Err(crate::Error::OutsideFittedRange {
                arm: no,
                joint: n as u8 + 1,
                angle: th[n].to_f64(),
                range: [h.range[0].to_f64(), h.range[1].to_f64()],
            });
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests;
