//! Integration tests of the constrained pivot-shift fit (`flexfit_fitter::hinge::polynomial`).
//!
//! Every reference number here is computed independently of the code under
//! test: known polynomials, Chebyshev theory, faer's QR least squares, or
//! normal equations solved in this file.

use faer::prelude::*;
use flexfit_fitter::hinge::polynomial::{
    FitError, FitOptions, Objective, Parity, PolyFit, fit_auto, fit_degree,
};

/// n equally spaced points from a to b inclusive.
fn linspace(a: f64, b: f64, n: usize) -> Vec<f64> {
    (0..n)
        .map(|i| a + (b - a) * i as f64 / (n - 1) as f64)
        .collect()
}

/// Σ c_i x^i by Horner (the test's own evaluator).
fn horner(c: &[f64], x: f64) -> f64 {
    c.iter().rev().fold(0.0, |acc, &ci| acc * x + ci)
}

fn max_abs(v: impl IntoIterator<Item = f64>) -> f64 {
    v.into_iter().fold(0.0, |m: f64, x| m.max(x.abs()))
}

/// Monomial coefficients of the Chebyshev polynomial T_n, in exact integers.
fn chebyshev_t_monomial(n: usize) -> Vec<i64> {
    let mut prev = vec![1_i64];
    let mut cur = vec![0_i64, 1];
    if n == 0 {
        return prev;
    }
    for _ in 1..n {
        let mut next = vec![0_i64; cur.len() + 1];
        for (k, &c) in cur.iter().enumerate() {
            next[k + 1] += 2 * c;
        }
        for (k, &c) in prev.iter().enumerate() {
            next[k] -= c;
        }
        prev = std::mem::replace(&mut cur, next);
    }
    cur
}

/// Solve the small dense system M x = r by Gaussian elimination with partial pivoting.
fn solve_dense(mut m: Vec<Vec<f64>>, mut r: Vec<f64>) -> Vec<f64> {
    let n = r.len();
    for col in 0..n {
        let piv = (col..n)
            .max_by(|&a, &b| m[a][col].abs().total_cmp(&m[b][col].abs()))
            .unwrap();
        m.swap(col, piv);
        r.swap(col, piv);
        let (top, bottom) = m.split_at_mut(col + 1);
        let pivot = &top[col];
        for (i, target) in bottom.iter_mut().enumerate() {
            let f = target[col] / pivot[col];
            for (x, &pv) in target[col..].iter_mut().zip(&pivot[col..]) {
                *x -= f * pv;
            }
            r[col + 1 + i] -= f * r[col];
        }
    }
    let mut x = vec![0.0; n];
    for row in (0..n).rev() {
        let s: f64 = (row + 1..n).map(|k| m[row][k] * x[k]).sum();
        x[row] = (r[row] - s) / m[row][row];
    }
    x
}

/// Unconstrained least-squares monomial coefficients in θ by faer's QR, fitted
/// in t = θ/θmax (for conditioning) and mapped back.
fn faer_lstsq(theta: &[f64], y: &[f64], degree: usize) -> Vec<f64> {
    let s = max_abs(theta.iter().copied());
    let a = Mat::<f64>::from_fn(theta.len(), degree + 1, |i, j| {
        (theta[i] / s).powi(j as i32)
    });
    let b = Mat::<f64>::from_fn(y.len(), 1, |i, _| y[i]);
    let x = a.qr().solve_lstsq(&b);
    (0..=degree).map(|j| x[(j, 0)] / s.powi(j as i32)).collect()
}

/// Max |Σ (a_i − b_i) θ^i| over the samples: coefficient differences measured
/// by what they do to the fitted values [m].
fn value_diff(a: &[f64], b: &[f64], theta: &[f64]) -> f64 {
    let d: Vec<f64> = a.iter().zip(b).map(|(x, y)| x - y).collect();
    max_abs(theta.iter().map(|&t| horner(&d, t)))
}

fn opts(objective: Objective, parity: Parity, zero_at_origin: bool) -> FitOptions {
    FitOptions {
        objective,
        parity,
        zero_at_origin,
        ..FitOptions::default()
    }
}

