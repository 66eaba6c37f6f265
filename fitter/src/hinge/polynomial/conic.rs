//! The clarabel problems of the L2 and the minimax fit.

use super::{
    FitError, Objective, SOLVER_MAX_ITER, SOLVER_STATIC_REG, SOLVER_TOL_L2, SOLVER_TOL_LINF,
};
use clarabel::algebra::CscMatrix;
use clarabel::solver::{
    DefaultSettings, DefaultSettingsBuilder, DefaultSolver, IPSolver, SolverStatus, SupportedConeT,
};

fn solver_settings(objective: Objective) -> Result<DefaultSettings<f64>, String> {
    let mut b = DefaultSettingsBuilder::default();
    b.verbose(false)
        .max_iter(SOLVER_MAX_ITER)
        .static_regularization_constant(SOLVER_STATIC_REG);
    match objective {
        Objective::L2 => b
            .tol_gap_abs(SOLVER_TOL_L2)
            .tol_gap_rel(SOLVER_TOL_L2)
            .tol_feas(SOLVER_TOL_L2)
            // The L2 answer is the one KKT solve: refine it to near machine
            // precision so the static regularisation leaves no bias (the
            // default 1e-13 leaves ~2e-14 of the data scale).
            .iterative_refinement_reltol(1e-15)
            .iterative_refinement_abstol(1e-16)
            .iterative_refinement_max_iter(20),
        // The LP's tolerance is relative to the L2 residual already, so the
        // default refinement suffices, and is ~3× faster than the tight one.
        Objective::Linf => b
            .tol_gap_abs(SOLVER_TOL_LINF)
            .tol_gap_rel(SOLVER_TOL_LINF)
            .tol_feas(SOLVER_TOL_LINF),
    };
    b.build().map_err(|e| e.to_string())
}

/// One clarabel problem: min ½xᵀPx + qᵀx s.t. Ax + s = b, s ∈ cones.
pub(super) struct ConicProblem {
    p: CscMatrix<f64>,
    q: Vec<f64>,
    a: CscMatrix<f64>,
    b: Vec<f64>,
    cones: Vec<SupportedConeT<f64>>,
}

impl ConicProblem {
    /// Run clarabel and return (x, iterations), or the status as an error.
    pub(super) fn solve(
        &self,
        objective: Objective,
        degree: usize,
    ) -> Result<(Vec<f64>, u32), FitError> {
        let settings = solver_settings(objective)
            .map_err(|message| FitError::SolverSetup { degree, message })?;
        let mut solver =
            DefaultSolver::new(&self.p, &self.q, &self.a, &self.b, &self.cones, settings).map_err(
                |e| FitError::SolverSetup {
                    degree,
                    message: e.to_string(),
                },
            )?;
        solver.solve();
        let sol = &solver.solution;
        if sol.status != SolverStatus::Solved || sol.x.iter().any(|v| !v.is_finite()) {
            return Err(FitError::SolverFailed {
                objective,
                degree,
                status: sol.status,
                iterations: sol.iterations,
            });
        }
        Ok((sol.x.clone(), sol.iterations))
    }
}

/// L2 in QR-reduced form: x = [a; r], min ½‖r‖² s.t. R a − r = Qᵀu, origin row · a = 0.
pub(super) fn l2_problem(r: &[Vec<f64>], qtu: &[f64], origin_row: Option<&[f64]>) -> ConicProblem {
    let p = qtu.len();
    let nx = 2 * p;
    // P = diag(0_p, I_p), upper triangular as clarabel expects.
    let p_mat =
        CscMatrix::new_from_triplets(nx, nx, (p..nx).collect(), (p..nx).collect(), vec![1.0; p]);
    let q = vec![0.0; nx];
    let (mut ri, mut ci, mut vi) = (Vec::new(), Vec::new(), Vec::new());
    let mut b = Vec::new();
    let mut row = 0;
    if let Some(e) = origin_row {
        for (j, &v) in e.iter().enumerate() {
            if v != 0.0 {
                ri.push(row);
                ci.push(j);
                vi.push(v);
            }
        }
        b.push(0.0);
        row += 1;
    }
    for (i, r_row) in r.iter().enumerate() {
        for (k, &v) in r_row.iter().enumerate().skip(i) {
            if v != 0.0 {
                ri.push(row);
                ci.push(k);
                vi.push(v);
            }
        }
        ri.push(row);
        ci.push(p + i);
        vi.push(-1.0);
        b.push(qtu[i]);
        row += 1;
    }
    ConicProblem {
        p: p_mat,
        q,
        a: CscMatrix::new_from_triplets(row, nx, ri, ci, vi),
        b,
        cones: vec![SupportedConeT::ZeroConeT(row)],
    }
}

/// L∞ as an LP: x = [a; τ], min τ s.t. B a − τ ≤ u, −B a − τ ≤ −u, origin row · a = 0
/// (called with the scaled L2 residual as `u`, so `a` is the correction δ).
pub(super) fn linf_problem(
    cols: &[Vec<f64>],
    u: &[f64],
    origin_row: Option<&[f64]>,
) -> ConicProblem {
    let p = cols.len();
    let n = u.len();
    let nx = p + 1;
    let p_mat = CscMatrix::zeros((nx, nx));
    let mut q = vec![0.0; nx];
    q[p] = 1.0;
    let (mut ri, mut ci, mut vi) = (Vec::new(), Vec::new(), Vec::new());
    let mut b = Vec::with_capacity(2 * n + 1);
    let mut cones = Vec::new();
    let mut row0 = 0;
    if let Some(e) = origin_row {
        for (j, &v) in e.iter().enumerate() {
            if v != 0.0 {
                ri.push(0);
                ci.push(j);
                vi.push(v);
            }
        }
        b.push(0.0);
        cones.push(SupportedConeT::ZeroConeT(1));
        row0 = 1;
    }
    // Rows row0 + 2k: (B a)_k − τ + s = u_k; row0 + 2k + 1: −(B a)_k − τ + s = −u_k.
    for (k, &uk) in u.iter().enumerate() {
        let (up, lo) = (row0 + 2 * k, row0 + 2 * k + 1);
        for (j, col) in cols.iter().enumerate() {
            let v = col[k];
            if v != 0.0 {
                ri.extend([up, lo]);
                ci.extend([j, j]);
                vi.extend([v, -v]);
            }
        }
        ri.extend([up, lo]);
        ci.extend([p, p]);
        vi.extend([-1.0, -1.0]);
        b.extend([uk, -uk]);
    }
    cones.push(SupportedConeT::NonnegativeConeT(2 * n));
    ConicProblem {
        p: p_mat,
        q,
        a: CscMatrix::new_from_triplets(row0 + 2 * n, nx, ri, ci, vi),
        b,
        cones,
    }
}
