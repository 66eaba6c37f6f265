//! `flexfit simulate`: simulated calibration measurements — set-points from the nominal
//! model's inverse, the attained pose from a truth model with injected errors, PSD
//! readings from the set-up model with its injected errors and noise.

use super::kin::read_poses;
use crate::error::CliError;
use crate::input::errors_file::read_errors;
use crate::input::meas_file::{
    MAX_MEASUREMENTS, format_measurements, format_measurements_with_ids,
};
use crate::model::{ModelArg, NominalArgs, build_model, measurement_setup, read_geometry};
use crate::output::{check_not_an_input, write_atomic};
use flexfit_fitter::calibration::setup::{Setup, SetupKind};
use flexfit_fitter::calibration::{CalibrationError, Noise, paper_trajectory, simulate};
use flexfit_kinematics::Pose;
use flexfit_reference::mechanism::Forward;
use flexfit_reference::solve::SolverOptions;
use std::cell::RefCell;
use std::fmt::Write as _;
use std::io::Write;
use std::path::{Path, PathBuf};

/// Half side of the paper trajectory's square task space, m (5 × 5 mm).
pub const PAPER_HALF: f64 = 2.5e-3;
/// The paper trajectory's rotations about x and about y, rad.
pub const PAPER_ANGLE: f64 = 45e-3;

/// `--setup`: which measurement set-up.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum SetupArg {
    /// The paper's laser, beam splitter and PSDs 1 and 2 (x, y, a, b).
    TwoPsd,
    /// PSDs 1 and 2 plus a second laser on the mirror along its +x onto PSD 3 (all six
    /// pose coordinates).
    SixDof,
}

impl SetupArg {
    /// The set-up kind.
    pub fn kind(self) -> SetupKind {
        match self {
            SetupArg::TwoPsd => SetupKind::TwoPsd,
            SetupArg::SixDof => SetupKind::SixDof,
        }
    }
}

/// `--trajectory`: a built-in pose set.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum TrajectoryArg {
    /// The paper's 20 poses: the corners of the 5 × 5 mm task space, at each the neutral
    /// orientation and ±45 mrad about x and about y.
    Paper,
    /// The paper's 20 poses, each followed by a return to the origin (the neutral pose):
    /// 40 poses, the paper's return-to-origin test of repeatability.
    PaperReturns,
}

/// Most readings `--repeat` takes of one pose.
pub const MAX_REPEAT: usize = 1000;

/// `flexfit simulate --errors ERRORS.toml --out MEAS.csv [options]`.
#[derive(Debug, clap::Args)]
#[command(group(clap::ArgGroup::new("pose_set").args(["poses", "trajectory"])))]
pub struct Args {
    /// ERRORS.toml: any of dz (6, m), dl1, dl2 (m), dphiz1, dphiz2 (rad), mount_rx,
    /// mount_ry (6 each, rad), psd1_scale, psd2_scale (2 each), setup_x, setup_y (m),
    /// setup_rx, setup_ry, setup_rz (rad), backlash (6, m; the rows are the order of
    /// the moves); all optional.
    #[arg(long, value_name = "ERRORS.toml")]
    errors: PathBuf,
    /// Commanded poses: header `x,y,z,a,b,c`, m and rad, at most 100000 rows [default:
    /// --trajectory paper].
    #[arg(long, value_name = "FILE.csv")]
    poses: Option<PathBuf>,
    /// A built-in pose set [default: paper].
    #[arg(long, value_enum)]
    trajectory: Option<TrajectoryArg>,
    /// Readings per pose (1 … 1000): each pose's row is written N times in a row with
    /// independent PSD noise and the same encoder readings (a sensor sampled at rest),
    /// and a last column `pose_id` (the pose's number) groups them; `flexfit calibrate`
    /// averages them.
    #[arg(long, value_name = "N", default_value_t = 1)]
    repeat: usize,
    /// Seed of the noise generator.
    #[arg(long, default_value_t = 1)]
    seed: u64,
    /// Multiplies the PSD noise of the geometry's [measurement]; 0 gives noise-free
    /// readings and unquantised encoders.
    #[arg(long, default_value_t = 1.0, allow_hyphen_values = true)]
    noise_scale: f64,
    /// The model standing for the real manipulator, with the errors applied: the full
    /// flexure model (its forward analysis, the errors injected into its [[arms]]), or a
    /// kinematic model (the errors applied to its parameters).
    #[arg(long, value_enum, default_value_t = ModelArg::Reference)]
    truth: ModelArg,
    /// The geometry file [default: geometry/reference.toml].
    #[arg(long)]
    geometry: Option<PathBuf>,
    /// The measurement file to write (atomically; never one of the inputs).
    #[arg(long, value_name = "MEAS.csv")]
    out: PathBuf,
    /// The measurement set-up: the paper's two PSDs (x, y, a, b), or six-dof: a
    /// second laser on the mirror along its +x onto PSD 3 (l3 = 25 mm, 1.11 µm per
    /// axis), which adds the columns y3, z3 and makes z and c measurable.
    #[arg(long, value_enum, default_value_t = SetupArg::TwoPsd)]
    setup: SetupArg,
    #[command(flatten)]
    nominal: NominalArgs,
}

