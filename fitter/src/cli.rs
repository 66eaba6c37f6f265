//! The `flexfit` command line: one subcommand per step of the flow.

use clap::{Parser, Subcommand};
use std::path::PathBuf;

mod beam;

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
