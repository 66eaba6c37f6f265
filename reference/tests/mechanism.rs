//! The full flexure model of the manipulator: exact limits and discretisation convergence.

mod common;

use common::{REFERENCE_GEOMETRY, reference};
use flexfit_reference::geometry::Geometry;
use flexfit_reference::mechanism::{Inverse, InverseResult};
use flexfit_reference::solve::SolverOptions;

/// The set-points of `a` and `b` agree to `tolerance` (m), arm by arm.
fn assert_same_set_points(a: &InverseResult, b: &InverseResult, tolerance: f64) {
    for i in 0..6 {
        assert!(
            (a.actuators[i] - b.actuators[i]).abs() < tolerance,
            "arm {}: {} vs {}",
            i + 1,
            a.actuators[i],
            b.actuators[i]
        );
    }
}

#[test]
fn neutral_pose_needs_no_travel_and_a_z_lift_moves_the_vertical_arms_rigidly() {
    let g = reference();
    let mut inv = Inverse::new(&g, SolverOptions::default()).unwrap();
    let r = inv.solve(&[0.0; 6]).unwrap();
    assert_eq!(r.actuators, [0.0; 6]);
    // arms 1, 3, 5 slide along +z: a pure lift translates them rigidly
    let dz = 1e-4;
    let r = inv.solve(&[0.0, 0.0, dz, 0.0, 0.0, 0.0]).unwrap();
    for i in [0, 2, 4] {
        assert!(
            (r.actuators[i] - dz).abs() < 1e-15,
            "arm {}: {}",
            i + 1,
            r.actuators[i]
        );
        assert!(r.joints[i][1..].iter().all(|t| t.abs() < 1e-13));
    }
    // the horizontal arms tilt by ~dz / 74 mm and the pivot shift pulls them in: a set-point
    // of the order of the second-order shift, positive and the same for the three of them
    for i in [1, 3, 5] {
        assert!(
            r.actuators[i] > 0.0 && r.actuators[i] < 1e-6,
            "arm {}: {}",
            i + 1,
            r.actuators[i]
        );
        assert!((r.actuators[i] - r.actuators[1]).abs() < 1e-14);
    }
}

#[test]
fn set_points_are_converged_in_the_discretisation_to_a_tenth_of_a_nanometre() {
    let g = reference();
    let pose = [2.5e-3, -2.5e-3, 5e-4, 45e-3, -45e-3, 1e-2];
    let coarse = Inverse::new(&g, SolverOptions::default())
        .unwrap()
        .solve(&pose)
        .unwrap();
    let fine = Inverse::new(
        &g,
        SolverOptions {
            initial_segments: 8,
            ..SolverOptions::default()
        },
    )
    .unwrap()
    .solve(&pose)
    .unwrap();
    assert_same_set_points(&coarse, &fine, 1e-10);
    assert!(coarse.stress.iter().all(|s| *s > 0.0 && *s < 1e9));
}

#[test]
fn forward_analysis_recovers_the_pose_up_to_the_mirror_reaction_of_the_inverse() {
    // The inverse holds the mirror (it needs a reaction to bend the hinges) and leaves the
    // actuators force-free; the forward analysis leaves the mirror unloaded and the
    // actuators take axial forces. The two states differ by the arms' compliance under
    // those loads (the cross hinges soften along the arm as they bend): at this corner by
    // tens of nanometres and about 20 µrad. The bound catches a broken analysis, not the
    // physics, which the comparison with the kinematic models quantifies.
    let g = reference();
    let pose = [2.5e-3, 2.5e-3, -5e-4, -45e-3, 45e-3, -1e-2];
    let (_, f) = common::inverse_then_forward(&g, &pose);
    for k in 0..3 {
        assert!((f.pose[k] - pose[k]).abs() < 2e-7, "{k}: {:?}", f.pose);
        assert!(
            (f.pose[3 + k] - pose[3 + k]).abs() < 5e-5,
            "{k}: {:?}",
            f.pose
        );
    }
}

#[test]
fn a_pose_outside_the_mechanism_gives_an_error_not_a_panic() {
    let g = reference();
    let mut inv = Inverse::new(&g, SolverOptions::default()).unwrap();
    assert!(inv.solve(&[f64::NAN, 0.0, 0.0, 0.0, 0.0, 0.0]).is_err());
    assert!(inv.solve(&[0.0, 0.0, 0.0, 4.0, 0.0, 0.0]).is_err());
}

/// The reference design with 50 µm leaves instead of 100 µm: eight times softer hinges
/// against the same torsion link, close to the design's limit.
fn thin_leaves() -> Geometry {
    let text = std::fs::read_to_string(REFERENCE_GEOMETRY).unwrap();
    let thin = text.replace("\nthickness = 1.0e-4 ", "\nthickness = 5.0e-5 ");
    assert_ne!(
        thin, text,
        "the leaf thickness line of the reference geometry"
    );
    Geometry::from_str(&thin, "reference.toml with 50 µm leaves").unwrap()
}

#[test]
fn a_warm_start_that_fails_starts_again_from_the_undeformed_state() {
    // Two neighbouring sample poses of the load correction (58 and 59 of its tour) for
    // which the path from the first to the second fails on the thin-leaved design while
    // the path from the undeformed state succeeds: the analysis must give the cold-start
    // answer, not an error.
    let g = thin_leaves();
    let first = [
        2.6856446926424915e-4,
        -1.2567329639661688e-3,
        -4.36026354021765e-4,
        3.908882601998273e-2,
        -4.1998382205302054e-2,
        9.3800405614082e-3,
    ];
    let second = [
        -3.407458787570885e-4,
        -2.078893819462666e-3,
        -3.1409012161840116e-4,
        3.6497538660647554e-2,
        -2.4403162956316976e-2,
        7.426717084204742e-3,
    ];
    let mut warm = Inverse::new(&g, SolverOptions::default()).unwrap();
    warm.solve(&first).unwrap();
    let after = warm
        .solve(&second)
        .expect("restarted from the undeformed state");
    let mut cold = Inverse::new(&g, SolverOptions::default()).unwrap();
    let direct = cold.solve(&second).unwrap();
    assert_same_set_points(&after, &direct, 1e-11);
}