/// The pose set and how to name a pose of it in messages.
struct PoseSet {
    poses: Vec<Pose>,
    /// Their lines in the pose file, or `None` for the paper trajectory.
    lines: Option<Vec<u64>>,
    source: String,
}

impl PoseSet {
    fn read(path: Option<&Path>, trajectory: Option<TrajectoryArg>) -> Result<PoseSet, CliError> {
        Ok(match path {
            Some(path) => {
                let rows = read_poses(path, MAX_MEASUREMENTS)?;
                PoseSet {
                    poses: rows.iter().map(|(_, p)| Pose::from_array(*p)).collect(),
                    lines: Some(rows.iter().map(|(l, _)| *l).collect()),
                    source: path.display().to_string(),
                }
            }
            None => match trajectory.unwrap_or(TrajectoryArg::Paper) {
                TrajectoryArg::Paper => PoseSet {
                    poses: paper_trajectory(PAPER_HALF, PAPER_ANGLE),
                    lines: None,
                    source: "the paper trajectory".to_string(),
                },
                TrajectoryArg::PaperReturns => PoseSet {
                    poses: paper_trajectory(PAPER_HALF, PAPER_ANGLE)
                        .into_iter()
                        .flat_map(|p| [p, Pose::NEUTRAL])
                        .collect(),
                    lines: None,
                    source: "the paper trajectory with returns to the origin".to_string(),
                },
            },
        })
    }

    /// Every pose `n` times in a row, with the pose number (1-based) of each row.
    fn repeated(self, n: usize) -> (PoseSet, Vec<i64>) {
        let ids = (1..=self.poses.len() as i64)
            .flat_map(|i| std::iter::repeat_n(i, n))
            .collect();
        let each = |v: &[Pose]| v.iter().flat_map(|p| std::iter::repeat_n(*p, n)).collect();
        let set = PoseSet {
            poses: each(&self.poses),
            lines: self
                .lines
                .map(|l| l.iter().flat_map(|x| std::iter::repeat_n(*x, n)).collect()),
            source: self.source,
        };
        (set, ids)
    }

    /// Where pose `row` (1-based) is: its file and line, or the trajectory's pose.
    fn place(&self, row: usize) -> String {
        match &self.lines {
            Some(l) => format!(
                "{}: line {}",
                self.source,
                l.get(row.wrapping_sub(1)).copied().unwrap_or(0)
            ),
            None => {
                let p = self.poses[row - 1].to_array();
                format!(
                    "{}: pose {row} (x = {:.2} mm, y = {:.2} mm, a = {:.1} mrad, b = {:.1} mrad)",
                    self.source,
                    p[0] * 1e3,
                    p[1] * 1e3,
                    p[3] * 1e3,
                    p[4] * 1e3
                )
            }
        }
    }
}

/// A calibration error with its pose row replaced by `place(row)` (file and line).
pub fn locate(e: CalibrationError, place: &dyn Fn(usize) -> String) -> CliError {
    match e {
        CalibrationError::Kinematics { row, what, message } => {
            CliError::fail(format!("{}: {what}: {message}", place(row)))
        }
        CalibrationError::Measure { row, source } => {
            CliError::fail(format!("{}: {source}", place(row)))
        }
        other => CliError::fail(other.to_string()),
    }
}

