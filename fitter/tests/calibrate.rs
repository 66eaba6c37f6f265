//! The measurement set-up model and the kinematic calibration.
//! Expected numbers are derived by hand from the geometry, not from the code under test.

mod common;
use common::{geometry, improved, level_poses};
use flexfit_fitter::calibration::setup::{MeasureError, Setup};
use flexfit_fitter::calibration::{
    CalibrationError, ErrorId, GeometricErrors, Identification, Measurement, Options, Selection,
    paper_trajectory,
};
use flexfit_kinematics::Pose;

fn setup() -> Setup {
    Setup::from_spec(geometry().measurement().expect("[measurement]"))
}

fn close(a: f64, b: f64, tol: f64) -> bool {
    (a - b).abs() <= tol
}

#[test]
fn reference_setup_is_the_papers() {
    let s = setup();
    assert_eq!(s.laser_offset, [0.01, 0.0, 0.0]);
    assert_eq!(s.l, [0.015, 0.055]);
    assert_eq!(s.half_size, 0.005);
}

#[test]
fn pure_translation_reads_and_reconstructs_exactly() {
    let s = setup();
    let (tx, ty, tz) = (1.2e-3, -2.1e-3, 3.0e-4);
    let r = s.readings(&Pose::new(tx, ty, tz, 0.0, 0.0, 0.0)).unwrap();
    // Beam parallel to z: both spots are offset by (tx, ty); PSD 1's x is mirrored.
    for (got, want) in r.iter().zip([-tx, ty, tx, ty]) {
        assert!(close(*got, want, 1e-18), "{r:?}");
    }
    let m = s.reconstruct(&r).unwrap();
    for (got, want) in m.iter().zip([tx, ty, 0.0, 0.0]) {
        assert!(close(*got, want, 1e-18), "{m:?}");
    }
}

#[test]
fn rotation_about_y_alone() {
    let s = setup();
    let (p, b) = (0.01, 0.03f64);
    let r = s.readings(&Pose::new(0.0, 0.0, 0.0, 0.0, b, 0.0)).unwrap();
    // Laser at (p cos b, 0, −p sin b), beam (sin b, 0, cos b); plane z = l.
    let dx = |l: f64| p * b.cos() + b.tan() * (l + p * b.sin()) - p;
    let want = [-dx(0.015), 0.0, dx(0.055), 0.0];
    for (got, w) in r.iter().zip(want) {
        assert!(close(*got, w, 1e-17), "{r:?} vs {want:?}");
    }
    let m = s.reconstruct(&r).unwrap();
    for (got, w) in m.iter().zip([0.0, 0.0, 0.0, b]) {
        assert!(close(*got, w, 1e-15), "{m:?}");
    }
}

#[test]
fn rotation_about_x_alone() {
    let s = setup();
    let a = -0.04f64;
    let r = s.readings(&Pose::new(0.0, 0.0, 0.0, a, 0.0, 0.0)).unwrap();
    // The laser on the x axis does not move; beam (0, −sin a, cos a).
    let want = [0.0, -a.tan() * 0.015, 0.0, -a.tan() * 0.055];
    for (got, w) in r.iter().zip(want) {
        assert!(close(*got, w, 1e-17), "{r:?} vs {want:?}");
    }
    let m = s.reconstruct(&r).unwrap();
    for (got, w) in m.iter().zip([0.0, 0.0, a, 0.0]) {
        assert!(close(*got, w, 1e-15), "{m:?}");
    }
}

#[test]
fn rotated_psd_reads_in_its_own_axes() {
    let mut s = setup();
    let (p1, p2) = (-0.02f64, 0.01f64);
    s.phi_z = [p1, p2];
    let (tx, ty) = (1e-3, 2e-3);
    let r = s.readings(&Pose::new(tx, ty, 0.0, 0.0, 0.0, 0.0)).unwrap();
    let want = [
        -(p1.cos() * tx + p1.sin() * ty),
        -p1.sin() * tx + p1.cos() * ty,
        p2.cos() * tx + p2.sin() * ty,
        -p2.sin() * tx + p2.cos() * ty,
    ];
    for (got, w) in r.iter().zip(want) {
        assert!(close(*got, w, 1e-18), "{r:?} vs {want:?}");
    }
    // Reconstruction with the same (nominal) angles undoes them.
    let m = s.reconstruct(&r).unwrap();
    assert!(close(m[0], tx, 1e-18) && close(m[1], ty, 1e-18));
}

