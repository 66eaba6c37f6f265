//! The six-DOF measurement option (beyond the paper): a second laser on the
//! mirror along its +x onto PSD 3, which sees z and c, so the z lift of the vertical
//! arms (Δz1 = Δz3 = Δz5), which the two PSDs cannot see, becomes identifiable.
//! Expected values are the injected errors or derived by hand from the stated set-up
//! dimensions (laser at (10 mm, 0, 0), l3 = 25 mm), never the code's output.

mod common;
use common::{improved, two_psd};
use flexfit_fitter::calibration::setup::{MeasureError, PSD3_L, PSD3_NOISE, Setup, SetupKind};
use flexfit_fitter::calibration::{
    Calibration, CalibrationError, ErrorId, GeometricErrors, Identification, Measurement, Options,
    Selection, paper_trajectory,
};
use flexfit_kinematics::Pose;

fn six_dof() -> Setup {
    two_psd().six_dof()
}

/// Example errors of the paper's size, plus a z lift (Δz1 = Δz3 = Δz5 += 150 µm) so that the
/// combination the two PSDs cannot see carries a large share of the error.
fn errors() -> GeometricErrors {
    GeometricErrors {
        dz: [2.5e-4, -2.0e-4, 1.5e-4, 5.0e-5, 1.5e-4, 3.0e-4],
        dl1: 1.0e-3,
        dphiz2: 8.5e-3,
        ..GeometricErrors::default()
    }
}

/// The mean z lift (Δz1 + Δz3 + Δz5) / 3 of the vertical arms.
fn z_lift(p: &GeometricErrors) -> f64 {
    (p.dz[0] + p.dz[2] + p.dz[4]) / 3.0
}

/// Noise-free measurements with the improved D-H model (with `errors`) as truth.
fn measure(errors: &GeometricErrors, setup: &Setup, poses: &[Pose]) -> Vec<Measurement> {
    common::simulate_improved(poses, errors, setup, None).expect("simulate")
}

/// Level poses: the centre and the corners of the 5 × 5 mm square, and ±10 mrad about z
/// at two corners; the beam of the first laser stays parallel to z throughout.
fn level_poses() -> Vec<Pose> {
    let mut v = common::level_poses();
    v.push(Pose::new(2.5e-3, 2.5e-3, 0.0, 0.0, 0.0, 1e-2));
    v.push(Pose::new(-2.5e-3, -2.5e-3, 0.0, 0.0, 0.0, -1e-2));
    v
}

/// One linearisation at zero (the CLI's identifiability check): rank and the
/// combinations of the dropped singular values.
fn first_step(setup: Setup, selection: Selection, meas: &[Measurement]) -> Calibration {
    let problem = Identification::new(improved(), setup, selection, meas).unwrap();
    let opts = Options {
        max_iterations: 1,
        ..Options::default()
    };
    problem
        .calibrate(&GeometricErrors::default(), &opts)
        .unwrap()
}

/// The three largest components of a dropped combination, sorted by name.
fn top3(cal: &Calibration, k: usize) -> Vec<String> {
    let mut names: Vec<String> = cal.dropped[k].parameters[..3]
        .iter()
        .map(|p| p.0.clone())
        .collect();
    names.sort();
    names
}

/// max_j |θ̂_j − θ_j| / expected_j, over the largest injected |θ_j| / expected_j.
fn worst_relative(
    selection: &Selection,
    estimate: &GeometricErrors,
    truth: &GeometricErrors,
) -> f64 {
    let scale = selection
        .0
        .iter()
        .map(|id| (id.get(truth) / id.expected()).abs())
        .fold(0.0, f64::max);
    selection
        .0
        .iter()
        .map(|id| (id.get(estimate) - id.get(truth)).abs() / id.expected() / scale)
        .fold(0.0, f64::max)
}

