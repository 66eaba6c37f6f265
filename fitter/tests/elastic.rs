//! What keeps the improved D-H model from the 78-member flexure model, each
//! cause isolated. The truth is always the reference inverse analysis of the mechanism.
// arms index parallel arrays (set-points, joints, truth)
#![allow(clippy::needless_range_loop)]

use flexfit_fitter::compare::{PoseKind, grid};
use flexfit_fitter::diagnostics::elastic::{ElasticChain, Response};
use flexfit_fitter::hinge::fit::{HingeFit, ParityChoice, fit_geometry};
use flexfit_fitter::hinge::polynomial::Objective;
use flexfit_fitter::nominal::manipulator::manipulator;
use flexfit_kinematics::{Manipulator, Model, Pose};
use flexfit_reference::geometry::Geometry;
use flexfit_reference::mechanism::Inverse;
use flexfit_reference::solve::SolverOptions;
use std::path::Path;
use std::sync::OnceLock;

const GEOMETRY: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../geometry/reference.toml");

fn geometry() -> &'static Geometry {
    static G: OnceLock<Geometry> = OnceLock::new();
    G.get_or_init(|| Geometry::from_path(Path::new(GEOMETRY)).expect("reference geometry"))
}

fn fits(max_error: f64) -> Vec<HingeFit> {
    fit_geometry(
        geometry(),
        Objective::L2,
        ParityChoice::Geometry,
        max_error,
        false,
    )
    .expect("fits")
    .1
}

fn improved() -> &'static Manipulator {
    static M: OnceLock<Manipulator> = OnceLock::new();
    M.get_or_init(|| manipulator(geometry(), Some(&fits(geometry().fit().max_error))).unwrap())
}

/// The three worst poses of the comparison grid for the improved model (corners with
/// a, b = ±45 mrad, c = ±10 mrad) and a translation corner.
const POSES: [[f64; 6]; 4] = [
    [0.0025, -0.0025, 0.0, -0.045, -0.045, -0.01],
    [-0.0025, -0.0025, 0.0, -0.045, 0.045, -0.01],
    [-0.0025, 0.0025, 0.0, 0.045, 0.045, 0.01],
    [0.0025, 0.0025, 0.0005, 0.0, 0.0, 0.0],
];

fn reference(g: &Geometry, poses: &[[f64; 6]]) -> Vec<[f64; 6]> {
    let mut inverse = Inverse::new(g, SolverOptions::default()).unwrap();
    poses
        .iter()
        .map(|p| inverse.solve(p).unwrap().actuators)
        .collect()
}

fn max_error(m: &Manipulator, poses: &[[f64; 6]], truth: &[[f64; 6]]) -> f64 {
    let mut worst: f64 = 0.0;
    for (p, t) in poses.iter().zip(truth) {
        let r = m.inverse(Model::ImprovedDh, &Pose::from_array(*p)).unwrap();
        for arm in 0..6 {
            worst = worst.max((r[arm] - t[arm]).abs());
        }
    }
    worst
}

/// Load-dependent hinge deflection: the improved D-H chain with every hinge and the
/// torsion link deflecting under the wrench that balances the joint stiffnesses (each
/// element its own reference model, full nonlinear response) reproduces the 78-member
/// model to a few nm where the rigid chain is 0.6 … 0.9 µm off. Linearised in the
/// wrench at each element's actual angle (compliance C(θ)), the same chain stays more
/// than 0.5 µm off: at large θ the hinges shorten quadratically in the twisting moment;
/// with only that quadratic displacement (no linear part) it is still 0.3 µm off.
#[test]
fn the_gap_is_the_nonlinear_response_of_the_hinges_to_the_arm_wrench() {
    let g = geometry();
    let m = improved();
    let truth = reference(g, &POSES);
    let mut chain = ElasticChain::new(g).unwrap();
    let (mut rigid, mut exact, mut linear, mut nonlinear) = (0.0f64, 0.0f64, 0.0f64, 0.0f64);
    for (p, t) in POSES.iter().zip(&truth) {
        let s = m
            .inverse_with_stats(Model::ImprovedDh, &Pose::from_array(*p))
            .unwrap();
        for arm in 0..6 {
            let q = &s.joints[arm];
            let e = chain.setpoint(&m.arms[arm], q, Response::Exact).unwrap();
            let l = chain.setpoint(&m.arms[arm], q, Response::Linear).unwrap();
            let n = chain
                .setpoint(&m.arms[arm], q, Response::NonlinearDisplacement)
                .unwrap();
            nonlinear = nonlinear.max((n - t[arm]).abs());
            rigid = rigid.max((s.actuators[arm] - t[arm]).abs());
            exact = exact.max((e - t[arm]).abs());
            linear = linear.max((l - t[arm]).abs());
        }
    }
    eprintln!(
        "max |r − r_ref|: rigid {:.4} µm, elastic exact {:.4} µm, elastic linear {:.4} µm, \
         nonlinear displacement only {:.4} µm",
        rigid * 1e6,
        exact * 1e6,
        linear * 1e6,
        nonlinear * 1e6
    );
    assert!(rigid > 8e-7, "rigid chain {rigid:e} m");
    assert!(exact < 2e-8, "elastic chain, exact response {exact:e} m");
    assert!(linear > 5e-7, "elastic chain, linear response {linear:e} m");
    // neither part alone: the linear part and the quadratic shortening both matter
    assert!(
        nonlinear > 3e-7,
        "elastic chain, nonlinear displacement only {nonlinear:e} m"
    );
}

