//! `flexfit hinge`: sweep the hinges of a geometry.

use super::{CliError, load_geometry};
use crate::hinge::sweep::{Sweeps, sweep_all};
use std::fmt::Write;
use std::io::IsTerminal;
use std::path::Path;

/// Runs the sweep and formats it.
pub fn run(
    geometry: &Path,
    hinge: Option<&str>,
    range_deg: f64,
    points: usize,
    json: bool,
) -> Result<String, CliError> {
    let g = load_geometry(geometry)?;
    if !(range_deg.is_finite() && range_deg > 0.0 && range_deg < 90.0) {
        return Err(CliError(format!(
            "--range-deg must lie in (0, 90), got {range_deg}"
        )));
    }
    if points < 3 || points.is_multiple_of(2) || points > 100_001 {
        return Err(CliError(format!(
            "--points must be odd, at least 3 (so that θ = 0 is a sample) and at most 100001, got {points}"
        )));
    }
    let sweeps = sweep_all(
        &g,
        hinge,
        range_deg.to_radians(),
        points,
        std::io::stderr().is_terminal(),
    )
    .map_err(|e| CliError(format!("{}: {e}", geometry.display())))?;
    if json {
        let mut s = serde_json::to_string_pretty(&sweeps).map_err(|e| CliError(e.to_string()))?;
        s.push('\n');
        Ok(s)
    } else {
        Ok(table(&sweeps))
    }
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
