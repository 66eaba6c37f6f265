//! `--model`, `--constants` and `--geometry`, the same for every command that takes
//! them, and the nominal model they stand for (`flexfit_fitter::nominal::build`).

use crate::error::CliError;
use flexfit_fitter::nominal::{Constants, GeneratedConstants, ModelKind, Nominal, build};
use flexfit_reference::geometry::{GeometryFile, MAX_FILE_BYTES, MeasurementSpec};
use flexfit_reference::input::ReadError;
use std::io::IsTerminal;
use std::path::Path;

/// The geometry used when `--geometry` is not given.
pub const DEFAULT_GEOMETRY: &str = "geometry/reference.toml";

/// `--model`: one value set for every command that takes one.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum ModelArg {
    /// Rigid links between spherical joints (paper section 2.3).
    FirstOrder,
    /// Serial chains with ideal hinges.
    BasicDh,
    /// Serial chains with the hinges' pivot shifts (the paper's improved model).
    ImprovedDh,
    /// The improved model plus the load correction of the set-points (the generated
    /// crate's `inverse`/`forward`: the mirror held, as the flexure model's inverse
    /// analysis).
    #[value(name = "improved-dh+load")]
    ImprovedDhLoad,
    /// That model for a free mirror: plus the free mirror's pose shift (a real mount;
    /// the generated crate's `inverse_free_mirror`/`forward_free_mirror`).
    #[value(name = "improved-dh+load+free")]
    ImprovedDhLoadFree,
    /// The full flexure model (beam members), solved by the reference solver.
    Reference,
    /// Alias of `improved-dh+load --constants generated`.
    Generated,
    /// Alias of `improved-dh+load+free --constants generated`.
    #[value(name = "generated+free")]
    GeneratedFree,
}

impl ModelArg {
    /// The name as given on the command line (and echoed in JSON outputs).
    pub fn name(self) -> &'static str {
        match self {
            ModelArg::Reference => "reference",
            ModelArg::Generated => "generated",
            ModelArg::GeneratedFree => "generated+free",
            other => other
                .kind()
                .map_or("reference", flexfit_fitter::nominal::ModelKind::name),
        }
    }

    /// The kinematic model it stands for; `None` for the full flexure model.
    pub fn kind(self) -> Option<ModelKind> {
        match self {
            ModelArg::FirstOrder => Some(ModelKind::FirstOrder),
            ModelArg::BasicDh => Some(ModelKind::BasicDh),
            ModelArg::ImprovedDh => Some(ModelKind::ImprovedDh),
            ModelArg::ImprovedDhLoad | ModelArg::Generated => Some(ModelKind::ImprovedDhLoad),
            ModelArg::ImprovedDhLoadFree | ModelArg::GeneratedFree => {
                Some(ModelKind::ImprovedDhLoadFree)
            }
            ModelArg::Reference => None,
        }
    }

    /// The constants it takes with `--constants constants`: the aliases fix them to the
    /// generated crate's, and contradict `--constants fit`.
    pub fn constants(self, constants: ConstantsArg) -> Result<Constants, CliError> {
        match (self, constants) {
            (ModelArg::Generated | ModelArg::GeneratedFree, ConstantsArg::Fit) => {
                Err(CliError::fail(format!(
                    "--model {} is the generated crate's constants, so --constants fit \
                     contradicts it; use --model {} --constants fit",
                    self.name(),
                    self.kind().map_or("", ModelKind::name)
                )))
            }
            (ModelArg::Generated | ModelArg::GeneratedFree, _) => Ok(Constants::Generated),
            (_, c) => Ok(c.into()),
        }
    }

    /// The kinematic model, or an error naming `flag` for the full flexure model where
    /// a command cannot use it.
    pub fn kinematic(self, flag: &str) -> Result<ModelKind, CliError> {
        self.kind().ok_or_else(|| {
            CliError::fail(format!(
                "{flag} reference: this command needs a kinematic model (first-order, \
                 basic-dh, improved-dh, improved-dh+load, improved-dh+load+free)"
            ))
        })
    }
}

