//! The errors of a real set-up, with the improved D-H model as the truth (no model
//! error, noise-free unless said): the PSD scale errors and the set-up frame in the
//! readings (against a chain product written out here), their recovery, the aliases
//! the set-up frame brings, the actuators' lost motion with return-to-origin poses, and
//! the repeatability at equal commands.

mod common;

use common::{improved, paper_sized_errors, simulate_improved, two_psd};
use flexfit_fitter::calibration::backlash::{approach_directions, output_positions};
use flexfit_fitter::calibration::procedure::{ProcedureError, Request, run};
use flexfit_fitter::calibration::setup::{SetupFrame, SetupKind};
use flexfit_fitter::calibration::{
    ErrorId, GeometricErrors, Identification, Measurement, Options, Selection, optimal_weights,
    paper_trajectory, repeatability,
};
use flexfit_kinematics::Pose;
use nalgebra::{Rotation3, Vector3};

/// The Jacobian's step factor of the procedure.
fn step() -> f64 {
    Options::default().step_factor
}

/// The paper's pattern at ±2 mm, ±30 mrad (room for the errors on the PSDs).
fn poses() -> Vec<Pose> {
    paper_trajectory(2e-3, 0.03)
}

/// The paper's pattern with a return to the origin after each pose (40 rows).
fn returns() -> Vec<Pose> {
    poses()
        .into_iter()
        .flat_map(|p| [p, Pose::NEUTRAL])
        .collect()
}

fn exact(errors: &GeometricErrors, poses: &[Pose]) -> Vec<Measurement> {
    simulate_improved(poses, errors, &two_psd(), None).expect("the simulation")
}

#[test]
fn scale_and_frame_errors_read_as_the_chain_product() {
    let nominal = two_psd();
    let pose = Pose::new(1.2e-3, -0.7e-3, 0.3e-3, 0.02, -0.015, 0.01);
    let (x, y, rx, ry, rz) = (4e-4, -3e-4, 2e-3, -4e-3, 5e-3);
    let mut moved = nominal;
    moved.frame = SetupFrame { x, y, rx, ry, rz };
    moved.scale = [[0.02, -0.01], [0.015, -0.02]];
    // the beam in the global frame: from the pose's laser point along the mirror's z
    let p = pose.to_array();
    let r = pose.rotation().unwrap();
    let rm = nalgebra::Matrix3::from_fn(|i, j| r[i][j]);
    let pl = Vector3::from(nominal.laser_offset);
    let s = Vector3::new(p[0], p[1], p[2]) + rm * pl;
    let d = rm * Vector3::z();
    // the set-up frame: Rz · Ry · Rx about the origin, then (x, y, 0)
    let frame = Rotation3::from_axis_angle(&Vector3::z_axis(), rz)
        * Rotation3::from_axis_angle(&Vector3::y_axis(), ry)
        * Rotation3::from_axis_angle(&Vector3::x_axis(), rx);
    let s_local = frame.inverse() * (s - Vector3::new(x, y, 0.0));
    let d_local = frame.inverse() * d;
    let got = moved.readings(&pose).unwrap();
    for k in 0..2 {
        let mu = (pl.z + nominal.l[k] - s_local.z) / d_local.z;
        let (dx, dy) = (
            s_local.x + mu * d_local.x - pl.x,
            s_local.y + mu * d_local.y - pl.y,
        );
        let (sn, cs) = nominal.phi_z[k].sin_cos();
        let u = (1.0 + moved.scale[k][0]) * (cs * dx + sn * dy);
        let v = (1.0 + moved.scale[k][1]) * (-sn * dx + cs * dy);
        let want = [if k == 0 { -u } else { u }, v];
        for j in 0..2 {
            assert!(
                (got[2 * k + j] - want[j]).abs() < 1e-15,
                "PSD {} axis {j}: {} vs {}",
                k + 1,
                got[2 * k + j],
                want[j]
            );
        }
    }
}

#[test]
fn a_scale_error_that_takes_the_reading_off_the_sensor_is_an_error() {
    let mut s = two_psd();
    s.scale[1][0] = 0.5;
    // 2.5 mm and 45 mrad about y: PSD 2's spot 4.98 mm out, 7.5 mm read
    let e = s
        .readings(&Pose::new(2.5e-3, 0.0, 0.0, 0.0, 0.045, 0.0))
        .unwrap_err();
    assert!(e.to_string().contains("scale error"), "{e}");
    assert!(e.to_string().contains("PSD 2"), "{e}");
}

/// Calibrates `meas` for `keys` through the procedure (cross-validated rank).
fn calibrate<'a>(
    meas: &'a [Measurement],
    keys: &[&str],
) -> (
    Identification<'a>,
    Result<flexfit_fitter::calibration::procedure::Outcome, ProcedureError>,
) {
    let sel = Selection::from_keys(keys).unwrap();
    let problem = Identification::new(improved(), two_psd(), sel, meas).unwrap();
    let outcome = run(&problem, None, &Request::default());
    (problem, outcome)
}

