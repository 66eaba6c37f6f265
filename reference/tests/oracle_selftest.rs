//! Self-tests of the independent beam oracle in `tests/oracle/mod.rs`.
//!
//! Every test compares the oracle against numbers from outside it:
//! published tables, closed-form solutions, linear beam theory, exact
//! mechanical identities (equilibrium, Maxwell–Betti reciprocity,
//! symmetry), or a second, independent method inside the oracle (elliptic
//! integrals vs. ODE shooting; shooting vs. a direct IVP vs. a closed-form
//! helix).

mod oracle;

use oracle::*;
use std::f64::consts::{FRAC_PI_2, PI};

/// Asserts `|got − want| ≤ tol_rel·|want| + tol_abs`.
#[track_caller]
fn assert_close(what: &str, got: f64, want: f64, tol_rel: f64, tol_abs: f64) {
    let err = (got - want).abs();
    assert!(
        err <= tol_rel * want.abs() + tol_abs,
        "{what}: got {got:.17e}, want {want:.17e}, error {err:.3e} (tol_rel {tol_rel:e}, tol_abs {tol_abs:e})"
    );
}

#[track_caller]
fn assert_vec_close(what: &str, got: [f64; 3], want: [f64; 3], tol: f64) {
    for i in 0..3 {
        assert!(
            (got[i] - want[i]).abs() <= tol,
            "{what}[{i}]: got {got:?}, want {want:?} (tol {tol:e})"
        );
    }
}

#[track_caller]
fn assert_mat_close(what: &str, got: &[[f64; 3]; 3], want: &[[f64; 3]; 3], tol: f64) {
    let d = mat3_max_abs_diff(got, want);
    assert!(
        d <= tol,
        "{what}: max diff {d:.3e} > {tol:e}\n got {got:?}\nwant {want:?}"
    );
}

fn transpose(a: &[[f64; 3]; 3]) -> [[f64; 3]; 3] {
    let mut t = [[0.0; 3]; 3];
    for i in 0..3 {
        for j in 0..3 {
            t[i][j] = a[j][i];
        }
    }
    t
}

fn mat_vec(a: &[[f64; 3]; 3], v: [f64; 3]) -> [f64; 3] {
    [
        a[0][0] * v[0] + a[0][1] * v[1] + a[0][2] * v[2],
        a[1][0] * v[0] + a[1][1] * v[1] + a[1][2] * v[2],
        a[2][0] * v[0] + a[2][1] * v[1] + a[2][2] * v[2],
    ]
}

fn cross(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}

const EX: [f64; 3] = [1.0, 0.0, 0.0];
const EY: [f64; 3] = [0.0, 1.0, 0.0];
const EZ: [f64; 3] = [0.0, 0.0, 1.0];

// ---------------------------------------------------------------------------
// Integrator
// ---------------------------------------------------------------------------

#[test]
fn dop853_harmonic_oscillator_forward_and_back() {
    // y'' = −y, y(0) = 1, y'(0) = 0 over about three periods.
    let rhs = |_s: f64, y: &[f64; 2]| [y[1], -y[0]];
    let (y, stats) = integrate_dop853(rhs, 0.0, 20.0, [1.0, 0.0], 1e-14, [1e-14; 2], |_, _| {})
        .expect("integration");
    assert_close("cos 20", y[0], 20f64.cos(), 0.0, 2e-13);
    assert_close("−sin 20", y[1], -20f64.sin(), 0.0, 2e-13);
    // An 8th-order method needs few steps even at this tolerance.
    assert!(stats.accepted < 400, "too many steps: {stats:?}");
    // Integrating back must return to the start.
    let (y0, _) = integrate_dop853(rhs, 20.0, 0.0, y, 1e-14, [1e-14; 2], |_, _| {}).expect("back");
    assert_close("back y", y0[0], 1.0, 0.0, 4e-13);
    assert_close("back y'", y0[1], 0.0, 0.0, 4e-13);
}

#[test]
fn dop853_error_follows_tolerance() {
    // y' = y cos s has the solution exp(sin s).
    let rhs = |s: f64, y: &[f64; 1]| [y[0] * s.cos()];
    let exact = 10f64.sin().exp();
    let mut previous = f64::INFINITY;
    for tol in [1e-6, 1e-9, 1e-12, 1e-14] {
        let (y, _) =
            integrate_dop853(rhs, 0.0, 10.0, [1.0], tol, [tol], |_, _| {}).expect("integration");
        let err = (y[0] - exact).abs() / exact;
        assert!(err < 50.0 * tol, "tol {tol:e}: error {err:e}");
        assert!(err < previous || err < 1e-15, "error did not decrease");
        previous = err;
    }
}