#[test]
fn combined_rotations_agree_to_second_order() {
    let s = setup();
    let err = |t: f64| {
        let pose = [1e-3, -1e-3, 0.0, t, -0.7 * t, 0.0];
        let m = s
            .reconstruct(&s.readings(&Pose::from_array(pose)).unwrap())
            .unwrap();
        // Positions relative to the laser offset, angles as they are.
        let e = [
            (m[0] - pose[0]) / 0.01,
            (m[1] - pose[1]) / 0.01,
            m[2] - pose[3],
            m[3] - pose[4],
        ];
        e.iter().fold(0.0f64, |a, v| a.max(v.abs()))
    };
    let (e1, e2) = (err(0.02), err(0.01));
    // The error is of third order: small against θ² and falling ~8× when θ halves.
    assert!(e1 < 0.02 * 0.02 * 0.02, "{e1}");
    assert!(e1 / e2 > 6.0, "{e1} {e2}");
}

#[test]
fn spot_off_a_sensor_is_an_error_naming_psd_and_pose() {
    let s = setup();
    let e = s
        .readings(&Pose::new(6e-3, 0.0, 0.0, 0.0, 0.0, 0.0))
        .unwrap_err();
    assert!(matches!(e, MeasureError::OffSensor { psd: 1, .. }), "{e:?}");
    // 3 mm + 45 mrad: PSD 1 sees 3 + 0.68 mm, PSD 2 3 + 2.5 mm.
    let e = s
        .readings(&Pose::new(3e-3, 0.0, 0.0, 0.0, 0.045, 0.0))
        .unwrap_err();
    let text = e.to_string();
    assert!(matches!(e, MeasureError::OffSensor { psd: 2, .. }), "{e:?}");
    assert!(
        text.contains("PSD 2") && text.contains("x = 3.000000e-3"),
        "{text}"
    );
}

fn paper_errors() -> GeometricErrors {
    GeometricErrors {
        dz: [1e-4, -2e-4, 0.0, 5e-5, 0.0, 3e-4],
        dl1: 1e-3,
        dphiz2: 8.5e-3,
        ..GeometricErrors::default()
    }
}

fn simulate_improved(errors: &GeometricErrors, poses: &[Pose]) -> Vec<Measurement> {
    try_simulate_improved(errors, poses).expect("simulate")
}

fn try_simulate_improved(
    errors: &GeometricErrors,
    poses: &[Pose],
) -> Result<Vec<Measurement>, CalibrationError> {
    common::simulate_improved(poses, errors, &setup(), None)
}

#[test]
fn paper_trajectory_recovers_injected_errors_without_noise() {
    let errors = paper_errors();
    // At ±45 mrad the nominal spot on PSD 2 is 2.5 + 2.475 mm from the centre, 25 µm
    // inside the edge; the injected errors move the mirror by ~0.26 mm, so the full
    // paper trajectory leaves the sensor (pose 4: +2.5 mm corner, +45 mrad about y).
    let full = paper_trajectory(2.5e-3, 45e-3);
    assert_eq!(full.len(), 20);
    let e = try_simulate_improved(&errors, &full).unwrap_err();
    assert!(
        e.to_string()
            .starts_with("pose 4: the laser spot misses PSD 2"),
        "{e}"
    );
    // The same pattern at ±35 mrad keeps ≥ 0.3 mm margin.
    let poses = paper_trajectory(2.5e-3, 35e-3);
    let meas = simulate_improved(&errors, &poses);
    let problem = Identification::new(improved(), setup(), Selection::paper(), &meas).unwrap();
    let cal = problem
        .calibrate(&GeometricErrors::default(), &Options::default())
        .unwrap();
    eprintln!("weights {:?}", cal.weights);
    eprintln!("condition number {:.3}", cal.condition_number);
    eprintln!("singular values {:?}", cal.singular_values);
    for (i, it) in cal.iterations.iter().enumerate() {
        eprintln!(
            "iteration {}: mean {:?} max {:?} scaled update {:.3e}",
            i + 1,
            it.mean,
            it.max,
            it.scaled_update
        );
    }
    eprintln!("estimate {:?}", cal.estimate);
    eprintln!("std {:?}", cal.std);
    let dec_last = cal.singular_values.len();
    assert_eq!(cal.rank, 8);
    assert_eq!(dec_last, 8);
    assert!(cal.converged);
    assert!(
        cal.iterations.len() <= 4,
        "{} iterations",
        cal.iterations.len()
    );
    // Every parameter, relative to the largest error in units of its expected error.
    let scale = Selection::paper()
        .0
        .iter()
        .map(|id| (id.get(&errors) / id.expected()).abs())
        .fold(0.0, f64::max);
    for id in &Selection::paper().0 {
        let rel = (id.get(&cal.estimate) - id.get(&errors)).abs() / id.expected() / scale;
        assert!(
            rel < 1e-9,
            "{}: {} vs {} ({rel:e})",
            id.name(),
            id.get(&cal.estimate),
            id.get(&errors)
        );
    }
    // Residual at the forward kinematics' precision.
    assert!(
        cal.final_max[0] < 1e-12 && cal.final_max[2] < 1e-10,
        "{:?}",
        cal.final_max
    );
}

