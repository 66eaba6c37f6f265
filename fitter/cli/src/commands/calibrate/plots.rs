//! `flexfit calibrate --plot DIR`: the calibration's SVG plots
//! (`flexfit_fitter::plot::calibration`) written into a folder.

use super::report::unit;
use crate::error::CliError;
use crate::output::write_folder;
use flexfit_fitter::calibration::procedure::Outcome;
use flexfit_fitter::calibration::{GeometricErrors, Identification, Selection};
use flexfit_fitter::plot::calibration::{CalibrationPlots, EstimateBar, calibration_plots};
use std::path::Path;

/// The files `--plot` writes into its folder.
pub const FILES: [&str; 3] = ["residuals.svg", "singular_values.svg", "estimates.svg"];

/// Writes `residuals.svg`, `singular_values.svg` and `estimates.svg` of `outcome`, a
/// calibration of `problem`, into `dir` (each atomically; the folder was checked not to
/// be an input). `lines` names the poses in messages.
pub fn write(
    dir: &Path,
    problem: &Identification,
    outcome: &Outcome,
    selection: &Selection,
    lines: &[u64],
) -> Result<(), CliError> {
    let place = |row: usize| {
        format!(
            "line {}",
            lines.get(row.wrapping_sub(1)).copied().unwrap_or(0)
        )
    };
    let fail = |e: flexfit_fitter::calibration::CalibrationError| {
        CliError::fail(format!("--plot: the residual for the plots: {e} ({})", {
            match &e {
                flexfit_fitter::calibration::CalibrationError::Kinematics { row, .. }
                | flexfit_fitter::calibration::CalibrationError::Measure { row, .. } => place(*row),
                _ => "all poses".to_string(),
            }
        }))
    };
    let before = problem
        .residual(&GeometricErrors::default())
        .map_err(fail)?;
    let after = problem
        .residual(&outcome.calibration.estimate)
        .map_err(fail)?;
    let estimates: Vec<EstimateBar> = selection
        .0
        .iter()
        .map(|id| EstimateBar {
            name: id.name(),
            estimate: id.get(&outcome.calibration.estimate),
            interval: outcome
                .interval
                .as_ref()
                .map(|i| [id.get(&i.low), id.get(&i.high)]),
            expected: id.expected(),
            unit: unit(*id),
        })
        .collect();
    let plots = calibration_plots(&CalibrationPlots {
        kind: problem.kind(),
        before: &before,
        after: &after,
        outcome,
        estimates: &estimates,
    })
    .map_err(|e| CliError::fail(format!("--plot: {e}")))?;
    for p in write_folder(dir, "--plot", &plots)? {
        eprintln!("wrote {}", p.display());
    }
    Ok(())
}