/// θ over ±20°, 121 samples: the typical sweep.
fn sweep_theta() -> Vec<f64> {
    linspace(-0.35, 0.35, 121)
}

#[test]
fn exact_recovery_of_known_polynomial() {
    let theta = sweep_theta();
    // Degree 5, c0 = 0, magnitudes like a real pivot shift [m / rad^i].
    // c5 θ⁵ reaches 2e-7 m at 20°, so degree 4 cannot meet 1 nm.
    let c = [0.0, 7.0e-6, -2.0e-7, 5.0e-7, -3.0e-6, 4.0e-5];
    let y: Vec<f64> = theta.iter().map(|&t| horner(&c, t)).collect();
    let scale = max_abs(y.iter().copied());

    for objective in [Objective::L2, Objective::Linf] {
        let o = opts(objective, Parity::Any, true);
        let fit = fit_degree(&theta, &y, 5, &o).unwrap();
        assert_eq!(fit.degree, 5);
        assert_eq!(fit.coefficients.len(), 6);
        assert_eq!(fit.coefficients[0], 0.0);
        let rel = fit.max_error / scale;
        assert!(rel < 1e-14, "{objective:?}: max error {rel:e} of scale");
        assert!(value_diff(&fit.coefficients, &c, &theta) / scale < 1e-14);
        assert!(fit.conversion_error / scale < 1e-14);
        // The equality-only L2 QP is solved by clarabel's initial KKT solve
        // (0 iterations); the LP needs interior-point iterations.
        assert_eq!(fit.solver_iterations > 0, objective == Objective::Linf);

        let auto = fit_auto(&theta, &y, &o).unwrap();
        assert_eq!(auto.degree, 5, "{objective:?}");
    }

    // A zero top coefficient: the data are really of degree 4, so fit_auto stops there.
    let c4 = [0.0, 7.0e-6, -2.0e-7, 5.0e-7, -3.0e-7];
    let y4: Vec<f64> = theta.iter().map(|&t| horner(&c4, t)).collect();
    let auto = fit_auto(&theta, &y4, &FitOptions::default()).unwrap();
    assert_eq!(auto.degree, 4);
    assert!(value_diff(&auto.coefficients, &c4, &theta) < 1e-14 * 2.5e-6);
}

#[test]
fn parity_forces_exact_zeros() {
    let theta = sweep_theta();
    let odd: Vec<f64> = theta.iter().map(|&t| 1e-5 * (2.0 * t).sin()).collect();
    let fit = fit_degree(&theta, &odd, 8, &opts(Objective::L2, Parity::Odd, true)).unwrap();
    assert_eq!(fit.coefficients.len(), 9);
    for i in (0..=8).step_by(2) {
        assert_eq!(fit.coefficients[i], 0.0, "even c{i}");
    }
    // On a symmetric grid odd and even columns are orthogonal, so the odd-only
    // fit equals the unconstrained least squares of degree 8 (whose even
    // coefficients vanish only to rounding).
    let reference = faer_lstsq(&theta, &odd, 8);
    assert!(value_diff(&fit.coefficients, &reference, &theta) < 1e-13 * 1e-5);
    // sin(2θ) = 2θ − (2θ)³/6 + …: truncation at θ⁹ leaves ~1e-12 m.
    assert!((fit.coefficients[1] / 2e-5 - 1.0).abs() < 1e-6);
    assert!(fit.max_error < 2e-12, "{:e}", fit.max_error);

    let even: Vec<f64> = theta
        .iter()
        .map(|&t| 1e-5 * ((2.0 * t).cos() - 1.0))
        .collect();
    for objective in [Objective::L2, Objective::Linf] {
        let fit = fit_degree(&theta, &even, 7, &opts(objective, Parity::Even, true)).unwrap();
        for i in (1..=7).step_by(2) {
            assert_eq!(fit.coefficients[i], 0.0, "{objective:?}: odd c{i}");
        }
        assert_eq!(fit.coefficients[0], 0.0);
        let rel = (fit.coefficients[2] / -2e-5 - 1.0).abs();
        // Minimax trades a little of the Taylor match for a smaller worst case.
        assert!(rel < 1e-5, "{objective:?}: c2 off by {rel:e}");
    }

    // fit_auto only tries degrees of the parity.
    let auto = fit_auto(&theta, &odd, &opts(Objective::L2, Parity::Odd, true)).unwrap();
    assert_eq!(auto.degree % 2, 1);
    assert!(auto.max_error <= 1e-9);
    let auto = fit_auto(&theta, &even, &opts(Objective::Linf, Parity::Even, true)).unwrap();
    assert_eq!(auto.degree % 2, 0);
    assert!(auto.max_error <= 1e-9);
}

