//! Pivot shift of a flexure hinge (paper section 2.7, eq. 11).

use crate::Real;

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
}

impl<T: Real> HingeShift<T> {
    /// An ideal hinge: ε ≡ 0, valid for every angle.
    pub const IDEAL: Self = HingeShift {
        coefficients: [[T::ZERO; MAX_TERMS]; 3],
        degree: 0,
        range: [T::NEG_INFINITY, T::INFINITY],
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
