//! `flexfit design`: what a flexure designer checks of a geometry: the mirror's
//! stiffness, the actuation stiffness, the actuator forces, the stresses and the
//! eigenfrequencies.

use crate::error::CliError;
use crate::model::{DEFAULT_GEOMETRY, read_geometry};
use crate::output::{Report, emit, write_folder};
use flexfit_fitter::design::stiffness::{PoseStiffness, Principal};
use flexfit_fitter::design::{Design, MemberStress, analyse};
use flexfit_reference::solve::SolverOptions;
use serde::Serialize;
use std::fmt::Write as _;
use std::io::Write;
use std::path::PathBuf;

/// `flexfit design [--geometry FILE] [--json] [--plot DIR]`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// The geometry file.
    #[arg(long, default_value = DEFAULT_GEOMETRY)]
    geometry: PathBuf,
    /// Print JSON instead of tables.
    #[arg(long)]
    json: bool,
    /// Write SVG maps of the largest stress and actuator force over x, y of the grid
    /// into this folder.
    #[arg(long, value_name = "DIR")]
    plot: Option<PathBuf>,
}

/// The report, SI units.
#[derive(Serialize)]
#[serde(transparent)]
struct Designed(Design);

/// Analyses the geometry and reports.
pub fn run(args: &Args, out: &mut dyn Write) -> Result<(), CliError> {
    let g = read_geometry(Some(&args.geometry))?;
    let design = analyse(&g.geometry, SolverOptions::default())
        .map_err(|e| CliError::fail(format!("{}: {e}", args.geometry.display())))?;
    if let Some(dir) = &args.plot {
        let plots = flexfit_fitter::plot::design::design_plots(&design)
            .map_err(|e| CliError::fail(e.to_string()))?;
        for p in write_folder(dir, "--plot", &plots)? {
            eprintln!("wrote {}", p.display());
        }
    }
    emit(&Designed(design), args.json, out)
}

impl Report for Designed {
    fn table(&self) -> String {
        table(&self.0)
    }
}

fn pose(p: &[f64; 6]) -> String {
    format!(
        "({:.2}, {:.2}, {:.2}) mm, ({:.1}, {:.1}, {:.1}) mrad",
        p[0] * 1e3,
        p[1] * 1e3,
        p[2] * 1e3,
        p[3] * 1e3,
        p[4] * 1e3,
        p[5] * 1e3
    )
}

fn direction(d: &[f64; 3]) -> String {
    format!("({:+.3}, {:+.3}, {:+.3})", d[0], d[1], d[2])
}

fn principal(out: &mut String, what: &str, unit: &str, scale: f64, p: &Principal) {
    let _ = writeln!(
        out,
        "  {what} [{unit}]: softest {:.4e} along {}, {:.4e} along {}, stiffest {:.4e} along {}",
        p.values[0] * scale,
        direction(&p.directions[0]),
        p.values[1] * scale,
        direction(&p.directions[1]),
        p.values[2] * scale,
        direction(&p.directions[2]),
    );
}

fn stiffness(out: &mut String, s: &PoseStiffness) {
    principal(out, "translational", "N/µm", 1e-6, &s.translational);
    principal(out, "rotational", "N m/mrad", 1e-3, &s.rotational);
}

fn member(m: &MemberStress) -> String {
    match (m.hinge, &m.hinge_type, m.leaf) {
        (Some(h), Some(t), Some(l)) => format!("arm {}, hinge {h} ({t}), leaf {l}", m.arm),
        _ => format!("arm {}, torsion link", m.arm),
    }
}

