//! The one way to build a nominal model: a validated geometry and the byte hash of its
//! file in, the model a user asked for ([`ModelKind`]) out, with where each of its parts
//! came from ([`Sources`]): fitted now, or the constants of the generated crate when the
//! geometry is the one it was generated from.
//!
//! Every consumer (the generator, `flexfit compare`, `ik`, `fk`, `simulate`,
//! `calibrate`, `plan-poses`, the tests) calls [`build`]; nothing else assembles a
//! model. The fitted parts are rounded as the generator rounds them
//! ([`super::rounding`]), so a model fitted now is bit for bit the generated crate's
//! when the geometry is the same.

use super::free_mirror::{FreeMirrorError, FreeMirrorFit};
use super::load_correction::{LoadCorrectionError, LoadCorrectionFit};
use super::manipulator::{ParamsError, manipulator, with_load_correction};
use super::rounding::{round_free_mirror, round_hinge_fit, round_load_correction};
use crate::hinge::fit::{GeometryFitError, HingeFit, ParityChoice, fit_geometry};
use crate::hinge::polynomial::Objective;
use flexfit_kinematics::{
    Actuators, Error, FreeMirror, HingeShift, LoadCorrection, Manipulator, Model, Pose,
};
use flexfit_reference::geometry::Geometry;
use serde::Serialize;
use std::fmt::Write as _;

/// The nominal model a user asks for (`--model`): which parts it has.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum ModelKind {
    /// Rigid links between spherical joints (paper section 2.3).
    FirstOrder,
    /// Serial chains with ideal hinges.
    BasicDh,
    /// Serial chains with pivot-shifting hinges (paper section 2.6).
    ImprovedDh,
    /// The improved model plus the load correction of each arm's set-point: the model
    /// of the generated crate's `inverse`/`forward` (the mirror held, as the flexure
    /// model's inverse analysis).
    ImprovedDhLoad,
    /// That model for a free mirror: its poses plus the free mirror's pose shift, the
    /// model of a real mount (the generated crate's `*_free_mirror` functions).
    ImprovedDhLoadFree,
}

impl ModelKind {
    /// Every kind, simplest first.
    pub const ALL: [ModelKind; 5] = [
        ModelKind::FirstOrder,
        ModelKind::BasicDh,
        ModelKind::ImprovedDh,
        ModelKind::ImprovedDhLoad,
        ModelKind::ImprovedDhLoadFree,
    ];

    /// The name on the command line and in JSON.
    pub fn name(self) -> &'static str {
        match self {
            ModelKind::FirstOrder => "first-order",
            ModelKind::BasicDh => "basic-dh",
            ModelKind::ImprovedDh => "improved-dh",
            ModelKind::ImprovedDhLoad => "improved-dh+load",
            ModelKind::ImprovedDhLoadFree => "improved-dh+load+free",
        }
    }

    /// How the kinematics evaluates it.
    pub fn kinematic_model(self) -> Model {
        match self {
            ModelKind::FirstOrder => Model::FirstOrder,
            ModelKind::BasicDh => Model::BasicDh,
            _ => Model::ImprovedDh,
        }
    }

    /// Whether the hinges carry their fitted pivot shifts.
    pub fn has_pivot_shifts(self) -> bool {
        matches!(
            self,
            ModelKind::ImprovedDh | ModelKind::ImprovedDhLoad | ModelKind::ImprovedDhLoadFree
        )
    }

    /// Whether the arms' set-points carry the load correction.
    pub fn has_load_correction(self) -> bool {
        matches!(
            self,
            ModelKind::ImprovedDhLoad | ModelKind::ImprovedDhLoadFree
        )
    }

    /// Whether the poses carry the free mirror's pose shift.
    pub fn has_free_mirror(self) -> bool {
        self == ModelKind::ImprovedDhLoadFree
    }

    /// Whether every part of `other` is a part of this kind, so that `other` can be
    /// taken from a model of this kind without fitting anything ([`Nominal::reduced`]).
    pub fn contains(self, other: ModelKind) -> bool {
        (!other.has_pivot_shifts() || self.has_pivot_shifts())
            && (!other.has_load_correction() || self.has_load_correction())
            && (!other.has_free_mirror() || self.has_free_mirror())
    }
}