#[test]
fn minimax_reaches_chebyshev_bound_and_equioscillates() {
    for n in [5_usize, 6, 8] {
        // Dense grid that contains the n + 1 extrema cos(kπ/n) of T_n; on it
        // the discrete minimax error of t^n equals the continuous one, 2^(1−n).
        let extrema: Vec<f64> = (0..=n)
            .map(|k| (k as f64 * std::f64::consts::PI / n as f64).cos())
            .collect();
        let mut x = linspace(-1.0, 1.0, 401);
        x.extend(&extrema);
        x.sort_by(f64::total_cmp);
        let y: Vec<f64> = x.iter().map(|&t| t.powi(n as i32)).collect();
        let bound = 2.0_f64.powi(1 - n as i32);

        let o = opts(Objective::Linf, Parity::Any, false);
        let fit = fit_degree(&x, &y, n - 1, &o).unwrap();
        let rel = (fit.max_error - bound).abs() / bound;
        assert!(
            rel < 1e-9,
            "n = {n}: Linf error {:e} vs {bound:e}",
            fit.max_error
        );

        // Equioscillation: the error t^n − p(t) is (−1)^k 2^(1−n) at cos(kπ/n),
        // i.e. n + 1 alternation points.
        for (k, &xk) in extrema.iter().enumerate() {
            let e = xk.powi(n as i32) - fit.eval(xk);
            let want = if k & 1 == 0 { bound } else { -bound };
            assert!((e - want).abs() < 1e-8 * bound, "n = {n}, k = {k}: {e:e}");
        }

        // The minimax polynomial is unique: p = t^n − T_n / 2^(n−1).
        let tn = chebyshev_t_monomial(n);
        let want: Vec<f64> = (0..n).map(|i| -(tn[i] as f64) * bound).collect();
        for (i, (&got, &w)) in fit.coefficients.iter().zip(&want).enumerate() {
            assert!((got - w).abs() < 1e-8, "n = {n}, c{i}: {got} vs {w}");
        }
        // And between the samples it is still within the bound.
        let fine = linspace(-1.0, 1.0, 20001);
        let cont = max_abs(fine.iter().map(|&t| t.powi(n as i32) - fit.eval(t)));
        assert!(cont <= bound * (1.0 + 1e-8), "n = {n}: continuous {cont:e}");

        // Least squares at the same degree is strictly worse in the max norm.
        let l2 = fit_degree(&x, &y, n - 1, &opts(Objective::L2, Parity::Any, false)).unwrap();
        assert!(
            l2.max_error > bound * 1.01,
            "n = {n}: L2 {:e}",
            l2.max_error
        );
        assert!(l2.rms_error < fit.rms_error);
    }
}

