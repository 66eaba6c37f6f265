//! Planar elastica under a transverse dead tip force, by ODE shooting.

use super::*;

/// Full result of [`planar_elastica_tip_load_solution`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PlanarElasticaSolution {
    /// Tip shortening `L − x_tip` [m] (positive when the tip moves back
    /// toward the root; can be slightly negative for an extensible rod at
    /// small load, where stretching outweighs the bending shortening).
    pub u: f64,
    /// Transverse tip displacement `y_tip` [m], positive in the load
    /// direction.
    pub v: f64,
    /// Tip rotation θ(L) [rad], positive toward the load.
    pub phi: f64,
    /// Root curvature θ'(0) [1/m] (signed like `phi`); EI·θ'(0) is the
    /// root bending moment.
    pub root_curvature: f64,
    /// |H(L) − H(0)| / H(L) for the exact first integral
    /// H = θ'²/2 + (PL²/EI)(sin θ + (P/2EA) sin² θ) (in units of 1/L²):
    /// a measure of the integration error.
    pub first_integral_defect: f64,
    /// |EI θ'(0) − P x_tip| / (EI θ'(0)): the global moment balance about
    /// the root, another measure of the integration error.
    pub moment_balance_defect: f64,
}

pub(super) fn check_planar_input(l: f64, ei: f64, ea: f64, p: f64) {
    assert!(l > 0.0 && l.is_finite(), "planar elastica: bad length {l}");
    assert!(ei > 0.0 && ei.is_finite(), "planar elastica: bad EI {ei}");
    assert!(ea > 0.0, "planar elastica: bad EA {ea}");
    assert!(p.is_finite(), "planar elastica: bad load {p}");
}

/// Planar elastica of a cantilever clamped at the origin along +x and
/// loaded at the tip by a dead force of magnitude `p` [N] in the +y
/// direction (perpendicular to the undeformed axis; `p < 0` loads in −y).
///
/// Arguments: length `l` [m], bending stiffness `ei` [N·m²], axial
/// stiffness `ea` [N] (`f64::INFINITY` for the inextensible elastica).
///
/// Returns `(u, v, phi)`: the tip shortening `u = L − x_tip` [m] (positive
/// = the tip moves back toward the root, whatever the sign of `p`), the
/// transverse tip displacement `v = y_tip` [m] (same sign as `p`), and the
/// tip rotation `phi = θ(L)` [rad] (same sign as `p`, |phi| < π/2).
///
/// Method: with θ(s) the tangent angle and N = P sin θ the axial force,
/// EI θ'' = −P (1 + N/EA) cos θ, x' = (1 + N/EA) cos θ,
/// y' = (1 + N/EA) sin θ, θ(0) = 0, θ'(L) = 0. The BVP is solved by
/// shooting from the free end on the tip angle (Brent's method), with
/// DOP853 at tolerance [`ODE_TOL`] integrating toward the root; the
/// tangent is carried as the unit vector (cos θ, sin θ), and the tip angle
/// is parametrised by φ itself below π/4 and by π/2 − φ above, so both
/// tiny loads (θ → 0) and huge loads (θ → π/2, where the solution hugs
/// the separatrix of the pendulum equation) keep full relative precision.
/// (Shooting on θ'(0) from the root, see
/// [`planar_elastica_tip_load_root_shooting`], loses about
/// sqrt(PL²/EI)/ln 10 digits.) Accuracy about 1e-13 relative for
/// 1e-8 ≤ PL²/EI ≤ 1e3 (see the self-tests).
///
/// # Panics
/// On non-positive `l`, `ei`, `ea` or non-finite `p`.
pub fn planar_elastica_tip_load(l: f64, ei: f64, ea: f64, p: f64) -> (f64, f64, f64) {
    let s = planar_elastica_tip_load_solution(l, ei, ea, p);
    (s.u, s.v, s.phi)
}

/// How the unknown tip angle is parametrised.
#[derive(Clone, Copy, Debug)]
pub(super) enum TipAngle {
    /// φ itself (used for φ ≤ π/4).
    Phi(f64),
    /// δ = π/2 − φ (used for φ ≥ π/4), so that cos φ = sin δ stays exact.
    Delta(f64),
}