/// The torsion link: its torque k₃θ₃ (0.55 N m/rad, ten times a TFCH) is what loads the
/// hinges. With its torsion constant divided by 100 the improved model's worst error
/// over the rotation corners of the comparison grid drops below 0.3 µm.
#[test]
fn the_torsion_link_torque_causes_most_of_the_gap() {
    let text = std::fs::read_to_string(GEOMETRY).unwrap();
    let soft = text.replacen("j = 7.2e-14 ", "j = 7.2e-16 ", 1);
    assert_ne!(
        soft, text,
        "torsion constant not found in the geometry file"
    );
    let dir = std::env::temp_dir().join(format!("flexfit-elastic-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("soft_link.toml");
    std::fs::write(&path, soft).unwrap();
    let soft = Geometry::from_path(&path).unwrap();
    let corners: Vec<[f64; 6]> = grid(geometry())
        .into_iter()
        .filter(|(p, k)| *k == PoseKind::Rotation && p[0].abs() == 2.5e-3)
        .map(|(p, _)| p)
        .collect();
    assert_eq!(corners.len(), 32);
    // the hinges are unchanged, so the same fits apply to both
    let nominal = max_error(improved(), &corners, &reference(geometry(), &corners));
    let softened = max_error(improved(), &corners, &reference(&soft, &corners));
    eprintln!(
        "rotation corners, max |r − r_ref|: nominal link {:.4} µm, link torsion / 100 {:.4} µm",
        nominal * 1e6,
        softened * 1e6
    );
    assert!(nominal > 8e-7, "{nominal:e}");
    assert!(softened < 3e-7, "{softened:e}");
    std::fs::remove_dir_all(&dir).ok();
}

/// Fit degree and range: fitting 100 times tighter (higher degrees) moves the improved
/// set-points at the worst poses by under 1 nm, so the fit is not the limit. The
/// fitted range (±20°) covers every hinge angle these poses need.
#[test]
fn the_fit_is_not_the_limit() {
    let tight = manipulator(geometry(), Some(&fits(1e-11))).unwrap();
    let mut moved: f64 = 0.0;
    let mut largest_angle: f64 = 0.0;
    for p in POSES {
        let pose = Pose::from_array(p);
        let a = improved()
            .inverse_with_stats(Model::ImprovedDh, &pose)
            .unwrap();
        let b = tight.inverse(Model::ImprovedDh, &pose).unwrap();
        for arm in 0..6 {
            moved = moved.max((a.actuators[arm] - b[arm]).abs());
            for th in &a.joints[arm][1..] {
                largest_angle = largest_angle.max(th.abs());
            }
        }
    }
    eprintln!(
        "set-points moved by {:.3e} m; largest hinge angle {largest_angle:.4} rad",
        moved
    );
    assert!(moved < 1e-9, "{moved:e}");
    assert!(largest_angle < geometry().fit().range);
}

/// Out-of-plane hinge motion: under a pure moment the symmetric TFCH has no parasitic
/// rotation about its other two axes (below 1e-12 rad over the whole sweep), so nothing
/// is lost by modelling each hinge as a planar joint with a pivot shift.
#[test]
fn hinges_have_no_out_of_plane_rotation() {
    let (sweeps, _) = fit_geometry(
        geometry(),
        Objective::L2,
        ParityChoice::Geometry,
        geometry().fit().max_error,
        false,
    )
    .unwrap();
    for s in &sweeps.hinges {
        let worst = s
            .samples
            .iter()
            .flat_map(|x| x.parasitic)
            .fold(0.0f64, |a, v| a.max(v.abs()));
        assert!(worst < 1e-12, "hinge {} {}: {worst:e} rad", s.name, s.axis);
    }
}