/// Where the fitted parts of a model come from (`--constants`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Constants {
    /// The generated crate's constants when the geometry file's bytes hash to its
    /// `GEOMETRY_HASH`, else fitted now.
    #[default]
    Auto,
    /// The generated crate's constants; an error for any other geometry.
    Generated,
    /// Fitted now from the geometry (sweeps, and for the load correction and the free
    /// mirror, reference analyses of the full flexure model).
    Fit,
}

impl Constants {
    /// The name on the command line.
    pub fn name(self) -> &'static str {
        match self {
            Constants::Auto => "auto",
            Constants::Generated => "generated",
            Constants::Fit => "fit",
        }
    }
}

/// Where one part of a built model came from.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Source {
    /// The model does not have this part.
    None,
    /// Fitted now from the geometry.
    Fitted,
    /// The constants of the generated crate.
    Generated,
}

impl Source {
    /// The name in JSON and tables.
    pub fn name(self) -> &'static str {
        match self {
            Source::None => "none",
            Source::Fitted => "fitted",
            Source::Generated => "generated",
        }
    }
}

/// Where each part of a model came from.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
pub struct Sources {
    /// The hinges' pivot shifts.
    pub pivot_shifts: Source,
    /// The arms' load correction.
    pub load_correction: Source,
    /// The free mirror's pose shift.
    pub free_mirror: Source,
}

/// The constants a generated crate bakes in, as its caller hands them over (the fitter
/// itself never depends on the crate it generates).
#[derive(Debug, Clone, Copy)]
pub struct GeneratedConstants {
    /// FNV-1a 64 of the bytes of the geometry file it was generated from.
    pub geometry_hash: u64,
    /// Its parameters: pivot shifts and load correction included.
    pub manipulator: Manipulator,
    /// Its free mirror's pose shift.
    pub free_mirror: FreeMirror,
}

/// What was fitted now to build a model, with the fits' own accuracy.
#[derive(Debug, Clone, Default)]
pub struct Fits {
    /// The hinges' pivot-shift fits (coefficients rounded as in the model).
    pub hinges: Option<Vec<HingeFit>>,
    /// The load correction's fit.
    pub load_correction: Option<LoadCorrectionFit>,
    /// The free mirror's fit.
    pub free_mirror: Option<FreeMirrorFit>,
}

/// A nominal model ready to evaluate.
#[derive(Debug, Clone)]
pub struct Nominal {
    /// Which model.
    pub kind: ModelKind,
    /// Its parameters, evaluated with [`ModelKind::kinematic_model`].
    pub manipulator: Manipulator,
    /// The free mirror's pose shift ([`ModelKind::ImprovedDhLoadFree`] only).
    pub free_mirror: Option<FreeMirror>,
    /// Where each part came from.
    pub sources: Sources,
    /// FNV-1a 64 of the geometry file's bytes.
    pub geometry_hash: u64,
    /// The generated crate's geometry hash, if a crate was handed over.
    pub generated_hash: Option<u64>,
    /// What was fitted now.
    pub fits: Fits,
    /// Per arm, how far along its mount frame's z its chain's first joint lies beyond
    /// the base point b_i, m (the layout's l0: 0 with the actuator first). The mount
    /// errors turn the chain about b_i, not about its first joint
    /// ([`crate::calibration::GeometricErrors::apply`]).
    pub chain_offsets: [f64; 6],
}