#[test]
fn psd3_reads_z_and_c_as_derived_by_hand() {
    let s = six_dof();
    let t = s.third.expect("third sensor");
    assert_eq!(s.kind(), SetupKind::SixDof);
    assert_eq!(two_psd().kind(), SetupKind::TwoPsd);
    assert_eq!(t.laser_offset, [0.01, 0.0, 0.0]);
    assert_eq!(t.l, PSD3_L);
    assert_eq!(t.noise, PSD3_NOISE);
    // A translation (x, y, z): the beam along x moves by (y, z) on PSD 3; x runs along
    // the beam and is not seen.
    let r = s
        .readings3(&Pose::new(1e-3, 2e-4, -3e-4, 0.0, 0.0, 0.0))
        .unwrap();
    assert!(
        (r[0] - 2e-4).abs() < 1e-18 && (r[1] + 3e-4).abs() < 1e-18,
        "{r:?}"
    );
    // Rotation γ about z: the laser moves to 10 mm (cos γ, sin γ, 0) and the beam turns
    // by γ; on the plane x = 10 + 25 mm the spot is at y = 35 mm · tan γ.
    let g = 8e-3;
    let r = s.readings3(&Pose::new(0.0, 0.0, 0.0, 0.0, 0.0, g)).unwrap();
    assert!((r[0] - 0.035 * g.tan()).abs() < 1e-17, "{r:?}");
    assert!(r[1].abs() < 1e-18, "{r:?}");
    // Rotation β about y: the laser drops to z = −10 mm · sin β, the beam tilts down by
    // β; on x = 35 mm: z = −10 sin β − (35 − 10 cos β) tan β = −35 mm · tan β.
    let b = 2e-2;
    let r = s.readings3(&Pose::new(0.0, 0.0, 0.0, 0.0, b, 0.0)).unwrap();
    assert!((r[1] + 0.035 * b.tan()).abs() < 1e-17, "{r:?}");
    assert!(r[0].abs() < 1e-18, "{r:?}");
    // PSDs 1 and 2 read as in the two-PSD set-up.
    let pose = Pose::new(1e-3, -2e-3, 3e-4, 2e-2, -3e-2, 5e-3);
    assert_eq!(
        s.readings(&pose).unwrap(),
        two_psd().readings(&pose).unwrap()
    );
    // A z lift of 6 mm misses PSD 3 (±5 mm) but not PSDs 1 and 2 (the beam is along z).
    let high = Pose::new(0.0, 0.0, 6e-3, 0.0, 0.0, 0.0);
    assert!(s.readings(&high).is_ok());
    match s.all_readings(&high) {
        Err(MeasureError::OffSensor { psd: 3, .. }) => {}
        other => panic!("{other:?}"),
    }
}

#[test]
fn six_readings_give_back_the_whole_pose() {
    let s = six_dof();
    for pose in [
        [0.0; 6],
        [2.5e-3, -2.5e-3, 5e-4, 45e-3, -45e-3, 1e-2],
        [-1e-3, 2e-3, -4e-4, -3e-2, 2e-2, -8e-3],
    ] {
        let r = s.all_readings(&Pose::from_array(pose)).unwrap();
        let back = s.reconstruct_pose(&r).unwrap();
        for k in 0..6 {
            assert!(
                (back[k] - pose[k]).abs() < 1e-15,
                "{k}: {back:?} vs {pose:?}"
            );
        }
        // In equation order x, y, a, b, z, c.
        let m = s.measure(&r).unwrap();
        assert_eq!(m, [back[0], back[1], back[3], back[4], back[2], back[5]]);
    }
    // The two-PSD set-up cannot do this.
    assert!(two_psd().reconstruct_pose(&[0.0; 6]).is_err());
    let bad = [0.0, 0.0, 0.0, 0.0, f64::NAN, 0.0];
    assert!(matches!(
        s.reconstruct_pose(&bad),
        Err(MeasureError::Invalid(_))
    ));
}

#[test]
fn six_dof_measurements_need_psd3_readings() {
    let poses = level_poses();
    let two = measure(&GeometricErrors::default(), &two_psd(), &poses);
    assert!(two.iter().all(|m| m.readings3.is_none()));
    let e = Identification::new(improved(), six_dof(), Selection::paper(), &two)
        .err()
        .expect("an error");
    assert_eq!(e, CalibrationError::MissingThird { row: 1 });
    // A six-DOF file analysed as two-PSD: PSD 3 is ignored, the same as two-PSD data.
    let six = measure(&GeometricErrors::default(), &six_dof(), &poses);
    assert!(six.iter().all(|m| m.readings3.is_some()));
    for (a, b) in two.iter().zip(&six) {
        assert_eq!(a.readings, b.readings);
    }
}

