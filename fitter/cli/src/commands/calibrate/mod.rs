//! `flexfit calibrate`: identify the geometric errors of the nominal model from a
//! measurement file (paper sections 4–5) and optionally write the calibrated geometry.

mod calibrated_geometry;
mod plots;
mod report;

use super::simulate::{SetupArg, locate};
use crate::error::CliError;
use crate::input::meas_file::{has_third_sensor, read_rows};
use crate::input::repeated_readings::{ReadingsSummary, average};
use crate::model::{NominalArgs, build_model, measurement_setup, read_geometry};
use crate::output::{check_not_an_input, emit};
use calibrated_geometry::write_calibrated;
use flexfit_fitter::calibration::procedure::{Poses, ProcedureError, Request, run as procedure};
use flexfit_fitter::calibration::setup::{Setup, SetupKind};
use flexfit_fitter::calibration::{Identification, Measurement, Selection};
use report::{Context, Report, approach_warnings, combination_text, findings, motion_text};
use std::io::Write;
use std::path::{Path, PathBuf};

/// The default `--params`: the paper's eight (Δz1 … Δz6, Δl1, Δφz2).
pub const DEFAULT_PARAMS: &str = "dz,dl1,dphiz2";

/// `flexfit calibrate MEAS.csv [options]`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// The measurement file (as written by `flexfit simulate`; at most 100000 rows).
    #[arg(value_name = "MEAS.csv")]
    measurements: PathBuf,
    /// Parameters to estimate, comma-separated ERRORS.toml keys.
    #[arg(long, value_name = "LIST", default_value = DEFAULT_PARAMS)]
    params: String,
    /// Held-out measurements: choose the rank on them and report the errors before and
    /// after calibration.
    #[arg(long, value_name = "HELDOUT.csv")]
    validate: Option<PathBuf>,
    /// Print JSON (SI units) instead of tables.
    #[arg(long)]
    json: bool,
    /// Write the geometry file with the calibrated parameters applied (atomically; never
    /// one of the inputs).
    #[arg(long, value_name = "CALIBRATED.toml")]
    out: Option<PathBuf>,
    /// The nominal geometry file [default: geometry/reference.toml].
    #[arg(long)]
    geometry: Option<PathBuf>,
    /// Keep this many singular values instead of the cross-validated choice (only this
    /// rank is solved).
    #[arg(long)]
    rank: Option<usize>,
    /// Reweight the equations (Huber, iteratively), choose the rank on the reweighted
    /// equations and flag outlier rows.
    #[arg(long)]
    robust: bool,
    /// The measurement set-up [default: six-dof if the file has PSD 3's columns y3, z3,
    /// else two-psd]; two-psd on a six-DOF file ignores PSD 3.
    #[arg(long, value_enum)]
    setup: Option<SetupArg>,
    /// Write SVG plots into this folder (created if needed): the residual of every pose
    /// before and after calibration, the singular values with the chosen rank, and each
    /// estimate with its 95 % interval.
    #[arg(long, value_name = "DIR")]
    plot: Option<PathBuf>,
    #[command(flatten)]
    nominal: NominalArgs,
}

/// The poses of a file (repeated readings averaged) with the first line of each.
struct MeasFile {
    path: PathBuf,
    measurements: Vec<Measurement>,
    lines: Vec<u64>,
    /// Readings averaged into each pose.
    samples: Vec<usize>,
    /// How its rows became poses, for the report.
    readings: ReadingsSummary,
}

impl MeasFile {
    fn read(path: &Path, setup: &Setup) -> Result<MeasFile, CliError> {
        let rows = read_rows(path, setup.half_size)?;
        let poses = average(&path.display().to_string(), &rows)?;
        let third = setup.third.map_or(0.0, |t| t.noise);
        let sigma = [
            setup.noise[0],
            setup.noise[0],
            setup.noise[1],
            setup.noise[1],
            third,
            third,
        ];
        let channels = if setup.third.is_some() { 6 } else { 4 };
        let readings = poses.summary(rows.len(), poses.within_scale(sigma, channels));
        Ok(MeasFile {
            path: path.to_path_buf(),
            measurements: poses.measurements,
            lines: poses.lines,
            samples: poses.samples,
            readings,
        })
    }

