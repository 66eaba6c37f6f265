//! Failures say their real cause: a structure that is not restrained, one whose member
//! stiffnesses f64 cannot resolve together, a target out of all scale, a member whose
//! length is lost to the rounding of its coordinates; and they come promptly.

mod common;

use common::beam::strip;
use common::{EXAMPLE_PROBLEM as EXAMPLE, reference, within};
use flexfit_reference::geometry::HingeAxis;
use flexfit_reference::hinge::{add_leaf, orientation};
use flexfit_reference::mechanism::{Forward, Inverse, MechanismError};
use flexfit_reference::problem::Problem;
use flexfit_reference::section::Section;
use flexfit_reference::solve::{MAX_TARGET_RATIO, SolveError, Solver, SolverOptions};
use flexfit_reference::structure::{Structure, StructureError};
use nalgebra::Vector3;
use std::time::Duration;

/// Runs `f`, which must return within a generous bound.
fn promptly<T>(f: impl FnOnce() -> T) -> T {
    within(Duration::from_secs(20), f)
}

/// The reference hinge as `flexfit hinge` builds it, with leaves of `thickness` (m):
/// base clamp held, moving clamp turned about x, its other five DOF free.
fn hinge_with_leaves(thickness: f64) -> Solver {
    let g = reference();
    let mut spec = g.hinge("tfch").unwrap().clone();
    spec.thickness = thickness;
    let material = g.material();
    let rot = orientation(HingeAxis::X);
    let mut s = Structure::new();
    let base = s.add_body(Vector3::zeros(), "tfch base clamp");
    let moving = s.add_body(rot * spec.pivot(), "tfch moving clamp");
    for leaf in spec.leaves() {
        add_leaf(&mut s, base, moving, &leaf, material, &rot, |p| rot * p).unwrap();
    }
    s.add_constraint(base, [true; 6]);
    s.add_constraint(moving, [false, false, false, true, false, false]);
    Solver::new(s, SolverOptions::default()).unwrap()
}

#[test]
fn a_supported_hinge_of_tenth_micrometre_leaves_is_ill_conditioned_not_unrestrained() {
    let mut solver = hinge_with_leaves(1e-7);
    let mut actions = solver.structure().zero_actions();
    actions.prescribed[1][3] = 0.01;
    let e = promptly(|| solver.solve(&actions)).unwrap_err();
    assert!(matches!(e, SolveError::IllConditioned { .. }), "{e}");
    let message = e.to_string();
    assert!(!message.contains("not restrained"), "{message}");
    for needle in [
        "member 2 (from 'tfch base clamp' to 'tfch moving clamp')",
        "thicker leaf",
    ] {
        assert!(message.contains(needle), "'{message}' lacks '{needle}'");
    }
    // the same hinge with the reference's 100 µm leaves solves
    let mut solver = hinge_with_leaves(1e-4);
    solver.solve(&actions).unwrap();
}

#[test]
fn a_structure_that_is_really_unrestrained_says_which_motion_is_free() {
    let free_rotation = EXAMPLE.replace("fix = \"all\"", "fix = [\"ux\", \"uy\", \"uz\"]");
    let e = promptly(|| Problem::from_str(&free_rotation, "p.toml").unwrap().solve()).unwrap_err();
    let message = e.to_string();
    for needle in [
        "not restrained",
        "rotate about",
        "through the reference point of body 'node at (0, 0, 0)'",
    ] {
        assert!(message.contains(needle), "'{message}' lacks '{needle}'");
    }
    let free_slide = EXAMPLE.replace(
        "fix = \"all\"",
        "fix = [\"uy\", \"uz\", \"rx\", \"ry\", \"rz\"]",
    );
    let e = promptly(|| Problem::from_str(&free_slide, "p.toml").unwrap().solve()).unwrap_err();
    let message = e.to_string();
    assert!(message.contains("not restrained"), "{message}");
    assert!(message.contains("translate along (1, 0, 0)"), "{message}");
}

#[test]
fn an_overloaded_but_supported_structure_is_not_called_unrestrained() {
    let overload = EXAMPLE.replace(
        "-0.208333333333333333]",
        "-500.0]\n[solver]\nmax_iterations = 1",
    );
    let message = promptly(|| Problem::from_str(&overload, "p.toml").unwrap().solve())
        .unwrap_err()
        .to_string();
    assert!(message.contains("cannot follow the load"), "{message}");
    assert!(!message.contains("not restrained"), "{message}");
}