/// `--model` and `--constants` of the commands that need a kinematic nominal model
/// (`simulate`, `calibrate`, `plan-poses`).
#[derive(Debug, Clone, Copy, clap::Args)]
pub struct NominalArgs {
    /// The nominal model (a kinematic one).
    #[arg(long, value_enum, default_value_t = ModelArg::ImprovedDh)]
    pub model: ModelArg,
    /// Where the fitted parts of the model come from.
    #[arg(long, value_enum, default_value_t = ConstantsArg::Auto)]
    pub constants: ConstantsArg,
}

impl NominalArgs {
    /// The kinematic model and its constants (`--model reference` is an error).
    pub fn resolve(&self) -> Result<(ModelKind, Constants), CliError> {
        Ok((
            self.model.kinematic("--model")?,
            self.model.constants(self.constants)?,
        ))
    }
}

/// `--constants`: where the fitted parts of a model come from.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, clap::ValueEnum)]
pub enum ConstantsArg {
    /// The generated crate's constants when the geometry file is the one it was
    /// generated from (same FNV-1a hash of its bytes), else fitted now; the output says
    /// which.
    #[default]
    Auto,
    /// The generated crate's constants; an error for another geometry.
    Generated,
    /// Fitted now (pivot shifts in ~0.05 s; the load correction ~12 s and the free
    /// mirror ~10 s in release, from the full flexure model).
    Fit,
}

impl From<ConstantsArg> for Constants {
    fn from(c: ConstantsArg) -> Constants {
        match c {
            ConstantsArg::Auto => Constants::Auto,
            ConstantsArg::Generated => Constants::Generated,
            ConstantsArg::Fit => Constants::Fit,
        }
    }
}

/// Reads at most [`MAX_FILE_BYTES`] of `path` (`what` names it in messages).
pub fn read_bounded(path: &Path, what: &str) -> Result<Vec<u8>, CliError> {
    let file = path.display();
    if path.is_dir() {
        return Err(CliError::fail(format!(
            "{file}: is a directory, expected the {what}"
        )));
    }
    flexfit_reference::input::read_bounded(path).map_err(|e| match e {
        ReadError::Io(e) => CliError::fail(format!("{file}: cannot read the {what}: {e}")),
        ReadError::TooLarge => CliError::fail(format!(
            "{file}: larger than {} MiB; that is not a {what}",
            MAX_FILE_BYTES >> 20
        )),
    })
}

/// Reads and validates the geometry file at `path` (default [`DEFAULT_GEOMETRY`]) with
/// the hash of its bytes.
pub fn read_geometry(path: Option<&Path>) -> Result<GeometryFile, CliError> {
    let path = path.unwrap_or(Path::new(DEFAULT_GEOMETRY));
    if path.is_dir() {
        return Err(CliError::fail(format!(
            "{}: is a directory, expected the geometry file",
            path.display()
        )));
    }
    GeometryFile::read(path).map_err(|e| CliError::fail(e.to_string()))
}

/// The measurement set-up of the geometry file `g` (its `[measurement]` table), which
/// simulations, calibrations and pose plans need.
pub fn measurement_setup(g: &GeometryFile) -> Result<&MeasurementSpec, CliError> {
    g.geometry.measurement().ok_or_else(|| {
        CliError::fail(format!(
            "{}: no [measurement] table: the set-up (laser, l1, l2, PSDs, noise) is needed",
            g.path.display()
        ))
    })
}

/// The nominal model `kind` of the geometry file `g` with its fitted parts from
/// `constants`.
pub fn build_model(
    g: &GeometryFile,
    kind: ModelKind,
    constants: Constants,
) -> Result<Nominal, CliError> {
    build(
        &g.geometry,
        g.hash,
        kind,
        constants,
        Some(&generated()),
        std::io::stderr().is_terminal(),
    )
    .map_err(|e| CliError::fail(format!("{}: {e}", g.path.display())))
}

/// The constants baked into the generated crate this binary is built with.
pub fn generated() -> GeneratedConstants {
    GeneratedConstants {
        geometry_hash: flexfit_generated::GEOMETRY_HASH,
        manipulator: flexfit_generated::MANIPULATOR,
        free_mirror: flexfit_generated::FREE_MIRROR,
    }
}
