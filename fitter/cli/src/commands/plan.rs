//! `flexfit plan-poses`: choose calibration poses from a candidate grid of the workspace
//! that keep the spot on both PSDs and maximise the smallest singular value (or the
//! determinant) of the weighted identification Jacobian; compare with the paper
//! trajectory.

use super::calibrate::DEFAULT_PARAMS;
use super::simulate::{PAPER_ANGLE, PAPER_HALF, SetupArg};
use crate::error::CliError;
use crate::model::{NominalArgs, build_model, measurement_setup, read_geometry};
use crate::output::{Report, emit, write_atomic};
use flexfit_fitter::calibration::setup::{Setup, SetupKind};
use flexfit_fitter::calibration::{
    APPROACH_STEP, CalibrationError, Decomposition, GeometricErrors, Identification, Measurement,
    Observability, Options, PlanCriterion, Selection, both_directions, observability,
    optimal_weights, paper_trajectory, plan_poses,
};
use flexfit_fitter::nominal::Nominal;
use flexfit_kinematics::Pose;
use serde::Serialize;
use std::fmt::Write as _;
use std::io::Write;
use std::path::PathBuf;

/// `--criterion` as the command line spells it.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum CriterionArg {
    /// Maximise the smallest singular value (E-optimal).
    MinSv,
    /// Maximise log det(Φᵀ W² Φ) (D-optimal).
    LogDet,
}

/// Most poses a plan may have: the candidate grid's size.
pub const MAX_COUNT: usize = 675;

/// `flexfit plan-poses --count N [options]`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// Number of poses (at most the 675 of the candidate grid).
    #[arg(long)]
    count: usize,
    /// Parameters to estimate, comma-separated ERRORS.toml keys.
    #[arg(long, value_name = "LIST", default_value = DEFAULT_PARAMS)]
    params: String,
    /// What to maximise.
    #[arg(long, value_enum, default_value_t = CriterionArg::MinSv)]
    criterion: CriterionArg,
    /// Margin between the nominal spot and each PSD edge, m (room for the errors).
    #[arg(
        long,
        value_name = "METRES",
        default_value_t = 1e-3,
        allow_hyphen_values = true
    )]
    margin: f64,
    /// The geometry file [default: geometry/reference.toml].
    #[arg(long)]
    geometry: Option<PathBuf>,
    /// Write the poses (header `x,y,z,a,b,c`, for `flexfit simulate --poses`).
    #[arg(long, value_name = "POSES.csv")]
    out: Option<PathBuf>,
    /// Print JSON (SI units) instead of a table.
    #[arg(long)]
    json: bool,
    /// The measurement set-up the poses are planned for (six-dof: the spot must also
    /// stay on PSD 3, and z, c are measured).
    #[arg(long, value_enum, default_value_t = SetupArg::TwoPsd)]
    setup: SetupArg,
    /// Visit each chosen pose from both directions (for `--params …,backlash`): write
    /// before each pose an approach pose whose set-points are all 50 µm below it, then
    /// the pose, an approach pose 50 µm above, and the pose again (4 rows per pose).
    #[arg(long)]
    both_directions: bool,
    #[command(flatten)]
    nominal: NominalArgs,
}

#[derive(Serialize)]
struct WeightsJson {
    translation: f64,
    columns: Vec<(String, f64)>,
}

#[derive(Serialize)]
struct PaperJson {
    poses: usize,
    singular_values: Vec<f64>,
    condition_number: f64,
    observability: Observability,
}