#[test]
fn level_poses_the_z_lift_deficiency_disappears_with_psd3() {
    let truth = errors();
    let poses = level_poses();
    let two = measure(&truth, &two_psd(), &poses);
    let six = measure(&truth, &six_dof(), &poses);

    // The paper's eight: with the beam parallel to z, Δl1 has no effect on either
    // set-up; the two PSDs also lose the z lift Δz1 = Δz3 = Δz5 (rank 6), PSD 3 sees it
    // (rank 7, only Δl1 dropped).
    let cal2 = first_step(two_psd(), Selection::paper(), &two);
    let cal6 = first_step(six_dof(), Selection::paper(), &six);
    eprintln!(
        "paper selection, level poses, two PSDs: σ {:?}",
        cal2.singular_values
    );
    eprintln!(
        "paper selection, level poses, six-DOF:  σ {:?}",
        cal6.singular_values
    );
    assert_eq!(cal2.rank, 6);
    assert_eq!(top3(&cal2, 0), ["dz[1]", "dz[3]", "dz[5]"]);
    assert!(cal2.dropped[0].motion.unwrap()[2].abs() > 0.9e-3);
    assert_eq!(cal2.dropped[1].parameters[0].0, ErrorId::Dl1.name());
    assert_eq!(cal6.rank, 7);
    assert_eq!(cal6.dropped.len(), 1);
    assert_eq!(cal6.dropped[0].parameters[0].0, ErrorId::Dl1.name());

    // Without Δl1 (the six Δz and Δφz2): the two PSDs still cannot identify the z lift;
    // the six-DOF set-up identifies all seven, and recovers the injected errors.
    let sel = Selection::from_keys(&["dz", "dphiz2"]).unwrap();
    let truth7 = GeometricErrors { dl1: 0.0, ..truth };
    let two = measure(&truth7, &two_psd(), &poses);
    let six = measure(&truth7, &six_dof(), &poses);
    let cal2 = first_step(two_psd(), sel.clone(), &two);
    eprintln!(
        "dz + dphiz2, level poses, two PSDs: σ {:?}",
        cal2.singular_values
    );
    assert_eq!(cal2.rank, 6);
    assert_eq!(top3(&cal2, 0), ["dz[1]", "dz[3]", "dz[5]"]);
    let problem = Identification::new(improved(), six_dof(), sel.clone(), &six).unwrap();
    let cal6 = problem
        .calibrate(&GeometricErrors::default(), &Options::default())
        .unwrap();
    eprintln!(
        "dz + dphiz2, level poses, six-DOF: cond {:.3}, σ {:?}",
        cal6.condition_number, cal6.singular_values
    );
    assert_eq!(cal6.rank, 7);
    assert!(cal6.dropped.is_empty());
    assert!(cal6.converged && cal6.iterations.len() <= 4);
    let rel = worst_relative(&sel, &cal6.estimate, &truth7);
    assert!(rel < 1e-9, "{rel:e}: {:?}", cal6.estimate);
    let lift = z_lift(&cal6.estimate);
    assert!(
        (lift - z_lift(&truth7)).abs() < 1e-9 * z_lift(&truth7),
        "{lift:e}"
    );
}

