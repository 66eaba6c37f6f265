//! `flexfit hinge`: sweep the hinges of a geometry.

use crate::error::CliError;
use crate::model::{DEFAULT_GEOMETRY, read_geometry};
use crate::output::{Report, emit};
use flexfit_fitter::hinge::sweep::{Sweeps, sweep_all};
use serde::Serialize;
use std::fmt::Write as _;
use std::io::{IsTerminal, Write};
use std::path::PathBuf;

/// Most angles of a sweep (`--points`, and the geometry's `[fit] points`).
pub const MAX_POINTS: usize = 100_001;

/// `flexfit hinge [--geometry FILE] [--hinge NAME] [--range-deg 20] [--points 81] [--json]`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// The geometry file.
    #[arg(long, default_value = DEFAULT_GEOMETRY)]
    geometry: PathBuf,
    /// Only this hinge type.
    #[arg(long)]
    hinge: Option<String>,
    /// Half range of the sweep, degrees.
    #[arg(long, default_value_t = 20.0)]
    range_deg: f64,
    /// Number of angles (odd, so that 0 is one of them; at most 100001).
    #[arg(long, default_value_t = 81)]
    points: usize,
    /// Print JSON (SI units) instead of a table.
    #[arg(long)]
    json: bool,
}

/// The sweeps (SI units).
#[derive(Serialize)]
#[serde(transparent)]
struct Swept(Sweeps);

impl Report for Swept {
    fn table(&self) -> String {
        table(&self.0)
    }
}

/// Runs the sweep and reports it.
pub fn run(args: &Args, out: &mut dyn Write) -> Result<(), CliError> {
    let g = read_geometry(Some(&args.geometry))?;
    let range_deg = args.range_deg;
    if !(range_deg.is_finite() && range_deg > 0.0 && range_deg < 90.0) {
        return Err(CliError::fail(format!(
            "--range-deg must lie in (0, 90), got {range_deg}"
        )));
    }
    let points = args.points;
    if points < 3 || points.is_multiple_of(2) || points > MAX_POINTS {
        return Err(CliError::fail(format!(
            "--points must be odd, at least 3 (so that θ = 0 is a sample) and at most {MAX_POINTS}, got {points}"
        )));
    }
    let sweeps = sweep_all(
        &g.geometry,
        args.hinge.as_deref(),
        range_deg.to_radians(),
        points,
        std::io::stderr().is_terminal(),
    )
    .map_err(|e| CliError::fail(format!("{}: {e}", args.geometry.display())))?;
    emit(&Swept(sweeps), args.json, out)
}

fn table(sweeps: &Sweeps) -> String {
    let mut out = String::new();
    for h in &sweeps.hinges {
        let _ = writeln!(
            out,
            "hinge '{}' about {}: leaf length {:.6} mm, {} angles, discretisation error ≤ {:.1e}",
            h.name,
            h.axis,
            h.leaf_length * 1e3,
            h.samples.len(),
            h.discretisation_error
        );
        let _ = writeln!(
            out,
            "{:>10} {:>14} {:>14} {:>14} {:>14} {:>14} {:>12} {:>10}",
            "θ [°]",
            "εx [µm]",
            "εy [µm]",
            "εz [µm]",
            "par1 [µrad]",
            "par2 [µrad]",
            "M [mN m]",
            "σ [MPa]"
        );
        for s in &h.samples {
            let _ = writeln!(
                out,
                "{:>10.4} {:>14.6} {:>14.6} {:>14.6} {:>14.6} {:>14.6} {:>12.6} {:>10.3}",
                s.theta.to_degrees(),
                s.eps[0] * 1e6,
                s.eps[1] * 1e6,
                s.eps[2] * 1e6,
                s.parasitic[0] * 1e6,
                s.parasitic[1] * 1e6,
                s.moment * 1e3,
                s.stress * 1e-6
            );
        }
    }
    out
}
