//! The floating-point type the kinematics is computed in.
//!
//! Everything is generic over [`Real`], implemented for `f64` (the reference
//! precision, required) and `f32` (for single-precision FPUs such as the
//! Cortex-M4F). All transcendental functions and the square root go through
//! `libm`, never `std`, so that a firmware build computes bit for bit what the
//! host computes.

use core::fmt::Debug;
use core::ops::{Add, AddAssign, Div, Mul, MulAssign, Neg, Sub, SubAssign};

mod sealed {
    pub trait Sealed {}
    impl Sealed for f32 {}
    impl Sealed for f64 {}
}

/// A floating-point scalar: `f64` or `f32`.
///
/// The trait is sealed; the tolerances below are part of the numerical
/// contract of this crate and are tuned per type.
pub trait Real:
    Copy
    + PartialOrd
    + Debug
    + Add<Output = Self>
    + Sub<Output = Self>
    + Mul<Output = Self>
    + Div<Output = Self>
    + Neg<Output = Self>
    + AddAssign
    + SubAssign
    + MulAssign
    + sealed::Sealed
    + 'static
{
    /// 0.
    const ZERO: Self;
    /// 1.
    const ONE: Self;
    /// +∞.
    const INFINITY: Self;
    /// −∞.
    const NEG_INFINITY: Self;
    /// Machine epsilon (the gap between 1 and the next number), dimensionless.
    const EPSILON: Self;
    /// Convergence tolerance of the Newton iterations, dimensionless: a
    /// position residual counts as converged below `TOLERANCE` times the arm
    /// length (f64: 1e-13 · 74 mm = 7.4e-15 m for the reference arm), an
    /// orientation residual below `TOLERANCE` rad.
    const TOLERANCE: Self;
    /// Smallest accepted |determinant| of a non-dimensionalised Jacobian
    /// (f64: 1e-16 as in the paper; f32: 1e-7). The paper's test depends on
    /// the units; here an arm's chain Jacobian has its position rows divided
    /// by the arm length (its columns are then O(1): the reference arm has
    /// |det| ≈ 0.32 at the neutral pose), and the forward pose Jacobian has its
    /// rotation columns divided by the mean arm length.
    const SINGULAR_DET: Self;

    /// Converts an `f64` (rounding to nearest for `f32`).
    fn from_f64(value: f64) -> Self;
    /// Converts to `f64` (exact).
    fn to_f64(self) -> f64;
    /// Square root (`libm`, correctly rounded).
    fn sqrt(self) -> Self;
    /// Sine of an angle in rad (`libm`).
    fn sin(self) -> Self;
    /// Cosine of an angle in rad (`libm`).
    fn cos(self) -> Self;
    /// Arc sine in rad, in [−π/2, π/2] (`libm`).
    fn asin(self) -> Self;
    /// Four-quadrant arc tangent of `self / x` in rad (`libm`).
    fn atan2(self, x: Self) -> Self;
    /// Absolute value.
    fn abs(self) -> Self;
    /// True unless NaN or ±∞.
    fn is_finite(self) -> bool;
}

/// `Real` for one primitive type: its constants, and each function the `libm`
/// routine of that precision, so that the two types cannot drift apart.
macro_rules! impl_real {
    ($t:ident, tolerance $tol:literal, singular_det $det:literal,
     $($method:ident: $libm:ident),+; atan2: $atan2:ident) => {
        impl Real for $t {
            const ZERO: Self = 0.0;
            const ONE: Self = 1.0;
            const INFINITY: Self = $t::INFINITY;
            const NEG_INFINITY: Self = $t::NEG_INFINITY;
            const EPSILON: Self = $t::EPSILON;
            const TOLERANCE: Self = $tol;
            const SINGULAR_DET: Self = $det;

            #[inline(always)]
            fn from_f64(value: f64) -> Self {
                value as $t
            }
            #[inline(always)]
            fn to_f64(self) -> f64 {
                self as f64
            }
            $(
                #[inline(always)]
                fn $method(self) -> Self {
                    libm::$libm(self)
                }
            )+
            #[inline(always)]
            fn atan2(self, x: Self) -> Self {
                libm::$atan2(self, x)
            }
            #[inline(always)]
            fn is_finite(self) -> bool {
                $t::is_finite(self)
            }
        }
    };
}

impl_real!(f64, tolerance 1e-13, singular_det 1e-16,
    sqrt: sqrt, sin: sin, cos: cos, asin: asin, abs: fabs; atan2: atan2);
impl_real!(f32, tolerance 4e-7, singular_det 1e-7,
    sqrt: sqrtf, sin: sinf, cos: cosf, asin: asinf, abs: fabsf; atan2: atan2f);
