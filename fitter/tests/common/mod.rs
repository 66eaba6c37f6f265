//! The reference geometry and its nominal improved D-H parameters, built once per test
//! binary by the one model-building path.
// each test binary uses its own subset
#![allow(dead_code)]

use flexfit_fitter::calibration::setup::Setup;
use flexfit_fitter::nominal::{Constants, ModelKind, Nominal, build};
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
