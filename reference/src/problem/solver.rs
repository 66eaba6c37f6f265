//! The `[solver]` table.

use toml::Spanned;

use super::context::{Ctx, Span};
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
            options.initial_steps = count(
                ctx,
                span.clone(),
                "steps",
                steps,
                MAX_LOAD_STEPS,
                "MAX_LOAD_STEPS",
            )?;
        }
        if let Some(t) = s.tolerance {
            if !(t.is_finite() && (1e-15..1.0).contains(&t)) {
                return Err(ctx.err(
                    span.clone(),
                    "solver.tolerance".into(),
                    format!("must lie in [1e-15, 1), got {t}"),
                ));
            }
            options.tolerance = t;
        }
        if let Some(m) = s.max_iterations {
            options.max_iterations = count(
                ctx,
                span,
                "max_iterations",
                m,
                MAX_ITERATIONS,
                "MAX_ITERATIONS",
            )?;
        }
    }
    Ok(options)
}

/// `value` of `[solver] key` if it is in 1..=`bound` (the constant `bound_name`).
fn count(
    ctx: &Ctx<'_>,
    span: Span,
    key: &str,
    value: usize,
    bound: usize,
    bound_name: &str,
) -> Result<usize, ProblemError> {
    if value == 0 || value > bound {
        return Err(ctx.err(
            span,
            format!("solver.{key}"),
            format!("must be in 1..={bound} ({bound_name}), got {value}"),
        ));
    }
    Ok(value)
}
