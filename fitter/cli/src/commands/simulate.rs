//! `flexfit simulate`: simulated calibration measurements — set-points from the nominal
//! improved D-H inverse, the attained pose from a truth model with injected errors, PSD
//! readings from the set-up model with its injected errors and noise.

use super::calibrate::{ModelArg, locate, nominal_model};
use super::meas_file::{format_measurements, write_atomic};
use super::{CliError, DEFAULT_GEOMETRY, load_geometry};
use crate::calibration::setup::{Setup, SetupKind};
use crate::calibration::{Commanding, GeometricErrors, Noise, paper_trajectory, simulate};
use flexfit_kinematics::{Model, Pose};
use flexfit_reference::geometry::{Geometry, Location};
use flexfit_reference::mechanism::Forward;
use flexfit_reference::solve::SolverOptions;
use std::cell::RefCell;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

/// Half side of the paper trajectory's square task space, m (5 × 5 mm).
pub const PAPER_HALF: f64 = 2.5e-3;
/// The paper trajectory's rotations about x and about y, rad.
pub const PAPER_ANGLE: f64 = 45e-3;

/// `--truth`: which model stands for the real manipulator.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum TruthArg {
    /// The full flexure model (78 members) of the geometry with the errors injected into
    /// its `[[arms]]` (dz, mount_rx, mount_ry); the forward analysis gives the pose.
    Reference,
    /// The improved D-H model with the errors applied to its parameters.
    ImprovedDh,
}

impl TruthArg {
    /// The name on the command line.
    pub fn name(self) -> &'static str {
        match self {
            TruthArg::Reference => "reference",
            TruthArg::ImprovedDh => "improved-dh",
        }
    }
}

/// `--setup`: which measurement set-up.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum SetupArg {
    /// The paper's laser, beam splitter and PSDs 1 and 2 (x, y, a, b).
    TwoPsd,
    /// PSDs 1 and 2 plus a second laser on the mirror along its +x onto PSD 3 (all six
    /// pose coordinates; see `measure`'s module docs).
    SixDof,
}

impl SetupArg {
    /// The set-up kind.
    pub fn kind(self) -> SetupKind {
        match self {
            SetupArg::TwoPsd => SetupKind::TwoPsd,
            SetupArg::SixDof => SetupKind::SixDof,
        }
    }
}

/// `--trajectory`: a built-in pose set.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum TrajectoryArg {
    /// The paper's 20 poses: the corners of the 5 × 5 mm task space, at each the neutral
    /// orientation and ±45 mrad about x and about y.
    Paper,
}

/// The arguments of `flexfit simulate`.
#[derive(Debug, Clone)]
pub struct Args {
    /// ERRORS.toml.
    pub errors: PathBuf,
    /// A pose file (header `x,y,z,a,b,c`, m and rad); `None`: the paper trajectory.
    pub poses: Option<PathBuf>,
    /// Random seed of the noise.
    pub seed: u64,
    /// Multiplies the set-up's noise; 0: noise-free readings and unquantised encoders.
    pub noise_scale: f64,
    /// The truth model.
    pub truth: TruthArg,
    /// The geometry file.
    pub geometry: Option<PathBuf>,
    /// MEAS.csv to write.
    pub out: PathBuf,
    /// The measurement set-up.
    pub setup: SetupArg,
    /// The nominal model whose inverse commands the set-points (and, with `--truth
    /// improved-dh`, the truth before the errors).
    pub model: ModelArg,
}

/// Reads ERRORS.toml: every key optional, SI units; an unknown key, a wrong type or a
/// non-finite value is an error naming the file, line:column and key.
pub fn read_errors(path: &Path) -> Result<GeometricErrors, CliError> {
    let file = path.display();
    let text = std::fs::read_to_string(path)
        .map_err(|e| CliError(format!("{file}: cannot read the errors file: {e}")))?;
    let p: GeometricErrors = toml::from_str(&text).map_err(|e| {
        let at = e
            .span()
            .map(|s| format!(":{}", Location::of_offset(&text, s.start)))
            .unwrap_or_default();
        CliError(format!(
            "{file}{at}: {} (keys: dz, dl1, dl2, dphiz1, dphiz2, mount_rx, mount_ry; SI units)",
            e.message().trim()
        ))
    })?;
    let scalars = [
        ("dl1", p.dl1),
        ("dl2", p.dl2),
        ("dphiz1", p.dphiz1),
        ("dphiz2", p.dphiz2),
    ];
    for (key, v) in scalars {
        if !v.is_finite() {
            return Err(CliError(format!("{file}: {key} = {v} is not finite")));
        }
    }
    for (key, a) in [
        ("dz", p.dz),
        ("mount_rx", p.mount_rx),
        ("mount_ry", p.mount_ry),
    ] {
        if let Some(i) = a.iter().position(|v| !v.is_finite()) {
            return Err(CliError(format!(
                "{file}: {key}[{}] = {} is not finite",
                i + 1,
                a[i]
            )));
        }
    }
    Ok(p)
}

/// The geometry with the arm errors of `errors` added to its `[[arms]]` entries.
pub fn geometry_with_errors(g: &Geometry, errors: &GeometricErrors) -> Result<Geometry, CliError> {
    let mut spec = g.spec().clone();
    for (i, arm) in spec.arms.iter_mut().enumerate().take(6) {
        arm.dz += errors.dz[i];
        arm.mount_rx += errors.mount_rx[i];
        arm.mount_ry += errors.mount_ry[i];
    }
    Geometry::new(spec).map_err(|e| CliError(format!("the geometry with the injected errors: {e}")))
}

