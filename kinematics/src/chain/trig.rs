//! Sine and cosine of the small angles of hinges and Newton steps, by Taylor
//! polynomials where they are exact to rounding.

use crate::Real;
use crate::lanes::Num;

/// (sin x, cos x). Hinge angles and Newton steps are small, so Taylor
/// polynomials replace libm there: for |x| ≤ 0.01 to x⁷ / x⁸ (truncation
/// < 1e-21) by Horner's scheme in x², for |x| ≤ 0.25 to x¹³ / x¹⁴
/// (truncation < 3e-20) in powers of x² (Estrin) for a short dependency
/// chain; beyond that libm.
/// Plain arithmetic, so still bit-identical on every target.
#[inline(always)]
pub(crate) fn sin_cos<T: Real>(x: T) -> (T, T) {
    let ax = x.abs();
    if ax <= T::from_f64(SIN_COS_SMALL) {
        sin_cos_small(x)
    } else if ax <= T::from_f64(SIN_COS_MID) {
        sin_cos_mid(x)
    } else {
        (x.sin(), x.cos())
    }
}

/// Largest |x| of [`sin_cos_small`].
pub(crate) const SIN_COS_SMALL: f64 = 0.01;
/// Largest |x| of [`sin_cos_mid`].
pub(crate) const SIN_COS_MID: f64 = 0.25;

/// [`sin_cos`] for |x| ≤ [`SIN_COS_SMALL`]: Horner in x² with the Taylor
/// coefficients to x⁷ / x⁸.
#[inline(always)]
pub(crate) fn sin_cos_small<S: Num>(x: S) -> (S, S) {
    let f = S::cst;
    let z = x * x;
    let s = x + (x * z) * (f(-1.0 / 6.0) + z * (f(1.0 / 120.0) + z * f(-1.0 / 5040.0)));
    let c = f(1.0)
        + z * (f(-0.5) + z * (f(1.0 / 24.0) + z * (f(-1.0 / 720.0) + z * f(1.0 / 40_320.0))));
    (s, c)
}

/// [`sin_cos`] for |x| ≤ [`SIN_COS_MID`]: to x¹³ / x¹⁴ in powers of x²
/// (Estrin).
#[inline(always)]
pub(crate) fn sin_cos_mid<S: Num>(x: S) -> (S, S) {
    let f = S::cst;
    let one = f(1.0);
    let z = x * x;
    let z2 = z * z;
    let z4 = z2 * z2;
    // sin x / x = Σ (−z)^k / (2k+1)!, cos x = Σ (−z)^k / (2k)!, k ≤ 6 / 7.
    let s = (one - z * f(1.0 / 6.0))
        + z2 * (f(1.0 / 120.0) - z * f(1.0 / 5040.0))
        + z4 * ((f(1.0 / 362_880.0) - z * f(1.0 / 39_916_800.0)) + z2 * f(1.0 / 6_227_020_800.0));
    let c = (one - z * f(0.5))
        + z2 * (f(1.0 / 24.0) - z * f(1.0 / 720.0))
        + z4 * ((f(1.0 / 40_320.0) - z * f(1.0 / 3_628_800.0))
            + z2 * (f(1.0 / 479_001_600.0) - z * f(1.0 / 87_178_291_200.0)));
    (x * s, c)
}
