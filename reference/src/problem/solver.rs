//! The `[solver]` table.

use toml::Spanned;

use super::context::Ctx;
use super::raw::RawSolver;
use super::{MAX_ITERATIONS, MAX_LOAD_STEPS, ProblemError};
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
            if steps == 0 || steps > MAX_LOAD_STEPS {
                return Err(ctx.err(
                    span,
                    "solver.steps".into(),
                    format!("must be in 1..={MAX_LOAD_STEPS} (MAX_LOAD_STEPS), got {steps}"),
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
            if m == 0 || m > MAX_ITERATIONS {
                return Err(ctx.err(
                    span,
                    "solver.max_iterations".into(),
                    format!("must be in 1..={MAX_ITERATIONS} (MAX_ITERATIONS), got {m}"),
                ));
            }
            options.max_iterations = m;
        }
    }
    Ok(options)
}
