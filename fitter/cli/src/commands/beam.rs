//! `flexfit beam`: the reference solver on a standalone problem file, and optionally the
//! tangent stiffness at one of its nodes.

use crate::error::CliError;
use crate::output::{Report, emit};
use flexfit_reference::problem::{NodeStiffness, Problem, ProblemSolution};
use serde::Serialize;
use std::fmt::Write as _;
use std::io::Write;
use std::path::PathBuf;

/// `flexfit beam PROBLEM.toml [--json] [--stiffness X,Y,Z]`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// The problem file.
    problem: PathBuf,
    /// Print JSON instead of a table.
    #[arg(long)]
    json: bool,
    /// Also report the 6 × 6 tangent stiffness at the node at X,Y,Z (m, its initial
    /// position) at the loaded equilibrium.
    #[arg(long, value_name = "X,Y,Z", value_parser = parse_point)]
    stiffness: Option<[f64; 3]>,
}

/// Parses `X,Y,Z` (m).
fn parse_point(text: &str) -> Result<[f64; 3], String> {
    let parts: Vec<&str> = text.split(',').map(str::trim).collect();
    let values: Vec<f64> = parts
        .iter()
        .map(|p| p.parse::<f64>().map_err(|e| format!("`{p}`: {e}")))
        .collect::<Result<_, _>>()?;
    match <[f64; 3]>::try_from(values) {
        Ok(v) if v.iter().all(|c| c.is_finite()) => Ok(v),
        Ok(_) => Err("the coordinates must be finite".to_owned()),
        Err(_) => Err(format!(
            "expected three coordinates X,Y,Z in m, got {}",
            parts.len()
        )),
    }
}

/// The solution, as the reference solver reports it (SI units), with the stiffness at a
/// node when asked for.
#[derive(Serialize)]
struct Solution {
    #[serde(flatten)]
    solution: ProblemSolution,
    #[serde(skip_serializing_if = "Option::is_none")]
    stiffness: Option<NodeStiffness>,
}

/// Reads, solves and reports a problem.
pub fn run(args: &Args, out: &mut dyn Write) -> Result<(), CliError> {
    if args.problem.is_dir() {
        return Err(CliError::fail(format!(
            "{}: is a directory, expected the problem file",
            args.problem.display()
        )));
    }
    let problem = Problem::from_path(&args.problem).map_err(|e| CliError::fail(e.to_string()))?;
    let fail = |e: flexfit_reference::problem::ProblemError| CliError::fail(e.to_string());
    let result = match args.stiffness {
        None => Solution {
            solution: problem.solve().map_err(fail)?,
            stiffness: None,
        },
        Some(at) => {
            let (solution, stiffness) = problem.solve_with_stiffness(at).map_err(fail)?;
            Solution {
                solution,
                stiffness: Some(stiffness),
            }
        }
    };
    emit(&result, args.json, out)
}

impl Report for Solution {
    fn table(&self) -> String {
        let mut out = table(&self.solution);
        if let Some(k) = &self.stiffness {
            let _ = writeln!(
                out,
                "tangent stiffness at ({}, {}, {}) m, rows force [N] and moment [N m], columns {} [m, rad]:",
                k.at[0],
                k.at[1],
                k.at[2],
                k.order.join(", ")
            );
            for row in &k.matrix {
                let _ = writeln!(
                    out,
                    "  {}",
                    row.iter()
                        .map(|v| format!("{v:>14.6e}"))
                        .collect::<Vec<_>>()
                        .join(" ")
                );
            }
        }
        out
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
