//! Shared helpers of the cross-crate tests in `tests/tests`: the reference geometry and
//! its models, built by the one model-building path (`flexfit_fitter::nominal::build`).

use flexfit_fitter::hinge::fit::HingeFit;
use flexfit_fitter::nominal::{Constants, GeneratedConstants, ModelKind, Nominal, build};
use flexfit_reference::geometry::{Geometry, GeometryFile};

/// The checked-in reference geometry file.
pub const GEOMETRY: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../geometry/reference.toml");

/// The reference geometry and the FNV-1a 64 hash of its file's bytes.
pub fn reference_file() -> (Geometry, u64) {
    let f = GeometryFile::read(GEOMETRY).expect("the reference geometry loads");
    (f.geometry, f.hash)
}

/// The checked-in reference geometry.
pub fn reference_geometry() -> Geometry {
    reference_file().0
}

/// The constants of the generated crate, as the command line hands them to the builder.
pub fn generated_constants() -> GeneratedConstants {
    GeneratedConstants {
        geometry_hash: flexfit_generated::GEOMETRY_HASH,
        manipulator: flexfit_generated::MANIPULATOR,
        free_mirror: flexfit_generated::FREE_MIRROR,
    }
}

/// The nominal model `kind` of the reference geometry with its parts from `constants`.
pub fn reference_model(kind: ModelKind, constants: Constants) -> Nominal {
    let (g, hash) = reference_file();
    build(
        &g,
        hash,
        kind,
        constants,
        Some(&generated_constants()),
        false,
    )
    .expect("the reference model builds")
}

/// The pivot-shift fits of every distinct hinge of `geometry` with its `[fit]` settings,
/// as `cargo xtask regenerate` makes them (rounded to the generator's digits).
pub fn fits(geometry: &Geometry) -> Vec<HingeFit> {
    build(
        geometry,
        0,
        ModelKind::ImprovedDh,
        Constants::Fit,
        None,
        false,
    )
    .expect("sweeps and fits")
    .fits
    .hinges
    .expect("the improved model has pivot-shift fits")
}

/// `v` to `digits` significant digits, as text.
pub fn sig(v: f64, digits: usize) -> String {
    if v == 0.0 {
        "0".to_string()
    } else {
        format!("{:.*e}", digits - 1, v)
    }
}
