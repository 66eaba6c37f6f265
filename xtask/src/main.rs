//! Project automation: `cargo xtask regenerate [--geometry FILE] [--out DIR [--name
//! PACKAGE]] [--check]`.

use clap::{Parser, Subcommand};
use std::path::{Path, PathBuf};
use std::process::ExitCode;

mod capi;
mod horner;
mod literals;
mod out;
mod regenerate;
mod render;

#[derive(Debug, Parser)]
#[command(name = "xtask")]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Debug, Subcommand)]
enum Command {
    /// Sweep and fit the hinges of a geometry and write the generated firmware crate.
    Regenerate {
        /// The geometry file (default: geometry/reference.toml of the workspace).
        #[arg(long)]
        geometry: Option<PathBuf>,
        /// Write a complete crate for this geometry into DIR (its `Cargo.toml` and
        /// `src/lib.rs`) instead of the workspace's `generated/`: for a firmware project.
        #[arg(long, value_name = "DIR")]
        out: Option<PathBuf>,
        /// Package name of the crate written by --out (default
        /// `flexfit-generated-<file stem>`).
        #[arg(long, value_name = "PACKAGE")]
        name: Option<String>,
        /// Do not write; exit non-zero when the checked-in crate differs.
        #[arg(long)]
        check: bool,
    },
}

/// The workspace root (the parent of this crate).
pub fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .parent()
        .expect("xtask lives in the workspace")
        .to_path_buf()
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    let result = match cli.command {
        Command::Regenerate {
            geometry,
            out,
            name,
            check,
        } => regenerate::run(
            geometry.as_deref(),
            check,
            &regenerate::Destination { out, name },
        ),
    };
    match result {
        Ok(message) => {
            eprintln!("{message}");
            ExitCode::SUCCESS
        }
        Err(message) => {
            eprintln!("error: {message}");
            ExitCode::from(2)
        }
    }
}
