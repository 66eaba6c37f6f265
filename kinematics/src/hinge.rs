//! Pivot shift of a flexure hinge (paper section 2.7, eq. 11) and its
//! parasitic rotation.

use crate::Real;
use crate::lanes::Num;

/// Capacity of a pivot-shift polynomial: coefficients of θ^0 … θ^15.
pub const MAX_TERMS: usize = 16;

/// Pivot shift ε(θ) of one flexure hinge: the displacement of the moving
/// body's point that coincides with the pivot at θ = 0, as polynomials in the
/// hinge angle θ \[rad\].
///
/// The joint of the improved D–H model is `Trans(ε(θ)) · Rot(θ)` (paper
/// eq. 11), `Rot` = Rx for the x-hinges (θ1, θ4) and Ry for the y-hinges
/// (θ2, θ5). ε is expressed in the chain frame *preceding* the joint, i.e. in
/// the arm's local axes x, y, z as they are just before the hinge; a fit made
/// in a hinge's own frame must be rotated into them (for a y-hinge that is the
/// hinge frame turned by Rz(+90°): ε_arm = (−ε_hinge,y, ε_hinge,x, ε_hinge,z)).
///
/// A hinge that is not symmetric (a two-leaf cross-spring pivot) also turns
/// a little about the other two axes; with a [`parasitic`](Self::parasitic)
/// rotation the joint is `Trans(ε(θ)) · Rot(θ) · R_par(φ(θ))`
/// ([`ParasiticRotation`]).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct HingeShift<T = f64> {
    /// `coefficients[k][i]` is the coefficient of θ^i in ε_k, k = 0, 1, 2 for
    /// the x, y, z component; unit m / rad^i. `[k][0]` is the constant term,
    /// normally 0 so that the neutral pose stays exact.
    pub coefficients: [[T; MAX_TERMS]; 3],
    /// Highest power evaluated, ≤ `MAX_TERMS − 1` (larger values are treated
    /// as `MAX_TERMS − 1`); coefficients above it are ignored.
    pub degree: usize,
    /// `[θ_min, θ_max]`, rad: the range the polynomials were fitted over. The
    /// improved model rejects solutions with the angle outside it.
    pub range: [T; 2],
    /// The parasitic rotation φ(θ) that comes with the hinge's rotation,
    /// [`ParasiticRotation::NONE`] for a symmetric hinge (a TFCH). Evaluated
    /// by the improved model only, over the same `range`.
    pub parasitic: ParasiticRotation<T>,
}

/// Parasitic rotation φ(θ) of a flexure hinge: the rotation of the moving
/// body about the two axes other than the hinge's, as polynomials in the hinge
/// angle θ \[rad\].
///
/// The hinge sweep holds the rotation-vector component ψ_k of the moving
/// clamp's rotation R = exp(\[ψ\]) about the hinge axis k at θ and records the
/// other two components. The joint is written `Trans(ε(θ)) · Rot_k(θ) ·
/// Rot_a(φ_a(θ)) · Rot_b(φ_b(θ))`, (a, b) the two other axes in increasing
/// order (x-hinge: y, z; y-hinge: x, z): the fitter obtains φ_a, φ_b as the
/// Cardan angles of Rot_k(θ)ᵀ · R, so the joint reproduces the swept pose up
/// to the Cardan decomposition's remainder about the hinge axis (a few nrad at
/// 15° for a cross-spring pivot with a 0.3 mrad parasitic rotation, which the
/// chain absorbs in θ). All rotations act about the shifted pivot, in the
/// frame just before the joint turned by the preceding factors.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ParasiticRotation<T = f64> {
    /// `coefficients[j][i]` is the coefficient of θ^i in φ_a (j = 0) and φ_b
    /// (j = 1), rad / rad^i; `[j][0]` is normally 0.
    pub coefficients: [[T; MAX_TERMS]; 2],
    /// Highest power evaluated, ≤ `MAX_TERMS − 1` (larger values are treated
    /// as `MAX_TERMS − 1`); coefficients above it are ignored.
    pub degree: usize,
}

impl<T: Real> ParasiticRotation<T> {
    /// No parasitic rotation: φ ≡ 0.
    pub const NONE: Self = ParasiticRotation {
        coefficients: [[T::ZERO; MAX_TERMS]; 2],
        degree: 0,
    };

    /// Whether φ ≡ 0: every coefficient up to the degree is ±0 (a NaN is
    /// not), so that the joint is the pivot shift's alone.
    #[inline(always)]
    pub fn is_none(&self) -> bool {
        let n = self.top();
        let mut off = 0u64;
        for c in &self.coefficients {
            for &v in &c[..=n] {
                off |= bits(v);
            }
        }
        off == 0
    }

