#![allow(clippy::needless_range_loop)]
//! Each failure gives its error variant with a message a user can act on.

mod common;

use common::*;
use flexfit_kinematics::{Error, HingeShift, Model, Pose};

#[test]
fn non_finite_input_names_the_field() {
    let m = reference();
    let e = m
        .inverse(
            Model::ImprovedDh,
            &Pose::new(0.0, 0.0, 0.0, 0.0, f64::NAN, 0.0),
        )
        .unwrap_err();
    assert_eq!(e, Error::NotFinite { what: "pose.b" });
    assert!(e.to_string().contains("pose.b"));
    let e = m
        .forward(Model::BasicDh, &[0.0, 0.0, f64::INFINITY, 0.0, 0.0, 0.0])
        .unwrap_err();
    assert_eq!(
        e,
        Error::NotFinite {
            what: "actuators[2]"
        }
    );
    let e = m.arms[0]
        .chain_transform(true, &[0.0, f64::NAN, 0.0, 0.0, 0.0, 0.0])
        .unwrap_err();
    assert_eq!(e, Error::NotFinite { what: "joints[1]" });
}

#[test]
fn unrepresentable_rotation() {
    let m = reference();
    // sin²(1.5) · 2 > 1.
    let p = Pose::new(0.0, 0.0, 0.0, 3.0, 3.0, 0.0);
    for model in [Model::FirstOrder, Model::BasicDh, Model::ImprovedDh] {
        match m.inverse(model, &p) {
            Err(Error::NotRepresentable { sum_of_squares }) => assert!(sum_of_squares > 1.0),
            other => panic!("{model:?}: {other:?}"),
        }
    }
    assert!(p.rotation().is_err() && p.euler_parameters().is_err());
}

#[test]
fn outside_the_fitted_range_names_arm_and_joint() {
    let mut m = reference();
    // Narrow arm 2's θ4 hinge so that a modest pose leaves it.
    m.arms[1].hinges[2].range = [-1e-3, 1e-3];
    let p = workspace_pose([1.0, 1.0, 1.0, 1.0, 1.0, 1.0]);
    let e = m.inverse(Model::ImprovedDh, &p).unwrap_err();
    match e {
        Error::OutsideFittedRange {
            arm,
            joint,
            angle,
            range,
        } => {
            assert_eq!((arm, joint), (2, 4));
            assert!(angle.abs() > 1e-3);
            assert_eq!(range, [-1e-3, 1e-3]);
        }
        other => panic!("{other:?}"),
    }
    let msg = e.to_string();
    assert!(msg.contains("arm 2") && msg.contains("θ4"), "{msg}");
    // The basic model has no fitted range.
    assert!(m.inverse(Model::BasicDh, &p).is_ok());
    // Forward kinematics checks the range too.
    let a = reference().inverse(Model::ImprovedDh, &p).unwrap();
    assert!(matches!(
        m.forward(Model::ImprovedDh, &a),
        Err(Error::OutsideFittedRange {
            arm: 2,
            joint: 4,
            ..
        })
    ));
}

/// The basic model's inverse error at a pose it cannot solve.
fn basic_inverse_error(pose: Pose) -> Error {
    reference().inverse(Model::BasicDh, &pose).unwrap_err()
}

#[test]
fn unreachable_pose_does_not_converge() {
    let e = basic_inverse_error(Pose::new(0.2, 0.0, 0.0, 0.0, 0.0, 0.0));
    assert!(
        matches!(
            e,
            Error::NotConverged { arm: Some(_), .. }
                | Error::SingularJacobian { .. }
                | Error::Overflow { .. }
        ),
        "{e:?}"
    );
    assert!(!e.to_string().is_empty());
    let e = reference()
        .forward(Model::BasicDh, &[0.5, -0.5, 0.5, -0.5, 0.5, -0.5])
        .unwrap_err();
    assert!(!e.to_string().is_empty(), "{e:?}");
}

#[test]
fn stretched_arm_is_singular_or_unreachable() {
    // A pose that straightens an arm fully along its axis cannot be reached
    // by bending; the error says so instead of returning nonsense.
    let e = basic_inverse_error(Pose::new(0.0, 0.0, 0.0, 0.0, 0.0, 2.5));
    assert!(!e.to_string().is_empty(), "{e:?}");
}

#[test]
fn validate_reports_bad_parameters() {
    assert_eq!(reference().validate(), Ok(()));
    type Corrupt = fn(&mut flexfit_kinematics::Manipulator);
    let cases: [(&str, Corrupt); 6] = [
        ("length", |m| m.arms[3].lengths[2] = -1.0),
        ("base", |m| m.arms[3].base[0] = f64::NAN),
        ("frame", |m| m.arms[3].frame[0][0] = 2.0),
        ("degree", |m| m.arms[3].hinges[0].degree = 99),
        ("range", |m| m.arms[3].hinges[0].range = [1.0, -1.0]),
        ("coefficient", |m| {
            m.arms[3].hinges[0].coefficients[1][1] = f64::INFINITY
        }),
    ];
    for (what, corrupt) in cases {
        let mut m = reference();
        corrupt(&mut m);
        match m.validate() {
            Err(e @ Error::InvalidParameter { arm: 4, .. }) => {
                assert!(e.to_string().contains("arm 4"), "{what}")
            }
            other => panic!("{what}: {other:?}"),
        }
    }
}

#[test]
fn every_message_is_a_sentence() {
    let errors = [
        Error::NotFinite { what: "pose.x" },
        Error::NotRepresentable {
            sum_of_squares: 1.5,
        },
        Error::NotARotation,
        Error::NotConverged {
            arm: Some(3),
            iterations: 8,
            residual: 1e-3,
        },
        Error::NotConverged {
            arm: None,
            iterations: 12,
            residual: 1e-3,
        },
        Error::SingularJacobian {
            arm: Some(1),
            determinant: 1e-20,
            threshold: 1e-16,
        },
        Error::SingularJacobian {
            arm: None,
            determinant: 1e-20,
            threshold: 1e-16,
        },
        Error::OutsideFittedRange {
            arm: 6,
            joint: 5,
            angle: 0.4,
            range: [-0.35, 0.35],
        },
        Error::Overflow { arm: Some(2) },
        Error::Overflow { arm: None },
        Error::InvalidParameter {
            arm: 1,
            what: "lengths l1 … l6 must be > 0",
        },
    ];
    for e in errors {
        let s = e.to_string();
        assert!(s.len() > 30, "{s}");
    }
}

#[test]
fn ideal_hinge_is_valid_everywhere() {
    assert!(HingeShift::<f64>::IDEAL.contains(1e9));
    assert!(!HingeShift::<f64>::IDEAL.contains(f64::NAN));
    assert_eq!(HingeShift::<f64>::IDEAL.shift(0.3), [0.0; 3]);
}
