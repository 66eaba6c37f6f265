//! Two arms computed side by side.
//!
//! [`P2`] holds one number of each of two arms; its arithmetic is lane-wise,
//! so a chain evaluated over `P2` is two independent chains whose operations
//! the compiler maps onto two-wide vector instructions (SSE2 on x86-64, one
//! register per pair instead of shuffles). Every lane computes exactly what
//! the scalar code computes with the same operations in the same order.

use core::ops::{Add, AddAssign, Div, Mul, MulAssign, Neg, Sub, SubAssign};

use crate::Real;

/// What the chain arithmetic needs of a number: a [`Real`] or a [`P2`].
pub(crate) trait Num:
    Copy
    + Add<Output = Self>
    + Sub<Output = Self>
    + Mul<Output = Self>
    + Div<Output = Self>
    + Neg<Output = Self>
    + AddAssign
    + SubAssign
    + MulAssign
{
    /// The constant `v` (rounded to the type) in every lane.
    fn cst(v: f64) -> Self;
    /// (sin x, cos x) lane-wise ([`crate::chain::sin_cos`]).
    fn sin_cos(self) -> (Self, Self);
}

impl<T: Real> Num for T {
    #[inline(always)]
    fn cst(v: f64) -> Self {
        T::from_f64(v)
    }
    #[inline(always)]
    fn sin_cos(self) -> (Self, Self) {
        crate::chain::sin_cos(self)
    }
}

/// One number of each of two arms, `[a, b]`: what one two-wide vector
/// register holds.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct P2<T>(pub [T; 2]);

impl<T: Real> P2<T> {
    /// `a` in both lanes.
    #[inline(always)]
    pub fn splat(a: T) -> Self {
        P2([a, a])
    }

    /// |x| lane-wise.
    #[inline(always)]
    pub fn abs(self) -> Self {
        P2([self.0[0].abs(), self.0[1].abs()])
    }

    /// Lane-wise `if a > b { a } else { b }` (one `maxpd` on x86-64); a NaN
    /// in `self` is dropped, so callers that must see it test finiteness
    /// separately.
    #[inline(always)]
    pub fn max(self, o: Self) -> Self {
        let m = |a: T, b: T| if a > b { a } else { b };
        P2([m(self.0[0], o.0[0]), m(self.0[1], o.0[1])])
    }
}

macro_rules! lane_op {
    ($tr:ident $f:ident $op:tt, $tra:ident $fa:ident $opa:tt) => {
        impl<T: Real> $tr for P2<T> {
            type Output = Self;
            #[inline(always)]
            fn $f(self, o: Self) -> Self {
                P2([self.0[0] $op o.0[0], self.0[1] $op o.0[1]])
            }
        }
        impl<T: Real> $tra for P2<T> {
            #[inline(always)]
            fn $fa(&mut self, o: Self) {
                self.0[0] $opa o.0[0];
                self.0[1] $opa o.0[1];
            }
        }
    };
}
lane_op!(Add add +, AddAssign add_assign +=);
lane_op!(Sub sub -, SubAssign sub_assign -=);
lane_op!(Mul mul *, MulAssign mul_assign *=);

impl<T: Real> Div for P2<T> {
    type Output = Self;
    #[inline(always)]
    fn div(self, o: Self) -> Self {
        P2([self.0[0] / o.0[0], self.0[1] / o.0[1]])
    }
}

impl<T: Real> Neg for P2<T> {
    type Output = Self;
    #[inline(always)]
    fn neg(self) -> Self {
        P2([-self.0[0], -self.0[1]])
    }
}

impl<T: Real> Num for P2<T> {
    #[inline(always)]
    fn cst(v: f64) -> Self {
        P2::splat(T::from_f64(v))
    }
    /// The polynomial of the larger |x| of the two lanes for both, so that
    /// both lanes run the same instructions.
    #[inline(always)]
    fn sin_cos(self) -> (Self, Self) {
        let [a, b] = self.0;
        let m = if b.abs() > a.abs() { b.abs() } else { a.abs() };
        if m <= T::from_f64(crate::chain::SIN_COS_SMALL) {
            crate::chain::sin_cos_small(self)
        } else if m <= T::from_f64(crate::chain::SIN_COS_MID) {
            crate::chain::sin_cos_mid(self)
        } else {
            let (sa, ca) = crate::chain::sin_cos(a);
            let (sb, cb) = crate::chain::sin_cos(b);
            (P2([sa, sb]), P2([ca, cb]))
        }
    }
}
