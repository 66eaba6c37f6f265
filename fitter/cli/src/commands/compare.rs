//! `flexfit compare`: every kinematic model against the full flexure model, and for a
//! design whose load correction misses the accuracy goal the set-point map fitted to the
//! full flexure model.

use crate::error::CliError;
use crate::model::{ConstantsArg, DEFAULT_GEOMETRY, build_model, read_geometry};
use crate::output::{Report, emit, write_folder};
use flexfit_fitter::compare::{Comparison, Stats, candidates, compare, standard_models};
use flexfit_fitter::nominal::set_point_map::choice::crate_inverse;
use flexfit_fitter::nominal::set_point_map::flexure_model::{self, FLEXURE_MODEL_GOAL};
use flexfit_fitter::nominal::{Constants, ModelKind, Nominal};
use flexfit_reference::geometry::Geometry;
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
    let mut c = compare(&g.geometry, &candidates(&models))
        .map_err(|e| CliError::fail(format!("{}: {e}", args.geometry.display())))?;
    flexure_map_row(&g.geometry, &loaded, &mut c);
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

/// Where the improved model with its load correction misses the accuracy goal, the row
/// `flexure-map`: the set-point map fitted to the full flexure model, which `cargo xtask
/// regenerate` gives such a design's crate where it is the more accurate (what it
/// measured goes to stderr).
fn flexure_map_row(geometry: &Geometry, loaded: &Nominal, c: &mut Comparison) {
    let name = ModelKind::ImprovedDhLoad.name();
    let Some(improved) = c.models.iter().find(|m| m.model == name) else {
        return;
    };
    if improved.failures == 0 && improved.all.max <= FLEXURE_MODEL_GOAL {
        return;
    }
    eprintln!(
        "{name} is {:.3} µm off, beyond the {:.1} µm goal: fitting the set-point map to the full flexure model, as the generator does for this design (its crate gets the more accurate of this map and the improved model's)",
        improved.all.max * 1e6,
        FLEXURE_MODEL_GOAL * 1e6
    );
    let m = &loaded.manipulator;
    match flexure_model::fit(geometry, m, &c.solved()) {
        Ok(f) => {
            if let Some(best) = &f.best {
                eprintln!(
                    "flexure-map: {} terms per arm, {} reference solves, worst {:.2} nm over the grid and {:.2} nm over its checks{}; largest leaf compression {:.2} × pi^2 EI/L^2 (arm {})",
                    best.coefficients.len(),
                    f.solves,
                    f.grid_error * 1e9,
                    best.max_error * 1e9,
                    if f.map.is_some() {
                        ""
                    } else {
                        " (no candidate met its target)"
                    },
                    f.compression.ratio,
                    f.compression.arm
                );
                c.add_model("flexure-map", |p| crate_inverse(m, loaded, Some(best), p));
            }
        }
        Err(e) => eprintln!("no set-point map could be fitted to the full flexure model: {e}"),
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
