//! `flexfit compare`: every kinematic model against the full flexure model.

use crate::error::CliError;
use crate::model::{ConstantsArg, DEFAULT_GEOMETRY, build_model, read_geometry};
use crate::output::{Report, emit, write_folder};
use flexfit_fitter::compare::{Comparison, Stats, candidates, compare, standard_models};
use flexfit_fitter::nominal::{Constants, ModelKind};
use serde::Serialize;
use std::fmt::Write as _;
use std::io::Write;
use std::path::PathBuf;

/// `flexfit compare [--geometry FILE] [--constants auto|generated|fit] [--json] [--plot DIR]`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// The geometry file.
    #[arg(long, default_value = DEFAULT_GEOMETRY)]
    geometry: PathBuf,
    /// Where the pivot shifts and the load correction come from.
    #[arg(long, value_enum, default_value_t = ConstantsArg::Auto)]
    constants: ConstantsArg,
    /// Print JSON (SI units) instead of a table.
    #[arg(long)]
    json: bool,
    /// Also write one SVG per model of its error over the xy plane,
    /// DIR/compare_<model>.svg (DIR is created if needed).
    #[arg(long, value_name = "DIR")]
    plot: Option<PathBuf>,
}

/// The comparison (SI units) with the source of the models' constants.
#[derive(Serialize)]
struct Compared {
    #[serde(flatten)]
    comparison: Comparison,
    /// How the corrected models were built: where their parts came from.
    constants: String,
}

impl Report for Compared {
    fn table(&self) -> String {
        format!(
            "models: {}\n{}",
            self.constants,
            table(&self.comparison, true)
        )
    }
}

/// Runs the comparison and reports it; with `--plot` also writes one SVG per model
/// (the paths are reported on stderr, so that stdout stays the table or the JSON).
pub fn run(args: &Args, out: &mut dyn Write) -> Result<(), CliError> {
    let g = read_geometry(Some(&args.geometry))?;
    let loaded = build_model(&g, ModelKind::ImprovedDhLoad, args.constants.into())?;
    // the generated crate's own row, for the geometry it was generated from
    let generated = if g.hash == flexfit_generated::GEOMETRY_HASH {
        Some(build_model(
            &g,
            ModelKind::ImprovedDhLoad,
            Constants::Generated,
        )?)
    } else {
        eprintln!(
            "{}: not the geometry flexfit-generated was made from (hash 0x{:016x}, the \
             crate's 0x{:016x}): no `generated` row",
            args.geometry.display(),
            g.hash,
            flexfit_generated::GEOMETRY_HASH
        );
        None
    };
    let models = standard_models(&loaded, generated.as_ref());
    let c = compare(&g.geometry, &candidates(&models))
        .map_err(|e| CliError::fail(format!("{}: {e}", args.geometry.display())))?;
    if let Some(dir) = &args.plot {
        let plots =
            flexfit_fitter::plot::compare_plots(&c).map_err(|e| CliError::fail(e.to_string()))?;
        for p in write_folder(dir, "--plot", &plots)? {
            eprintln!("wrote {}", p.display());
        }
    }
    emit(
        &Compared {
            comparison: c,
            constants: loaded.description(),
        },
        args.json,
        out,
    )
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
        "{} poses; reference: full flexure model ({} members), discretisation error ≤ {:.1e}",
        c.poses.len(),
        c.reference_members,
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