    /// (φ_a, φ_b) \[rad\] at the angle `theta` \[rad\].
    pub fn rotation(&self, theta: T) -> [T; 2] {
        self.eval(theta).0
    }

    /// (dφ_a/dθ, dφ_b/dθ), rad/rad, at the angle `theta` \[rad\].
    pub fn rotation_derivative(&self, theta: T) -> [T; 2] {
        self.eval(theta).1
    }

    #[inline(always)]
    fn top(&self) -> usize {
        if self.degree < MAX_TERMS {
            self.degree
        } else {
            MAX_TERMS - 1
        }
    }

    /// (φ, dφ/dθ) by Horner's scheme, value and derivative together.
    #[inline(always)]
    pub(crate) fn eval(&self, theta: T) -> ([T; 2], [T; 2]) {
        let n = self.top();
        let c = &self.coefficients;
        let mut v = [c[0][n], c[1][n]];
        let mut d = [T::ZERO; 2];
        for i in (0..n).rev() {
            for k in 0..2 {
                d[k] = d[k] * theta + v[k];
                v[k] = v[k] * theta + c[k][i];
            }
        }
        (v, d)
    }
}

impl<T: Real> HingeShift<T> {
    /// An ideal hinge: ε ≡ 0, valid for every angle.
    pub const IDEAL: Self = HingeShift {
        coefficients: [[T::ZERO; MAX_TERMS]; 3],
        degree: 0,
        range: [T::NEG_INFINITY, T::INFINITY],
        parasitic: ParasiticRotation::NONE,
    };

    /// ε(θ), m, at the angle `theta` \[rad\].
    pub fn shift(&self, theta: T) -> [T; 3] {
        self.eval(theta).0
    }

    /// dε/dθ, m/rad, at the angle `theta` \[rad\].
    pub fn shift_derivative(&self, theta: T) -> [T; 3] {
        self.eval(theta).1
    }

    /// Whether `theta` \[rad\] lies in the fitted range (NaN does not).
    pub fn contains(&self, theta: T) -> bool {
        theta >= self.range[0] && theta <= self.range[1]
    }

    /// (ε(θ), dε/dθ) by Horner's scheme, value and derivative together.
    ///
    /// With all coefficients +0 both results are exactly +0 for any finite θ,
    /// which is what makes the improved model reduce bit for bit to the basic
    /// one.
    #[inline(always)]
    pub(crate) fn eval(&self, theta: T) -> ([T; 3], [T; 3]) {
        let n = if self.degree < MAX_TERMS {
            self.degree
        } else {
            MAX_TERMS - 1
        };
        let c = &self.coefficients;
        // The three components advance together: three independent Horner
        // chains for the processor to overlap.
        let mut v = [c[0][n], c[1][n], c[2][n]];
        let mut d = [T::ZERO; 3];
        for i in (0..n).rev() {
            for k in 0..3 {
                d[k] = d[k] * theta + v[k];
                v[k] = v[k] * theta + c[k][i];
            }
        }
        (v, d)
    }

    /// Whether component `k` of ε is identically zero within the degree
    /// (ε_x of an x-hinge, ε_y of a y-hinge): [`eval_without`](Self::eval_without)
    /// may then skip it. `==` is false for NaN, so a corrupted coefficient is
    /// still evaluated.
    #[inline(always)]
    pub(crate) fn is_zero(&self, k: usize) -> bool {
        let n = if self.degree < MAX_TERMS {
            self.degree
        } else {
            MAX_TERMS - 1
        };
        self.coefficients
            .get(k)
            .is_some_and(|c| c[..=n].iter().all(|&c| c == T::ZERO))
    }

    /// Whether the hinge is ideal: degree 0 and ε(0) = 0 (each coefficient
    /// ±0; a NaN is not), so that ε ≡ 0 and the improved model may skip it
    /// exactly as the basic model does.
    #[inline(always)]
    pub(crate) fn is_ideal(&self) -> bool {
        let c = &self.coefficients;
        self.degree == 0 && (bits(c[0][0]) | bits(c[1][0]) | bits(c[2][0])) == 0
    }

