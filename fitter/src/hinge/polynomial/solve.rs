//! One fit of a given degree on the scaled samples: QR reduction (faer), the L2 problem, the
//! minimax correction, and the conversion back to monomials in θ.

use super::chebyshev::{Scaled, chebyshev_to_monomial, chebyshev_values, clenshaw};
use super::conic::{l2_problem, linf_problem};
use super::{FitError, FitOptions, Objective, PolyFit, RANK_TOL};
use faer::Mat;

pub(super) fn fit_scaled(
    s: &Scaled,
    theta: &[f64],
    values: &[f64],
    degree: usize,
    opts: &FitOptions,
) -> Result<PolyFit, FitError> {
    // Free basis functions: the powers the parity allows.
    let basis: Vec<usize> = (0..=degree).filter(|&j| opts.parity.allows(j)).collect();
    let p = basis.len();
    let n = s.t.len();
    if p == 0 {
        return Err(FitError::InvalidOptions(format!(
            "degree {degree} with {:?} parity leaves no free coefficient; use degree ≥ 1",
            opts.parity
        )));
    }
    if n < p {
        return Err(FitError::TooFewPoints {
            points: n,
            required: p,
            degree,
        });
    }
    // Column-major sample matrix B[k][j] = T_basis[j](t_k).
    let mut cols = vec![vec![0.0; n]; p];
    for (k, &t) in s.t.iter().enumerate() {
        let tv = chebyshev_values(t, degree);
        for (col, &j) in cols.iter_mut().zip(&basis) {
            col[k] = tv[j];
        }
    }
    // ε(0) = 0 row: T_j(t0) at t0, the image of θ = 0. For the symmetric map
    // t0 = 0 and T_j(0) = cos(jπ/2) ∈ {0, ±1} exactly. With Odd parity the row
    // is identically zero (the basis already satisfies ε(0) = 0), and a zero
    // equality row would only make the KKT system singular, so it is dropped.
    let origin_row: Option<Vec<f64>> = if opts.zero_at_origin {
        let t0 = -s.theta_shift / s.theta_scale;
        let tv = chebyshev_values(t0, degree);
        let mut row: Vec<f64> = basis.iter().map(|&j| tv[j]).collect();
        // θ = 0 outside the sampled range gives |T_j(t0)| ≫ 1; an equality
        // row can be scaled freely, so keep it O(1) for the KKT system.
        let big = row.iter().fold(0.0_f64, |m, v| m.max(v.abs()));
        if big > 1.0 {
            row.iter_mut().for_each(|v| *v /= big);
        }
        (big > 0.0).then_some(row)
    } else {
        None
    };

    let (r, qtu) = qr_reduce(&cols, &s.u);
    let rmax = (0..p).fold(0.0_f64, |m, i| m.max(r[i][i].abs()));
    if (0..p).any(|i| r[i][i].abs() <= RANK_TOL * rmax) {
        return Err(FitError::RankDeficient { degree });
    }

    // L2 in all cases: it is the answer for Objective::L2 and the starting
    // point of the minimax correction below.
    let (x, mut iterations) =
        l2_problem(&r, &qtu, origin_row.as_deref()).solve(Objective::L2, degree)?;
    let mut a_free = x[..p].to_vec();
    if opts.objective == Objective::Linf {
        // Solve for the correction δ to the L2 solution, with the L2 residual
        // scaled to unit max. The LP then has an O(1) optimum instead of one
        // that can be 1e-10 of the data (smooth data at high degree), where
        // clarabel's feasibility tolerance is relative to the data, not to
        // the optimum, and it stalls at AlmostSolved.
        let resid: Vec<f64> = (0..n)
            .map(|k| s.u[k] - cols.iter().zip(&a_free).map(|(c, a)| c[k] * a).sum::<f64>())
            .collect();
        let rho = resid.iter().fold(0.0_f64, |m, v| m.max(v.abs()));
        if rho > 0.0 {
            let scaled: Vec<f64> = resid.iter().map(|v| v / rho).collect();
            // e·δ = 0 keeps ε(0) = 0, since the L2 solution already satisfies it.
            let (x, it) = linf_problem(&cols, &scaled, origin_row.as_deref())
                .solve(Objective::Linf, degree)?;
            iterations += it;
            for (a, d) in a_free.iter_mut().zip(&x) {
                *a += rho * d;
            }
        }
    }

    // Full Chebyshev coefficient vector (scaled units), zeros where the parity excludes.
    let mut a = vec![0.0; degree + 1];
    for (&j, &v) in basis.iter().zip(&a_free) {
        a[j] = v;
    }
    let ct = chebyshev_to_monomial(&a);
    // Undo the scalings: ε = value_scale · Σ ct_i ((θ − shift)/scale)^i,
    // expanded by Horner's scheme on polynomials in θ (exact for shift = 0
    // up to the rounding of the powers of 1/scale).
    let (alpha, beta) = (1.0 / s.theta_scale, -s.theta_shift / s.theta_scale);
    let mut coefficients = vec![0.0; degree + 1];
    for (k, &c) in ct.iter().enumerate().rev() {
        // coefficients ← coefficients · (αθ + β) + c; degree so far is degree − k − 1.
        for i in (0..degree - k + 1).rev() {
            let lower = if i > 0 { coefficients[i - 1] } else { 0.0 };
            coefficients[i] = coefficients[i] * beta + lower * alpha;
        }
        coefficients[0] += c;
    }
    for c in &mut coefficients {
        *c *= s.value_scale;
    }
    if opts.zero_at_origin {
        // The equality holds to clarabel's feasibility tolerance (and the
        // conversion adds rounding); the firmware constant must be exactly 0.
        // The effect of this snap is included in `conversion_error`.
        coefficients[0] = 0.0;
    }

    let mut fit = PolyFit {
        coefficients,
        degree,
        range: theta
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), &v| {
                (lo.min(v), hi.max(v))
            }),
        rms_error: 0.0,
        max_error: 0.0,
        objective: opts.objective,
        parity: opts.parity,
        zero_at_origin: opts.zero_at_origin,
        samples: n,
        conversion_error: 0.0,
        solver_iterations: iterations,
    };
    let (mut sum2, mut emax, mut cmax) = (0.0, 0.0_f64, 0.0_f64);
    for ((&th, &v), &t) in theta.iter().zip(values).zip(&s.t) {
        let pv = fit.eval(th);
        let e = pv - v;
        sum2 += e * e;
        emax = emax.max(e.abs());
        cmax = cmax.max((pv - s.value_scale * clenshaw(&a, t)).abs());
    }
    fit.rms_error = (sum2 / n as f64).sqrt();
    fit.max_error = emax;
    fit.conversion_error = cmax;
    Ok(fit)
}

