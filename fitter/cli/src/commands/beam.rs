//! `flexfit beam`: the reference solver on a standalone problem file.

use crate::error::CliError;
use crate::output::{Report, emit};
use flexfit_reference::problem::{Problem, ProblemSolution};
use serde::Serialize;
use std::fmt::Write as _;
use std::io::Write;
use std::path::PathBuf;

/// `flexfit beam PROBLEM.toml [--json]`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// The problem file.
    problem: PathBuf,
    /// Print JSON instead of a table.
    #[arg(long)]
    json: bool,
}

/// The solution, as the reference solver reports it (SI units).
#[derive(Serialize)]
#[serde(transparent)]
struct Solution(ProblemSolution);

/// Reads, solves and reports a problem.
pub fn run(args: &Args, out: &mut dyn Write) -> Result<(), CliError> {
    if args.problem.is_dir() {
        return Err(CliError::fail(format!(
            "{}: is a directory, expected the problem file",
            args.problem.display()
        )));
    }
    let problem = Problem::from_path(&args.problem).map_err(|e| CliError::fail(e.to_string()))?;
    let solution = problem.solve().map_err(|e| CliError::fail(e.to_string()))?;
    emit(&Solution(solution), args.json, out)
}

impl Report for Solution {
    fn table(&self) -> String {
        table(&self.0)
    }
}

fn table(s: &ProblemSolution) -> String {
    let mut out = String::new();
    let _ = writeln!(
        out,
        "{:>4}  {:>14} {:>14} {:>14}  {:>13} {:>13} {:>13}  {:>10}",
        "node", "x [mm]", "y [mm]", "z [mm]", "ux [µm]", "uy [µm]", "uz [µm]", "angle [°]"
    );
    for (i, n) in s.nodes.iter().enumerate() {
        let angle = 2.0 * n.rotation[0].abs().min(1.0).acos();
        let _ = writeln!(
            out,
            "{:>4}  {:>14.9} {:>14.9} {:>14.9}  {:>13.6} {:>13.6} {:>13.6}  {:>10.6}",
            i,
            n.position[0] * 1e3,
            n.position[1] * 1e3,
            n.position[2] * 1e3,
            n.displacement[0] * 1e6,
            n.displacement[1] * 1e6,
            n.displacement[2] * 1e6,
            angle.to_degrees()
        );
    }
    for r in &s.reactions {
        let _ = writeln!(
            out,
            "reaction at ({:.6}, {:.6}, {:.6}) mm: force [{:.6e}, {:.6e}, {:.6e}] N, moment [{:.6e}, {:.6e}, {:.6e}] N m",
            r.at[0] * 1e3,
            r.at[1] * 1e3,
            r.at[2] * 1e3,
            r.force[0],
            r.force[1],
            r.force[2],
            r.moment[0],
            r.moment[1],
            r.moment[2]
        );
    }
    let _ = writeln!(
        out,
        "Newton iterations: {}, load steps: {}; discretisation: {}, segments per member {:?}, estimated error {:.1e}",
        s.iterations,
        s.load_steps,
        s.discretisation.scheme,
        s.discretisation.segments_per_member,
        s.discretisation.estimated_error
    );
    out
}