// ---------------------------------------------------------------------------
// Elliptic integrals (needed by the closed-form elastica)
// ---------------------------------------------------------------------------

#[test]
fn carlson_integrals_match_published_and_closed_form_values() {
    // Test values from Carlson, "Numerical computation of real or complex
    // elliptic integrals", Numer. Algorithms 10 (1995), 13-digit.
    assert_close(
        "RF(1,2,0)",
        carlson_rf(1.0, 2.0, 0.0),
        1.3110287771461,
        1e-13,
        0.0,
    );
    assert_close(
        "RF(2,3,4)",
        carlson_rf(2.0, 3.0, 4.0),
        0.58408284167715,
        1e-13,
        0.0,
    );
    assert_close(
        "RD(0,2,1)",
        carlson_rd(0.0, 2.0, 1.0),
        1.7972103521034,
        1e-13,
        0.0,
    );
    assert_close(
        "RD(2,3,4)",
        carlson_rd(2.0, 3.0, 4.0),
        0.16510527294261,
        1e-13,
        0.0,
    );
    // Homogeneity: R_F(x,x,x) = x^(−1/2), R_D(x,x,x) = x^(−3/2).
    for x in [0.01, 1.0, 7.5] {
        assert_close(
            "RF(x,x,x)",
            carlson_rf(x, x, x),
            1.0 / f64::sqrt(x),
            1e-15,
            0.0,
        );
        assert_close("RD(x,x,x)", carlson_rd(x, x, x), x.powf(-1.5), 1e-15, 0.0);
    }
    // Degenerate moduli: k = 0 and k = 1 have elementary forms.
    for phi in [0.1, 0.7, 1.3, 1.5] {
        assert_close("F(φ,0)", elliptic_f(phi, 0.0), phi, 1e-15, 0.0);
        assert_close("E(φ,0)", elliptic_e(phi, 0.0), phi, 1e-15, 0.0);
        assert_close(
            "F(φ,1)",
            elliptic_f(phi, 1.0),
            f64::sin(phi).atanh(),
            1e-14,
            0.0,
        );
        assert_close("E(φ,1)", elliptic_e(phi, 1.0), f64::sin(phi), 1e-15, 0.0);
    }
}

#[test]
fn complete_integrals_agm_agree_with_carlson_and_legendre() {
    // K(1/√2) = Γ(1/4)² / (4√π), and Legendre's relation for k = k' gives
    // E(1/√2) = (π/2 + K²) / (2K).
    let gamma_quarter = 3.625_609_908_221_908;
    let k_lemn = gamma_quarter * gamma_quarter / (4.0 * PI.sqrt());
    let e_lemn = (FRAC_PI_2 + k_lemn * k_lemn) / (2.0 * k_lemn);
    let k = f64::sqrt(0.5);
    assert_close("K(1/√2)", complete_elliptic_k(k), k_lemn, 1e-15, 0.0);
    assert_close("E(1/√2)", complete_elliptic_e(k), e_lemn, 1e-15, 0.0);
    for k in [0.0, 0.1, 0.3, 0.5, 0.8, 0.95, 0.999, 0.999_999] {
        let kk = complete_elliptic_k(k);
        let ee = complete_elliptic_e(k);
        // AGM (complete) and Carlson (incomplete at π/2) are independent.
        assert_close("K vs F(π/2)", elliptic_f(FRAC_PI_2, k), kk, 1e-14, 0.0);
        assert_close("E vs E(π/2)", elliptic_e(FRAC_PI_2, k), ee, 1e-14, 0.0);
        if k > 0.0 && k < 0.9999 {
            let kp = ((1.0 - k) * (1.0 + k)).sqrt();
            let (kk2, ee2) = (complete_elliptic_k(kp), complete_elliptic_e(kp));
            let legendre = ee * kk2 + ee2 * kk - kk * kk2;
            assert_close("Legendre relation", legendre, FRAC_PI_2, 1e-14, 0.0);
        }
    }
}

// ---------------------------------------------------------------------------
// Planar elastica
// ---------------------------------------------------------------------------