/// Runs the simulation and writes MEAS.csv; returns a summary.
pub fn run(args: &Args) -> Result<String, CliError> {
    if !(args.noise_scale.is_finite() && args.noise_scale >= 0.0) {
        return Err(CliError(format!(
            "--noise-scale must be a finite number ≥ 0, got {}",
            args.noise_scale
        )));
    }
    let errors = read_errors(&args.errors)?;
    let (poses, lines): (Vec<Pose>, Option<Vec<u64>>) = match &args.poses {
        Some(path) => {
            let rows = super::kin::read_batch(path, super::kin::POSE_COLUMNS)?;
            (
                rows.iter().map(|(_, p)| Pose::from_array(*p)).collect(),
                Some(rows.iter().map(|(l, _)| *l).collect()),
            )
        }
        None => (paper_trajectory(PAPER_HALF, PAPER_ANGLE), None),
    };
    let gpath = args
        .geometry
        .as_deref()
        .unwrap_or(Path::new(DEFAULT_GEOMETRY));
    let g = load_geometry(gpath)?;
    let spec = g.measurement().ok_or_else(|| {
        CliError(format!(
            "{}: no [measurement] table: the set-up (laser, l1, l2, PSDs, noise) is needed",
            gpath.display()
        ))
    })?;
    let setup = Setup::from_spec(spec).with_kind(args.setup.kind());
    let nominal_model = nominal_model(&g, gpath, args.model)?;
    let nominal = nominal_model.manipulator;
    let noise = (args.noise_scale > 0.0).then_some(Noise {
        seed: args.seed,
        scale: args.noise_scale,
    });
    let source = match &args.poses {
        Some(p) => p.display().to_string(),
        None => "the paper trajectory".to_string(),
    };
    let place = |row: usize| match &lines {
        Some(l) => format!("{source}: line {}", l.get(row - 1).copied().unwrap_or(0)),
        None => {
            let p = poses[row - 1].to_array();
            format!(
                "{source}: pose {row} (x = {:.2} mm, y = {:.2} mm, a = {:.1} mrad, b = {:.1} mrad)",
                p[0] * 1e3,
                p[1] * 1e3,
                p[3] * 1e3,
                p[4] * 1e3
            )
        }
    };
    let started = std::time::Instant::now();
    let measurements = match args.truth {
        TruthArg::ImprovedDh => {
            let truth_m = errors.apply(&nominal);
            let truth = |q: &[f64; 6]| {
                truth_m
                    .forward(Model::ImprovedDh, q)
                    .map_err(|e| e.to_string())
            };
            simulate(
                Commanding {
                    manipulator: &nominal,
                    model: Model::ImprovedDh,
                    free_mirror: nominal_model.free_mirror.as_ref(),
                },
                &truth,
                &setup,
                &errors,
                &poses,
                noise,
            )
        }
        TruthArg::Reference => {
            let tg = geometry_with_errors(&g, &errors)?;
            let forward = Forward::new(&tg, SolverOptions::default())
                .map_err(|e| CliError(format!("the reference model: {e}")))?;
            let forward = RefCell::new(forward);
            let truth = |q: &[f64; 6]| {
                forward
                    .borrow_mut()
                    .solve(q)
                    .map(|r| Pose::from_array(r.pose))
                    .map_err(|e| e.to_string())
            };
            simulate(
                Commanding {
                    manipulator: &nominal,
                    model: Model::ImprovedDh,
                    free_mirror: nominal_model.free_mirror.as_ref(),
                },
                &truth,
                &setup,
                &errors,
                &poses,
                noise,
            )
        }
    }
    .map_err(|e| locate(e, &place))?;
    write_atomic(&args.out, format_measurements(&measurements).as_bytes())?;
    let mut out = String::new();
    let _ = writeln!(
        out,
        "wrote {} measurements of {source} to {}",
        measurements.len(),
        args.out.display()
    );
    let _ = writeln!(
        out,
        "truth: {} model of {} with the errors of {}; set-points from the nominal {} inverse",
        match args.truth {
            TruthArg::Reference => "the full flexure (reference)",
            TruthArg::ImprovedDh => "the nominal (--model)",
        },
        gpath.display(),
        args.errors.display(),
        args.model.name()
    );
    let _ = writeln!(out, "model: {}", nominal_model.description);
    match noise {
        Some(n) => {
            let _ = writeln!(
                out,
                "noise: scale {} (PSD 1 {:.3} µm, PSD 2 {:.3} µm per axis, encoders quantised to {:.3} µm), seed {}",
                n.scale,
                n.scale * setup.noise[0] * 1e6,
                n.scale * setup.noise[1] * 1e6,
                setup.encoder_resolution * 1e6,
                n.seed
            );
            if let Some(t) = setup.third {
                let _ = writeln!(
                    out,
                    "       PSD 3 {:.3} µm per axis (separate generator)",
                    n.scale * t.noise * 1e6
                );
            }
        }
        None => {
            let _ = writeln!(out, "noise: none (exact readings, unquantised encoders)");
        }
    }
    let _ = match setup.third {
        Some(t) => writeln!(
            out,
            "set-up: six-dof: PSDs 1 and 2, and a second laser at ({}, {}, {}) mm on the mirror along its +x onto PSD 3 at l3 = {} mm (columns y3, z3)",
            t.laser_offset[0] * 1e3,
            t.laser_offset[1] * 1e3,
            t.laser_offset[2] * 1e3,
            t.l * 1e3
        ),
        None => writeln!(out, "set-up: two-psd (PSDs 1 and 2)"),
    };
    let _ = writeln!(out, "time: {:.3} s", started.elapsed().as_secs_f64());
    Ok(out)
}