#[test]
fn psd_scale_errors_are_recovered_exactly_without_noise() {
    let errors = GeometricErrors {
        psd1_scale: [0.02, -0.02],
        psd2_scale: [-0.015, 0.02],
        ..paper_sized_errors()
    };
    let meas = exact(&errors, &poses());
    let (problem, outcome) = calibrate(&meas, &["dz", "dl1", "dphiz2", "psd1_scale", "psd2_scale"]);
    let outcome = outcome.unwrap();
    let est = outcome.calibration.estimate;
    for id in &problem.selection.0 {
        let err = (id.get(&est) - id.get(&errors)).abs() / id.expected();
        eprintln!(
            "{}: {:.6e} (injected {:.6e})",
            id.name(),
            id.get(&est),
            id.get(&errors)
        );
        assert!(err < 1e-7, "{}: {err:e}", id.name());
    }
}

#[test]
fn set_up_frame_errors_alias_actuator_offsets_and_psd_rotations() {
    let errors = GeometricErrors {
        setup_x: 5e-4,
        setup_y: -5e-4,
        setup_rx: 5e-3,
        setup_ry: -5e-3,
        setup_rz: 5e-3,
        ..paper_sized_errors()
    };
    let meas = exact(&errors, &poses());
    let keys = [
        "dz", "dl1", "dphiz1", "dphiz2", "setup_x", "setup_y", "setup_rx", "setup_ry", "setup_rz",
    ];
    let (problem, outcome) = calibrate(&meas, &keys);
    let outcome = outcome.unwrap();
    eprintln!(
        "singular values {:?}, rank {} of {}",
        outcome.decomposition.s, outcome.chosen, outcome.numerical_rank
    );
    // a rotation about the origin is one about the beam's axis and a shift: setup_rz,
    // equal PSD rotations and setup_y alias each other exactly, so one combination is
    // undetermined and the rest is estimated
    assert_eq!(outcome.numerical_rank, keys.len() + 5 - 1);
    assert_eq!(outcome.aliased.len(), 1);
    let cal = &outcome.calibration;
    let found = problem
        .aliases(&cal.estimate, &cal.weights, step())
        .unwrap();
    for a in &found {
        eprintln!("{}", a.text(&problem.selection));
    }
    let named = |who: &str, with: &str| {
        found
            .iter()
            .any(|a| a.parameter == who && a.aliases.iter().any(|(n, _)| n.starts_with(with)))
    };
    for s in ["setup_x", "setup_y", "setup_rx", "setup_ry"] {
        assert!(named(s, "dz["), "{s} should alias a combination of dz");
    }
    assert!(named("setup_rz", "dphiz1") && named("setup_rz", "dphiz2"));
    // rz: equal PSD rotations, Δφz1 = Δφz2 = −rz (in the alias: the change of each
    // that looks like rz by its expected error)
    let rz = found.iter().find(|a| a.parameter == "setup_rz").unwrap();
    let phi = |n: &str| rz.aliases.iter().find(|(m, _)| m == n).unwrap().1;
    let e = ErrorId::SetupRz.expected();
    assert!((phi("dphiz1") / e - 1.0).abs() < 0.05, "{:?}", rz.aliases);
    assert!((phi("dphiz2") / e - 1.0).abs() < 0.05, "{:?}", rz.aliases);
    // the identifiable part: the measured pose of held-out poses is predicted
    let held: Vec<Pose> = (0..9)
        .map(|k| {
            let t = k as f64;
            Pose::new(
                1.5e-3 * (t * 0.9).sin(),
                1.5e-3 * (t * 1.7).cos(),
                0.0,
                0.025 * (t * 0.7).sin(),
                0.025 * (t * 1.3).cos(),
                0.0,
            )
        })
        .collect();
    let held_meas = exact(&errors, &held);
    let check =
        Identification::new(improved(), two_psd(), problem.selection.clone(), &held_meas).unwrap();
    let eps = check.residual(&outcome.calibration.estimate).unwrap();
    let (xy, ab) = eps.chunks(4).fold((0.0f64, 0.0f64), |(a, b), e| {
        (
            a.max(e[0].abs()).max(e[1].abs()),
            b.max(e[2].abs()).max(e[3].abs()),
        )
    });
    eprintln!(
        "held out: max x, y {:.3} µm, a, b {:.3} µrad",
        xy * 1e6,
        ab * 1e6
    );
    assert!(xy < 5e-6 && ab < 50e-6);
}

