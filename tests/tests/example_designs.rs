//! The example designs shipped beside the reference mount, against their own full flexure
//! model: the flexure Gough–Stewart hexapod (`geometry/hexapod.toml`, actuators inside
//! the struts, so every arm takes the kinematics' general path) must meet the accuracy
//! goal of the improved model with its load correction over the comparison grid, as the
//! reference design does. The errors are set-point differences against the reference
//! solver's inverse analysis, an independent computation.

use flexfit_fitter::compare::{candidates, compare};
use flexfit_fitter::nominal::{Constants, ModelKind, build};
use flexfit_reference::geometry::GeometryFile;

/// The accuracy goal of the improved model with its corrections, m.
const GOAL: f64 = 0.3e-6;

#[test]
fn the_hexapod_meets_the_accuracy_goal_over_its_workspace() {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../geometry/hexapod.toml");
    let file = GeometryFile::read(path).expect("the hexapod loads");
    let g = &file.geometry;
    let nominal = build(
        g,
        file.hash,
        ModelKind::ImprovedDhLoad,
        Constants::Fit,
        None,
        false,
    )
    .expect("the hexapod's model is fitted");
    for arm in &nominal.manipulator.arms {
        assert_eq!(arm.sequence.actuator(), 2, "the actuator in the strut");
    }
    let models = vec![("improved-dh+load".to_string(), nominal)];
    let c = compare(g, &candidates(&models)).expect("the comparison runs");
    let m = &c.models[0];
    eprintln!(
        "hexapod, {} poses: improved-dh+load max {:.3} nm (translations {:.3} nm, rotations {:.3} nm), mean {:.3} nm; stroke {:?} µm",
        c.poses.len(),
        m.all.max * 1e9,
        m.translations.max * 1e9,
        m.rotations.max * 1e9,
        m.all.mean * 1e9,
        c.stroke.map(|s| (s * 1e6 * 1e3).round() / 1e3)
    );
    assert_eq!(m.failures, 0, "every grid pose solves");
    assert!(m.all.max <= GOAL, "max error {:.1} nm", m.all.max * 1e9);
    // the struts do move: the goal is not met trivially
    assert!(c.stroke.iter().all(|s| *s > 0.5e-3), "{:?}", c.stroke);
}