    /// "FILE: line L" of measurement `row` (1-based).
    fn place(&self, row: usize) -> String {
        format!(
            "{}: line {}",
            self.path.display(),
            self.lines.get(row.wrapping_sub(1)).copied().unwrap_or(0)
        )
    }
}

/// Runs the calibration and reports it.
pub fn run(args: &Args, out: &mut dyn Write) -> Result<(), CliError> {
    let g = read_geometry(args.geometry.as_deref())?;
    if let Some(o) = &args.out {
        let mut inputs: Vec<&Path> = vec![&args.measurements, &g.path];
        inputs.extend(args.validate.as_deref());
        check_not_an_input(o, "--out", &inputs)?;
    }
    if let Some(dir) = &args.plot {
        let mut inputs: Vec<&Path> = vec![&args.measurements, &g.path];
        inputs.extend(args.validate.as_deref());
        inputs.extend(args.out.as_deref());
        check_not_an_input(dir, "--plot", &inputs)?;
        for name in plots::FILES {
            check_not_an_input(&dir.join(name), "--plot", &inputs)?;
        }
    }
    let spec = measurement_setup(&g)?;
    let file = args.measurements.display().to_string();
    let six_in_file = has_third_sensor(&args.measurements);
    let kind = match args.setup {
        Some(a) => a.kind(),
        None if six_in_file => SetupKind::SixDof,
        None => SetupKind::TwoPsd,
    };
    if kind == SetupKind::SixDof && !six_in_file && args.measurements.is_file() {
        return Err(CliError::fail(format!(
            "{file}: --setup six-dof needs PSD 3's readings, but the header has no columns \
             y3, z3; simulate with `flexfit simulate --setup six-dof` or use --setup two-psd"
        )));
    }
    if let Some(p) = &args.validate
        && kind == SetupKind::SixDof
        && !has_third_sensor(p)
        && p.is_file()
    {
        return Err(CliError::fail(format!(
            "{}: the calibration uses the six-DOF set-up but the held-out file has no PSD 3 \
             columns y3, z3; give a six-DOF file or --setup two-psd",
            p.display()
        )));
    }
    let setup = Setup::from_spec(spec).with_kind(kind);
    let keys: Vec<&str> = args.params.split(',').collect();
    let selection =
        Selection::from_keys(&keys).map_err(|e| CliError::fail(format!("--params: {e}")))?;
    let meas = MeasFile::read(&args.measurements, &setup)?;
    let held = match &args.validate {
        Some(p) => Some(MeasFile::read(p, &setup)?),
        None => None,
    };
    let d = selection.len();
    let rows_per_pose = kind.rows();
    let n = meas.measurements.len();
    if rows_per_pose * n < d {
        return Err(CliError::fail(format!(
            "{file}: {n} pose{} give{} {} equations ({rows_per_pose} per pose) for {d} parameters ({}): give at least {} poses",
            if n == 1 { "" } else { "s" },
            if n == 1 { "s" } else { "" },
            rows_per_pose * n,
            report::keys(&selection).join(", "),
            d.div_ceil(rows_per_pose)
        )));
    }
    if let Some(k) = args.rank
        && (k == 0 || k > d)
    {
        return Err(CliError::fail(format!(
            "--rank {k}: between 1 and the number of parameters, {d}"
        )));
    }
    let (model_kind, constants) = args.nominal.resolve()?;
    let nominal = build_model(&g, model_kind, constants)?;
    let problem = Identification::new(&nominal, setup, selection.clone(), &meas.measurements)
        .and_then(|p| p.with_samples(&meas.samples))
        .map_err(|e| locate(e, &|row| meas.place(row)))?;
    let check = match &held {
        Some(h) => Some(
            Identification::new(&nominal, setup, selection.clone(), &h.measurements)
                .and_then(|p| p.with_samples(&h.samples))
                .map_err(|e| locate(e, &|row| h.place(row)))?,
        ),
        None => None,
    };
    let approach = approach_warnings(&problem);
    let request = Request {
        rank: args.rank,
        robust: args.robust,
    };
    let outcome = procedure(&problem, check.as_ref(), &request).map_err(|e| match e {
        ProcedureError::Undetermined {
            numerical_rank,
            combinations,
        } => undetermined(
            &file,
            n,
            d,
            kind,
            &selection,
            numerical_rank,
            &combinations,
            &initial_aliases(&problem),
            &approach,
        ),
        ProcedureError::Calibration { poses, source } => match (poses, &held) {
            (Poses::HeldOut, Some(h)) => locate(source, &|row| h.place(row)),
            _ => locate(source, &|row| meas.place(row)),
        },
    })?;
    if let Some(o) = &args.out {
        let mut inputs: Vec<&Path> = vec![&args.measurements, &g.path];
        inputs.extend(args.validate.as_deref());
        write_calibrated(
            &g,
            &outcome.calibration.estimate,
            o,
            &args.measurements,
            &inputs,
        )?;
    }
    if let Some(dir) = &args.plot {
        plots::write(dir, &problem, &outcome, &selection, &meas.lines)?;
    }
    let context = Context {
        file,
        geometry: g.path.display().to_string(),
        validate: args.validate.as_ref().map(|p| p.display().to_string()),
        out: args.out.as_ref().map(|p| p.display().to_string()),
        lines: meas.lines.clone(),
        model_name: args.nominal.model.name(),
        forced_rank: args.rank.is_some(),
        readings: meas.readings.clone(),
        findings: findings(&problem, &outcome),
    };
    let report = Report::new(&outcome, &nominal, &selection, kind, context);
    if args.json {
        // the tables carry them; in JSON mode they would be seen by scripts only
        for w in report.warning_lines() {
            eprintln!("{w}");
        }
    }
    emit(&report, args.json, out)
}

