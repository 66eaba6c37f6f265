//! `flexfit plan-poses`: choose calibration poses from a candidate grid of the workspace
//! that keep the spot on both PSDs and maximise the smallest singular value (or the
//! determinant) of the weighted identification Jacobian; compare with the paper
//! trajectory.

use super::calibrate::nominal_manipulator;
use super::meas_file::write_atomic;
use super::simulate::{PAPER_ANGLE, PAPER_HALF, SetupArg};
use super::{CliError, DEFAULT_GEOMETRY, load_geometry};
use crate::calibration::setup::{Setup, SetupKind};
use crate::calibration::{
    Decomposition, GeometricErrors, Identification, Measurement, Options, PlanCriterion, Selection,
    observability, optimal_weights, paper_trajectory, plan_poses,
};
use flexfit_kinematics::{Manipulator, Model, Pose};
use serde_json::json;
use std::fmt::Write as _;
use std::path::Path;

/// `--criterion` as the command line spells it.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum CriterionArg {
    /// Maximise the smallest singular value (E-optimal).
    MinSv,
    /// Maximise log det(Φᵀ W² Φ) (D-optimal).
    LogDet,
}

/// The arguments of `flexfit plan-poses`.
#[derive(Debug, Clone, Copy)]
pub struct Args<'a> {
    /// Number of poses to choose.
    pub count: usize,
    /// Comma-separated ERRORS.toml keys.
    pub params: &'a str,
    /// The criterion.
    pub criterion: CriterionArg,
    /// Margin kept between the nominal spot and each PSD's edge, m.
    pub margin: f64,
    /// The geometry file.
    pub geometry: Option<&'a Path>,
    /// Pose file to write.
    pub out: Option<&'a Path>,
    /// JSON output.
    pub json: bool,
    /// The measurement set-up.
    pub setup: SetupArg,
}

/// The candidate grid: x, y at −, 0, + the workspace half range, a, b at five levels
/// over ± the half range, c at −, 0, +; z = 0.
fn candidates(g: &flexfit_reference::geometry::Geometry) -> Vec<Pose> {
    let w = g.workspace().half_ranges();
    let mut out = Vec::new();
    for x in [-1.0, 0.0, 1.0] {
        for y in [-1.0, 0.0, 1.0] {
            for a in [-1.0, -0.5, 0.0, 0.5, 1.0] {
                for b in [-1.0, -0.5, 0.0, 0.5, 1.0] {
                    for c in [-1.0, 0.0, 1.0] {
                        out.push(Pose::new(
                            x * w[0],
                            y * w[1],
                            0.0,
                            a * w[3],
                            b * w[4],
                            c * w[5],
                        ));
                    }
                }
            }
        }
    }
    out
}

/// Noise-free nominal measurements of the poses whose spot stays `margin` inside both
/// PSDs (and PSD 3 for the six-DOF set-up; others are dropped).
fn nominal_measurements(
    m: &Manipulator,
    setup: &Setup,
    poses: &[Pose],
    margin: f64,
) -> Vec<Measurement> {
    let mut strict = *setup;
    strict.half_size = setup.half_size - margin;
    if let Some(t) = strict.third.as_mut() {
        t.half_size -= margin;
    }
    poses
        .iter()
        .filter_map(|p| {
            let q = m.inverse(Model::ImprovedDh, p).ok()?;
            let attained = m.forward(Model::ImprovedDh, &q).ok()?;
            strict.all_readings(&attained).ok()?;
            let readings = setup.readings(&attained).ok()?;
            let readings3 = match setup.third {
                Some(_) => Some(setup.readings3(&attained).ok()?),
                None => None,
            };
            Some(Measurement {
                commanded: *p,
                setpoints: q,
                readings,
                readings3,
            })
        })
        .collect()
}