#[test]
fn l2_matches_independent_least_squares_when_constraint_inactive() {
    let theta = sweep_theta();
    // Unconstrained fit of a generic smooth function against faer's QR.
    let y: Vec<f64> = theta
        .iter()
        .map(|&t| 1e-5 * (t.exp() - 0.8 + 0.3 * (4.0 * t).sin()))
        .collect();
    let scale = max_abs(y.iter().copied());
    let fit = fit_degree(&theta, &y, 6, &opts(Objective::L2, Parity::Any, false)).unwrap();
    let reference = faer_lstsq(&theta, &y, 6);
    let d = value_diff(&fit.coefficients, &reference, &theta);
    assert!(d < 1e-13 * scale, "fit differs from faer by {d:e} m");
    for (got, want) in fit.coefficients.iter().zip(&reference) {
        assert!(
            (got - want).abs() <= 1e-9 * want.abs().max(1e-12),
            "{got:e} vs {want:e}"
        );
    }

    // Odd data on a symmetric grid: the unconstrained LS already has c0 = 0,
    // so imposing ε(0) = 0 must not change the solution.
    let y: Vec<f64> = theta
        .iter()
        .map(|&t| 1e-5 * ((3.0 * t).sin() + 0.2 * t.powi(3)))
        .collect();
    let fit = fit_degree(&theta, &y, 5, &opts(Objective::L2, Parity::Any, true)).unwrap();
    let reference = faer_lstsq(&theta, &y, 5);
    assert!(reference[0].abs() < 1e-18);
    assert!(value_diff(&fit.coefficients, &reference, &theta) < 1e-13 * 1e-5);
}

#[test]
fn origin_constraint_is_exact_and_matches_constrained_least_squares() {
    let theta = sweep_theta();
    // Data with an offset of 2 µm, which the constraint must not follow.
    let y: Vec<f64> = theta
        .iter()
        .map(|&t| 2e-6 + 5e-6 * t - 3e-6 * t * t + 1e-6 * t.powi(3) + 1e-7 * (5.0 * t).sin())
        .collect();
    let degree = 3;
    let fit = fit_degree(&theta, &y, degree, &opts(Objective::L2, Parity::Any, true)).unwrap();
    assert!(fit.coefficients[0].abs() < 1e-18);
    assert!(fit.eval(0.0).abs() < 1e-18);

    // Analytic constrained solution: drop the constant column and solve the
    // normal equations of the remaining columns t, t², t³ (t = θ/θmax keeps
    // the 3 × 3 Gram matrix well conditioned).
    let s = 0.35;
    let cols = |t: f64| (1..=degree).map(move |j| (t / s).powi(j as i32));
    let mut g = vec![vec![0.0; degree]; degree];
    let mut r = vec![0.0; degree];
    for (&t, &yk) in theta.iter().zip(&y) {
        let v: Vec<f64> = cols(t).collect();
        for i in 0..degree {
            r[i] += v[i] * yk;
            for j in 0..degree {
                g[i][j] += v[i] * v[j];
            }
        }
    }
    let x = solve_dense(g, r);
    let mut want = vec![0.0];
    want.extend(x.iter().enumerate().map(|(i, v)| v / s.powi(i as i32 + 1)));
    for (i, (&got, &w)) in fit.coefficients.iter().zip(&want).enumerate().skip(1) {
        assert!((got - w).abs() <= 1e-10 * w.abs(), "c{i}: {got:e} vs {w:e}");
    }
    assert!(value_diff(&fit.coefficients, &want, &theta) < 1e-16);

    // The constrained fit is worse than the unconstrained one (the offset is real).
    let free = fit_degree(&theta, &y, degree, &opts(Objective::L2, Parity::Any, false)).unwrap();
    assert!((free.coefficients[0] - 2e-6).abs() < 1e-8);
    assert!(free.rms_error < fit.rms_error);

    // Minimax obeys the same equality.
    let linf = fit_degree(
        &theta,
        &y,
        degree,
        &opts(Objective::Linf, Parity::Any, true),
    )
    .unwrap();
    assert_eq!(linf.coefficients[0], 0.0);
    // The worst residual of both is the 2 µm offset at θ = 0, which no
    // constrained fit can remove; minimax attains exactly that bound.
    assert!(
        (linf.max_error - 2e-6).abs() < 1e-15,
        "{:e}",
        linf.max_error
    );
    assert!((fit.max_error - 2e-6).abs() < 1e-15, "{:e}", fit.max_error);
}