/// The QR reduction of the column-major N × p matrix `cols` (faer's Householder QR),
/// applied to `u`: R (p × p, row-major, upper triangular) and the first p entries of Qᵀu
/// (the reflectors applied to `u` directly, without forming Q).
fn qr_reduce(cols: &[Vec<f64>], u: &[f64]) -> (Vec<Vec<f64>>, Vec<f64>) {
    use faer::linalg::householder;
    use faer::{Conj, Par, dyn_stack::MemBuffer, dyn_stack::MemStack};
    let (p, n) = (cols.len(), u.len());
    let b = Mat::from_fn(n, p, |i, j| cols[j][i]);
    let qr = b.qr();
    let r = qr.thin_R();
    let mut qtu = Mat::from_fn(n, 1, |i, _| u[i]);
    let scratch =
        householder::apply_block_householder_sequence_transpose_on_the_left_in_place_scratch::<f64>(
            n,
            qr.Q_coeff().nrows(),
            1,
        );
    householder::apply_block_householder_sequence_transpose_on_the_left_in_place_with_conj(
        qr.Q_basis(),
        qr.Q_coeff(),
        Conj::No,
        qtu.as_mut(),
        Par::Seq,
        MemStack::new(&mut MemBuffer::new(scratch)),
    );
    let rows = (0..p)
        .map(|i| {
            (0..p)
                .map(|k| if k >= i && i < n { r[(i, k)] } else { 0.0 })
                .collect()
        })
        .collect();
    let qtu = (0..p)
        .map(|i| if i < n { qtu[(i, 0)] } else { 0.0 })
        .collect();
    (rows, qtu)
}
