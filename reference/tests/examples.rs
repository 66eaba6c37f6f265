//! The shipped example designs through the reference solver: the flexure hexapod (its
//! actuators inside the struts, body-to-body sliders) and the cross-spring mount, at the
//! neutral pose and at a workspace corner; the strut actuator's set-points against the
//! first-order Gough–Stewart statement; and forward(inverse(pose)).

mod common;

use flexfit_reference::geometry::Geometry;
use flexfit_reference::mechanism::{Inverse, InverseResult};
use flexfit_reference::solve::SolverOptions;
use std::path::PathBuf;
use std::time::Instant;

fn example(name: &str) -> Geometry {
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../geometry")
        .join(name);
    Geometry::from_path(&path).unwrap_or_else(|e| panic!("{e}"))
}

/// The largest |θ| of any hinge of any arm, rad (the joints after the actuator's r).
fn largest_hinge_angle(r: &InverseResult) -> f64 {
    r.joints
        .iter()
        .flat_map(|q| q[1..].iter())
        .fold(0.0f64, |a, t| a.max(t.abs()))
}

fn corner(g: &Geometry) -> [f64; 6] {
    let h = g.workspace().half_ranges();
    [h[0], h[1], -h[2], -h[3], h[4], -h[5]]
}

#[test]
fn hexapod_inverse_solves_at_neutral_and_at_a_workspace_corner() {
    let g = example("hexapod.toml");
    let start = Instant::now();
    let mut inv = Inverse::new(&g, SolverOptions::default()).unwrap();
    let r = inv.solve(&[0.0; 6]).unwrap();
    // the as-built arm is in equilibrium at zero travel with every joint at rest
    for i in 0..6 {
        assert!(
            r.joints[i].iter().all(|q| q.abs() < 1e-13),
            "{:?}",
            r.joints[i]
        );
    }
    let pose = corner(&g);
    let r = inv.solve(&pose).unwrap();
    let most = largest_hinge_angle(&r);
    eprintln!(
        "hexapod at the corner {pose:?}: set-points {:?} m; joints (r, θ1…θ5) {:?}; largest hinge angle {:.4} rad ({:.2} deg); peak leaf stress {:.1} MPa; {:?}",
        r.actuators,
        r.joints,
        most,
        most.to_degrees(),
        r.stress.iter().fold(0.0f64, |a, s| a.max(*s)) * 1e-6,
        start.elapsed()
    );
    // the hinge angles lie well inside the fitted range
    assert!(most < g.fit().range);
    assert!(r.stress.iter().all(|s| *s > 0.0 && *s < 1e9));
}

#[test]
fn strut_actuator_set_points_follow_the_strut_length_to_first_order() {
    // To first order a rigid displacement δ of the platform changes the length of a
    // Gough–Stewart strut by z_i·δ (its unit vector along the strut), whatever the
    // joints at its ends, and the actuator inside the strut takes up exactly that change
    // (it carries no axial force). Second-order terms are |δ|²/L ≈ 1e-5 of it at 1 µm.
    let g = example("hexapod.toml");
    let mut inv = Inverse::new(&g, SolverOptions::default()).unwrap();
    let d = 1e-6;
    for delta in [[0.0, 0.0, d], [d, 0.0, 0.0], [0.0, d, 0.0]] {
        let r = inv
            .solve(&[delta[0], delta[1], delta[2], 0.0, 0.0, 0.0])
            .unwrap();
        for (i, arm) in g.arms().iter().enumerate() {
            let expect = arm.z().dot(&nalgebra::Vector3::from(delta));
            assert!(
                (r.actuators[i] - expect).abs() < 1e-3 * d,
                "arm {}: {} vs {expect} for {delta:?}",
                i + 1,
                r.actuators[i]
            );
        }
    }
    // the symmetric hexapod: a pure z lift moves every strut alike
    let r = inv.solve(&[0.0, 0.0, d, 0.0, 0.0, 0.0]).unwrap();
    for i in 1..6 {
        assert!((r.actuators[i] - r.actuators[0]).abs() < 1e-6 * d);
    }
}

#[test]
fn hexapod_forward_of_the_inverse_returns_the_pose() {
    // As for the reference design, the inverse holds the platform and the forward
    // analysis leaves it unloaded; the two differ by the arms' compliance under the
    // platform's reaction. The bound catches a broken slider, not that physics.
    let g = example("hexapod.toml");
    let pose = corner(&g).map(|v| 0.5 * v);
    let (r, f) = common::inverse_then_forward(&g, &pose);
    let err: Vec<f64> = (0..6).map(|k| f.pose[k] - pose[k]).collect();
    eprintln!("hexapod forward(inverse(pose)) - pose: {err:?} (m, rad)");
    for k in 0..3 {
        assert!(err[k].abs() < 2e-7, "{k}: {:?}", f.pose);
        assert!(err[3 + k].abs() < 5e-5, "{k}: {:?}", f.pose);
    }
    // the held sliders keep their set-points
    for i in 0..6 {
        assert!(
            (f.joints[i][0] - r.actuators[i]).abs() < 1e-12,
            "arm {}: {} vs {}",
            i + 1,
            f.joints[i][0],
            r.actuators[i]
        );
    }
}

#[test]
fn cross_spring_inverse_solves_at_neutral_and_at_a_workspace_corner() {
    let g = example("cross-spring.toml");
    let mut inv = Inverse::new(&g, SolverOptions::default()).unwrap();
    let r = inv.solve(&[0.0; 6]).unwrap();
    assert_eq!(r.actuators, [0.0; 6]);
    let pose = corner(&g);
    let r = inv.solve(&pose).unwrap();
    let most = largest_hinge_angle(&r);
    eprintln!(
        "cross-spring at the corner {pose:?}: set-points {:?} m; largest hinge angle {most:.4} rad; peak leaf stress {:.1} MPa",
        r.actuators,
        r.stress.iter().fold(0.0f64, |a, s| a.max(*s)) * 1e-6
    );
    assert!(most < g.fit().range);
    assert!(r.stress.iter().all(|s| *s > 0.0 && *s < 1e9));
}
