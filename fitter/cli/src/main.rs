//! The `flexfit` command line: one subcommand per step of the flow.

use clap::{Parser, Subcommand};
use std::path::PathBuf;

mod beam;
pub mod calibrate;
pub mod compare;
mod csv_table;
mod fit;
mod hinge;
mod kin;
pub mod meas_file;
pub mod plan;
pub mod simulate;

/// flexfit: kinematics toolchain for flexure-based precision manipulators.
#[derive(Debug, Parser)]
#[command(name = "flexfit", version, about)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Debug, Subcommand)]
enum Command {
    /// Solve a standalone large-deflection beam problem (TOML, SI units).
    Beam {
        /// The problem file.
        problem: PathBuf,
        /// Print JSON instead of a table.
        #[arg(long)]
        json: bool,
    },
    /// Compare every kinematic model with the full flexure model on a workspace grid.
    Compare {
        /// The geometry file.
        #[arg(long, default_value = DEFAULT_GEOMETRY)]
        geometry: PathBuf,
        /// Print JSON (SI units) instead of a table.
        #[arg(long)]
        json: bool,
        /// Also write one SVG per model of its error over the xy plane,
        /// DIR/compare_<model>.svg (DIR is created if needed).
        #[arg(long, value_name = "DIR")]
        plot: Option<PathBuf>,
    },
    /// Sweep every distinct three-flexure cross hinge of a geometry over ±range.
    Hinge {
        /// The geometry file.
        #[arg(long, default_value = DEFAULT_GEOMETRY)]
        geometry: PathBuf,
        /// Only this hinge type.
        #[arg(long)]
        hinge: Option<String>,
        /// Half range of the sweep, degrees.
        #[arg(long, default_value_t = 20.0)]
        range_deg: f64,
        /// Number of angles (odd, so that 0 is one of them).
        #[arg(long, default_value_t = 81)]
        points: usize,
        /// Print JSON (SI units) instead of a table.
        #[arg(long)]
        json: bool,
    },
    /// Sweep and fit the pivot shift ε(θ) of every distinct hinge of a geometry.
    ///
    /// The sweep range and number of angles come from the geometry's [fit] table.
    Fit {
        /// The geometry file.
        #[arg(long, default_value = DEFAULT_GEOMETRY)]
        geometry: PathBuf,
        /// What the fit minimises: least squares (l2) or the worst-case error (linf).
        #[arg(long, value_enum, default_value_t = fit::ObjectiveArg::L2)]
        objective: fit::ObjectiveArg,
        /// Parity of each component: from the hinge's symmetry, or none imposed.
        #[arg(long, value_enum, default_value_t = crate::hinge::fit::ParityChoice::Geometry)]
        parity: crate::hinge::fit::ParityChoice,
        /// Worst-case fit error the automatic degree choice must reach, m
        /// [default: the geometry's fit.max_error].
        #[arg(long, value_name = "METRES", allow_hyphen_values = true)]
        max_error: Option<f64>,
        /// Print JSON (SI units) instead of a table.
        #[arg(long)]
        json: bool,
        /// Also write one SVG per hinge, DIR/<name>_<axis>.svg (DIR is created if needed).
        #[arg(long, value_name = "DIR")]
        plot: Option<PathBuf>,
    },
    /// Inverse kinematics: mirror poses to actuator set-points.
    ///
    /// A pose the model cannot reach is reported as an error in its row; the other rows are
    /// still solved and the exit code is 0. Bad arguments or a malformed file give exit code 2.
    #[command(group(clap::ArgGroup::new("input").required(true).args(["pose", "poses"])))]
    Ik {
        /// Kinematic model.
        #[arg(long, value_enum)]
        model: kin::ModelArg,
        /// One pose: x, y, z (m) and a, b, c (rad), comma-separated, e.g. 1e-4,0,0,0,0,-2e-3.
        #[arg(long, value_name = "X,Y,Z,A,B,C", allow_hyphen_values = true, value_parser = kin::parse_pose)]
        pose: Option<[f64; 6]>,
        /// A CSV file of poses: header `x,y,z,a,b,c`, one pose a row, m and rad.
        #[arg(long, value_name = "FILE.csv")]
        poses: Option<PathBuf>,
        /// The geometry file [default: geometry/reference.toml]; not used by `--model
        /// generated`, whose constants are baked in.
        #[arg(long)]
        geometry: Option<PathBuf>,
        /// Print JSON (SI units) instead of a table.
        #[arg(long)]
        json: bool,
    },
    /// Forward kinematics: actuator set-points to mirror poses.
    ///
    /// Set-points the model cannot reach are reported as an error in their row; the other
    /// rows are still solved and the exit code is 0. Bad arguments or a malformed file give
    /// exit code 2.
    #[command(group(clap::ArgGroup::new("input").required(true).args(["actuators", "actuators_file"])))]
    Fk {
        /// Kinematic model.
        #[arg(long, value_enum)]
        model: kin::ModelArg,
        /// One set of set-points r1 … r6 (m), comma-separated.
        #[arg(long, value_name = "R1,...,R6", allow_hyphen_values = true, value_parser = kin::parse_actuators)]
        actuators: Option<[f64; 6]>,
        /// A CSV file of set-points: header `r1,r2,r3,r4,r5,r6`, one set a row, m.
        #[arg(long, value_name = "FILE.csv")]
        actuators_file: Option<PathBuf>,
        /// The geometry file [default: geometry/reference.toml]; not used by `--model
        /// generated`, whose constants are baked in.
        #[arg(long)]
        geometry: Option<PathBuf>,
        /// Print JSON (SI units) instead of a table.
        #[arg(long)]
        json: bool,
    },
    /// Simulate calibration measurements: commanded poses, encoder readings, PSD readings.
    ///
    /// Set-points come from the nominal (--model) improved D-H inverse; the truth model
    /// with the injected errors gives the attained pose, the set-up model (with its
    /// injected errors and noise) the PSD readings. Writes MEAS.csv with header
    /// `x,y,z,a,b,c,r1,r2,r3,r4,r5,r6,x1,y1,x2,y2` (SI units); with `--setup six-dof`
    /// also PSD 3's `y3,z3`.
    #[command(group(clap::ArgGroup::new("pose_set").args(["poses", "trajectory"])))]
    Simulate {
        /// ERRORS.toml: any of dz (6, m), dl1, dl2 (m), dphiz1, dphiz2 (rad), mount_rx,
        /// mount_ry (6 each, rad); all optional.
        #[arg(long, value_name = "ERRORS.toml")]
        errors: PathBuf,
        /// Commanded poses: header `x,y,z,a,b,c`, m and rad [default: --trajectory paper].
        #[arg(long, value_name = "FILE.csv")]
        poses: Option<PathBuf>,
        /// A built-in pose set.
        #[arg(long, value_enum)]
        trajectory: Option<simulate::TrajectoryArg>,
        /// Seed of the noise generator.
        #[arg(long, default_value_t = 1)]
        seed: u64,
        /// Multiplies the PSD noise of the geometry's [measurement]; 0 gives noise-free
        /// readings and unquantised encoders.
        #[arg(long, default_value_t = 1.0, allow_hyphen_values = true)]
        noise_scale: f64,
        /// The model standing for the real manipulator.
        #[arg(long, value_enum, default_value_t = simulate::TruthArg::Reference)]
        truth: simulate::TruthArg,
        /// The geometry file [default: geometry/reference.toml].
        #[arg(long)]
        geometry: Option<PathBuf>,
        /// The measurement file to write (atomically).
        #[arg(long, value_name = "MEAS.csv")]
        out: PathBuf,
        /// The measurement set-up: the paper's two PSDs (x, y, a, b), or six-dof: a
        /// second laser on the mirror along its +x onto PSD 3 (l3 = 25 mm, 1.11 µm per
        /// axis), which adds the columns y3, z3 and makes z and c measurable.
        #[arg(long, value_enum, default_value_t = simulate::SetupArg::TwoPsd)]
        setup: simulate::SetupArg,
        /// The nominal model whose inverse commands the set-points (and the truth before
        /// the errors with --truth improved-dh): improved-dh (pivot shifts),
        /// improved-dh+load (plus the load-dependent set-point correction: the generated
        /// crate's constants if the geometry file is the one it was generated from, else
        /// fitted now, ~12 s), or improved-dh+load+free (that model for a free mirror:
        /// plus the free mirror's pose shift, likewise generated or fitted now, ~10 s more).
        #[arg(long, value_enum, default_value_t = calibrate::DEFAULT_MODEL)]
        model: calibrate::ModelArg,
    },
    /// Calibrate the improved D-H model from a measurement file (iterated truncated SVD).
    ///
    /// With --model improved-dh+load the model includes the load-dependent set-point
    /// correction; with improved-dh+load+free also the free mirror's pose shift, the model
    /// of a real mount (and of the flexure model's forward analysis, --truth reference).
    ///
    /// Prints the weights, condition number, singular values, small-singular-value
    /// combinations, the error norm against the number of singular values kept (rank
    /// chosen by leave-one-out cross-validation, or on --validate), the iterations, and
    /// the estimate with standard deviations and 95 % intervals. Exit code 2 on a
    /// malformed file, an off-sensor reading or a pose set that cannot identify the
    /// parameters.
    Calibrate {
        /// The measurement file (as written by `flexfit simulate`).
        #[arg(value_name = "MEAS.csv")]
        measurements: PathBuf,
        /// Parameters to estimate, comma-separated ERRORS.toml keys.
        #[arg(long, value_name = "LIST", default_value = calibrate::DEFAULT_PARAMS)]
        params: String,
        /// Held-out measurements: choose the rank on them and report the errors before and
        /// after calibration.
        #[arg(long, value_name = "HELDOUT.csv")]
        validate: Option<PathBuf>,
        /// Print JSON (SI units) instead of tables.
        #[arg(long)]
        json: bool,
        /// Write the geometry file with the calibrated parameters applied.
        #[arg(long, value_name = "CALIBRATED.toml")]
        out: Option<PathBuf>,
        /// The nominal geometry file [default: geometry/reference.toml].
        #[arg(long)]
        geometry: Option<PathBuf>,
        /// Keep this many singular values instead of the cross-validated choice.
        #[arg(long)]
        rank: Option<usize>,
        /// Reweight the equations (Huber, iteratively) and flag outlier rows.
        #[arg(long)]
        robust: bool,
        /// The measurement set-up [default: six-dof if the file has PSD 3's columns y3, z3,
        /// else two-psd]; two-psd on a six-DOF file ignores PSD 3.
        #[arg(long, value_enum)]
        setup: Option<simulate::SetupArg>,
        /// The model calibrated: improved-dh (pivot shifts), improved-dh+load (plus the
        /// load-dependent set-point correction: the generated crate's constants if the
        /// geometry file is the one it was generated from, else fitted now, ~12 s), or
        /// improved-dh+load+free (plus the free mirror's pose shift, likewise).
        #[arg(long, value_enum, default_value_t = calibrate::DEFAULT_MODEL)]
        model: calibrate::ModelArg,
    },
    /// Choose calibration poses that best determine the parameters.
    ///
    /// From a grid of the workspace (x, y at three levels, a, b at five, c at three; z = 0),
    /// keeping the spot --margin inside both PSDs for the nominal model, chooses --count
    /// poses maximising the smallest singular value (or the determinant) of the weighted
    /// identification Jacobian (greedy, then exchanges), and compares the condition number
    /// with the paper trajectory's.
    PlanPoses {
        /// Number of poses.
        #[arg(long)]
        count: usize,
        /// Parameters to estimate, comma-separated ERRORS.toml keys.
        #[arg(long, value_name = "LIST", default_value = calibrate::DEFAULT_PARAMS)]
        params: String,
        /// What to maximise.
        #[arg(long, value_enum, default_value_t = plan::CriterionArg::MinSv)]
        criterion: plan::CriterionArg,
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
        #[arg(long, value_enum, default_value_t = simulate::SetupArg::TwoPsd)]
        setup: simulate::SetupArg,
    },
}