/// The aliases at the nominal parameters, with the weights that minimise the condition
/// number there (empty if the kinematics fail).
fn initial_aliases(problem: &Identification) -> Vec<flexfit_fitter::calibration::Alias> {
    let p0 = flexfit_fitter::calibration::GeometricErrors::default();
    let step = flexfit_fitter::calibration::Options::default().step_factor;
    let Ok(phi) = problem.jacobian(&p0, step) else {
        return Vec::new();
    };
    let weights =
        flexfit_fitter::calibration::optimal_weights(&phi, problem.kind(), &problem.selection);
    problem.aliases(&p0, &weights, step).unwrap_or_default()
}

/// The message of a pose set that cannot identify the parameters; `approach`: the arms
/// whose lost motion needs both approach directions.
#[allow(clippy::too_many_arguments)]
fn undetermined(
    file: &str,
    poses: usize,
    d: usize,
    kind: SetupKind,
    selection: &Selection,
    numerical_rank: usize,
    combinations: &[flexfit_fitter::calibration::Combination],
    aliases: &[flexfit_fitter::calibration::Alias],
    approach: &[String],
) -> CliError {
    let aliases: String = aliases
        .iter()
        .map(|a| format!("; {}", a.text(selection)))
        .chain(approach.iter().map(|w| format!("; {w}")))
        .collect();
    let combos: Vec<String> = combinations
        .iter()
        .map(|c| {
            let motion = c.motion.map_or(String::new(), |m| {
                format!("; it moves the mirror {}", motion_text(&m, 1))
            });
            format!(
                "[{}] (σ{}/σ1 = {:.1e}{motion})",
                combination_text(&c.parameters, selection),
                c.index,
                c.relative
            )
        })
        .collect();
    let hint = match kind {
        SetupKind::TwoPsd => {
            " (the two-PSD set-up does not measure z and c; --setup six-dof adds PSD 3, \
             which does)"
        }
        SetupKind::SixDof => "",
    };
    CliError::fail(format!(
        "{file}: the {poses} poses cannot identify the {d} parameters with the {} set-up: \
         the identification Jacobian has rank {numerical_rank}; not determined (in \
         units of each parameter's expected error): {}. Add poses that excite them \
         (e.g. rotations about x and y at several positions) or leave them out with \
         --params{hint}{aliases}",
        kind.name(),
        combos.join("; ")
    ))
}
