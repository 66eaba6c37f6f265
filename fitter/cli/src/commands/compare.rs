//! `flexfit compare`: every kinematic model against the full flexure model.

use super::{CliError, load_geometry};
use crate::compare::{Comparison, StandardModels, Stats, compare};
use crate::hinge::fit::ParityChoice;
use crate::hinge::polynomial::Objective;
use flexfit_reference::geometry::fnv1a64;
use std::fmt::Write;
use std::path::Path;

/// Runs the comparison and formats it; with `plot` also writes one SVG per model there
/// (the paths are reported on stderr, so that stdout stays the table or the JSON).
pub fn run(path: &Path, json: bool, plot: Option<&Path>) -> Result<String, CliError> {
    let g = load_geometry(path)?;
    let (_, fits) =
        super::fit::fit_geometry(&g, path, Objective::L2, ParityChoice::Geometry, None)?;
    let mut models =
        StandardModels::new(&g, &fits).map_err(|e| CliError(format!("{}: {e}", path.display())))?;
    let bytes = std::fs::read(path)
        .map_err(|e| CliError(format!("{}: cannot read: {e}", path.display())))?;
    let hash = fnv1a64(&bytes);
    if hash != flexfit_generated::GEOMETRY_HASH {
        eprintln!(
            "{}: not the geometry flexfit-generated was made from (hash 0x{hash:016x}, the \
             crate's 0x{:016x}): no `generated` row",
            path.display(),
            flexfit_generated::GEOMETRY_HASH
        );
        models = models.without_generated();
    }
    let candidates = models.candidates();
    let c = compare(&g, &candidates).map_err(|e| CliError(format!("{}: {e}", path.display())))?;
    if let Some(dir) = plot {
        for p in crate::plot::write_compare_plots(dir, &c).map_err(|e| CliError(e.to_string()))? {
            eprintln!("wrote {}", p.display());
        }
    }
    if json {
        let mut s = serde_json::to_string_pretty(&c).map_err(|e| CliError(e.to_string()))?;
        s.push('\n');
        Ok(s)
    } else {
        Ok(table(&c, true))
    }
}

fn row(out: &mut String, part: &str, s: &Stats) {
    let p = s.worst_pose;
    let _ = writeln!(
        out,
        "  {part:<13} {:>12.4} {:>12.4} {:>9.3} {:>9.3}   arm {} at ({:.2}, {:.2}, {:.2}) mm, ({:.1}, {:.1}, {:.1}) mrad",
        s.max * 1e6,
        s.mean * 1e6,
        s.max_percent,
        s.mean_percent,
        s.worst_arm,
        p[0] * 1e3,
        p[1] * 1e3,
        p[2] * 1e3,
        p[3] * 1e3,
        p[4] * 1e3,
        p[5] * 1e3
    );
}

/// The comparison as a table; `timings` adds the measured times (left out of snapshots).
pub fn table(c: &Comparison, timings: bool) -> String {
    let mut out = String::new();
    let _ = writeln!(
        out,
        "{} poses; reference: full flexure model (78 members), discretisation error ≤ {:.1e}",
        c.poses.len(),
        c.reference_discretisation_error
    );
    let _ = writeln!(
        out,
        "stroke per arm [µm]: {}",
        c.stroke
            .iter()
            .map(|s| format!("{:.3}", s * 1e6))
            .collect::<Vec<_>>()
            .join(", ")
    );
    if timings {
        let _ = writeln!(
            out,
            "reference inverse: {:.3} ms per pose (warm-started along the grid)",
            c.reference_time_per_pose * 1e3
        );
    }
    for m in &c.models {
        let _ = write!(out, "\n{}", m.model);
        if m.failures > 0 {
            let _ = write!(out, " ({} poses failed)", m.failures);
        }
        if timings {
            let _ = write!(
                out,
                ": {:.3} µs per pose, reference / model = {:.0}",
                m.time_per_pose * 1e6,
                c.reference_time_per_pose / m.time_per_pose.max(1e-12)
            );
        }
        out.push('\n');
        let _ = writeln!(
            out,
            "  {:<13} {:>12} {:>12} {:>9} {:>9}   worst",
            "", "max [µm]", "mean [µm]", "max [%]", "mean [%]"
        );
        row(&mut out, "translations", &m.translations);
        row(&mut out, "rotations", &m.rotations);
        row(&mut out, "all", &m.all);
    }
    out
}