    /// Bits that are zero exactly when ε has the structure of a TFCH fit
    /// about `axis` (0: x, 1: y) that [`eval_parity`] evaluates: degree
    /// ≤ 6, ε_axis ≡ 0 (its coefficients θ^0 … θ^6 zero, even above the
    /// degree), the other lateral component odd in θ, ε_z even, and the
    /// coefficients of θ^(degree+1) … θ^6 zero (so that the polynomials can
    /// be evaluated over the whole window θ^0 … θ^6). A coefficient
    /// counts as zero if it is ±0 (a NaN does not): the result is the OR of
    /// the [`bits`] of the coefficients that must vanish, so the OR of two
    /// hinges' results tests both.
    #[inline(always)]
    pub(crate) fn off_structure(&self, axis: usize) -> u64 {
        if self.degree >= PARITY_TERMS {
            return u64::MAX;
        }
        let c = &self.coefficients;
        let (own, lateral) = if axis == 0 { (0, 1) } else { (1, 0) };
        let mut off = 0u64;
        for i in 0..PARITY_TERMS {
            // the lateral component has no even powers, ε_z no odd ones
            let wrong = if i % 2 == 0 { lateral } else { 2 };
            off |= bits(c[own][i]) | bits(c[wrong][i]);
        }
        for i in self.degree + 1..PARITY_TERMS {
            off |= bits(c[lateral][i]) | bits(c[2][i]);
        }
        off
    }

    /// [`eval`](Self::eval) for a hinge whose component `Z` (0 or 1) is
    /// identically zero ([`is_zero`](Self::is_zero)): that component is
    /// returned as +0, the other two bit for bit as `eval` computes them
    /// (leading zero coefficients add exact zeros to Horner's scheme).
    #[inline(always)]
    pub(crate) fn eval_without<const Z: usize>(&self, theta: T) -> ([T; 3], [T; 3]) {
        let n = if self.degree < MAX_TERMS {
            self.degree
        } else {
            MAX_TERMS - 1
        };
        let a = if Z == 0 { 1 } else { 0 };
        let c = &self.coefficients;
        let mut v = [c[a][n], c[2][n]];
        let mut d = [T::ZERO; 2];
        for i in (0..n).rev() {
            d[0] = d[0] * theta + v[0];
            v[0] = v[0] * theta + c[a][i];
            d[1] = d[1] * theta + v[1];
            v[1] = v[1] * theta + c[2][i];
        }
        let mut e = [T::ZERO; 3];
        let mut de = [T::ZERO; 3];
        e[a] = v[0];
        e[2] = v[1];
        de[a] = d[0];
        de[2] = d[1];
        (e, de)
    }
}

/// The bits of `v` without the sign: zero exactly for ±0, so an OR of them
/// tests many coefficients for zero at once (`== 0.0` one by one costs a
/// compare and a flag merge each).
#[inline(always)]
fn bits<T: Real>(v: T) -> u64 {
    v.to_f64().to_bits() << 1
}

/// Coefficients of θ^0 … θ^6: the window of [`HingeShift::off_structure`].
/// The fitter chooses each hinge's degree (up to the geometry's
/// `fit.max_degree`) for the required accuracy, 6 for the reference design at
/// 1 nm; a fit of degree 7 or more takes the general path, exact but slower.
pub(crate) const PARITY_TERMS: usize = 7;

/// Highest power of u = θ² in the lateral component's P(u) (θ^5) of
/// [`eval_parity`].
const LATERAL_TOP: usize = (PARITY_TERMS - 2) / 2;
/// Highest power of u = θ² in ε_z's Q(u) (θ^6) of [`eval_parity`].
const AXIAL_TOP: usize = (PARITY_TERMS - 1) / 2;

/// Where [`eval_parity`]'s coefficient of θ^i is in a packed list of the
/// lateral component's odd powers then ε_z's even powers
/// ([`crate::PairConstants::hinges`]).
#[inline(always)]
pub(crate) const fn parity_slot(axial: bool, i: usize) -> usize {
    if axial {
        LATERAL_TOP + 1 + i / 2
    } else {
        i / 2
    }
}

