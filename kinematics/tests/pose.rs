#![allow(clippy::needless_range_loop)]
//! Pose ↔ rotation matrix ↔ Euler parameters (paper eq. 6–7).

mod common;

use common::*;
use flexfit_kinematics::{Error, Pose};

#[test]
fn rotation_matches_eq_6_7() {
    let mut rng = Rng::new(5);
    for _ in 0..500 {
        let p = Pose::new(
            0.0,
            0.0,
            0.0,
            3.0 * rng.sym(),
            1.0 * rng.sym(),
            0.5 * rng.sym(),
        );
        let Ok(r) = p.rotation() else { continue };
        let m = pose_4x4(&p);
        for i in 0..3 {
            for j in 0..3 {
                assert!(
                    (r[i][j] - m[i][j]).abs() < 1e-14,
                    "{p:?} {i} {j} {:e}",
                    r[i][j] - m[i][j]
                );
            }
        }
        // Eq. 6: λ from the matrix.
        let l0 = 0.5 * (1.0 + r[0][0] + r[1][1] + r[2][2]).sqrt();
        let l = p.euler_parameters().unwrap();
        assert!((l[0] - l0).abs() < 1e-12);
        assert!((l[1] - (r[2][1] - r[1][2]) / (4.0 * l0)).abs() < 1e-12);
        assert!((l[1] - (p.a / 2.0).sin()).abs() < 1e-15);
    }
}

#[test]
fn rotation_round_trips() {
    let mut rng = Rng::new(9);
    for _ in 0..2000 {
        let p = Pose::new(
            rng.sym(),
            rng.sym(),
            rng.sym(),
            3.0 * rng.sym(),
            3.0 * rng.sym(),
            3.0 * rng.sym(),
        );
        let Ok(r) = p.rotation() else { continue };
        let q = Pose::from_rotation(p.translation(), &r).unwrap();
        let back = q.rotation().unwrap();
        for i in 0..3 {
            for j in 0..3 {
                assert!((r[i][j] - back[i][j]).abs() < 1e-14, "{p:?}");
            }
        }
        let q2 =
            Pose::from_euler_parameters(p.translation(), p.euler_parameters().unwrap()).unwrap();
        for (x, y) in p.to_array().iter().zip(q2.to_array()) {
            assert!((x - y).abs() < 1e-7, "{p:?} {q2:?}");
        }
    }
}

#[test]
fn small_angles_round_trip_precisely() {
    let p = workspace_pose([0.3, -0.7, 0.2, 1.0, -0.4, 0.9]);
    let q = Pose::from_rotation(p.translation(), &p.rotation().unwrap()).unwrap();
    for (x, y) in p.to_array().iter().zip(q.to_array()) {
        assert!((x - y).abs() < 1e-15);
    }
}

#[test]
fn quaternion_sign_and_scale_do_not_matter() {
    let p = workspace_pose([0.1, 0.2, 0.3, 0.4, 0.5, 0.6]);
    let l = p.euler_parameters().unwrap();
    let neg = l.map(|v| -2.0 * v);
    let q = Pose::from_euler_parameters(p.translation(), neg).unwrap();
    for (x, y) in p.to_array().iter().zip(q.to_array()) {
        assert!((x - y).abs() < 1e-15);
    }
}

#[test]
fn bad_rotations_are_rejected() {
    let t = [0.0; 3];
    let mirror = [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, -1.0]];
    assert_eq!(Pose::from_rotation(t, &mirror), Err(Error::NotARotation));
    let skewed = [[1.0, 0.1, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]];
    assert_eq!(Pose::from_rotation(t, &skewed), Err(Error::NotARotation));
    let nan = [[f64::NAN; 3]; 3];
    assert!(matches!(
        Pose::from_rotation(t, &nan),
        Err(Error::NotFinite { .. })
    ));
    assert_eq!(
        Pose::from_euler_parameters(t, [0.0; 4]),
        Err(Error::NotARotation)
    );
    // A half-turn about x: λ0 = 0, a = π.
    let half = [[1.0, 0.0, 0.0], [0.0, -1.0, 0.0], [0.0, 0.0, -1.0]];
    let p = Pose::from_rotation(t, &half).unwrap();
    assert!((p.a.abs() - std::f64::consts::PI).abs() < 1e-12);
}