#[test]
fn paper_example_recovers_degree_and_coefficients() {
    // Paper: y_c = −2.028e-4·θ² + 7.005e-3·θ [mm]; in metres, plus a cubic term
    // of 5e-7 m/rad³ (1.5 nm at 20°, enough that degree 2 cannot meet 1 nm).
    let c = [0.0, 7.005e-6, -2.028e-7, 5e-7];
    let theta = linspace(-20f64.to_radians(), 20f64.to_radians(), 81);
    let y: Vec<f64> = theta.iter().map(|&t| horner(&c, t)).collect();

    let quad = fit_degree(&theta, &y, 2, &FitOptions::default()).unwrap();
    assert!(
        quad.max_error > 2e-9,
        "degree 2 already fits: {:e}",
        quad.max_error
    );

    for objective in [Objective::L2, Objective::Linf] {
        let o = opts(objective, Parity::Any, true);
        let fit = fit_auto(&theta, &y, &o).unwrap();
        assert_eq!(fit.degree, 3, "{objective:?}");
        assert_eq!(fit.coefficients[0], 0.0);
        for (i, (&got, &want)) in fit.coefficients.iter().zip(&c).enumerate().skip(1) {
            let rel = (got - want).abs() / want.abs();
            assert!(rel < 1e-10, "{objective:?} c{i}: rel {rel:e}");
        }
        assert!(fit.max_error < 1e-18);
        assert_eq!(fit.range, (theta[0], theta[80]));
        assert_eq!(fit.samples, 81);
    }
}

#[test]
fn typical_sweep_meets_one_nanometre_with_accurate_coefficients() {
    // A smooth non-polynomial pivot shift like a cross-spring pivot's:
    // ~Lθ²/(6√2) plus higher harmonics, L = 9.5 mm, 161 samples over ±20°.
    let theta = linspace(-0.35, 0.35, 161);
    let l = 9.5e-3;
    let y: Vec<f64> = theta
        .iter()
        .map(|&t| l * (1.0 - t.cos()) / (3.0 * 2f64.sqrt()) + 2e-5 * (t - t.sin()) + 1e-6 * t.sin())
        .collect();
    let scale = max_abs(y.iter().copied());
    for objective in [Objective::L2, Objective::Linf] {
        let fit = fit_auto(&theta, &y, &opts(objective, Parity::Any, true)).unwrap();
        assert!(fit.max_error <= 1e-9, "{objective:?}");
        // Independent check of the reported error.
        let e = max_abs(
            theta
                .iter()
                .zip(&y)
                .map(|(&t, &v)| horner(&fit.coefficients, t) - v),
        );
        assert!((e - fit.max_error).abs() < 1e-18);
        assert!(
            fit.conversion_error < 1e-13 * scale,
            "{:e}",
            fit.conversion_error
        );
        assert!(fit.degree >= 3 && fit.degree <= 8, "degree {}", fit.degree);
        // The degree below does not meet the target (lowest degree is chosen).
        let lower = fit_degree(
            &theta,
            &y,
            fit.degree - 1,
            &opts(objective, Parity::Any, true),
        );
        assert!(lower.unwrap().max_error > 1e-9);
    }
}

#[test]
fn derivative_and_eval_of_known_polynomial() {
    let fit = fit_degree(
        &linspace(-0.3, 0.3, 41),
        &linspace(-0.3, 0.3, 41)
            .iter()
            .map(|&t| 3e-6 * t - 1e-6 * t * t + 4e-7 * t.powi(3))
            .collect::<Vec<_>>(),
        3,
        &FitOptions::default(),
    )
    .unwrap();
    for t in [-0.3, -0.1, 0.0, 0.2, 0.25] {
        let d = 3e-6 - 2e-6 * t + 1.2e-6 * t * t;
        assert!((fit.derivative(t) - d).abs() < 1e-18, "θ = {t}");
        let v = 3e-6 * t - 1e-6 * t * t + 4e-7 * t.powi(3);
        assert!((fit.eval(t) - v).abs() < 1e-19);
    }
}