/// Inextensible cantilever under a transverse tip load, as tabulated by
/// Mattiasson (1981, Int. J. Numer. Meth. Eng. 17) from the elliptic
/// integral solution of Bisshopp & Drucker (1945): PL²/EI,
/// (L − x_tip)/L, v/L, and the tip angle in rad where quoted.
const MATTIASSON_TIP_LOAD: [(f64, f64, f64, Option<f64>); 6] = [
    (1.0, 0.05643, 0.30172, Some(0.46135)),
    (2.0, 0.16064, 0.49346, Some(0.78175)),
    (3.0, 0.25442, 0.60325, Some(0.98602)),
    (4.0, 0.32894, 0.66996, None),
    (5.0, 0.38763, 0.71379, None),
    (10.0, 0.55500, 0.81061, None),
];

#[test]
fn elliptic_elastica_matches_published_table() {
    for (lam, u_pub, v_pub, phi_pub) in MATTIASSON_TIP_LOAD {
        let (u, v, phi) = planar_elastica_elliptic(1.0, 1.0, lam);
        // Published to 5 decimals: allow half a unit in the last place.
        assert_close("u/L", u, u_pub, 0.0, 5e-6);
        assert_close("v/L", v, v_pub, 0.0, 5e-6);
        if let Some(phi_pub) = phi_pub {
            assert_close("phi", phi, phi_pub, 0.0, 5e-6);
        }
        // Exact identity of the inextensible elastica: moment balance
        // EI θ'(0) = P x_tip and the first integral θ'(0)² = 2(P/EI) sin φ
        // give sin φ = (PL²/EI)(x_tip/L)² / 2.
        let x = 1.0 - u;
        assert_close("sin φ identity", phi.sin(), 0.5 * lam * x * x, 1e-13, 0.0);
    }
}

#[test]
fn ode_elastica_matches_published_table() {
    for (lam, u_pub, v_pub, phi_pub) in MATTIASSON_TIP_LOAD {
        // Dimensional input: L = 0.3 m, EI = 2 N·m².
        let (l, ei) = (0.3, 2.0);
        let p = lam * ei / (l * l);
        let (u, v, phi) = planar_elastica_tip_load(l, ei, f64::INFINITY, p);
        assert_close("u/L", u / l, u_pub, 0.0, 5e-6);
        assert_close("v/L", v / l, v_pub, 0.0, 5e-6);
        if let Some(phi_pub) = phi_pub {
            assert_close("phi", phi, phi_pub, 0.0, 5e-6);
        }
    }
}

#[test]
fn ode_and_elliptic_elastica_agree_to_1e_11() {
    // Two independent oracles: ODE shooting vs. elliptic integrals. The
    // closed form evaluates u = L − x_tip by difference, which costs
    // digits for small loads, hence the looser u tolerance.
    let (l, ei) = (1.7, 0.35);
    for lam in [
        0.02, 0.1, 0.5, 1.0, 2.0, 5.0, 10.0, 30.0, 100.0, 300.0, 1000.0,
    ] {
        for sign in [1.0, -1.0] {
            let p = sign * lam * ei / (l * l);
            let (u1, v1, phi1) = planar_elastica_tip_load(l, ei, f64::INFINITY, p);
            let (u2, v2, phi2) = planar_elastica_elliptic(l, ei, p);
            assert_close("u", u1, u2, 1e-10, 0.0);
            assert_close("v", v1, v2, 1e-12, 0.0);
            assert_close("phi", phi1, phi2, 1e-12, 0.0);
            if lam >= 0.5 {
                assert_close("u", u1, u2, 1e-12, 0.0);
            }
            assert!(v1.signum() == sign && phi1.signum() == sign && u1 > 0.0);
        }
    }
}

#[test]
fn extensible_elastica_tip_and_root_shooting_agree() {
    // The closed form has no extensible counterpart; the classical
    // root-to-tip shooting on θ'(0) (different state, direction and
    // unknown) is the independent check there.
    let (l, ei) = (0.8, 0.05);
    for lam in [0.05, 0.5, 5.0, 40.0] {
        let p = lam * ei / (l * l);
        for ea in [f64::INFINITY, 30.0 * p, 3.0 * p] {
            let (u1, v1, phi1) = planar_elastica_tip_load(l, ei, ea, p);
            let (u2, v2, phi2) = planar_elastica_tip_load_root_shooting(l, ei, ea, p);
            assert_close("u", u1, u2, 1e-11, 0.0);
            assert_close("v", v1, v2, 1e-11, 0.0);
            assert_close("phi", phi1, phi2, 1e-11, 0.0);
        }
    }
}

