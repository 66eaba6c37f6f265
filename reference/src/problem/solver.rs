//! The `[solver]` table.

use toml::Spanned;

use super::ProblemError;
use super::context::Ctx;
use super::raw::RawSolver;
use crate::solve::SolverOptions;

/// The solver settings: the defaults with the table's values.
pub(super) fn options(
    ctx: &Ctx<'_>,
    raw: Option<&Spanned<RawSolver>>,
) -> Result<SolverOptions, ProblemError> {
    let mut options = SolverOptions::default();
    if let Some(s) = raw {
        let span = Some(s.span());
        let s = s.get_ref();
        if let Some(steps) = s.steps {
            if steps == 0 || steps > 100_000 {
                return Err(ctx.err(
                    span,
                    "solver.steps".into(),
                    format!("must be in 1..=100000, got {steps}"),
                ));
            }
            options.initial_steps = steps;
        }
        if let Some(t) = s.tolerance {
            if !(t.is_finite() && (1e-15..1.0).contains(&t)) {
                return Err(ctx.err(
                    span,
                    "solver.tolerance".into(),
                    format!("must lie in [1e-15, 1), got {t}"),
                ));
            }
            options.tolerance = t;
        }
        if let Some(m) = s.max_iterations {
            if m == 0 || m > 1000 {
                return Err(ctx.err(
                    span,
                    "solver.max_iterations".into(),
                    format!("must be in 1..=1000, got {m}"),
                ));
            }
            options.max_iterations = m;
        }
    }
    Ok(options)
}