#[test]
fn errors_are_specific() {
    let theta = sweep_theta();
    let mut y: Vec<f64> = theta.iter().map(|&t| 1e-5 * t).collect();
    y[17] = f64::NAN;
    let err = fit_auto(&theta, &y, &FitOptions::default()).unwrap_err();
    assert!(matches!(
        err,
        FitError::NonFinite {
            quantity: "values",
            index: 17,
            ..
        }
    ));
    assert!(err.to_string().contains("values[17]"), "{err}");

    let mut th = theta.clone();
    th[3] = f64::INFINITY;
    let err = fit_degree(&th, &theta, 2, &FitOptions::default()).unwrap_err();
    assert!(matches!(
        err,
        FitError::NonFinite {
            quantity: "theta",
            index: 3,
            ..
        }
    ));

    let err = fit_degree(&theta, &theta[1..], 2, &FitOptions::default()).unwrap_err();
    assert!(matches!(
        err,
        FitError::LengthMismatch {
            theta: 121,
            values: 120
        }
    ));

    let err = fit_degree(&[0.1, 0.2, 0.3, 0.4], &[1.0; 4], 5, &FitOptions::default()).unwrap_err();
    assert!(matches!(
        err,
        FitError::TooFewPoints {
            points: 4,
            required: 6,
            degree: 5
        }
    ));
    assert!(err.to_string().contains("at least 6 samples"), "{err}");

    // ±θ samples carry only 3 distinct |θ| for 4 odd coefficients.
    let th = [-0.3, -0.2, -0.1, 0.1, 0.2, 0.3];
    let err = fit_degree(&th, &th, 7, &opts(Objective::L2, Parity::Odd, true)).unwrap_err();
    assert!(
        matches!(err, FitError::RankDeficient { degree: 7 }),
        "{err}"
    );

    // A kink is not polynomial: the degree limit is reported with the best fit.
    let kink: Vec<f64> = theta.iter().map(|&t| 1e-5 * t.abs()).collect();
    let o = FitOptions {
        max_degree: 6,
        ..FitOptions::default()
    };
    let err = fit_auto(&theta, &kink, &o).unwrap_err();
    match &err {
        FitError::DegreeLimit {
            max_degree,
            target,
            best_degree,
            best_error,
            best,
        } => {
            assert_eq!(*max_degree, 6);
            assert_eq!(*target, 1e-9);
            assert!(*best_degree <= 6);
            assert!(*best_error > 1e-9);
            assert_eq!(best.max_error, *best_error);
        }
        other => panic!("unexpected {other}"),
    }
    assert!(err.to_string().contains("raise max_degree"), "{err}");

    let o = FitOptions {
        max_error: 0.0,
        ..FitOptions::default()
    };
    assert!(matches!(
        fit_auto(&theta, &kink, &o),
        Err(FitError::InvalidOptions(_))
    ));
}