#[test]
fn extensible_elastica_diagnostics_and_convergence_to_inextensible() {
    let (l, ei) = (0.05, 1e-3);
    for lam in [0.5, 3.0, 20.0] {
        let p = lam * ei / (l * l);
        let inext = planar_elastica_tip_load_solution(l, ei, f64::INFINITY, p);
        let mut previous_gap: Option<f64> = None;
        for ea in [p * 1e3, p * 2e3, p * 4e3] {
            let s = planar_elastica_tip_load_solution(l, ei, ea, p);
            // Exact invariants of the extensible problem (the first integral
            // and the global moment balance) hold to integration accuracy.
            assert!(s.first_integral_defect < 1e-12, "{s:?}");
            assert!(s.moment_balance_defect < 1e-12, "{s:?}");
            // Stretching is tension (N = P sin θ > 0): the tip goes further
            // out in both directions than for the inextensible rod.
            let gap = s.v - inext.v;
            assert!(gap > 0.0 && s.u < inext.u);
            // The effect is first order in P/EA: halving P/EA halves it.
            if let Some(g) = previous_gap {
                assert_close("first-order in P/EA", g / gap, 2.0, 2e-2, 0.0);
            }
            previous_gap = Some(gap);
        }
    }
}

#[test]
fn elastica_small_loads_follow_linear_theory() {
    let (l, ei) = (0.2, 0.5);
    let ea = 1e4;
    let error = |lam: f64| {
        let p = lam * ei / (l * l);
        let (u, v, phi) = planar_elastica_tip_load(l, ei, ea, p);
        let (v_lin, phi_lin) = linear_cantilever_tip(l, ei, p);
        let u_2nd = second_order_tip_shortening(l, ei, ea, p);
        (
            (v / v_lin - 1.0).abs(),
            (phi / phi_lin - 1.0).abs(),
            (u / u_2nd - 1.0).abs(),
        )
    };
    let (ev1, ep1, eu1) = error(2e-3);
    let (ev2, ep2, eu2) = error(1e-3);
    // Relative deviations are O(λ²): tiny, and they drop by 4 when the
    // load is halved.
    for (what, e1, e2) in [("v", ev1, ev2), ("phi", ep1, ep2), ("u", eu1, eu2)] {
        assert!(e1 < 1e-5, "{what}: relative deviation {e1:e}");
        assert_close(what, e1 / e2, 4.0, 0.05, 0.0);
    }
}

#[test]
fn elastica_matches_third_order_perturbation_series() {
    // Regular perturbation of θ'' = −λ cos θ, θ(0) = 0, θ'(1) = 0 in
    // λ = PL²/EI (worked by hand: θ = λ(s − s²/2) + λ³θ₃ + …) gives
    // φ = λ/2 − 11λ³/240 + O(λ⁵) and v/L = λ/3 − 4λ³/105 + O(λ⁵). Check the
    // cubic coefficients, which probe the nonlinearity itself.
    let (l, ei) = (0.7, 0.2);
    for lam in [1e-2, 2e-2] {
        let p = lam * ei / (l * l);
        let (_, v, phi) = planar_elastica_tip_load(l, ei, f64::INFINITY, p);
        let c_phi = (phi - lam / 2.0) / lam.powi(3);
        let c_v = (v / l - lam / 3.0) / lam.powi(3);
        // The neglected O(λ⁵) terms shift the coefficients by O(λ²).
        assert_close(
            "φ cubic coefficient",
            c_phi,
            -11.0 / 240.0,
            5.0 * lam * lam,
            0.0,
        );
        assert_close(
            "v cubic coefficient",
            c_v,
            -4.0 / 105.0,
            5.0 * lam * lam,
            0.0,
        );
    }
}

// ---------------------------------------------------------------------------
// End moment
// ---------------------------------------------------------------------------