/// Runs the planning; returns the table or JSON.
pub fn run(args: &Args) -> Result<String, CliError> {
    if !(args.margin.is_finite() && args.margin >= 0.0) {
        return Err(CliError(format!(
            "--margin must be a finite number of metres ≥ 0, got {}",
            args.margin
        )));
    }
    let gpath = args.geometry.unwrap_or(Path::new(DEFAULT_GEOMETRY));
    let g = load_geometry(gpath)?;
    let spec = g.measurement().ok_or_else(|| {
        CliError(format!(
            "{}: no [measurement] table: the set-up is needed",
            gpath.display()
        ))
    })?;
    let setup = Setup::from_spec(spec).with_kind(args.setup.kind());
    let kind = setup.kind();
    if args.margin >= setup.half_size {
        return Err(CliError(format!(
            "--margin {} m leaves nothing of the ±{} m PSD area",
            args.margin, setup.half_size
        )));
    }
    let keys: Vec<&str> = args.params.split(',').collect();
    let selection = Selection::from_keys(&keys).map_err(|e| CliError(format!("--params: {e}")))?;
    let nominal = nominal_manipulator(&g, gpath)?;
    let started = std::time::Instant::now();
    let grid = candidates(&g);
    let cand = nominal_measurements(&nominal, &setup, &grid, args.margin);
    if cand.len() < args.count {
        return Err(CliError(format!(
            "only {} of the {} candidate poses keep the spot {} mm inside both PSDs; ask for \
             fewer poses or a smaller --margin",
            cand.len(),
            grid.len(),
            args.margin * 1e3
        )));
    }
    let paper_poses = paper_trajectory(PAPER_HALF, PAPER_ANGLE);
    // The paper trajectory without margin (its ±45 mrad poses are 24 µm from the edge).
    let paper = nominal_measurements(&nominal, &setup, &paper_poses, 0.0);
    let p0 = GeometricErrors::default();
    let step = Options::default().step_factor;
    let err = |e: crate::calibration::CalibrationError| CliError(e.to_string());
    let paper_problem = Identification::new(
        &nominal,
        Model::ImprovedDh,
        setup,
        selection.clone(),
        &paper,
    )
    .map_err(err)?;
    let paper_phi = paper_problem.jacobian(&p0, step).map_err(err)?;
    // One set of weights for both, those that are best for the paper trajectory.
    let weights = optimal_weights(&paper_phi, kind, &selection);
    let paper_dec =
        Decomposition::of(&paper_problem.weighted(&paper_phi, &weights)).map_err(err)?;
    let problem = Identification::new(&nominal, Model::ImprovedDh, setup, selection.clone(), &cand)
        .map_err(err)?;
    let blocks = problem.weighted_blocks(&p0, &weights, step).map_err(err)?;
    let criterion = match args.criterion {
        CriterionArg::MinSv => PlanCriterion::MinSingularValue,
        CriterionArg::LogDet => PlanCriterion::LogDet,
    };
    let plan = plan_poses(&blocks, args.count, criterion)
        .map_err(|e| CliError(format!("--count {}: {e}", args.count)))?;
    let chosen: Vec<Pose> = plan.chosen.iter().map(|&i| cand[i].commanded).collect();
    // The chosen set with its own optimal weights, like the paper's.
    let chosen_meas: Vec<Measurement> = plan.chosen.iter().map(|&i| cand[i]).collect();
    let own = Identification::new(
        &nominal,
        Model::ImprovedDh,
        setup,
        selection.clone(),
        &chosen_meas,
    )
    .map_err(err)?;
    let own_phi = own.jacobian(&p0, step).map_err(err)?;
    let own_w = optimal_weights(&own_phi, kind, &selection);
    let own_dec = Decomposition::of(&own.weighted(&own_phi, &own_w)).map_err(err)?;
    let elapsed = started.elapsed().as_secs_f64();
    if let Some(out) = args.out {
        let mut s = String::from("x,y,z,a,b,c\n");
        for p in &chosen {
            let v = p.to_array();
            let _ = writeln!(
                s,
                "{}",
                v.iter()
                    .map(|x| format!("{x:e}"))
                    .collect::<Vec<_>>()
                    .join(",")
            );
        }
        write_atomic(out, s.as_bytes())?;
    }
    let paper_cond = paper_dec.condition_number();
    if args.json {
        let value = json!({
            "criterion": format!("{:?}", criterion),
            "setup": kind.name(),
            "candidates": cand.len(),
            "grid": grid.len(),
            "poses": chosen.iter().map(|p| p.to_array()).collect::<Vec<_>>(),
            "singular_values": plan.singular_values,
            "condition_number": plan.condition_number,
            "condition_number_own_weights": own_dec.condition_number(),
            "observability": observability(&plan.singular_values, chosen.len()),
            "exchanges": plan.exchanges,
            "weights": {"translation": weights.translation, "columns": weights.kinds.iter().map(|(k, w)| (format!("{k:?}"), *w)).collect::<Vec<_>>()},
            "paper": {
                "poses": paper.len(),
                "singular_values": paper_dec.s,
                "condition_number": paper_cond,
                "observability": observability(&paper_dec.s, paper.len()),
            },
            "time": elapsed,
        });
        let mut s = serde_json::to_string_pretty(&value).map_err(|e| CliError(e.to_string()))?;
        s.push('\n');
        return Ok(s);
    }
    let mut o = String::new();
    let _ = writeln!(
        o,
        "{} of {} grid poses keep the spot {:.3} mm inside {} ({} set-up); chose {} by {:?} (greedy, then {} exchanges)",
        cand.len(),
        grid.len(),
        args.margin * 1e3,
        if kind == SetupKind::SixDof {
            "all three PSDs"
        } else {
            "both PSDs"
        },
        kind.name(),
        chosen.len(),
        criterion,
        plan.exchanges
    );
    let _ = writeln!(
        o,
        "weights (optimal for the paper trajectory, used for both): x, y rows {:.4} rad/m; {}",
        weights.translation,
        weights
            .kinds
            .iter()
            .map(|(k, w)| format!("{k:?} {w:.4}"))
            .collect::<Vec<_>>()
            .join(", ")
    );
    let _ = writeln!(
        o,
        "  {:>4} {:>10} {:>10} {:>10} {:>10} {:>10} {:>10}",
        "pose", "x [mm]", "y [mm]", "z [mm]", "a [mrad]", "b [mrad]", "c [mrad]"
    );
    for (i, p) in chosen.iter().enumerate() {
        let _ = write!(o, "  {:>4}", i + 1);
        for v in p.to_array() {
            let _ = write!(o, " {:>10.4}", v * 1e3);
        }
        o.push('\n');
    }
    let po = observability(&paper_dec.s, paper.len());
    let co = observability(&plan.singular_values, chosen.len());
    let _ = writeln!(
        o,
        "\n  {:<28} {:>6} {:>12} {:>12} {:>12} {:>12}",
        "", "poses", "cond", "σ_min", "O1", "O4"
    );
    let _ = writeln!(
        o,
        "  {:<28} {:>6} {:>12.3} {:>12.5e} {:>12.5e} {:>12.5e}",
        "plan",
        chosen.len(),
        plan.condition_number,
        plan.singular_values.last().copied().unwrap_or(0.0),
        co.o1,
        co.o4
    );
    let _ = writeln!(
        o,
        "  {:<28} {:>6} {:>12.3} {:>12.5e} {:>12.5e} {:>12.5e}",
        "paper trajectory (±45 mrad)",
        paper.len(),
        paper_cond,
        paper_dec.s.last().copied().unwrap_or(0.0),
        po.o1,
        po.o4
    );
    let _ = writeln!(
        o,
        "plan with its own optimal weights: condition number {:.3}",
        own_dec.condition_number()
    );
    if let Some(out) = args.out {
        let _ = writeln!(o, "wrote the poses to {}", out.display());
    }
    let _ = writeln!(o, "time: {elapsed:.3} s");
    Ok(o)
}