fn table(d: &Design) -> String {
    let mut out = String::new();
    let _ = writeln!(
        out,
        "mirror stiffness at its centre, actuators held ({})",
        d.stiffness.method
    );
    let _ = writeln!(out, "neutral pose:");
    let _ = writeln!(
        out,
        "  {:>12} {:>12} {:>12} {:>12} {:>12} {:>12}   (N/m, N/rad; N m/m, N m/rad)",
        "ux", "uy", "uz", "rx", "ry", "rz"
    );
    for row in &d.stiffness.neutral.matrix {
        let _ = writeln!(
            out,
            "  {}",
            row.iter()
                .map(|v| format!("{v:>12.4e}"))
                .collect::<Vec<_>>()
                .join(" ")
        );
    }
    stiffness(&mut out, &d.stiffness.neutral);
    let softest = d
        .stiffness
        .corners
        .iter()
        .min_by(|a, b| a.translational.values[0].total_cmp(&b.translational.values[0]));
    let softest_rot = d
        .stiffness
        .corners
        .iter()
        .min_by(|a, b| a.rotational.values[0].total_cmp(&b.rotational.values[0]));
    let _ = writeln!(out, "{} workspace corners:", d.stiffness.corners.len());
    if let (Some(t), Some(r)) = (softest, softest_rot) {
        let _ = writeln!(
            out,
            "  softest translation {:.4e} N/µm at {}; softest rotation {:.4e} N m/mrad at {}",
            t.translational.values[0] * 1e-6,
            pose(&t.pose),
            r.rotational.values[0] * 1e-3,
            pose(&r.pose)
        );
    }
    let _ = writeln!(
        out,
        "\nactuation stiffness (mirror free) [N/µm]: {}",
        d.actuation_stiffness
            .iter()
            .map(|a| format!("{:.6}", a.value * 1e-6))
            .collect::<Vec<_>>()
            .join(", ")
    );
    let _ = writeln!(out, "\nactuator forces over {} poses:", d.grid.len());
    for a in &d.actuator_forces.per_arm {
        let _ = writeln!(
            out,
            "  arm {}: max |F| = {:.4} N at {}",
            a.arm,
            a.force.abs(),
            pose(&a.pose)
        );
    }
    let _ = writeln!(
        out,
        "\nstress (von Mises: axial, bending, torsional shear) over the grid, {} members:",
        d.stress.members.len()
    );
    let m = &d.stress.max;
    let _ = writeln!(
        out,
        "  largest {:.2} MPa in {} at {}",
        m.stress * 1e-6,
        member(m),
        pose(&m.pose)
    );
    if let Some(leaf) = d
        .stress
        .members
        .iter()
        .filter(|m| m.part == "leaf")
        .max_by(|a, b| a.stress.total_cmp(&b.stress))
    {
        let _ = writeln!(
            out,
            "  largest in a leaf {:.2} MPa in {} at {}",
            leaf.stress * 1e-6,
            member(leaf),
            pose(&leaf.pose)
        );
    }
    if let Some(s) = &d.stress.min_safety {
        let _ = writeln!(
            out,
            "  smallest safety factor {:.2} (allowable {:.0} MPa) in {} at {}",
            s.safety_factor.unwrap_or(f64::NAN),
            s.allowable.unwrap_or(f64::NAN) * 1e-6,
            member(s),
            pose(&s.pose)
        );
    }
    let _ = writeln!(out, "\nhinge types at rest:");
    for h in &d.hinges {
        let _ = writeln!(
            out,
            "  {}: rotational stiffness {:.6e} N m/rad",
            h.name, h.rotational
        );
    }
    let _ = writeln!(out, "\nmasses:");
    match (d.mass.mirror, d.mass.arms) {
        (Some(m), Some(a)) => {
            let _ = writeln!(
                out,
                "  mirror {:.2} g, arms' flexible members {:.3} g ({:.2} % of the mirror's)",
                m * 1e3,
                a * 1e3,
                100.0 * a / m
            );
        }
        (m, a) => {
            let _ = writeln!(
                out,
                "  mirror {}, arms' flexible members {}",
                m.map_or("not given".to_owned(), |m| format!("{:.2} g", m * 1e3)),
                a.map_or("not known".to_owned(), |a| format!("{:.3} g", a * 1e3))
            );
        }
    }
    if let Some(modes) = &d.modes {
        let _ = writeln!(
            out,
            "\neigenfrequencies (rigid mirror on massless arms, neutral pose):"
        );
        for (i, md) in modes.iter().enumerate() {
            let _ = writeln!(
                out,
                "  {}: {:>10.2} Hz  mostly {}  shape (u [m], r·ρ [m]) ({})",
                i + 1,
                md.frequency,
                md.dominant,
                md.shape
                    .iter()
                    .map(|v| format!("{v:+.3}"))
                    .collect::<Vec<_>>()
                    .join(", ")
            );
        }
    }
    for n in &d.notes {
        let _ = writeln!(out, "note: {n}");
    }
    out
}