#[test]
fn results_and_options_round_trip_through_json() {
    let theta = sweep_theta();
    let y: Vec<f64> = theta.iter().map(|&t| 7e-6 * t - 2e-7 * t * t).collect();
    let fit = fit_auto(&theta, &y, &FitOptions::default()).unwrap();
    let json = serde_json::to_string(&fit).unwrap();
    let back: PolyFit = serde_json::from_str(&json).unwrap();
    assert_eq!(back, fit);
    assert!(json.contains("\"objective\":\"l2\""), "{json}");

    let o: FitOptions = serde_json::from_str(r#"{"objective": "linf", "parity": "odd"}"#).unwrap();
    assert_eq!(o.objective, Objective::Linf);
    assert_eq!(o.parity, Parity::Odd);
    assert_eq!(o.max_error, 1e-9);
    assert!(o.zero_at_origin);
}

#[test]
fn asymmetric_range_is_mapped_onto_chebyshev_interval() {
    // One-sided sweep [0, 0.35] and one that excludes θ = 0: the degree-7
    // polynomial with c0 = 0 is recovered, and ε(0) = 0 is imposed even
    // though θ = 0 lies outside the second range.
    let c = [
        0.0, 7.0e-6, -2.0e-7, 5.0e-7, -3.0e-6, 4.0e-5, -2.0e-5, 1.0e-5,
    ];
    for (lo, hi) in [(0.0, 0.35), (0.05, 0.35), (-0.35, 0.1)] {
        let theta = linspace(lo, hi, 101);
        let y: Vec<f64> = theta.iter().map(|&t| horner(&c, t)).collect();
        let scale = max_abs(y.iter().copied());
        for objective in [Objective::L2, Objective::Linf] {
            let fit = fit_degree(&theta, &y, 7, &opts(objective, Parity::Any, true)).unwrap();
            assert_eq!(fit.coefficients[0], 0.0);
            let rel = fit.max_error / scale;
            assert!(rel < 1e-12, "[{lo}, {hi}] {objective:?}: {rel:e}");
            assert!(value_diff(&fit.coefficients, &c, &theta) / scale < 1e-12);
            // Over these short ranges θ⁶, θ⁷ contribute < 1 nm, so ask for 1e-16 m.
            let tight = FitOptions {
                max_error: 1e-16,
                ..opts(objective, Parity::Any, true)
            };
            let auto = fit_auto(&theta, &y, &tight).unwrap();
            assert_eq!(auto.degree, 7, "[{lo}, {hi}] {objective:?}");
        }
    }
}

/// Robustness sweep: 300 random smooth (half of them noisy) data sets, both
/// objectives, all parities, with and without ε(0) = 0, degrees 1…12. Every
/// fit must reach clarabel's `Solved`.
#[test]
fn robustness_many_random_fits() {
    use rand::RngExt;
    let mut rng = flexfit_fitter::random::seeded(12345);
    let mut rnd = move || -> f64 { rng.random_range(-1.0..1.0) };
    let mut failures = Vec::new();
    let mut worst_vs_faer: f64 = 0.0;
    for case in 0..300 {
        let theta = linspace(-0.35, 0.35, 81 + case % 81);
        let scale = 10f64.powf(-6.0 + 2.0 * rnd().abs());
        let (a1, a2, a3, w) = (rnd(), rnd(), rnd(), 1.0 + 4.0 * rnd().abs());
        let offset = if case % 3 == 0 { 0.1 * rnd() } else { 0.0 };
        let noise = if case & 1 == 0 { 1e-3 } else { 0.0 };
        let y: Vec<f64> = theta
            .iter()
            .map(|&t| {
                scale
                    * (offset
                        + a1 * t
                        + a2 * (1.0 - (w * t).cos())
                        + a3 * (w * t).sin() * t * t
                        + noise * rnd())
            })
            .collect();
        let ys = max_abs(y.iter().copied());
        for objective in [Objective::L2, Objective::Linf] {
            for parity in [Parity::Any, Parity::Odd, Parity::Even] {
                for zero in [true, false] {
                    for degree in [1, 2, 3, 5, 8, 12] {
                        match fit_degree(&theta, &y, degree, &opts(objective, parity, zero)) {
                            Ok(f)
                                if objective == Objective::L2 && parity == Parity::Any && !zero =>
                            {
                                let r = faer_lstsq(&theta, &y, degree);
                                let d = value_diff(&f.coefficients, &r, &theta) / ys;
                                worst_vs_faer = worst_vs_faer.max(d);
                            }
                            Ok(_) => {}
                            Err(e) => failures.push(format!(
                                "case {case} {objective:?} {parity:?} {zero} d{degree}: {e}"
                            )),
                        }
                    }
                }
            }
        }
    }
    println!("worst L2 vs faer: {worst_vs_faer:e} of the data scale");
    assert!(failures.is_empty(), "{failures:#?}");
    assert!(worst_vs_faer < 1e-13);
}

#[test]
fn the_geometrys_degree_cap_is_what_the_kinematics_holds() {
    // a geometry that validates can always be generated: its highest fit degree has a
    // slot in HingeShift's coefficients
    assert_eq!(
        flexfit_reference::geometry::MAX_FIT_DEGREE_CAP + 1,
        flexfit_kinematics::MAX_TERMS
    );
}
