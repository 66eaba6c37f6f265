//! The reference geometry and its nominal improved D-H parameters, built once per test
//! binary.

use flexfit_fitter::calibration::setup::Setup;
use flexfit_fitter::hinge::fit::{ParityChoice, fit_sweep};
use flexfit_fitter::hinge::polynomial::Objective;
use flexfit_fitter::hinge::sweep::sweep_all;
use flexfit_fitter::nominal::manipulator::manipulator;
use flexfit_kinematics::Manipulator;
use flexfit_reference::geometry::Geometry;
use std::sync::OnceLock;

/// The reference geometry.
pub fn geometry() -> &'static Geometry {
    static G: OnceLock<Geometry> = OnceLock::new();
    G.get_or_init(|| {
        Geometry::from_path(std::path::Path::new(super::GEOMETRY)).expect("reference geometry")
    })
}

/// The two-PSD set-up of the reference geometry's `[measurement]`.
pub fn two_psd() -> Setup {
    Setup::from_spec(geometry().measurement().expect("[measurement]"))
}

/// The improved D-H parameters of the reference geometry (as tests/src/lib.rs `fits`).
pub fn improved() -> &'static Manipulator {
    static M: OnceLock<Manipulator> = OnceLock::new();
    M.get_or_init(|| {
        let g = geometry();
        let f = g.fit();
        let sweeps = sweep_all(g, None, f.range, f.points, false).expect("sweeps");
        let fits: Vec<_> = sweeps
            .hinges
            .iter()
            .map(|s| {
                fit_sweep(
                    g,
                    s,
                    Objective::L2,
                    ParityChoice::Geometry,
                    f.max_error,
                    f.max_degree,
                )
                .expect("fit")
            })
            .collect();
        manipulator(g, Some(&fits)).expect("parameters")
    })
}
