//! Shared helpers of the cross-crate tests in `tests/tests`.

use flexfit_fitter::hinge::fit::{HingeFit, ParityChoice, fit_geometry};
use flexfit_fitter::hinge::polynomial::Objective;
use flexfit_reference::geometry::Geometry;

/// The checked-in reference geometry.
pub fn reference_geometry() -> Geometry {
    Geometry::from_path(std::path::Path::new(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../geometry/reference.toml"
    )))
    .expect("the reference geometry loads")
}

/// Sweeps and fits every distinct hinge of `geometry` with its [fit] settings, as
/// `cargo xtask regenerate` does.
pub fn fits(geometry: &Geometry) -> Vec<HingeFit> {
    let max_error = geometry.fit().max_error;
    fit_geometry(
        geometry,
        Objective::L2,
        ParityChoice::Geometry,
        max_error,
        false,
    )
    .expect("sweeps and fits")
    .1
}

/// `v` to `digits` significant digits, as text.
pub fn sig(v: f64, digits: usize) -> String {
    if v == 0.0 {
        "0".to_string()
    } else {
        format!("{:.*e}", digits - 1, v)
    }
}
