//! flexfit: kinematics toolchain for flexure-based precision manipulators.
//!
//! The command line over `flexfit-fitter`: one subcommand per step of the flow, each
//! with its arguments (a `clap::Args` struct) and its result (a struct that serialises
//! to the JSON output, printed otherwise as a table) in a module of `commands/`.

mod commands;
mod error;
mod input;
mod model;
mod output;

use clap::{Parser, Subcommand};
use commands::{beam, calibrate, compare, design, fit, hinge, kin, plan, simulate};
use error::CliError;
use std::io::Write;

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
    Beam(beam::Args),
    /// Compare every kinematic model with the full flexure model on a workspace grid.
    Compare(compare::Args),
    /// What a designer checks: stiffness, actuator forces, stresses, eigenfrequencies.
    ///
    /// From the full flexure model over the comparison grid: the mirror's 6 × 6
    /// stiffness at its centre with the actuators held (neutral pose and workspace
    /// corners), each arm's actuation stiffness, the actuator forces, the largest von
    /// Mises stress per leaf with the safety factor, and the six eigenfrequencies of the
    /// mirror on massless arms (with a `[mirror]` table).
    Design(design::Args),
    /// Sweep every distinct three-flexure cross hinge of a geometry over ±range.
    Hinge(hinge::Args),
    /// Sweep and fit the pivot shift ε(θ) of every distinct hinge of a geometry.
    ///
    /// The sweep range and number of angles come from the geometry's [fit] table.
    Fit(fit::Args),
    /// Inverse kinematics: mirror poses to actuator set-points.
    ///
    /// A pose the model cannot reach is reported as an error in its row; the other rows are
    /// still solved and the exit code is 0. Bad arguments or a malformed file give exit code 2.
    /// A file of poses is streamed: read, solved and written 4096 rows at a time.
    Ik(kin::IkArgs),
    /// Forward kinematics: actuator set-points to mirror poses.
    ///
    /// Set-points the model cannot reach are reported as an error in their row; the other
    /// rows are still solved and the exit code is 0. Bad arguments or a malformed file give
    /// exit code 2. A file of set-points is streamed.
    Fk(kin::FkArgs),
    /// Simulate calibration measurements: commanded poses, encoder readings, PSD readings.
    ///
    /// Set-points come from the nominal (--model) inverse; the truth model with the
    /// injected errors gives the attained pose, the set-up model (with its injected errors
    /// and noise) the PSD readings. Writes MEAS.csv with header
    /// `x,y,z,a,b,c,r1,r2,r3,r4,r5,r6,x1,y1,x2,y2` (SI units); with `--setup six-dof`
    /// also PSD 3's `y3,z3`.
    Simulate(simulate::Args),
    /// Calibrate the nominal model from a measurement file (iterated truncated SVD).
    ///
    /// Prints the weights, condition number, singular values, small-singular-value
    /// combinations, the error norm against the number of singular values kept (rank
    /// chosen by leave-one-out cross-validation, or on --validate), the iterations, and
    /// the estimate with standard deviations and 95 % intervals. Exit code 2 on a
    /// malformed file, an off-sensor reading or a pose set that cannot identify the
    /// parameters.
    Calibrate(calibrate::Args),
    /// Choose calibration poses that best determine the parameters.
    ///
    /// From a grid of the workspace (x, y at three levels, a, b at five, c at three; z = 0),
    /// keeping the spot --margin inside both PSDs for the nominal model, chooses --count
    /// poses maximising the smallest singular value (or the determinant) of the weighted
    /// identification Jacobian (greedy, then exchanges), and compares the condition number
    /// with the paper trajectory's.
    PlanPoses(plan::Args),
}

fn run(command: &Command, out: &mut dyn Write) -> Result<(), CliError> {
    match command {
        Command::Beam(a) => beam::run(a, out),
        Command::Compare(a) => compare::run(a, out),
        Command::Design(a) => design::run(a, out),
        Command::Hinge(a) => hinge::run(a, out),
        Command::Fit(a) => fit::run(a, out),
        Command::Ik(a) => kin::run_ik(a, out),
        Command::Fk(a) => kin::run_fk(a, out),
        Command::Simulate(a) => simulate::run(a, out),
        Command::Calibrate(a) => calibrate::run(a, out),
        Command::PlanPoses(a) => plan::run(a, out),
    }
}

fn main() -> std::process::ExitCode {
    let cli = match Cli::try_parse() {
        Ok(cli) => cli,
        Err(e) => {
            let code = if e.use_stderr() { 2 } else { 0 };
            let _ = e.print();
            return std::process::ExitCode::from(code);
        }
    };
    let stdout = std::io::stdout();
    let mut out = std::io::BufWriter::new(stdout.lock());
    let result = run(&cli.command, &mut out)
        .and_then(|()| out.flush().map_err(|e| CliError::output("the output", &e)));
    match result {
        Ok(()) | Err(CliError::Closed) => std::process::ExitCode::SUCCESS,
        Err(CliError::Fail(message)) => {
            // what was written so far goes out before the error
            let _ = out.flush();
            eprintln!("error: {message}");
            std::process::ExitCode::from(2)
        }
    }
}