#[test]
fn lost_motion_is_recovered_from_return_to_origin_poses() {
    let b = 1e-5;
    let errors = GeometricErrors {
        backlash: [b; 6],
        ..paper_sized_errors()
    };
    let poses = returns();
    let meas = exact(&errors, &poses);
    // the spread at the origin, written out: each row's measured pose from the truth
    // at the output positions its approach directions give
    let setpoints: Vec<[f64; 6]> = poses
        .iter()
        .map(|p| improved().inverse(p).unwrap())
        .collect();
    let dirs = approach_directions(&setpoints);
    let truth = errors.apply(&improved().manipulator, &improved().chain_offsets);
    let setup = two_psd();
    let true_setup = errors.apply_setup(&setup);
    let measured: Vec<[f64; 6]> = (0..poses.len())
        .map(|i| {
            let out = output_positions(&setpoints[i], &dirs[i], &errors.backlash);
            let pose = truth.forward(improved().model(), &out).unwrap();
            let r = true_setup.all_readings(&pose).unwrap();
            setup.measure(&r).unwrap()
        })
        .collect();
    let origin: Vec<usize> = (1..poses.len()).step_by(2).collect();
    let spread = |k: usize| {
        let v: Vec<f64> = origin.iter().map(|&i| measured[i][k]).collect();
        v.iter().cloned().fold(f64::NEG_INFINITY, f64::max)
            - v.iter().cloned().fold(f64::INFINITY, f64::min)
    };
    let commanded: Vec<[f64; 6]> = poses.iter().map(|p| p.to_array()).collect();
    let problem_meas: Vec<[f64; 6]> = {
        let p = Identification::new(improved(), two_psd(), Selection::paper(), &meas).unwrap();
        p.measured().to_vec()
    };
    let r = repeatability(&commanded, &problem_meas, &dirs, SetupKind::TwoPsd).unwrap();
    let want_xy = spread(0).max(spread(1));
    let want_ab = spread(2).max(spread(3));
    eprintln!(
        "origin spread: x, y {:.2} µm, a, b {:.1} µrad ({} patterns)",
        r.max_xy * 1e6,
        r.max_ab * 1e6,
        r.poses[0].groups.len()
    );
    assert_eq!(r.poses.len(), 1);
    assert!((r.max_xy - want_xy).abs() < 1e-12 && (r.max_ab - want_ab).abs() < 1e-10);
    // 10 µm of play on every arm: tens of µm and about a milliradian
    assert!(
        r.max_xy > 1e-5 && r.max_ab > 3e-4,
        "{} {}",
        r.max_xy,
        r.max_ab
    );
    // estimated with the rest: exact
    let (problem, outcome) = calibrate(&meas, &["dz", "dl1", "dphiz2", "backlash"]);
    let outcome = outcome.unwrap();
    for id in &problem.selection.0 {
        let got = id.get(&outcome.calibration.estimate);
        assert!(
            (got - id.get(&errors)).abs() < 1e-10,
            "{}: {got:e} vs {:e}",
            id.name(),
            id.get(&errors)
        );
    }
}

#[test]
fn lost_motion_of_an_arm_approached_from_one_side_aliases_its_offset() {
    // set-points designed row by row: arm 1 only rises, the others go up and down
    let poses: Vec<Pose> = (1..=16)
        .map(|k| {
            let t = k as f64;
            let q: [f64; 6] = std::array::from_fn(|i| {
                if i == 0 {
                    2e-5 * t
                } else {
                    3e-4 * (t * (1.3 + 0.7 * i as f64)).sin()
                }
            });
            improved().forward(&q).unwrap()
        })
        .collect();
    let errors = GeometricErrors {
        backlash: [1e-5; 6],
        ..paper_sized_errors()
    };
    let meas = exact(&errors, &poses);
    let keys = ["dz", "dl1", "dphiz2", "backlash"];
    let (problem, outcome) = calibrate(&meas, &keys);
    assert_eq!(
        flexfit_fitter::calibration::backlash::one_sided_arms(problem.directions()),
        vec![0]
    );
    match outcome {
        Err(ProcedureError::Undetermined { numerical_rank, .. }) => {
            assert_eq!(numerical_rank, problem.selection.len() - 1);
            let p0 = GeometricErrors::default();
            let phi = problem.jacobian(&p0, step()).unwrap();
            let w = optimal_weights(&phi, SetupKind::TwoPsd, &problem.selection);
            let found = problem.aliases(&p0, &w, step()).unwrap();
            eprintln!("{}", found[0].text(&problem.selection));
            assert_eq!(found.len(), 1, "{found:?}");
            assert!(found[0].residual < 1e-6, "{}", found[0].residual);
            assert_eq!(found[0].parameter, "backlash[1]");
            // b_1 toward +r is an offset of −b_1 along z_1: backlash[1] = −dz[1]
            assert_eq!(found[0].aliases.len(), 1, "{:?}", found[0].aliases);
            let (name, change) = &found[0].aliases[0];
            assert_eq!(name, "dz[1]");
            assert!((change / 1e-5 + 1.0).abs() < 1e-6, "{change}");
        }
        other => panic!("expected undetermined, got {:?}", other.map(|o| o.chosen)),
    }
}
