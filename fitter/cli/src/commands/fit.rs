//! `flexfit fit`: sweep and fit the pivot shift of every distinct hinge of a geometry.

use super::{CliError, load_geometry};
use crate::hinge::fit::{HingeFit, ParityChoice};
use crate::hinge::polynomial::{Objective, PolyFit};
use crate::hinge::sweep::Sweeps;
use flexfit_reference::geometry::Geometry;
use serde::Serialize;
use std::fmt::Write;
use std::io::IsTerminal;
use std::path::Path;

/// `--objective` as the command line spells it.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum ObjectiveArg {
    /// Least squares.
    L2,
    /// Minimax: the worst-case error over the samples.
    Linf,
}

impl From<ObjectiveArg> for Objective {
    fn from(o: ObjectiveArg) -> Self {
        match o {
            ObjectiveArg::L2 => Objective::L2,
            ObjectiveArg::Linf => Objective::Linf,
        }
    }
}

/// `flexfit fit --json`: one fit per distinct hinge, SI units.
#[derive(Serialize)]
struct FitsJson<'a> {
    fits: &'a [HingeFit],
}

/// Sweeps every distinct hinge of `g` over its `[fit]` range and fits the three shift
/// components; `max_error` (m) defaults to the geometry's `fit.max_error`. `path` is only
/// used in error messages.
pub(super) fn fit_geometry(
    g: &Geometry,
    path: &Path,
    objective: Objective,
    parity: ParityChoice,
    max_error: Option<f64>,
) -> Result<(Sweeps, Vec<HingeFit>), CliError> {
    let spec = g.fit();
    let max_error = max_error.unwrap_or(spec.max_error);
    // fit_auto would reject it too, but only after the sweeps and naming a hinge.
    if !(max_error.is_finite() && max_error > 0.0) {
        return Err(CliError(format!(
            "--max-error must be a positive number of metres, got {max_error}"
        )));
    }
    crate::hinge::fit::fit_geometry(
        g,
        objective,
        parity,
        max_error,
        std::io::stderr().is_terminal(),
    )
    .map_err(|e| CliError(format!("{}: {e}", path.display())))
}

/// Runs the sweeps and fits, writes the plots if asked, and formats the fits.
pub fn run(
    geometry: &Path,
    objective: Objective,
    parity: ParityChoice,
    max_error: Option<f64>,
    json: bool,
    plot: Option<&Path>,
) -> Result<String, CliError> {
    let g = load_geometry(geometry)?;
    let (sweeps, fits) = fit_geometry(&g, geometry, objective, parity, max_error)?;
    let written = match plot {
        Some(dir) => crate::plot::write_hinge_plots(dir, &sweeps.hinges, &fits)
            .map_err(|e| CliError(e.to_string()))?,
        None => Vec::new(),
    };
    if json {
        let mut s = serde_json::to_string_pretty(&FitsJson { fits: &fits })
            .map_err(|e| CliError(e.to_string()))?;
        s.push('\n');
        Ok(s)
    } else {
        let mut out = table(&fits);
        for p in written {
            let _ = writeln!(out, "wrote {}", p.display());
        }
        Ok(out)
    }
}

/// `µm/rad^i`, the unit of the coefficient of θ^i when ε is in µm.
fn coefficient_unit(i: usize) -> String {
    match i {
        0 => "µm".to_string(),
        1 => "µm/rad".to_string(),
        _ => format!("µm/rad^{i}"),
    }
}

/// A length in m as nm: fixed point down to 1e-4 nm, so that the usual sub-nm errors
/// read at a glance, and in exponent form below that (a `--max-error` far below 1 nm).
fn nanometres(metres: f64) -> String {
    let nm = metres * 1e9;
    if nm == 0.0 || nm.abs() >= 1e-4 {
        format!("{nm:.4}")
    } else {
        format!("{nm:.3e}")
    }
}

fn parity_name(c: &PolyFit) -> &'static str {
    match c.parity {
        crate::hinge::polynomial::Parity::Any => "any",
        crate::hinge::polynomial::Parity::Odd => "odd",
        crate::hinge::polynomial::Parity::Even => "even",
    }
}

fn table(fits: &[HingeFit]) -> String {
    let mut out = String::new();
    for (n, f) in fits.iter().enumerate() {
        if n > 0 {
            out.push('\n');
        }
        let c = &f.components;
        let _ = writeln!(
            out,
            "hinge '{}' about {}: θ from {:.3}° to {:.3}°, {} samples, {} fit, max error {} nm, \
             discretisation error ≤ {:.1e}, segments per leaf {:?}",
            f.name,
            f.axis,
            f.range.0.to_degrees(),
            f.range.1.to_degrees(),
            c[0].samples,
            match c[0].objective {
                Objective::L2 => "least-squares (l2)",
                Objective::Linf => "minimax (linf)",
            },
            nanometres(f.max_error),
            f.discretisation_error,
            f.segments,
        );
        let row = |out: &mut String, label: &str, cells: [String; 3]| {
            let _ = writeln!(
                out,
                "  {label:<16} {:>17} {:>17} {:>17}",
                cells[0], cells[1], cells[2]
            );
        };
        row(&mut out, "", ["ε_x".into(), "ε_y".into(), "ε_z".into()]);
        row(
            &mut out,
            "degree",
            c.each_ref().map(|c| c.degree.to_string()),
        );
        row(
            &mut out,
            "parity",
            c.each_ref().map(|c| parity_name(c).into()),
        );
        row(
            &mut out,
            "RMS error [nm]",
            c.each_ref().map(|c| nanometres(c.rms_error)),
        );
        row(
            &mut out,
            "max error [nm]",
            c.each_ref().map(|c| nanometres(c.max_error)),
        );
        let top = c.iter().map(|c| c.degree).max().unwrap_or(0);
        for i in 0..=top {
            row(
                &mut out,
                &format!("c{i} [{}]", coefficient_unit(i)),
                c.each_ref().map(|c| match c.coefficients.get(i) {
                    // µm/rad^i from m/rad^i
                    Some(v) => format!("{:.9e}", v * 1e6),
                    None => "-".into(),
                }),
            );
        }
    }
    out
}
