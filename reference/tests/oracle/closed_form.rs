//! Closed-form limits: the pure end moment (circular roll-up), the linear
//! (small-deflection) cantilever, and the torsion constant of a rectangle.

use super::*;

/// `1 − sin(x)/x`, accurate for all x (series for |x| < 1).
pub(super) fn one_minus_sinc(x: f64) -> f64 {
    if x.abs() < 1.0 {
        // Alternating series Σ_{n≥1} (−1)^{n+1} x^{2n}/(2n+1)!.
        let x2 = x * x;
        let mut term = x2 / 6.0;
        let mut sum: f64 = 0.0;
        let mut n = 1.0;
        while term.abs() > 1e-18 * sum.abs().max(f64::MIN_POSITIVE) {
            sum += term;
            n += 1.0;
            term *= -x2 / ((2.0 * n) * (2.0 * n + 1.0));
        }
        sum
    } else {
        1.0 - x.sin() / x
    }
}

/// `sin(x)/x`, with the limit 1 at 0.
pub(super) fn sinc(x: f64) -> f64 {
    if x.abs() < 1e-4 {
        1.0 - x * x / 6.0 * (1.0 - x * x / 20.0)
    } else {
        x.sin() / x
    }
}

/// `(1 − cos x)/x`, with the limit 0 at 0 (written as 2 sin²(x/2)/x, which
/// has no cancellation).
pub(super) fn versine_over_x(x: f64) -> f64 {
    if x == 0.0 {
        0.0
    } else {
        2.0 * (0.5 * x).sin().powi(2) / x
    }
}

/// Exact roll-up of a cantilever (clamped at the origin along +x) by a dead
/// end moment `m` [N·m] about +z (bending toward +y for `m > 0`).
///
/// With φ = ML/EI and ρ = EI/M the rod is a circular arc and the tip is at
/// `(ρ sin φ, ρ (1 − cos φ))`, valid for any φ (several turns included;
/// axial strain is zero because the axial force is zero).
///
/// Returns `(u, v, phi)` with the same convention as
/// [`planar_elastica_tip_load`]: `u = L − x_tip` [m] (shortening), `v =
/// y_tip` [m], `phi = ML/EI` [rad] (unwrapped, not reduced modulo 2π). The
/// M → 0 limit is evaluated by series, so `m = 0` gives `(0, 0, 0)` and
/// tiny moments keep full relative precision. Accuracy: a few ulps.
pub fn end_moment_circle(l: f64, ei: f64, m: f64) -> (f64, f64, f64) {
    assert!(
        l > 0.0 && ei > 0.0 && m.is_finite(),
        "end moment: bad input"
    );
    let phi = m * l / ei;
    (l * one_minus_sinc(phi), l * versine_over_x(phi), phi)
}

// 4. Linear (small-deflection) limits
// ---------------------------------------------------------------------------

/// Linear cantilever under a transverse tip force `p` [N]: returns the tip
/// deflection `PL³/(3EI)` [m] and the tip rotation `PL²/(2EI)` [rad].
pub fn linear_cantilever_tip(l: f64, ei: f64, p: f64) -> (f64, f64) {
    (p * l.powi(3) / (3.0 * ei), p * l * l / (2.0 * ei))
}

/// Linear cantilever under a tip moment `m` [N·m]: returns the tip
/// deflection `ML²/(2EI)` [m] and the tip rotation `ML/EI` [rad].
pub fn linear_cantilever_tip_moment(l: f64, ei: f64, m: f64) -> (f64, f64) {
    (m * l * l / (2.0 * ei), m * l / ei)
}

/// Linear axial elongation `FL/EA` [m] under an axial force `f` [N].
pub fn linear_axial_extension(l: f64, ea: f64, f: f64) -> f64 {
    f * l / ea
}

/// Linear twist `ML/GJ` [rad] under a torque `m` [N·m].
pub fn linear_torsion_twist(l: f64, gj: f64, m: f64) -> f64 {
    m * l / gj
}

/// Leading-order tip shortening `L − x_tip` [m] of a cantilever under a
/// transverse tip force `p`: `L λ²/15 − (P/EA) λ L/3` with λ = PL²/EI
/// (bending shortening ½∫θ² ds of the linear deflection shape minus the
/// axial stretch ∫(N/EA) ds with N ≈ Pθ). Relative error O(λ²).
pub fn second_order_tip_shortening(l: f64, ei: f64, ea: f64, p: f64) -> f64 {
    let lam = p * l * l / ei;
    l * (lam * lam / 15.0 - (p / ea) * lam / 3.0)
}

/// Torsion constant J [m⁴] of a solid rectangle `width` × `thickness` [m]
/// (either order) from the exact Saint-Venant series (Timoshenko & Goodier,
/// *Theory of Elasticity*, §109), with b ≥ t the longer and shorter sides:
///
/// J = (1/3) b t³ [1 − (192/π⁵)(t/b) Σ_{n = 1, 3, 5, …} tanh(nπb/(2t))/n⁵].
///
/// The series is summed directly over the first 10 001 odd terms, smallest
/// first, and the remaining tail (where tanh = 1 to double precision since
/// πb/(2t) ≥ π/2) is added as ∫ of n⁻⁵/2, so the sum is exact to about
/// 1e-18; J is accurate to a few ulps.
pub fn rectangle_torsion_constant(width: f64, thickness: f64) -> f64 {
    assert!(
        width > 0.0 && thickness > 0.0,
        "torsion constant: dimensions must be positive"
    );
    let (b, t) = if width >= thickness {
        (width, thickness)
    } else {
        (thickness, width)
    };
    let ratio = t / b;
    let arg = FRAC_PI_2 / ratio; // πb/(2t)
    const N_MAX: u32 = 20_001;
    let mut sum = 0.0;
    let mut n = N_MAX;
    while n >= 1 {
        let nf = f64::from(n);
        sum += (nf * arg).tanh() / nf.powi(5);
        if n < 2 {
            break;
        }
        n -= 2;
    }
    // Σ_{odd n > N_MAX} n⁻⁵ ≈ ∫_{N_MAX+1}^∞ x⁻⁵ dx / 2.
    sum += 1.0 / (8.0 * f64::from(N_MAX + 1).powi(4));
    b * t.powi(3) / 3.0 * (1.0 - 192.0 / PI.powi(5) * ratio * sum)
}