#[test]
fn end_moment_circle_exact_points() {
    let (l, ei) = (2.0, 3.0);
    let m_for = |phi: f64| phi * ei / l;
    // Quarter circle: tip at (ρ, ρ) with ρ = 2L/π.
    let (u, v, phi) = end_moment_circle(l, ei, m_for(FRAC_PI_2));
    let rho = 2.0 * l / PI;
    assert_close("quarter u", u, l - rho, 1e-15, 0.0);
    assert_close("quarter v", v, rho, 1e-15, 0.0);
    assert_close("quarter phi", phi, FRAC_PI_2, 1e-15, 0.0);
    // Half circle: tip back at x = 0, at height 2ρ = 2L/π.
    let (u, v, _) = end_moment_circle(l, ei, m_for(PI));
    assert_close("half u", u, l, 0.0, 1e-15);
    assert_close("half v", v, 2.0 * l / PI, 1e-15, 0.0);
    // Full circle (and two full turns): tip back at the root.
    for turns in [1.0, 2.0] {
        let (u, v, phi) = end_moment_circle(l, ei, m_for(2.0 * PI * turns));
        assert_close("full u", u, l, 0.0, 1e-15);
        assert_close("full v", v, 0.0, 0.0, 1e-15);
        assert_close("full phi", phi, 2.0 * PI * turns, 1e-15, 0.0);
    }
    // One and a half turns: like the half circle but a third of the radius.
    let (u, v, _) = end_moment_circle(l, ei, m_for(3.0 * PI));
    assert_close("3π u", u, l, 0.0, 1e-15);
    assert_close("3π v", v, 2.0 * l / (3.0 * PI), 1e-15, 0.0);
    // Negative moment mirrors.
    let (u1, v1, p1) = end_moment_circle(l, ei, 0.7);
    let (u2, v2, p2) = end_moment_circle(l, ei, -0.7);
    assert_eq!((u1, -v1, -p1), (u2, v2, p2));
}

#[test]
fn end_moment_circle_small_moment_limit() {
    let (l, ei) = (0.4, 0.02);
    assert_eq!(end_moment_circle(l, ei, 0.0), (0.0, 0.0, 0.0));
    for m in [1e-30, 1e-12, 1e-6, 1e-4] {
        let (u, v, phi) = end_moment_circle(l, ei, m);
        let (v_lin, phi_lin) = linear_cantilever_tip_moment(l, ei, m);
        let phi_exact = m * l / ei;
        // v = ρ(1 − cos φ) = (L/2)φ (1 − φ²/12 + …); u = L φ²/6 (1 − φ²/20 + …).
        assert_close(
            "v",
            v,
            v_lin * (1.0 - phi_exact * phi_exact / 12.0),
            1e-13,
            0.0,
        );
        assert_close(
            "u",
            u,
            l * phi_exact * phi_exact / 6.0 * (1.0 - phi_exact * phi_exact / 20.0),
            1e-12,
            0.0,
        );
        assert_close("phi", phi, phi_lin, 1e-15, 0.0);
    }
}

// ---------------------------------------------------------------------------
// 3-D rod
// ---------------------------------------------------------------------------

#[test]
fn rod_3d_in_plane_loads_match_planar_elastica() {
    let (l, gj, eiy, eiz) = (0.5, 0.8, 1.3, 0.9);
    for lam in [0.3, 2.0, 8.0, 20.0] {
        for ea in [f64::INFINITY, 50.0] {
            // x–y plane: a +y force bends about z (EIz).
            let p = lam * eiz / (l * l);
            let tip = rod_3d_tip_loads(l, ea, gj, eiy, eiz, [0.0, p, 0.0], [0.0; 3]);
            let (u, v, phi) = planar_elastica_tip_load(l, eiz, ea, p);
            assert_vec_close("xy position", tip.position, [l - u, v, 0.0], 1e-12 * l);
            assert_mat_close(
                "xy rotation",
                &tip.rotation,
                &rotation_about(EZ, phi),
                1e-12,
            );
            assert_vec_close(
                "xy root moment",
                tip.moment_root,
                [0.0, 0.0, p * (l - u)],
                1e-12 * p * l,
            );
            // x–z plane: a +z force bends about −y (EIy).
            let p = lam * eiy / (l * l);
            let tip = rod_3d_tip_loads(l, ea, gj, eiy, eiz, [0.0, 0.0, p], [0.0; 3]);
            let (u, v, phi) = planar_elastica_tip_load(l, eiy, ea, p);
            assert_vec_close("xz position", tip.position, [l - u, 0.0, v], 1e-12 * l);
            assert_mat_close(
                "xz rotation",
                &tip.rotation,
                &rotation_about(EY, -phi),
                1e-12,
            );
        }
    }
}

