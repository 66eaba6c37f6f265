//! The `flexfit` command line: one subcommand per step of the flow.

use clap::{Parser, Subcommand};
use std::path::PathBuf;

mod beam;
mod hinge;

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
        Command::Beam { problem, json } => beam::run(&problem, json),
        Command::Hinge {
            geometry,
            hinge,
            range_deg,
            points,
            json,
        } => hinge::run(&geometry, hinge.as_deref(), range_deg, points, json),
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