/// The geometry used when `--geometry` is not given.
pub const DEFAULT_GEOMETRY: &str = "geometry/reference.toml";

/// Reads a geometry file, mapping its error to a one-line message.
pub fn load_geometry(
    path: &std::path::Path,
) -> Result<flexfit_reference::geometry::Geometry, CliError> {
    flexfit_reference::geometry::Geometry::from_path(path).map_err(|e| CliError(e.to_string()))
}

/// A failure the user can act on; printed as one line, exit code 2.
#[derive(Debug)]
pub struct CliError(pub String);

/// Runs the command line; returns the process exit code.
pub fn main() -> i32 {
    let cli = match Cli::try_parse() {
        Ok(cli) => cli,
        Err(e) => {
            let code = if e.use_stderr() { 2 } else { 0 };
            let _ = e.print();
            return code;
        }
    };
    let result = match cli.command {
        Command::Compare {
            geometry,
            json,
            plot,
        } => compare::run(&geometry, json, plot.as_deref()),
        Command::Beam { problem, json } => beam::run(&problem, json),
        Command::Hinge {
            geometry,
            hinge,
            range_deg,
            points,
            json,
        } => hinge::run(&geometry, hinge.as_deref(), range_deg, points, json),
        Command::Fit {
            geometry,
            objective,
            parity,
            max_error,
            json,
            plot,
        } => fit::run(
            &geometry,
            objective.into(),
            parity,
            max_error,
            json,
            plot.as_deref(),
        ),
        Command::Ik {
            model,
            pose,
            poses,
            geometry,
            json,
        } => kin::run_ik(model, pose, poses.as_deref(), geometry.as_deref(), json),
        Command::Fk {
            model,
            actuators,
            actuators_file,
            geometry,
            json,
        } => kin::run_fk(
            model,
            actuators,
            actuators_file.as_deref(),
            geometry.as_deref(),
            json,
        ),
        Command::Simulate {
            errors,
            poses,
            trajectory: _,
            seed,
            noise_scale,
            truth,
            geometry,
            out,
            setup,
            model,
        } => simulate::run(&simulate::Args {
            errors,
            poses,
            seed,
            noise_scale,
            truth,
            geometry,
            out,
            setup,
            model,
        }),
        Command::Calibrate {
            measurements,
            params,
            validate,
            json,
            out,
            geometry,
            rank,
            robust,
            setup,
            model,
        } => calibrate::run(&calibrate::Args {
            measurements: &measurements,
            params: &params,
            validate: validate.as_deref(),
            json,
            out: out.as_deref(),
            geometry: geometry.as_deref(),
            rank,
            robust,
            setup,
            model,
        }),
        Command::PlanPoses {
            count,
            params,
            criterion,
            margin,
            geometry,
            out,
            json,
            setup,
        } => plan::run(&plan::Args {
            count,
            params: &params,
            criterion,
            margin,
            geometry: geometry.as_deref(),
            out: out.as_deref(),
            json,
            setup,
        }),
    };
    match result {
        Ok(text) => {
            print!("{text}");
            0
        }
        Err(CliError(message)) => {
            eprintln!("error: {message}");
            2
        }
    }
}