/// Why a model cannot be built.
#[derive(Debug, thiserror::Error)]
pub enum NominalError {
    /// `--constants generated` for a geometry the generated crate was not made from.
    #[error(
        "--constants generated: the geometry file hashes to 0x{file:016x}, not the generated \
         crate's 0x{generated:016x}; regenerate the crate from it (`cargo xtask regenerate \
         --geometry FILE`) or use --constants fit"
    )]
    NotTheGeneratedGeometry {
        /// The file's hash.
        file: u64,
        /// The generated crate's.
        generated: u64,
    },
    /// `--constants generated` where no generated crate is at hand.
    #[error("--constants generated: no generated crate is linked here; use --constants fit")]
    NoGeneratedCrate,
    /// A hinge sweep or fit failed.
    #[error(transparent)]
    HingeFit(#[from] GeometryFitError),
    /// The fits do not fit the kinematics.
    #[error(transparent)]
    Params(#[from] ParamsError),
    /// The load correction could not be fitted.
    #[error(transparent)]
    LoadCorrection(#[from] LoadCorrectionError),
    /// The free mirror's pose shift could not be fitted.
    #[error(transparent)]
    FreeMirror(#[from] FreeMirrorError),
    /// A fitting thread panicked (a bug).
    #[error("the {0} fit panicked")]
    Panicked(&'static str),
}

/// Builds the nominal model `kind` of `geometry`, whose file's bytes hash (FNV-1a 64) to
/// `file_hash`, with its fitted parts from `constants`; `generated` is the generated
/// crate's constants where the caller links it. With `show_progress` the hinge sweeps
/// draw a progress bar on stderr.
///
/// Fitting takes ~0.05 s for the pivot shifts, ~12 s for the load correction and ~10 s
/// for the free mirror in release (the last two in parallel); the generated crate's
/// constants take nothing.
pub fn build(
    geometry: &Geometry,
    file_hash: u64,
    kind: ModelKind,
    constants: Constants,
    generated: Option<&GeneratedConstants>,
    show_progress: bool,
) -> Result<Nominal, NominalError> {
    let matching = generated.filter(|g| g.geometry_hash == file_hash);
    let use_generated = match constants {
        Constants::Fit => false,
        Constants::Auto => matching.is_some(),
        Constants::Generated => match (generated, matching) {
            (None, _) => return Err(NominalError::NoGeneratedCrate),
            (Some(g), None) => {
                return Err(NominalError::NotTheGeneratedGeometry {
                    file: file_hash,
                    generated: g.geometry_hash,
                });
            }
            (Some(_), Some(_)) => true,
        },
    };
    match matching {
        Some(g) if use_generated => Ok(Nominal {
            chain_offsets: chain_offsets(geometry),
            ..from_generated(kind, g)
        }),
        _ => {
            let full = fit(
                geometry,
                file_hash,
                kind,
                generated.map(|g| g.geometry_hash),
                show_progress,
            )?;
            Ok(full
                .reduced(kind)
                .expect("a fitted model has every part `kind` asks for"))
        }
    }
}

/// [`Nominal::chain_offsets`] of `geometry`.
fn chain_offsets(geometry: &Geometry) -> [f64; 6] {
    std::array::from_fn(|i| geometry.arm_layout(i).l0)
}

/// The nominal model `kind` of the generated crate's constants `generated`, for its
/// own geometry (no geometry file is needed: the constants are the model). Its
/// [`Nominal::chain_offsets`] are 0, which is right for kinematics alone; [`build`] sets
/// them from the geometry file, as calibration needs.
pub fn from_generated(kind: ModelKind, generated: &GeneratedConstants) -> Nominal {
    let full = Nominal {
        kind: ModelKind::ImprovedDhLoadFree,
        manipulator: generated.manipulator,
        free_mirror: Some(generated.free_mirror),
        sources: Sources {
            pivot_shifts: Source::Generated,
            load_correction: Source::Generated,
            free_mirror: Source::Generated,
        },
        geometry_hash: generated.geometry_hash,
        generated_hash: Some(generated.geometry_hash),
        fits: Fits::default(),
        chain_offsets: [0.0; 6],
    };
    full.reduced(kind)
        .expect("the generated crate has every part of every kind")
}

/// Fits what `kind` needs from `geometry`, as the generator does: pivot shifts of the
/// geometry's `[fit]` settings (least squares, parity from the hinge's symmetry),
/// rounded; the load correction against the model with those rounded shifts; the free
/// mirror independently, in parallel.
fn fit(
    geometry: &Geometry,
    file_hash: u64,
    kind: ModelKind,
    generated_hash: Option<u64>,
    show_progress: bool,
) -> Result<Nominal, NominalError> {
    let ideal = manipulator(geometry, None)?;
    let mut out = Nominal {
        kind,
        manipulator: ideal,
        free_mirror: None,
        sources: Sources {
            pivot_shifts: Source::None,
            load_correction: Source::None,
            free_mirror: Source::None,
        },
        geometry_hash: file_hash,
        generated_hash,
        fits: Fits::default(),
        chain_offsets: chain_offsets(geometry),
    };
    if !kind.has_pivot_shifts() {
        return Ok(out);
    }
    let (_, raw) = fit_geometry(
        geometry,
        Objective::L2,
        ParityChoice::Geometry,
        geometry.fit().max_error,
        show_progress,
    )?;
    let hinges: Vec<HingeFit> = raw.iter().map(round_hinge_fit).collect();
    let shifted = manipulator(geometry, Some(&hinges))?;
    out.manipulator = shifted;
    out.sources.pivot_shifts = Source::Fitted;
    out.fits.hinges = Some(hinges);
    if !kind.has_load_correction() {
        return Ok(out);
    }
    let (load, free) = std::thread::scope(|s| {
        let free = kind
            .has_free_mirror()
            .then(|| s.spawn(|| super::free_mirror::fit_geometry(geometry)));
        let load = super::load_correction::fit_geometry(geometry, &shifted);
        let free = free.map(|h| h.join());
        (load, free)
    });
    let mut load = load?;
    round_load_correction(&mut load.correction);
    for k in &mut load.kinds {
        round_load_correction(&mut k.correction);
    }
    out.manipulator = shifted;
    for (arm, c) in out.manipulator.arms.iter_mut().zip(load.arm_corrections()) {
        arm.load_correction = c;
    }
    out.sources.load_correction = Source::Fitted;
    out.fits.load_correction = Some(load);
    if let Some(free) = free {
        let mut free = free.map_err(|_| NominalError::Panicked("free-mirror"))??;
        round_free_mirror(&mut free.mirror);
        out.free_mirror = Some(free.mirror);
        out.sources.free_mirror = Source::Fitted;
        out.fits.free_mirror = Some(free);
    }
    Ok(out)
}

impl Nominal {
    /// How the kinematics evaluates it.
    pub fn model(&self) -> Model {
        self.kind.kinematic_model()
    }

    /// The model `kind` taken from this one without fitting anything: parts `kind` does
    /// not have are removed (ideal hinges, no load correction, no free mirror). `None`
    /// when `kind` has a part this model lacks.
    pub fn reduced(&self, kind: ModelKind) -> Option<Nominal> {
        if !self.kind.contains(kind) {
            return None;
        }
        let mut out = self.clone();
        out.kind = kind;
        if !kind.has_pivot_shifts() {
            for arm in &mut out.manipulator.arms {
                arm.hinges = [HingeShift::IDEAL; 4];
            }
            out.sources.pivot_shifts = Source::None;
            out.fits.hinges = None;
        }
        if !kind.has_load_correction() {
            out.manipulator = with_load_correction(&out.manipulator, &LoadCorrection::NONE);
            out.sources.load_correction = Source::None;
            out.fits.load_correction = None;
        }
        if !kind.has_free_mirror() {
            out.free_mirror = None;
            out.sources.free_mirror = Source::None;
            out.fits.free_mirror = None;
        }
        Some(out)
    }

    /// Set-points (m) for the mirror pose `pose`; for a free mirror, of the held pose
    /// whose release lands the mirror at `pose`.
    pub fn inverse(&self, pose: &Pose) -> Result<Actuators, Error> {
        let held = self.held_pose(pose)?;
        self.manipulator.inverse(self.model(), &held)
    }

    /// The pose the set-points `setpoints` (m) give; for a free mirror, where the mirror
    /// settles when released.
    pub fn forward(&self, setpoints: &Actuators) -> Result<Pose, Error> {
        let held = self.manipulator.forward(self.model(), setpoints)?;
        match &self.free_mirror {
            Some(f) => f.free_pose(&held),
            None => Ok(held),
        }
    }

    /// The held pose the kinematic chains must reach for the mirror pose `pose`: `pose`
    /// itself unless the model has a free mirror.
    pub fn held_pose(&self, pose: &Pose) -> Result<Pose, Error> {
        match &self.free_mirror {
            Some(f) => f.held_pose(pose),
            None => Ok(*pose),
        }
    }

    /// One line for the output: the model and where each part came from.
    pub fn description(&self) -> String {
        let mut s = String::from(match self.kind {
            ModelKind::FirstOrder => "first-order geometric (rigid links, spherical joints)",
            ModelKind::BasicDh => "basic D-H (ideal hinges)",
            ModelKind::ImprovedDh => "improved D-H (pivot shifts)",
            ModelKind::ImprovedDhLoad => "improved D-H with the load correction",
            ModelKind::ImprovedDhLoadFree => {
                "improved D-H with the load correction and the free mirror's pose shift \
                 (a free mirror: the model's poses + δp)"
            }
        });
        let generated = [
            self.sources.pivot_shifts,
            self.sources.load_correction,
            self.sources.free_mirror,
        ]
        .contains(&Source::Generated);
        if generated {
            let _ = write!(
                s,
                "; constants of the generated crate (geometry hash 0x{:016x} matches)",
                self.geometry_hash
            );
        } else if self.sources.pivot_shifts == Source::Fitted {
            s.push_str("; fitted now (");
            let mut parts = vec!["pivot shifts".to_string()];
            if let Some(f) = &self.fits.load_correction {
                let kinds = match f.kinds.len() {
                    0 | 1 => String::new(),
                    n => format!(" over {n} kinds of arm"),
                };
                parts.push(format!(
                    "load correction: {} samples{kinds}, max residual {:.2} nm",
                    f.samples,
                    f.max_residual * 1e9
                ));
            }
            if let Some(f) = &self.fits.free_mirror {
                parts.push(format!(
                    "free mirror: {} poses, max residual {:.2} nm, {:.3} µrad",
                    f.samples,
                    f.max_residual[0] * 1e9,
                    f.max_residual[1] * 1e6
                ));
            }
            s.push_str(&parts.join("; "));
            s.push(')');
            match self.generated_hash {
                Some(g) if g != self.geometry_hash => {
                    let _ = write!(
                        s,
                        "; geometry hash 0x{:016x}, not the generated crate's 0x{g:016x}",
                        self.geometry_hash
                    );
                }
                _ => {}
            }
        }
        s
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use flexfit_reference::geometry::GeometryFile;
    use std::path::Path;

    /// The hexapod's struts, as its file lays them out (pivots at 5, 13, 31 (actuator),
    /// 49, 67, 75 mm of an 80 mm strut), become chains starting at the base pivot.
    #[test]
    fn the_hexapods_struts_become_chains_from_their_first_pivot() {
        use flexfit_kinematics::Joint;
        let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../geometry/hexapod.toml");
        let file = GeometryFile::read(&path).unwrap();
        let nominal = build(
            &file.geometry,
            file.hash,
            ModelKind::BasicDh,
            Constants::Fit,
            None,
            false,
        )
        .unwrap();
        let expected = [8e-3, 18e-3, 18e-3, 18e-3, 8e-3, 5e-3];
        for (i, arm) in nominal.manipulator.arms.iter().enumerate() {
            assert_eq!(
                arm.sequence.joints,
                [
                    Joint::HingeX,
                    Joint::HingeY,
                    Joint::Actuator,
                    Joint::Torsion,
                    Joint::HingeX,
                    Joint::HingeY
                ]
            );
            for (k, (l, e)) in arm.lengths.iter().zip(expected).enumerate() {
                assert!((l - e).abs() < 1e-15, "arm {i} l{}", k + 1);
            }
            // the first pivot lies 75 mm below the attachment point along the strut
            let z = arm.base_frame[2];
            for ((b, p), z) in arm.base.iter().zip(arm.attach).zip(z) {
                assert!((b - (p - 75e-3 * z)).abs() < 1e-15, "arm {i} base");
            }
        }
        // the neutral pose needs no actuator travel
        let r = nominal.inverse(&flexfit_kinematics::Pose::new(0.0, 0.0, 0.0, 0.0, 0.0, 0.0));
        assert!(r.unwrap().iter().all(|v| v.abs() < 1e-15));
    }
}