/// Runs the simulation and writes MEAS.csv; reports a summary.
pub fn run(args: &Args, out: &mut dyn Write) -> Result<(), CliError> {
    if !(args.noise_scale.is_finite() && args.noise_scale >= 0.0) {
        return Err(CliError::fail(format!(
            "--noise-scale must be a finite number ≥ 0, got {}",
            args.noise_scale
        )));
    }
    let g = read_geometry(args.geometry.as_deref())?;
    // before any work: the output must not destroy an input
    let mut inputs: Vec<&Path> = vec![&args.errors, &g.path];
    inputs.extend(args.poses.as_deref());
    check_not_an_input(&args.out, "--out", &inputs)?;
    if !(1..=MAX_REPEAT).contains(&args.repeat) {
        return Err(CliError::fail(format!(
            "--repeat {}: readings per pose, 1 … {MAX_REPEAT}",
            args.repeat
        )));
    }
    let errors = read_errors(&args.errors)?;
    let (poses, ids) = PoseSet::read(args.poses.as_deref(), args.trajectory)?.repeated(args.repeat);
    if poses.poses.len() > MAX_MEASUREMENTS {
        return Err(CliError::fail(format!(
            "--repeat {}: {} rows, more than a measurement file holds ({MAX_MEASUREMENTS})",
            args.repeat,
            poses.poses.len()
        )));
    }
    let spec = measurement_setup(&g)?;
    let setup = Setup::from_spec(spec).with_kind(args.setup.kind());
    let (kind, constants) = args.nominal.resolve()?;
    let nominal = build_model(&g, kind, constants)?;
    let noise = (args.noise_scale > 0.0).then_some(Noise {
        seed: args.seed,
        scale: args.noise_scale,
    });
    let place = |row: usize| poses.place(row);
    let started = std::time::Instant::now();
    let measurements = match args.truth.kind() {
        Some(truth_kind) => {
            // the nominal model's parts serve when they come from the same constants
            let truth_constants = args.truth.constants(args.nominal.constants)?;
            let reused = (truth_constants == constants)
                .then(|| nominal.reduced(truth_kind))
                .flatten();
            let mut truth = match reused {
                Some(t) => t,
                None => build_model(&g, truth_kind, truth_constants)?,
            };
            truth.manipulator = errors.apply(&truth.manipulator, &truth.chain_offsets);
            let truth = |q: &[f64; 6]| truth.forward(q).map_err(|e| e.to_string());
            simulate(&nominal, &truth, &setup, &errors, &poses.poses, noise)
        }
        None => {
            let tg = errors.apply_to_geometry(&g.geometry).map_err(|e| {
                CliError::fail(format!("the geometry with the injected errors: {e}"))
            })?;
            let forward = Forward::new(&tg, SolverOptions::default())
                .map_err(|e| CliError::fail(format!("the reference model: {e}")))?;
            let forward = RefCell::new(forward);
            let truth = |q: &[f64; 6]| {
                forward
                    .borrow_mut()
                    .solve(q)
                    .map(|r| Pose::from_array(r.pose))
                    .map_err(|e| e.to_string())
            };
            simulate(&nominal, &truth, &setup, &errors, &poses.poses, noise)
        }
    }
    .map_err(|e| locate(e, &place))?;
    write_atomic(
        &args.out,
        if args.repeat > 1 {
            format_measurements_with_ids(&measurements, Some(&ids))
        } else {
            format_measurements(&measurements)
        }
        .as_bytes(),
        "--out",
        &inputs,
    )?;
    let mut o = String::new();
    let _ = writeln!(
        o,
        "wrote {} measurements of {} to {}{}",
        measurements.len(),
        poses.source,
        args.out.display(),
        if args.repeat > 1 {
            format!(
                " ({} readings of each of {} poses, column pose_id)",
                args.repeat,
                measurements.len() / args.repeat
            )
        } else {
            String::new()
        }
    );
    let _ = writeln!(
        o,
        "truth: the {} model of {} with the errors of {}; set-points from the nominal {} inverse",
        match args.truth.kind() {
            None => "full flexure (reference)".to_string(),
            Some(k) => k.name().to_string(),
        },
        g.path.display(),
        args.errors.display(),
        args.nominal.model.name()
    );
    let _ = writeln!(o, "model: {}", nominal.description());
    match noise {
        Some(n) => {
            let _ = writeln!(
                o,
                "noise: scale {} (PSD 1 {:.3} µm, PSD 2 {:.3} µm per axis, encoders quantised to {:.3} µm), seed {}",
                n.scale,
                n.scale * setup.noise[0] * 1e6,
                n.scale * setup.noise[1] * 1e6,
                setup.encoder_resolution * 1e6,
                n.seed
            );
            if let Some(t) = setup.third {
                let _ = writeln!(
                    o,
                    "       PSD 3 {:.3} µm per axis (separate generator)",
                    n.scale * t.noise * 1e6
                );
            }
        }
        None => {
            let _ = writeln!(o, "noise: none (exact readings, unquantised encoders)");
        }
    }
    let _ = match setup.third {
        Some(t) => writeln!(
            o,
            "set-up: six-dof: PSDs 1 and 2, and a second laser at ({}, {}, {}) mm on the mirror along its +x onto PSD 3 at l3 = {} mm (columns y3, z3)",
            t.laser_offset[0] * 1e3,
            t.laser_offset[1] * 1e3,
            t.laser_offset[2] * 1e3,
            t.l * 1e3
        ),
        None => writeln!(o, "set-up: two-psd (PSDs 1 and 2)"),
    };
    let _ = writeln!(o, "time: {:.3} s", started.elapsed().as_secs_f64());
    out.write_all(o.as_bytes())
        .map_err(|e| CliError::output("the output", &e))
}