/// (ε, dε/dθ) at `theta` \[rad\] (m, m/rad) of a hinge about `axis` (0: x,
/// 1: y) with the structure of [`HingeShift::off_structure`]; `c(k, i)` is
/// the coefficient of θ^i in ε_k (m/rad^i), for i ≤ 6.
///
/// The lateral component is θ P(u), u = θ², with dε/dθ = P + 2u P'(u), the
/// axial one Q(u) with dε/dθ = 2θ Q'(u), over the fixed window θ^0 … θ^6
/// (the zeros above the degree add exact zeros), and ε_axis is +0:
/// straight-line code with a third of the operations of
/// [`HingeShift::eval`]'s Horner scheme in θ over all three components. As
/// accurate (one rounding more for u, no additions of zero coefficients),
/// but not the same bits.
#[inline(always)]
pub(crate) fn eval_parity<N: Num>(
    axis: usize,
    theta: N,
    c: impl Fn(usize, usize) -> N,
) -> ([N; 3], [N; 3]) {
    let zero = N::cst(0.0);
    let lateral = if axis == 0 { 1 } else { 0 };
    let u = theta * theta;
    // P(u) = Σ c_{2m+1} u^m and Q(u) = Σ c_{2m} u^m with their derivatives,
    // two independent Horner schemes for the processor to overlap; the
    // derivatives' first step (0 · u + leading coefficient) is folded.
    let mut p = c(lateral, 2 * LATERAL_TOP + 1);
    let mut dp = p;
    p = p * u + c(lateral, 2 * LATERAL_TOP - 1);
    for m in (0..LATERAL_TOP - 1).rev() {
        dp = dp * u + p;
        p = p * u + c(lateral, 2 * m + 1);
    }
    let mut q = c(2, 2 * AXIAL_TOP);
    let mut dq = q;
    q = q * u + c(2, 2 * AXIAL_TOP - 2);
    for m in (0..AXIAL_TOP - 1).rev() {
        dq = dq * u + q;
        q = q * u + c(2, 2 * m);
    }
    let mut e = [zero; 3];
    let mut de = [zero; 3];
    e[lateral] = theta * p;
    de[lateral] = p + (u + u) * dp;
    e[2] = q;
    de[2] = (theta + theta) * dq;
    (e, de)
}

// The integration tests' hinges, so that the parity scheme is checked here on
// the hinges it is checked on there.
#[cfg(test)]
#[path = "../tests/common/hinges.rs"]
mod test_hinges;

#[cfg(test)]
mod tests {
    use super::test_hinges::{tfch_x, tfch_y};
    use super::*;

    #[test]
    fn parity_evaluation_agrees_with_horner() {
        for (axis, h) in [(0, tfch_x()), (1, tfch_y())] {
            assert_eq!(h.off_structure(axis), 0);
            for k in -40..=40 {
                let theta = 0.35 * k as f64 / 40.0;
                let (e, de) = h.eval(theta);
                let (s, ds) = eval_parity(axis, theta, |c, i| h.coefficients[c][i]);
                assert_eq!(s[axis].to_bits(), 0, "ε_axis is +0");
                assert_eq!(ds[axis].to_bits(), 0);
                for c in 0..3 {
                    assert!((s[c] - e[c]).abs() <= 4.0 * f64::EPSILON * e[c].abs() + 1e-30);
                    assert!((ds[c] - de[c]).abs() <= 8.0 * f64::EPSILON * de[c].abs() + 1e-30);
                }
            }
        }
    }

    #[test]
    fn anything_off_the_structure_is_detected() {
        let h = tfch_x();
        // the other axis, and each kind of coefficient that must vanish
        assert_ne!(h.off_structure(1), 0);
        for (c, i) in [(0, 3), (1, 2), (2, 1), (1, 0), (2, 5), (1, 6), (0, 6)] {
            let mut g = h;
            g.coefficients[c][i] = 1e-12;
            assert_ne!(g.off_structure(0), 0, "coefficient [{c}][{i}]");
            g.coefficients[c][i] = f64::NAN;
            assert_ne!(g.off_structure(0), 0, "NaN at [{c}][{i}]");
        }
        // θ^7 is outside the window: ignored at degree 6 (as `eval` ignores
        // it), a degree-7 hinge takes the general path
        let mut g = h;
        g.coefficients[2][7] = 1e-3;
        g.coefficients[1][7] = 1e-3;
        assert_eq!(g.off_structure(0), 0);
        g.degree = 7;
        assert_ne!(g.off_structure(0), 0);
        // a coefficient above the degree (ignored by `eval`) must not be
        // evaluated over the window either
        let mut g = h;
        g.degree = 5;
        assert_ne!(g.off_structure(0), 0);
        g.coefficients[2][6] = 0.0;
        assert_eq!(g.off_structure(0), 0);
        // beyond the window
        let mut g = h;
        g.degree = 8;
        assert_ne!(g.off_structure(0), 0);
        // signed zeros are zeros
        let mut g = h;
        g.coefficients[0][4] = -0.0;
        g.coefficients[2][3] = -0.0;
        assert_eq!(g.off_structure(0), 0);
    }

    #[test]
    fn ideal_means_degree_zero_and_no_offset() {
        assert!(HingeShift::<f64>::IDEAL.is_ideal());
        let mut h = HingeShift::<f64>::IDEAL;
        h.coefficients[2][0] = -0.0;
        assert!(h.is_ideal());
        h.coefficients[1][0] = f64::NAN;
        assert!(!h.is_ideal());
        assert!(!tfch_x().is_ideal());
    }
}
