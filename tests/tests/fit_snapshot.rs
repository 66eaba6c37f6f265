//! Snapshot of the pivot-shift fit of the reference geometry: coefficients to 6
//! significant digits, errors to 0.01 nm. A geometry change shows here as a reviewable
//! diff of fit accuracy (`cargo insta review`).

use flexfit_tests::{fits, reference_geometry, sig};
use std::fmt::Write;

#[test]
fn fit_summary_of_the_reference_geometry() {
    let g = reference_geometry();
    let mut out = String::new();
    for f in fits(&g) {
        let _ = writeln!(
            out,
            "hinge {} about {}: range [{:.4}, {:.4}] rad, max error {:.2} nm",
            f.name,
            f.axis,
            f.range.0,
            f.range.1,
            f.max_error * 1e9
        );
        for (c, p) in ['x', 'y', 'z'].iter().zip(&f.components) {
            let coefficients: Vec<String> = p.coefficients.iter().map(|v| sig(*v, 6)).collect();
            let _ = writeln!(
                out,
                "  eps_{c}: degree {}, rms {:.2} nm, max {:.2} nm, c = [{}] (m/rad^i)",
                p.degree,
                p.rms_error * 1e9,
                p.max_error * 1e9,
                coefficients.join(", ")
            );
        }
        assert!(
            f.max_error <= g.fit().max_error,
            "the fit misses its required accuracy"
        );
    }
    insta::assert_snapshot!(out);
}
