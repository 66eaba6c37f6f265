//! Hinge sweeps: grid, continuation in both directions, and the parities the mirror
//! symmetry of the TFCH implies (ε along the arm even in θ, the lateral ε odd).

use flexfit_fitter::hinge::sweep::{angles, sweep, sweep_all};
use flexfit_reference::geometry::{Geometry, HingeAxis};

fn reference() -> Geometry {
    Geometry::from_path(std::path::Path::new(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../geometry/reference.toml"
    )))
    .unwrap()
}

#[test]
fn sweep_covers_the_grid_and_has_the_symmetric_hinge_parities() {
    let g = reference();
    let s = sweep(&g, "tfch", HingeAxis::X, 20f64.to_radians(), 81, None).unwrap();
    assert_eq!(s.samples.len(), 81);
    let grid = angles(20f64.to_radians(), 81);
    for (a, b) in s.samples.iter().zip(&grid) {
        assert_eq!(a.theta, *b);
    }
    assert_eq!(s.samples[40].theta, 0.0);
    assert_eq!(s.samples[40].eps, [0.0; 3]);
    for k in 0..40 {
        let (lo, hi) = (&s.samples[k], &s.samples[80 - k]);
        assert_eq!(lo.theta, -hi.theta);
        // even along the arm, odd across it, antisymmetric moment; scale 1e-4 m
        assert!((lo.eps[2] - hi.eps[2]).abs() < 1e-15, "{k}");
        assert!((lo.eps[1] + hi.eps[1]).abs() < 1e-15, "{k}");
        assert!((lo.moment + hi.moment).abs() < 1e-12 * hi.moment.abs());
        assert!(hi.stress > 0.0);
    }
    assert!(s.discretisation_error < 1e-11);
}

#[test]
fn sweep_all_finds_the_x_and_y_hinges_and_rejects_unknown_names() {
    let g = reference();
    let all = sweep_all(&g, None, 0.1, 5, false).unwrap();
    let kinds: Vec<(&str, &str)> = all
        .hinges
        .iter()
        .map(|h| (h.name.as_str(), h.axis.as_str()))
        .collect();
    assert_eq!(kinds, vec![("tfch", "x"), ("tfch", "y")]);
    let err = sweep_all(&g, Some("nope"), 0.1, 5, false).unwrap_err();
    assert!(err.to_string().contains("nope"));
}