#[test]
fn rod_3d_shooting_with_zero_force_matches_pure_moment_ivp() {
    let (l, ea, gj, eiy, eiz) = (0.7, 1e3, 0.4, 1.1, 2.5);
    for m in [[0.3, -0.8, 1.9], [2.0, 0.5, 0.0], [-0.1, 3.0, -4.0]] {
        let a = rod_3d_tip_loads(l, ea, gj, eiy, eiz, [0.0; 3], m);
        let b = rod_3d_pure_moment(l, gj, eiy, eiz, m);
        assert_vec_close("position", a.position, b.position, 1e-12 * l);
        assert_mat_close("rotation", &a.rotation, &b.rotation, 1e-12);
        assert_vec_close("root moment", a.moment_root, m, 1e-12);
        // Pure moment: the body-frame moment Rᵀm moves on the sphere of
        // radius |m| and keeps the elastic energy density constant (Euler's
        // free-rigid-body invariants), so check both at the tip.
        let mu = mat_vec(&transpose(&b.rotation), m);
        let energy = |v: [f64; 3]| v[0] * v[0] / gj + v[1] * v[1] / eiy + v[2] * v[2] / eiz;
        assert_close(
            "|Rᵀm|",
            mu.iter().map(|x| x * x).sum(),
            m.iter().map(|x| x * x).sum(),
            1e-12,
            0.0,
        );
        assert_close("energy", energy(mu), energy(m), 1e-12, 0.0);
    }
}

#[test]
fn rod_3d_pure_moment_matches_exact_helix() {
    let (l, gj, ei) = (1.2, 0.6, 1.5);
    for m in [
        [0.0, 0.0, 2.0],
        [0.9, 0.0, 1.3],
        [1.5, -2.2, 0.7],
        [-3.0, 1.0, 8.0],
        [1e-9, 2e-9, -1e-9],
    ] {
        let ivp = rod_3d_pure_moment(l, gj, ei, ei, m);
        let exact = rod_3d_isotropic_pure_moment_exact(l, gj, ei, m);
        assert_vec_close("position", ivp.position, exact.position, 1e-12 * l);
        // The phase error grows with the total rotation (up to ~10 rad here).
        assert_mat_close("rotation", &ivp.rotation, &exact.rotation, 3e-12);
        let shot = rod_3d_tip_loads(l, f64::INFINITY, gj, ei, ei, [0.0; 3], m);
        assert_vec_close(
            "shooting position",
            shot.position,
            exact.position,
            1e-12 * l,
        );
        assert_mat_close("shooting rotation", &shot.rotation, &exact.rotation, 3e-12);
    }
}

#[test]
fn rod_3d_moment_about_z_matches_end_moment_circle() {
    let (l, ea, gj, ei) = (0.9, 1e2, 0.3, 0.45);
    for phi in [0.01, 1.0, PI, 5.0, 2.0 * PI, 3.0 * PI] {
        let mz = phi * ei / l;
        let (u, v, phi_c) = end_moment_circle(l, ei, mz);
        let want_r = [l - u, v, 0.0];
        let want_rot = rotation_about(EZ, phi_c);
        let a = rod_3d_tip_loads(l, ea, gj, ei, ei, [0.0; 3], [0.0, 0.0, mz]);
        let b = rod_3d_pure_moment(l, gj, ei, ei, [0.0, 0.0, mz]);
        for (what, tip) in [("shooting", a), ("ivp", b)] {
            assert_vec_close(what, tip.position, want_r, 1e-12 * l);
            assert_mat_close(what, &tip.rotation, &want_rot, 1e-12);
        }
    }
}

#[test]
fn rod_3d_pure_torsion_twists_by_ml_over_gj() {
    let (l, ea, gj, eiy, eiz) = (0.25, 1e5, 0.02, 0.3, 0.7);
    for t in [0.001, 0.05, 0.2] {
        let twist = linear_torsion_twist(l, gj, t);
        let want = rotation_about(EX, twist);
        let a = rod_3d_tip_loads(l, ea, gj, eiy, eiz, [0.0; 3], [t, 0.0, 0.0]);
        let b = rod_3d_pure_moment(l, gj, eiy, eiz, [t, 0.0, 0.0]);
        for (what, tip) in [("shooting", a), ("ivp", b)] {
            assert_vec_close(what, tip.position, [l, 0.0, 0.0], 1e-13 * l);
            assert_mat_close(what, &tip.rotation, &want, 1e-12);
            assert_close(what, rotation_vector(&tip.rotation)[0], twist, 1e-12, 0.0);
        }
    }
}

#[test]
fn rod_3d_axial_force_stretches_by_fl_over_ea() {
    let (l, ea, gj, eiy, eiz) = (0.4, 2e3, 0.5, 1.0, 1.0);
    // Tension, and compression well below the Euler load π²EI/(4L²).
    for f in [25.0, -3.0] {
        let tip = rod_3d_tip_loads(l, ea, gj, eiy, eiz, [f, 0.0, 0.0], [0.0; 3]);
        let want = l + linear_axial_extension(l, ea, f);
        assert_vec_close("position", tip.position, [want, 0.0, 0.0], 1e-13 * l);
        assert_mat_close("rotation", &tip.rotation, &rotation_about(EX, 0.0), 1e-13);
    }
}