#[test]
fn targets_out_of_all_scale_are_refused_before_solving() {
    let huge = EXAMPLE.replace("-0.208333333333333333]", "-1.0e300]");
    let e = promptly(|| Problem::from_str(&huge, "p.toml").unwrap().solve()).unwrap_err();
    let message = e.to_string();
    assert!(
        message.contains("force on body 'node at (0.02, 0, 0)'"),
        "{message}"
    );
    assert!(
        message.contains("-1e300") && message.contains("MAX_TARGET_RATIO"),
        "{message}"
    );

    let (mut s, root, tip) = strip(0.005, 1e-4, Vector3::z());
    s.add_constraint(root, [true; 6]);
    s.add_constraint(tip, [false, false, true, false, false, false]);
    let mut solver = Solver::new(s, SolverOptions::default()).unwrap();
    let mut actions = solver.structure().zero_actions();
    actions.prescribed[1][2] = 1e308;
    let e = promptly(|| solver.solve(&actions)).unwrap_err();
    match &e {
        SolveError::TargetOutOfRange { value, limit, .. } => {
            assert_eq!(*value, 1e308);
            assert!(*limit <= MAX_TARGET_RATIO * 0.021, "{e}");
        }
        _ => panic!("{e}"),
    }
    assert!(e.to_string().contains("uz of body 'tip'"), "{e}");
}

#[test]
fn absurd_poses_and_set_points_are_refused_at_once_naming_the_value() {
    let g = reference();
    let mut inverse = Inverse::new(&g, SolverOptions::default()).unwrap();
    let coordinate_of = |e: &MechanismError| match e {
        MechanismError::PoseOutOfRange { coordinate, .. } => Some(*coordinate),
        _ => None,
    };
    let e = promptly(|| inverse.solve(&[1e308, 0.0, 0.0, 0.0, 0.0, 0.0])).unwrap_err();
    assert_eq!(coordinate_of(&e), Some("x"), "{e}");
    let message = e.to_string();
    assert!(
        message.contains("x = 1e308") && message.contains("arm length"),
        "{message}"
    );
    // a whole metre is beyond the 74 mm arms as well, and is refused without solving
    let e = promptly(|| inverse.solve(&[0.0, 1.0, 0.0, 0.0, 0.0, 0.0])).unwrap_err();
    assert!(e.to_string().contains("at most 0.074 m"), "{e}");
    // an angle whose sine happens to give a rotation is still no angle of the pose
    let e = promptly(|| inverse.solve(&[0.0, 0.0, 0.0, 1e308, 0.0, 0.0])).unwrap_err();
    assert_eq!(coordinate_of(&e), Some("a"), "{e}");
    assert!(matches!(
        inverse.solve(&[f64::INFINITY, 0.0, 0.0, 0.0, 0.0, 0.0]),
        Err(MechanismError::Pose(_))
    ));
    // the analysis still works after the refusals
    inverse.solve(&[1e-4, 0.0, 0.0, 0.0, 0.0, 0.0]).unwrap();

    let mut forward = Forward::new(&g, SolverOptions::default()).unwrap();
    let e = promptly(|| forward.solve(&[1e308; 6])).unwrap_err();
    assert!(
        matches!(e, MechanismError::SetpointOutOfRange { arm: 1, .. }),
        "{e}"
    );
    assert!(e.to_string().contains("1e308"), "{e}");
    let mut set_points = [0.0; 6];
    set_points[3] = f64::NAN;
    assert!(matches!(
        forward.solve(&set_points),
        Err(MechanismError::Setpoint { arm: 4, .. })
    ));
}

#[test]
fn a_member_length_lost_to_rounding_says_so() {
    let mut s = Structure::new();
    let a = s.add_body(Vector3::new(1e300, 0.0, 0.0), "a");
    let b = s.add_body(Vector3::new(1e300 + 0.01, 0.0, 0.0), "b");
    let add = |s: &mut Structure, from: Vector3<f64>, to: Vector3<f64>| {
        s.add_member(
            a,
            from,
            b,
            to,
            Vector3::z(),
            Section::rectangle(0.005, 1e-4),
            2e11,
            2e11 / 2.6,
            (0.0025, 5e-5),
            None,
        )
    };
    let e = add(
        &mut s,
        Vector3::new(1e300, 0.0, 0.0),
        Vector3::new(1e300 + 0.01, 0.0, 0.0),
    )
    .unwrap_err();
    assert!(
        matches!(e, StructureError::LengthLostToRounding { .. }),
        "{e}"
    );
    assert!(e.to_string().contains("coordinates are too large"), "{e}");
    // a millimetre member a kilometre from the origin keeps its length to 1e-10
    add(
        &mut s,
        Vector3::new(1e3, 0.0, 0.0),
        Vector3::new(1e3 + 1e-3, 0.0, 0.0),
    )
    .unwrap();
    // coincident points near the origin are a zero length, as before
    let e = add(
        &mut s,
        Vector3::new(0.01, 0.0, 0.0),
        Vector3::new(0.01, 0.0, 0.0),
    )
    .unwrap_err();
    assert!(matches!(e, StructureError::ZeroLength { .. }), "{e}");
}
