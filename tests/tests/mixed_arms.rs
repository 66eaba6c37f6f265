//! A mechanism with two kinds of arm (`tests/geometry/mixed-arms.toml`: the reference
//! mount with arms 1 – 3 built hinge(y) before hinge(x)) gets one load correction per
//! kind, and its improved model with those corrections must meet the accuracy goal over
//! the comparison grid, as the reference design does. The errors are set-point
//! differences against the reference solver's inverse analysis of the full flexure
//! model, an independent computation.

use flexfit_fitter::compare::{candidates, compare};
use flexfit_fitter::nominal::{Constants, ModelKind, build};
use flexfit_reference::geometry::GeometryFile;

/// The accuracy goal of the improved model with its corrections, m.
const GOAL: f64 = 0.3e-6;

#[test]
fn the_mixed_arm_mechanism_meets_the_accuracy_goal_with_a_correction_per_kind() {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/geometry/mixed-arms.toml");
    let file = GeometryFile::read(path).expect("the mixed-arm geometry loads");
    let g = &file.geometry;
    let nominal = build(
        g,
        file.hash,
        ModelKind::ImprovedDhLoad,
        Constants::Fit,
        None,
        false,
    )
    .expect("the mixed-arm model is fitted");
    let arms = &nominal.manipulator.arms;
    assert!(!arms[0].sequence.is_reference() && arms[3].sequence.is_reference());
    assert_eq!(arms[0].load_correction, arms[1].load_correction);
    assert_eq!(arms[4].load_correction, arms[5].load_correction);
    assert_ne!(arms[0].load_correction, arms[3].load_correction);
    let without = nominal
        .reduced(ModelKind::ImprovedDh)
        .expect("the improved model without its correction");
    let models = vec![
        ("improved-dh".to_string(), without),
        ("improved-dh+load".to_string(), nominal),
    ];
    let c = compare(g, &candidates(&models)).expect("the comparison runs");
    let (plain, loaded) = (&c.models[0], &c.models[1]);
    eprintln!(
        "mixed arms, {} poses: improved-dh max {:.1} nm; improved-dh+load max {:.2} nm (translations {:.2} nm, rotations {:.2} nm), mean {:.3} nm",
        c.poses.len(),
        plain.all.max * 1e9,
        loaded.all.max * 1e9,
        loaded.translations.max * 1e9,
        loaded.rotations.max * 1e9,
        loaded.all.mean * 1e9,
    );
    assert_eq!(loaded.failures, 0, "every grid pose solves");
    assert!(
        loaded.all.max <= GOAL,
        "max error {:.1} nm",
        loaded.all.max * 1e9
    );
    // the correction does the work: without it the goal is missed
    assert!(
        plain.all.max > GOAL,
        "improved D-H alone {:.1} nm",
        plain.all.max * 1e9
    );
}