/// A general, strongly nonlinear spatial load case used below.
fn general_case() -> (f64, f64, f64, f64, f64, [f64; 3], [f64; 3]) {
    let (l, ea, gj, eiy, eiz) = (0.6, 400.0, 0.7, 1.0, 1.8);
    (l, ea, gj, eiy, eiz, [-1.5, 4.0, 6.0], [0.9, -1.2, 2.0])
}

#[test]
fn rod_3d_general_load_satisfies_global_equilibrium_and_orthonormality() {
    let (l, ea, gj, eiy, eiz, f, m) = general_case();
    let tip = rod_3d_tip_loads(l, ea, gj, eiy, eiz, f, m);
    // The root moment comes from the shooting unknown, the position from
    // the integration: they must satisfy m(0) = M + r(L) × F.
    let rxf = cross(tip.position, f);
    let want = [m[0] + rxf[0], m[1] + rxf[1], m[2] + rxf[2]];
    assert_vec_close("root moment", tip.moment_root, want, 1e-12);
    let rtr = mat3_mul(&transpose(&tip.rotation), &tip.rotation);
    assert_mat_close("RᵀR", &rtr, &rotation_about(EX, 0.0), 1e-14);
    // Strongly nonlinear: the tip has moved back by over a third of L.
    assert!(tip.position[0] < 0.65 * l, "{tip:?}");
}

#[test]
fn rod_3d_dead_force_compliance_is_symmetric() {
    // A dead force is conservative, so ∂r(L)/∂F is the inverse of an
    // energy Hessian and must be symmetric (Maxwell–Betti) at any
    // equilibrium, however large the deflection. An error in the 3-D
    // equations (e.g. a wrong sign or frame in the curvature law) breaks it.
    let (l, ea, gj, eiy, eiz, f0, _) = general_case();
    let h = 1e-4;
    let mut jac = [[0.0; 3]; 3];
    for j in 0..3 {
        let mut fp = f0;
        let mut fm = f0;
        fp[j] += h;
        fm[j] -= h;
        let rp = rod_3d_tip_loads(l, ea, gj, eiy, eiz, fp, [0.0; 3]).position;
        let rm = rod_3d_tip_loads(l, ea, gj, eiy, eiz, fm, [0.0; 3]).position;
        for i in 0..3 {
            jac[i][j] = (rp[i] - rm[i]) / (2.0 * h);
        }
    }
    let size = jac.iter().flatten().fold(0.0f64, |a, v| a.max(v.abs()));
    for i in 0..3 {
        for j in 0..i {
            assert!(
                (jac[i][j] - jac[j][i]).abs() < 1e-7 * size,
                "compliance not symmetric: {jac:?}"
            );
        }
    }
    // And it is genuinely nonlinear (not the diagonal linear compliance).
    assert!(jac[0][2].abs() > 1e-3 * size);
}

#[test]
fn rod_3d_is_equivariant_under_rotation_about_the_axis() {
    let (l, ea, gj, eiy, eiz, f, m) = general_case();
    let base = rod_3d_tip_loads(l, ea, gj, eiy, eiz, f, m);
    // Rotating the loads by Q = Rot(e1, 90°) while swapping EIy and EIz is
    // the same physical problem seen in a rotated frame.
    let q = rotation_about(EX, FRAC_PI_2);
    let rot = rod_3d_tip_loads(l, ea, gj, eiz, eiy, mat_vec(&q, f), mat_vec(&q, m));
    assert_turned("", &rot, &base, &q, l);
    assert_vec_close(
        "root moment",
        rot.moment_root,
        mat_vec(&q, base.moment_root),
        1e-11,
    );
    // With an isotropic section any angle works.
    let q = rotation_about(EX, 0.37);
    let base = rod_3d_tip_loads(l, ea, gj, eiy, eiy, f, m);
    let rot = rod_3d_tip_loads(l, ea, gj, eiy, eiy, mat_vec(&q, f), mat_vec(&q, m));
    assert_turned("iso ", &rot, &base, &q, l);
}