#[test]
fn paper_trajectory_six_dof_recovers_all_eight_and_the_z_lift() {
    let truth = errors();
    // ±35 mrad (the ±45 mrad poses take the spot off PSD 2 with errors of this size).
    let poses = paper_trajectory(2.5e-3, 35e-3);
    let two = measure(&truth, &two_psd(), &poses);
    let six = measure(&truth, &six_dof(), &poses);
    let sel = Selection::paper();

    let p6 = Identification::new(improved(), six_dof(), sel.clone(), &six).unwrap();
    let cal6 = p6
        .calibrate(&GeometricErrors::default(), &Options::default())
        .unwrap();
    let p2 = Identification::new(improved(), two_psd(), sel.clone(), &two).unwrap();
    let cal2 = p2
        .calibrate(&GeometricErrors::default(), &Options::default())
        .unwrap();
    eprintln!(
        "paper trajectory ±35 mrad, two PSDs: cond {:.3}, weights {:?}, σ {:?}",
        cal2.condition_number, cal2.weights, cal2.singular_values
    );
    eprintln!(
        "paper trajectory ±35 mrad, six-DOF:  cond {:.3}, weights {:?}, σ {:?}",
        cal6.condition_number, cal6.weights, cal6.singular_values
    );
    // Six-DOF: full rank, no refusal, converged, every parameter and the z lift to
    // 1e-9 relative, and the z and c residuals at rounding level.
    assert_eq!(cal6.rank, 8);
    assert!(cal6.dropped.is_empty());
    assert!(cal6.converged, "{:?}", cal6.iterations);
    assert!(cal6.iterations.len() <= 4, "{}", cal6.iterations.len());
    let rel = worst_relative(&sel, &cal6.estimate, &truth);
    assert!(rel < 1e-9, "{rel:e}: {:?}", cal6.estimate);
    let lift = z_lift(&cal6.estimate);
    assert!(
        (lift - z_lift(&truth)).abs() < 1e-9 * z_lift(&truth),
        "{lift:e} vs {:e}",
        z_lift(&truth)
    );
    let zc = cal6.final_zc.expect("z, c statistics");
    assert!(zc.max[0] < 1e-12 && zc.max[1] < 1e-10, "{zc:?}");
    assert!(cal2.final_zc.is_none());

    // Two PSDs on the same poses: the weakest combination is the z lift, seen only
    // through the beam's tilt (z · tan(angle)); the third sensor lifts it, and the
    // condition number drops.
    let last2 = (cal2.singular_values.len() - 1, cal2.singular_values[7]);
    let w2 = cal2.weights.clone();
    let phi2 = p2.jacobian(&GeometricErrors::default(), 0.01).unwrap();
    let dec2 = flexfit_fitter::calibration::Decomposition::of(&p2.weighted(&phi2, &w2)).unwrap();
    let c = p2.combination(&dec2, last2.0, &w2, &GeometricErrors::default());
    eprintln!("two PSDs, σ8: {c:?}");
    let mut names: Vec<&str> = c.parameters[..3].iter().map(|p| p.0.as_str()).collect();
    names.sort();
    assert_eq!(names, ["dz[1]", "dz[3]", "dz[5]"]);
    assert!(
        cal6.condition_number < 0.5 * cal2.condition_number,
        "{} vs {}",
        cal6.condition_number,
        cal2.condition_number
    );
    // The six-DOF σ_min relative to σ_max is larger than the two PSDs'.
    let rel6 = cal6.singular_values[7] / cal6.singular_values[0];
    let rel2 = cal2.singular_values[7] / cal2.singular_values[0];
    assert!(rel6 > 2.0 * rel2, "{rel6:e} vs {rel2:e}");
}

#[test]
fn psd3_noise_propagates_as_derived() {
    use rand::RngExt;
    // First order at the neutral pose (see `measure`'s module docs): PSDs 1 and 2 give
    // a, b with √(0.83² + 1.11²) µm / 40 mm = 34.7 µrad and w = y + 10 mm · c with
    // √((55 · 0.83)² + (15 · 1.11)²) / 40 = 1.215 µm; PSD 3 then c over the 25 mm lever,
    // √(1.11² + 1.215²) µm / 25 mm = 65.8 µrad, and z = z3 + 35 mm · b,
    // √(1.11² + (35 mm · 34.65 µrad)²) = 1.644 µm; y = 1.4 w − 0.4 y3, 1.758 µm.
    let s = six_dof();
    let r0 = s.all_readings(&Pose::NEUTRAL).unwrap();
    let sig = [0.83e-6, 0.83e-6, 1.11e-6, 1.11e-6, PSD3_NOISE, PSD3_NOISE];
    let mut g = flexfit_fitter::random::seeded(7);
    let n = 4000;
    let mut sum2 = [0.0; 6];
    for _ in 0..n {
        let r: [f64; 6] = std::array::from_fn(|k| {
            r0[k] + sig[k] * g.sample::<f64, _>(rand_distr::StandardNormal)
        });
        let p = s.reconstruct_pose(&r).unwrap();
        for k in 0..6 {
            sum2[k] += p[k] * p[k] / n as f64;
        }
    }
    let std = sum2.map(f64::sqrt);
    eprintln!("std x, y, z, a, b, c: {std:?}");
    // 4000 samples: the std's relative error is about 1.1 %; allow 5 %.
    for (k, want) in [
        (0, 1.215e-6),
        (1, 1.758e-6),
        (2, 1.644e-6),
        (3, 34.65e-6),
        (4, 34.65e-6),
        (5, 65.8e-6),
    ] {
        assert!(
            (std[k] / want - 1.0).abs() < 0.05,
            "{k}: {} vs {want}",
            std[k]
        );
    }
}