impl TipAngle {
    /// (cos φ, sin φ) without cancellation.
    fn tangent(self) -> (f64, f64) {
        match self {
            TipAngle::Phi(phi) => {
                let (s, c) = phi.sin_cos();
                (c, s)
            }
            TipAngle::Delta(delta) => delta.sin_cos(),
        }
    }

    fn phi(self) -> f64 {
        match self {
            TipAngle::Phi(phi) => phi,
            TipAngle::Delta(delta) => FRAC_PI_2 - delta,
        }
    }
}

/// Integrates the non-dimensional planar elastica from the tip (σ = 0) to
/// the root (σ = 1), σ = 1 − s/L, for load parameter `lam` = PL²/EI,
/// `eps` = P/EA and the given tip angle. State:
/// `[cos θ, sin θ, θ', x_tip − x, y_tip − y, σ − (x_tip − x)]` (the last
/// one is the shortening, integrated directly so it never cancels).
/// Returns the root state and the smallest sin θ seen at any step end.
pub(super) fn planar_shoot_from_tip(lam: f64, eps: f64, tip: TipAngle) -> ([f64; 6], f64) {
    let (c0, s0) = tip.tangent();
    let rhs = |_sigma: f64, z: &[f64; 6]| -> [f64; 6] {
        let n = z[0].hypot(z[1]);
        let (c, s) = (z[0] / n, z[1] / n);
        let stretch = 1.0 + eps * s;
        // 1 − cos θ without cancellation for small θ.
        let one_minus_c = if c > 0.0 { s * s / (1.0 + c) } else { 1.0 - c };
        [
            z[2] * z[1],
            -z[2] * z[0],
            lam * stretch * c,
            stretch * c,
            stretch * s,
            one_minus_c - eps * s * c,
        ]
    };
    // Absolute tolerances scaled to each component's natural size near the
    // tip, so the controller keeps relative accuracy where cos θ (large
    // loads) or sin θ (small loads) is tiny; the floor only avoids 0/0.
    let scales = [c0, s0, lam * c0, 1.0, s0, s0 * s0];
    let atol = scales.map(|a| ODE_TOL * a.max(1e-300));
    let mut min_sin = f64::INFINITY;
    let (z, _) = integrate_dop853(
        rhs,
        0.0,
        1.0,
        [c0, s0, 0.0, 0.0, 0.0, 0.0],
        ODE_TOL,
        atol,
        |_, z| min_sin = min_sin.min(z[1] / z[0].hypot(z[1])),
    )
    .unwrap_or_else(|e| panic!("planar elastica: integration failed: {e:?}"));
    (z, min_sin)
}

