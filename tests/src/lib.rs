//! Shared helpers of the cross-crate tests in `tests/tests`.

use flexfit_fitter::fit::Objective;
use flexfit_fitter::hinge_fit::{HingeFit, ParityChoice, fit_sweep};
use flexfit_fitter::sweep::sweep_all;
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
    let f = geometry.fit();
    let sweeps = sweep_all(geometry, None, f.range, f.points, false).expect("sweeps");
    sweeps
        .hinges
        .iter()
        .map(|s| {
            fit_sweep(
                geometry,
                s,
                Objective::L2,
                ParityChoice::Geometry,
                f.max_error,
                f.max_degree,
            )
            .expect("fit")
        })
        .collect()
}

/// `v` to `digits` significant digits, as text.
pub fn sig(v: f64, digits: usize) -> String {
    if v == 0.0 {
        "0".to_string()
    } else {
        format!("{:.*e}", digits - 1, v)
    }
}
