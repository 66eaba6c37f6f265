//! The inextensible planar elastica in closed form: the second, independent oracle.

use super::*;

/// Closed-form inextensible planar elastica under a transverse dead tip
/// force (Bisshopp & Drucker 1945): same problem and return convention as
/// [`planar_elastica_tip_load`] with `ea = ∞`.
///
/// With α the tip angle, k = sqrt((1 + sin α)/2) and ψ₁ = asin(1/(k√2)),
/// `PL²/EI = [K(k) − F(ψ₁, k)]²`, `x_tip = sqrt(2 sin α · EI/P)` and
/// `y_tip·sqrt(P/EI) = [K − F(ψ₁)] − 2[E(k) − E(ψ₁, k)]`.
/// The differences K − F(ψ₁) and E − E(ψ₁) are evaluated without
/// cancellation through the addition theorem: they equal F(χ, k) and
/// E(χ, k) − sqrt(sin α / 2) with sin χ = sqrt(sin α)/k, cos χ = k'/k.
/// The unknown is parametrised by δ = π/2 − α, for which k = cos(δ/2) and
/// k' = sin(δ/2) exactly, so large loads (α → π/2) lose no precision.
///
/// Accuracy: `v` and `phi` about 1e-14 relative for PL²/EI ≥ 1e-2. The
/// shortening u = L − x_tip is formed by difference, so its relative error
/// is about 1e-16/(u/L) (1e-11 at PL²/EI = 0.02); use the ODE oracle for
/// tiny loads.
pub fn planar_elastica_elliptic(l: f64, ei: f64, p: f64) -> (f64, f64, f64) {
    assert!(
        l > 0.0 && ei > 0.0 && p.is_finite(),
        "elliptic elastica: bad input"
    );
    if p == 0.0 {
        return (0.0, 0.0, 0.0);
    }
    let sign = p.signum();
    let lam = p.abs() * l * l / ei;
    let sqrt_lam = lam.sqrt();
    // (F(χ, k), E(χ, k), sin α) for a given δ, with sin χ, cos χ, k² and
    // k'² formed directly from δ: cos χ = tan(δ/2) and k' = sin(δ/2) are
    // tiny for large loads and must not be recovered from χ or k.
    let integrals = |delta: f64| {
        let (kp, k) = (0.5 * delta).sin_cos();
        let sin_alpha = delta.cos();
        let (f, e) = legendre_fe(sin_alpha.sqrt() / k, kp / k, k * k, kp * kp);
        (f, e, sin_alpha)
    };
    // G(δ) = F(χ(δ), k(δ)) − sqrt(λ): +∞ as δ → 0 (K diverges like
    // ln(8/δ)), −sqrt(λ) at δ = π/2; decreasing in between.
    let g = |delta: f64| integrals(delta).0 - sqrt_lam;
    let mut d_lo = 0.5;
    while g(d_lo) <= 0.0 {
        d_lo *= 0.5;
        assert!(d_lo > 1e-300, "elliptic elastica: load too large");
    }
    let delta = brent(g, d_lo, FRAC_PI_2, 0.0).expect("elliptic elastica: no root");
    let (ff, ee, sin_alpha) = integrals(delta);
    let x_tip = (2.0 * sin_alpha).sqrt() / ff;
    let y_tip = 1.0 - 2.0 * (ee - (0.5 * sin_alpha).sqrt()) / ff;
    (
        l * (1.0 - x_tip),
        sign * l * y_tip,
        sign * (FRAC_PI_2 - delta),
    )
}