/// The tip `turned` is the tip `base` seen in the frame turned by `q`, in position (to
/// 1e-12 of the length `l`) and rotation; `what` prefixes the quantities' names.
#[track_caller]
fn assert_turned(what: &str, turned: &RodTip, base: &RodTip, q: &[[f64; 3]; 3], l: f64) {
    assert_vec_close(
        &format!("{what}position"),
        turned.position,
        mat_vec(q, base.position),
        1e-12 * l,
    );
    let want = mat3_mul(&mat3_mul(q, &base.rotation), &transpose(q));
    assert_mat_close(&format!("{what}rotation"), &turned.rotation, &want, 1e-12);
}

#[test]
fn rod_3d_small_loads_follow_linear_superposition() {
    let (l, ea, gj, eiy, eiz) = (0.3, 50.0, 0.05, 0.08, 0.12);
    let (f1, m1) = ([2.0, 0.3, -0.5], [0.02, 0.04, -0.03]);
    let deviation = |scale: f64| {
        let f = f1.map(|v| v * scale);
        let m = m1.map(|v| v * scale);
        let tip = rod_3d_tip_loads(l, ea, gj, eiy, eiz, f, m);
        let (vy_f, ty_f) = linear_cantilever_tip(l, eiz, f[1]);
        let (vy_m, ty_m) = linear_cantilever_tip_moment(l, eiz, m[2]);
        let (vz_f, tz_f) = linear_cantilever_tip(l, eiy, f[2]);
        let (vz_m, tz_m) = linear_cantilever_tip_moment(l, eiy, m[1]);
        let r_lin = [
            l + linear_axial_extension(l, ea, f[0]),
            vy_f + vy_m,
            vz_f - vz_m,
        ];
        let theta_lin = [linear_torsion_twist(l, gj, m[0]), -tz_f + tz_m, ty_f + ty_m];
        let theta = rotation_vector(&tip.rotation);
        let mut dev: f64 = 0.0;
        for i in 0..3 {
            dev = dev.max((tip.position[i] - r_lin[i]).abs() / l);
            dev = dev.max((theta[i] - theta_lin[i]).abs());
        }
        // Size of the linear response, to make the deviation relative.
        let size = theta_lin.iter().fold(0.0f64, |a, v| a.max(v.abs()));
        (dev, size)
    };
    let (d1, s1) = deviation(1e-3);
    let (d2, s2) = deviation(5e-4);
    // Absolute deviation O(load²): relative deviation O(load), and halving
    // the load divides the deviation by about 4 (at least 3.5).
    assert!(d1 < 1e-2 * s1, "deviation {d1:e} vs response {s1:e}");
    assert!(d2 < d1 / 3.5, "deviation not quadratic: {d1:e} -> {d2:e}");
    assert!(d2 > 0.0 && s2 > 0.0);
}

// ---------------------------------------------------------------------------
// Torsion constant
// ---------------------------------------------------------------------------

#[test]
fn rectangle_torsion_constant_matches_tables_and_limits() {
    // Square: J ≈ 0.1406 a⁴ (Timoshenko & Goodier).
    let a = 0.01;
    assert_close(
        "square",
        rectangle_torsion_constant(a, a) / a.powi(4),
        0.1406,
        0.0,
        5e-5,
    );
    // Coefficient k₁ in J = k₁ b t³ (Timoshenko & Goodier, Roark), 3 digits.
    for (ratio, k1) in [
        (1.5, 0.196),
        (2.0, 0.229),
        (3.0, 0.263),
        (4.0, 0.281),
        (5.0, 0.291),
        (10.0, 0.312),
    ] {
        let (t, b) = (1e-3, ratio * 1e-3);
        let j = rectangle_torsion_constant(b, t);
        assert_close("k1", j / (b * t.powi(3)), k1, 0.0, 5e-4);
        // Argument order does not matter.
        assert_eq!(j, rectangle_torsion_constant(t, b));
    }
    // Thin strip: J → (b t³/3)(1 − c t/b) with
    // c = (192/π⁵) Σ_{n odd} n⁻⁵ = (192/π⁵)(31/32) ζ(5), ζ(5) = 1.03692775514337.
    let c = 192.0 / PI.powi(5) * (31.0 / 32.0) * 1.036_927_755_143_37;
    for ratio in [20.0, 100.0, 1e4] {
        let (t, b) = (2e-4, ratio * 2e-4);
        let j = rectangle_torsion_constant(b, t);
        let thin = b * t.powi(3) / 3.0;
        assert_close("thin strip", j / thin, 1.0 - c / ratio, 1e-14, 0.0);
    }
}