#[test]
fn smallest_singular_value_of_the_paper_selection() {
    // The paper's 8th singular value: a Δz combination that moves the mirror along z,
    // which the PSDs only see through the beam's tilt (z · tan(angle)).
    let poses = paper_trajectory(2.5e-3, 45e-3);
    let meas = simulate_improved(&GeometricErrors::default(), &poses);
    let problem = Identification::new(improved(), setup(), Selection::paper(), &meas).unwrap();
    let opts = Options {
        rank: Some(7),
        max_iterations: 1,
        ..Options::default()
    };
    let cal = problem
        .calibrate(&GeometricErrors::default(), &opts)
        .unwrap();
    let c = &cal.dropped[0];
    eprintln!("8th: {c:?}");
    let m = c.motion.expect("motion");
    // Mostly z translation: |z| dominates x, y; rotation small against z / arm length.
    assert!(m[2].abs() > 10.0 * m[0].abs().max(m[1].abs()), "{m:?}");
    let norms = problem
        .error_norms(&GeometricErrors::default(), &cal.weights, 0.01, None)
        .unwrap();
    assert_eq!(norms.len(), 9);
}

#[test]
fn rank_deficiency_names_the_combination() {
    // Neutral orientation only: the beam stays parallel to z, so Δl1 has no effect.
    let poses = level_poses();
    let meas = simulate_improved(&GeometricErrors::default(), &poses);
    let problem = Identification::new(improved(), setup(), Selection::paper(), &meas).unwrap();
    let opts = Options {
        max_iterations: 1,
        ..Options::default()
    };
    let cal = problem
        .calibrate(&GeometricErrors::default(), &opts)
        .unwrap();
    eprintln!("{:?} {:?}", cal.singular_values, cal.dropped);
    assert!(cal.rank < 8);
    // Rank 6: Δl1 alone, and the z translation Δz1 = Δz3 = Δz5 (exactly unobservable
    // when the beam is parallel to z).
    assert_eq!(cal.rank, 6);
    let last = cal.dropped.last().expect("a dropped combination");
    assert_eq!(last.parameters[0].0, ErrorId::Dl1.name());
    let z = &cal.dropped[0];
    let mut names: Vec<&str> = z.parameters[..3].iter().map(|p| p.0.as_str()).collect();
    names.sort();
    assert_eq!(names, ["dz[1]", "dz[3]", "dz[5]"]);
    assert!(z.motion.unwrap()[2].abs() > 0.9e-3);
}

#[test]
fn selection_keys() {
    let s = Selection::from_keys(&["dz", "dl1", "dphiz2"]).unwrap();
    assert_eq!(s, Selection::paper());
    assert!(Selection::from_keys(&["dz", "bogus"]).is_err());
    let p: GeometricErrors =
        toml::from_str("dz = [1.0e-4, -2.0e-4, 0.0, 5.0e-5, 0.0, 3.0e-4]\ndphiz2 = 8.5e-3")
            .unwrap();
    assert_eq!(p.dz[5], 3e-4);
    assert!(toml::from_str::<GeometricErrors>("dzz = 1.0").is_err());
}

