//! The reference geometry and its nominal improved D-H parameters, built once per test
//! binary by the one model-building path.
// each test binary uses its own subset
#![allow(dead_code)]

use flexfit_fitter::calibration::setup::Setup;
use flexfit_fitter::calibration::{
    CalibrationError, GeometricErrors, Measurement, Noise, simulate,
};
use flexfit_fitter::nominal::{Constants, ModelKind, Nominal, build};
use flexfit_kinematics::Pose;
use flexfit_reference::geometry::{Geometry, GeometryFile};
use std::sync::OnceLock;

/// The reference geometry file.
pub const GEOMETRY: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../geometry/reference.toml");

/// The reference geometry and the FNV-1a 64 hash of its file.
pub fn file() -> &'static (Geometry, u64) {
    static G: OnceLock<(Geometry, u64)> = OnceLock::new();
    G.get_or_init(|| {
        let f = GeometryFile::read(GEOMETRY).expect("reference geometry");
        (f.geometry, f.hash)
    })
}

/// The reference geometry.
pub fn geometry() -> &'static Geometry {
    &file().0
}

/// The two-PSD set-up of the reference geometry's `[measurement]`.
pub fn two_psd() -> Setup {
    Setup::from_spec(geometry().measurement().expect("[measurement]"))
}

/// The improved D-H model of the reference geometry, fitted now.
pub fn improved() -> &'static Nominal {
    static M: OnceLock<Nominal> = OnceLock::new();
    M.get_or_init(|| {
        let (g, hash) = file();
        build(g, *hash, ModelKind::ImprovedDh, Constants::Fit, None, false)
            .expect("the improved model")
    })
}

/// Errors of the paper's size: Δz up to 300 µm, Δl1 2 mm, Δφz2 10 mrad.
pub fn paper_sized_errors() -> GeometricErrors {
    GeometricErrors {
        dz: [2e-4, -3e-4, 1.5e-4, 1e-4, -2.5e-4, 3e-4],
        dl1: 2e-3,
        dphiz2: 1e-2,
        ..GeometricErrors::default()
    }
}

/// Simulated measurements of `poses` with `setup` and `noise`: the improved model with
/// `errors` applied is the truth, so no model error is in play.
pub fn simulate_improved(
    poses: &[Pose],
    errors: &GeometricErrors,
    setup: &Setup,
    noise: Option<Noise>,
) -> Result<Vec<Measurement>, CalibrationError> {
    let nominal = improved();
    let truth_m = errors.apply(&nominal.manipulator, &nominal.chain_offsets);
    let truth = |q: &[f64; 6]| {
        truth_m
            .forward(nominal.model(), q)
            .map_err(|e| e.to_string())
    };
    simulate(nominal, &truth, setup, errors, poses, noise)
}

/// [`simulate_improved`] with the two-PSD set-up and its noise of `seed`.
pub fn measure_improved(poses: &[Pose], errors: &GeometricErrors, seed: u64) -> Vec<Measurement> {
    let noise = Some(Noise { seed, scale: 1.0 });
    simulate_improved(poses, errors, &two_psd(), noise).expect("the simulation")
}

/// Level poses: the centre and the corners of the 5 × 5 mm square, not tilted, so the
/// beam of the first laser stays parallel to z (Δl1 has no effect on the readings).
pub fn level_poses() -> Vec<Pose> {
    [
        (0.0, 0.0),
        (2.5e-3, 2.5e-3),
        (-2.5e-3, 2.5e-3),
        (-2.5e-3, -2.5e-3),
        (2.5e-3, -2.5e-3),
    ]
    .iter()
    .map(|&(x, y)| Pose::new(x, y, 0.0, 0.0, 0.0, 0.0))
    .collect()
}
