//! Project automation: `cargo xtask regenerate [--geometry FILE] [--out DIR [--name
//! PACKAGE]] [--accept-error METRES] [--check]`.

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
        /// Write the crate even when its model misses the accuracy goal against the full
        /// flexure model (0.3 µm over the comparison grid), up to this error, m (e.g.
        /// 5e-6); the refusal says how far off the design is.
        #[arg(long, value_name = "METRES", value_parser = positive_metres)]
        accept_error: Option<f64>,
    },
}

/// `--accept-error`'s value: a positive, finite length in metres.
fn positive_metres(text: &str) -> Result<f64, String> {
    match text.parse::<f64>() {
        Ok(v) if v.is_finite() && v > 0.0 => Ok(v),
        _ => Err(format!(
            "`{text}` is not a positive length in metres (for example 5e-6 for 5 µm)"
        )),
    }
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
            accept_error,
        } => regenerate::run(
            geometry.as_deref(),
            check,
            &regenerate::Destination {
                out,
                name,
                accept_error,
            },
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

#[cfg(test)]
mod tests {
    use super::positive_metres;

    #[test]
    fn accept_error_takes_a_positive_length_in_metres() {
        assert_eq!(positive_metres("5e-6"), Ok(5e-6));
        for bad in ["0", "-1e-6", "inf", "NaN", "5 µm", ""] {
            let e = positive_metres(bad).expect_err(bad);
            assert!(e.contains("positive length in metres"), "{e}");
        }
    }
}