#[test]
fn student_t_quantile_matches_tables() {
    use flexfit_fitter::calibration::t_quantile_95;
    // Two-sided 95 % quantiles from the standard tables (to the tables' 3 decimals),
    // down to one degree of freedom.
    for (dof, want) in [
        (1, 12.706),
        (2, 4.303),
        (3, 3.182),
        (5, 2.571),
        (10, 2.228),
        (30, 2.042),
        (72, 1.993),
        (1000, 1.962),
    ] {
        let got = t_quantile_95(dof as f64);
        assert!((got - want).abs() <= 5e-4, "dof {dof}: {got} vs {want}");
    }
}

#[test]
fn observability_indices_of_known_singular_values() {
    use flexfit_fitter::calibration::observability;
    // σ = 8, 2, 0.5 over 4 poses: O1 = (8 · 2 · 0.5)^(1/3) / 2 = 1, O3 = 1/16, O4 = 1/32.
    let o = observability(&[8.0, 2.0, 0.5], 4);
    assert!((o.o1 - 1.0).abs() < 1e-12, "{o:?}");
    assert!((o.o3 - 0.0625).abs() < 1e-15, "{o:?}");
    assert!((o.o4 - 0.03125).abs() < 1e-15, "{o:?}");
    assert_eq!(observability(&[1.0, 0.0], 3).o1, 0.0);
}

#[test]
fn leave_one_out_and_rank_scan_on_exact_data() {
    let errors = paper_errors();
    let poses = paper_trajectory(2.5e-3, 35e-3);
    let meas = simulate_improved(&errors, &poses);
    let problem = Identification::new(improved(), setup(), Selection::paper(), &meas).unwrap();
    let points = problem
        .rank_scan(&GeometricErrors::default(), &Options::default(), 8, None)
        .unwrap();
    assert_eq!(points.len(), 8);
    // Exact data: all eight singular values predict every held-out pose exactly, and
    // dropping any of them leaves an error; the rank choice is 8.
    assert!(points[7].check_norm < 1e-9, "{}", points[7].check_norm);
    assert!(points[6].check_norm > 1e-6, "{}", points[6].check_norm);
    assert_eq!(flexfit_fitter::calibration::choose_rank(&points), Some(8));
    // The identified combinations evaluate to the injected errors' values.
    let cal = &points[7].calibration;
    for c in &cal.identified {
        let want = c.value_of(&Selection::paper(), &errors);
        assert!(
            (c.estimate - want).abs() < 1e-7 * want.abs().max(1.0),
            "{c:?}"
        );
    }
}

#[test]
fn plan_poses_finds_the_best_pair_on_a_small_problem() {
    use faer::Mat;
    use flexfit_fitter::calibration::{PlanCriterion, plan_poses};
    // One-row "poses" in two parameters: e1, e2, (e1 + e2)/√2 · 1.2 and 0.5 e1.
    // Best pair for σ_min: {e1, e2} (σ_min = 1); {e1, 1.2 (e1+e2)/√2} has σ_min ≈ 0.71.
    let rows = [
        [1.0, 0.0],
        [0.0, 1.0],
        [1.2 / 2f64.sqrt(), 1.2 / 2f64.sqrt()],
        [0.5, 0.0],
    ];
    let blocks: Vec<Mat<f64>> = rows
        .iter()
        .map(|r| Mat::from_fn(1, 2, |_, c| r[c]))
        .collect();
    let plan = plan_poses(&blocks, 2, PlanCriterion::MinSingularValue).unwrap();
    assert_eq!(plan.chosen, [0, 1]);
    assert!((plan.value - 1.0).abs() < 1e-12, "{plan:?}");
    assert!((plan.condition_number - 1.0).abs() < 1e-12, "{plan:?}");
    // D-optimal: det of {e1, e2} is 1, of {e2, 1.2(e1+e2)/√2} is 0.72, {e1, …} 0.72.
    let plan = plan_poses(&blocks, 2, PlanCriterion::LogDet).unwrap();
    assert_eq!(plan.chosen, [0, 1]);
    // Too few rows for the parameters.
    assert!(plan_poses(&blocks, 1, PlanCriterion::LogDet).is_err());
}
