//! `flexfit fit`: sweep and fit the pivot shift of every distinct hinge of a geometry.

use crate::error::CliError;
use crate::model::{DEFAULT_GEOMETRY, read_geometry};
use crate::output::{Report, emit, write_folder};
use flexfit_fitter::hinge::fit::{HingeFit, ParityChoice, fit_geometry};
use flexfit_fitter::hinge::polynomial::{Objective, Parity, PolyFit};
use serde::Serialize;
use std::fmt::Write as _;
use std::io::{IsTerminal, Write};
use std::path::PathBuf;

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

/// `--parity` as the command line spells it.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum ParityArg {
    /// From the geometry: a hinge symmetric about its mid-height has an even shift along
    /// the arm and odd shifts across it.
    Geometry,
    /// No parity constraint.
    None,
}

impl From<ParityArg> for ParityChoice {
    fn from(p: ParityArg) -> Self {
        match p {
            ParityArg::Geometry => ParityChoice::Geometry,
            ParityArg::None => ParityChoice::None,
        }
    }
}

/// `flexfit fit [--geometry FILE] [--objective l2|linf] [--parity geometry|none]
/// [--max-error M] [--json] [--plot DIR]`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// The geometry file.
    #[arg(long, default_value = DEFAULT_GEOMETRY)]
    geometry: PathBuf,
    /// What the fit minimises: least squares (l2) or the worst-case error (linf).
    #[arg(long, value_enum, default_value_t = ObjectiveArg::L2)]
    objective: ObjectiveArg,
    /// Parity of each component: from the hinge's symmetry, or none imposed.
    #[arg(long, value_enum, default_value_t = ParityArg::Geometry)]
    parity: ParityArg,
    /// Worst-case fit error the automatic degree choice must reach, m
    /// [default: the geometry's fit.max_error].
    #[arg(long, value_name = "METRES", allow_hyphen_values = true)]
    max_error: Option<f64>,
    /// Print JSON (SI units) instead of a table.
    #[arg(long)]
    json: bool,
    /// Also write one SVG per hinge, DIR/<name>_<axis>.svg (DIR is created if needed).
    #[arg(long, value_name = "DIR")]
    plot: Option<PathBuf>,
}

/// `flexfit fit --json`: one fit per distinct hinge, SI units.
#[derive(Serialize)]
struct Fits {
    fits: Vec<HingeFit>,
    /// The plots written (not in the JSON, which is about the fits).
    #[serde(skip)]
    written: Vec<PathBuf>,
}

impl Report for Fits {
    fn table(&self) -> String {
        let mut out = table(&self.fits);
        for p in &self.written {
            let _ = writeln!(out, "wrote {}", p.display());
        }
        out
    }
}

/// Runs the sweeps and fits, writes the plots if asked, and reports the fits.
pub fn run(args: &Args, out: &mut dyn Write) -> Result<(), CliError> {
    let g = read_geometry(Some(&args.geometry))?;
    let max_error = args.max_error.unwrap_or(g.geometry.fit().max_error);
    // fit_auto would reject it too, but only after the sweeps and naming a hinge.
    if !(max_error.is_finite() && max_error > 0.0) {
        return Err(CliError::fail(format!(
            "--max-error must be a positive number of metres, got {max_error}"
        )));
    }
    let (sweeps, fits) = fit_geometry(
        &g.geometry,
        args.objective.into(),
        args.parity.into(),
        max_error,
        std::io::stderr().is_terminal(),
    )
    .map_err(|e| CliError::fail(format!("{}: {e}", args.geometry.display())))?;
    let written = match &args.plot {
        Some(dir) => {
            let plots = flexfit_fitter::plot::hinge_plots(&sweeps.hinges, &fits)
                .map_err(|e| CliError::fail(e.to_string()))?;
            write_folder(dir, "--plot", &plots)?
        }
        None => Vec::new(),
    };
    emit(&Fits { fits, written }, args.json, out)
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
        Parity::Any => "any",
        Parity::Odd => "odd",
        Parity::Even => "even",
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