/// The plan (SI units).
#[derive(Serialize)]
struct Planned {
    criterion: String,
    setup: &'static str,
    candidates: usize,
    grid: usize,
    poses: Vec<[f64; 6]>,
    singular_values: Vec<f64>,
    condition_number: f64,
    condition_number_own_weights: f64,
    observability: Observability,
    exchanges: usize,
    weights: WeightsJson,
    paper: PaperJson,
    time: f64,
    /// With `--both-directions`: the poses in the order written (approach poses
    /// included).
    #[serde(skip_serializing_if = "Option::is_none")]
    visits: Option<Vec<[f64; 6]>>,
    #[serde(skip)]
    margin: f64,
    #[serde(skip)]
    kind: SetupKind,
    #[serde(skip)]
    out: Option<PathBuf>,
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
    m: &Nominal,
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
            let q = m.inverse(p).ok()?;
            let attained = m.forward(&q).ok()?;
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

/// Runs the planning and reports it.
pub fn run(args: &Args, out: &mut dyn Write) -> Result<(), CliError> {
    if !(args.margin.is_finite() && args.margin >= 0.0) {
        return Err(CliError::fail(format!(
            "--margin must be a finite number of metres ≥ 0, got {}",
            args.margin
        )));
    }
    if args.count == 0 || args.count > MAX_COUNT {
        return Err(CliError::fail(format!(
            "--count {}: between 1 and the {MAX_COUNT} poses of the candidate grid",
            args.count
        )));
    }
    let g = read_geometry(args.geometry.as_deref())?;
    if let Some(o) = &args.out {
        crate::output::check_not_an_input(o, "--out", &[&g.path])?;
    }
    let spec = measurement_setup(&g)?;
    let setup = Setup::from_spec(spec).with_kind(args.setup.kind());
    let kind = setup.kind();
    if args.margin >= setup.half_size {
        return Err(CliError::fail(format!(
            "--margin {} m leaves nothing of the ±{} m PSD area",
            args.margin, setup.half_size
        )));
    }
    let keys: Vec<&str> = args.params.split(',').collect();
    let selection =
        Selection::from_keys(&keys).map_err(|e| CliError::fail(format!("--params: {e}")))?;
    let (model, constants) = args.nominal.resolve()?;
    let nominal = build_model(&g, model, constants)?;
    let started = std::time::Instant::now();
    let grid = candidates(&g.geometry);
    let cand = nominal_measurements(&nominal, &setup, &grid, args.margin);
    if cand.len() < args.count {
        return Err(CliError::fail(format!(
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
    let err = |e: CalibrationError| CliError::fail(e.to_string());
    let paper_problem =
        Identification::new(&nominal, setup, selection.clone(), &paper).map_err(err)?;
    let paper_phi = paper_problem.jacobian(&p0, step).map_err(err)?;
    // One set of weights for both, those that are best for the paper trajectory.
    let weights = optimal_weights(&paper_phi, kind, &selection);
    let paper_dec =
        Decomposition::of(&paper_problem.weighted(&paper_phi, &weights)).map_err(err)?;
    let problem = Identification::new(&nominal, setup, selection.clone(), &cand).map_err(err)?;
    let blocks = problem.weighted_blocks(&p0, &weights, step).map_err(err)?;
    let criterion = match args.criterion {
        CriterionArg::MinSv => PlanCriterion::MinSingularValue,
        CriterionArg::LogDet => PlanCriterion::LogDet,
    };
    let plan = plan_poses(&blocks, args.count, criterion)
        .map_err(|e| CliError::fail(format!("--count {}: {e}", args.count)))?;
    let chosen: Vec<Pose> = plan.chosen.iter().map(|&i| cand[i].commanded).collect();
    // The chosen set with its own optimal weights, like the paper's.
    let chosen_meas: Vec<Measurement> = plan.chosen.iter().map(|&i| cand[i]).collect();
    let own = Identification::new(&nominal, setup, selection.clone(), &chosen_meas).map_err(err)?;
    let own_phi = own.jacobian(&p0, step).map_err(err)?;
    let own_w = optimal_weights(&own_phi, kind, &selection);
    let own_dec = Decomposition::of(&own.weighted(&own_phi, &own_w)).map_err(err)?;
    let visits = if args.both_directions {
        let v = both_directions(&nominal, &chosen, APPROACH_STEP).map_err(err)?;
        // the approach poses are measured too: their spots must stay on the sensors
        let kept = nominal_measurements(&nominal, &setup, &v, 0.0);
        if kept.len() != v.len() {
            return Err(CliError::fail(format!(
                "--both-directions: {} of the approach poses take the spot off a PSD; use a \
                 larger --margin",
                v.len() - kept.len()
            )));
        }
        Some(v)
    } else {
        None
    };
    let elapsed = started.elapsed().as_secs_f64();
    if let Some(path) = &args.out {
        let mut s = String::from("x,y,z,a,b,c\n");
        for p in visits.as_ref().unwrap_or(&chosen) {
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
        write_atomic(path, s.as_bytes(), "--out", &[&g.path])?;
    }
    let planned = Planned {
        criterion: format!("{criterion:?}"),
        setup: kind.name(),
        candidates: cand.len(),
        grid: grid.len(),
        poses: chosen.iter().map(|p| p.to_array()).collect(),
        observability: observability(&plan.singular_values, chosen.len()),
        singular_values: plan.singular_values,
        condition_number: plan.condition_number,
        condition_number_own_weights: own_dec.condition_number(),
        exchanges: plan.exchanges,
        weights: WeightsJson {
            translation: weights.translation,
            columns: weights
                .kinds
                .iter()
                .map(|(k, w)| (format!("{k:?}"), *w))
                .collect(),
        },
        paper: PaperJson {
            poses: paper.len(),
            condition_number: paper_dec.condition_number(),
            observability: observability(&paper_dec.s, paper.len()),
            singular_values: paper_dec.s,
        },
        time: elapsed,
        visits: visits.map(|v| v.iter().map(|p| p.to_array()).collect()),
        margin: args.margin,
        kind,
        out: args.out.clone(),
    };
    emit(&planned, args.json, out)
}

impl Report for Planned {
    fn table(&self) -> String {
        let kind = self.kind;
        let mut o = String::new();
        let _ = writeln!(
            o,
            "{} of {} grid poses keep the spot {:.3} mm inside {} ({} set-up); chose {} by {} (greedy, then {} exchanges)",
            self.candidates,
            self.grid,
            self.margin * 1e3,
            if kind == SetupKind::SixDof {
                "all three PSDs"
            } else {
                "both PSDs"
            },
            kind.name(),
            self.poses.len(),
            self.criterion,
            self.exchanges
        );
        let _ = writeln!(
            o,
            "weights (optimal for the paper trajectory, used for both): x, y rows {:.4} rad/m; {}",
            self.weights.translation,
            self.weights
                .columns
                .iter()
                .map(|(k, w)| format!("{k} {w:.4}"))
                .collect::<Vec<_>>()
                .join(", ")
        );
        let _ = writeln!(
            o,
            "  {:>4} {:>10} {:>10} {:>10} {:>10} {:>10} {:>10}",
            "pose", "x [mm]", "y [mm]", "z [mm]", "a [mrad]", "b [mrad]", "c [mrad]"
        );
        for (i, p) in self.poses.iter().enumerate() {
            let _ = write!(o, "  {:>4}", i + 1);
            for v in p {
                let _ = write!(o, " {:>10.4}", v * 1e3);
            }
            o.push('\n');
        }
        let (po, co) = (&self.paper.observability, &self.observability);
        let _ = writeln!(
            o,
            "\n  {:<28} {:>6} {:>12} {:>12} {:>12} {:>12}",
            "", "poses", "cond", "σ_min", "O1", "O4"
        );
        let _ = writeln!(
            o,
            "  {:<28} {:>6} {:>12.3} {:>12.5e} {:>12.5e} {:>12.5e}",
            "plan",
            self.poses.len(),
            self.condition_number,
            self.singular_values.last().copied().unwrap_or(0.0),
            co.o1,
            co.o4
        );
        let _ = writeln!(
            o,
            "  {:<28} {:>6} {:>12.3} {:>12.5e} {:>12.5e} {:>12.5e}",
            "paper trajectory (±45 mrad)",
            self.paper.poses,
            self.paper.condition_number,
            self.paper.singular_values.last().copied().unwrap_or(0.0),
            po.o1,
            po.o4
        );
        let _ = writeln!(
            o,
            "plan with its own optimal weights: condition number {:.3}",
            self.condition_number_own_weights
        );
        if let Some(v) = &self.visits {
            let _ = writeln!(
                o,
                "both directions: each pose after an approach pose with every set-point {} µm below it and again after one {} µm above ({} rows)",
                APPROACH_STEP * 1e6,
                APPROACH_STEP * 1e6,
                v.len()
            );
        }
        if let Some(out) = &self.out {
            let _ = writeln!(o, "wrote the poses to {}", out.display());
        }
        let _ = writeln!(o, "time: {:.3} s", self.time);
        o
    }
}
