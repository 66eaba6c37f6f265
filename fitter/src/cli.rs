//! The `flexfit` command line: one subcommand per step of the flow.

use clap::{Parser, Subcommand};
use std::path::PathBuf;

mod beam;
pub mod compare;
mod fit;
mod hinge;
mod kin;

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
        #[arg(long, value_enum, default_value_t = crate::hinge_fit::ParityChoice::Geometry)]
        parity: crate::hinge_fit::ParityChoice,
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