/// As [`planar_elastica_tip_load`], with the root curvature and two
/// accuracy diagnostics.
pub fn planar_elastica_tip_load_solution(
    l: f64,
    ei: f64,
    ea: f64,
    p: f64,
) -> PlanarElasticaSolution {
    check_planar_input(l, ei, ea, p);
    if p == 0.0 {
        return PlanarElasticaSolution {
            u: 0.0,
            v: 0.0,
            phi: 0.0,
            root_curvature: 0.0,
            first_integral_defect: 0.0,
            moment_balance_defect: 0.0,
        };
    }
    // The problem is odd in p (mirror about the x axis); solve for |p|.
    let sign = p.signum();
    let p = p.abs();
    let lam = p * l * l / ei; // load parameter PL²/EI
    let eps = p / ea; // axial strain per unit sin θ (0 if inextensible)

    // Shooting residual: sin θ at the root. Walking from the tip toward the
    // root, θ decreases monotonically through the first half swing of the
    // pendulum. Using the smallest sin θ seen at any step end (not just
    // the value at the root) classifies every tip angle whose trajectory
    // already crossed θ = 0 before the root as "too small", even if it
    // swung past −π; so the residual's sign is monotone in φ and the only
    // root in (0, π/2) is the fundamental solution. Near that root the
    // value is the smooth sin θ(0).
    let g = |tip: TipAngle| planar_shoot_from_tip(lam, eps, tip).1;
    // φ = 0 gives a negative residual and φ = π/2 (θ ≡ π/2, an exact
    // equilibrium) a positive one; split the bracket at π/4 to pick the
    // well-conditioned parametrisation.
    let tip = if g(TipAngle::Phi(FRAC_PI_4)) >= 0.0 {
        let phi = brent(|x| g(TipAngle::Phi(x)), 0.0, FRAC_PI_4, 0.0)
            .expect("planar elastica: no root for φ ≤ π/4");
        TipAngle::Phi(phi)
    } else {
        let delta = brent(|x| g(TipAngle::Delta(x)), 0.0, FRAC_PI_4, 0.0)
            .expect("planar elastica: no root for φ ≥ π/4");
        TipAngle::Delta(delta)
    };
    let (z, _) = planar_shoot_from_tip(lam, eps, tip);
    let (_, s_tip) = tip.tangent();
    let s_root = z[1] / z[0].hypot(z[1]);
    let (kappa_root, x_tip, y_tip, shortening) = (z[2], z[3], z[4], z[5]);
    let h_tip = lam * (s_tip + 0.5 * eps * s_tip * s_tip);
    let h_root = 0.5 * kappa_root * kappa_root + lam * (s_root + 0.5 * eps * s_root * s_root);
    PlanarElasticaSolution {
        u: l * shortening,
        v: sign * l * y_tip,
        phi: sign * tip.phi(),
        root_curvature: sign * kappa_root / l,
        first_integral_defect: (h_tip - h_root).abs() / h_tip,
        moment_balance_defect: (kappa_root - lam * x_tip).abs() / kappa_root,
    }
}

/// The same problem and return convention as [`planar_elastica_tip_load`],
/// solved the classical way: θ(s) integrated from the root and shooting on
/// θ'(0) (Brent's method) until θ'(L) = 0. Kept as an independent
/// cross-check of the extensible case (the closed form covers only
/// EA = ∞). Near the separatrix this formulation amplifies round-off in
/// θ'(0) by about exp(sqrt(PL²/EI)), so use it only for PL²/EI ≲ 50
/// (accuracy then about 1e-13 relative).
pub fn planar_elastica_tip_load_root_shooting(l: f64, ei: f64, ea: f64, p: f64) -> (f64, f64, f64) {
    check_planar_input(l, ei, ea, p);
    if p == 0.0 {
        return (0.0, 0.0, 0.0);
    }
    let sign = p.signum();
    let p = p.abs();
    let lam = p * l * l / ei;
    let eps = p / ea;
    // State [θ, θ', s − x, y] in s̃ = s/L.
    let rhs = |_s: f64, y: &[f64; 4]| -> [f64; 4] {
        let (sin_t, cos_t) = y[0].sin_cos();
        let stretch = 1.0 + eps * sin_t;
        [
            y[1],
            -lam * stretch * cos_t,
            2.0 * (0.5 * y[0]).sin().powi(2) - eps * sin_t * cos_t,
            stretch * sin_t,
        ]
    };
    let atol = [1.0, lam, lam * lam, lam].map(|a| ODE_TOL * a.min(1.0));
    // Residual: the smallest θ' at any step end (θ' decreases monotonically
    // while θ < π/2), which makes higher-mode shots count as "κ0 too small".
    let shoot = |k0: f64| -> ([f64; 4], f64) {
        let mut min_k = f64::INFINITY;
        let (y, _) = integrate_dop853(rhs, 0.0, 1.0, [0.0, k0, 0.0, 0.0], ODE_TOL, atol, |_, y| {
            min_k = min_k.min(y[1])
        })
        .unwrap_or_else(|e| panic!("planar elastica: integration failed: {e:?}"));
        (y, min_k)
    };
    // κ0 = 0 gives θ' < 0 at once; beyond the separatrix value
    // sqrt(2λ(1 + ε/2)) the first integral keeps θ' > 0 for ever.
    let k_hi = 1.01 * (2.0 * lam * (1.0 + 0.5 * eps)).sqrt();
    let k0 = brent(|k| shoot(k).1, 0.0, k_hi, 0.0)
        .expect("planar elastica (root shooting): no root bracketed");
    let (y, _) = shoot(k0);
    (l * y[2], sign * l * y[3], sign * y[0])
}
