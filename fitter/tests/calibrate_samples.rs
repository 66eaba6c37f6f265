//! Poses averaged from several readings (`Identification::with_samples`): a pose of
//! weight N is the same equations as the pose listed N times, and its noise model has
//! the PSD part divided by N.

mod common;
use common::{improved, measure_improved, paper_sized_errors, two_psd};
use flexfit_fitter::calibration::{
    CalibrationError, Identification, Options, Selection, optimal_weights, paper_trajectory,
};

#[test]
fn a_pose_of_three_readings_weighs_as_the_pose_three_times() {
    let poses = paper_trajectory(2e-3, 30e-3);
    let meas = measure_improved(&poses, &paper_sized_errors(), 5);
    let selection = Selection::from_keys(&["dz", "dl1", "dphiz2"]).unwrap();
    // pose 4 three times, the others once
    let mut tripled = meas.clone();
    tripled.insert(4, meas[4]);
    tripled.insert(4, meas[4]);
    let mut counts = vec![1; meas.len()];
    counts[4] = 3;
    let nominal = improved();
    let weighted = Identification::new(nominal, two_psd(), selection.clone(), &meas)
        .unwrap()
        .with_samples(&counts)
        .unwrap();
    let repeated = Identification::new(nominal, two_psd(), selection.clone(), &tripled).unwrap();
    // weights relative to the mean count 22/20
    assert_eq!(weighted.pose_weight(4), 3.0 / 1.1);
    assert_eq!(weighted.pose_weight(0), 1.0 / 1.1);
    assert_eq!((weighted.samples(4), weighted.samples(0)), (3, 1));
    // fixed weights: the same weighted least squares up to the global factor 1.1,
    // which the solution does not see; both converged to 1e-10 of the expected errors,
    // so they agree to 1e-9 of them
    let options = Options {
        weights: Some(optimal_weights(
            &repeated.jacobian(&Default::default(), 0.01).unwrap(),
            repeated.kind(),
            &selection,
        )),
        rank: Some(8),
        max_iterations: 100,
        ..Options::default()
    };
    let a = weighted.calibrate(&Default::default(), &options).unwrap();
    let b = repeated.calibrate(&Default::default(), &options).unwrap();
    // converged: the last update below 1e-10 of each expected error
    assert!(a.converged && b.converged);
    for id in &selection.0 {
        let (x, y) = (id.get(&a.estimate), id.get(&b.estimate));
        assert!(
            (x - y).abs() <= 1e-9 * id.expected(),
            "{}: {x:e} vs {y:e}",
            id.name()
        );
    }
    // the noise model: pose 4's PSD part divided by 3 (no quantisation in this
    // comparison: the encoder term is the same for both, so take differences against
    // a problem with one reading)
    let single = Identification::new(nominal, two_psd(), selection.clone(), &meas).unwrap();
    let p = Default::default();
    let (c3, c1) = (
        weighted.noise_covariance(&p).unwrap(),
        single.noise_covariance(&p).unwrap(),
    );
    let mut setup = two_psd();
    setup.encoder_resolution = 0.0;
    let psd_only = Identification::new(nominal, setup, selection.clone(), &meas)
        .unwrap()
        .noise_covariance(&p)
        .unwrap();
    for r in 0..4 {
        for c in 0..4 {
            let quantisation = c1[4][(r, c)] - psd_only[4][(r, c)];
            let want = psd_only[4][(r, c)] / 3.0 + quantisation;
            assert!(
                (c3[4][(r, c)] - want).abs() <= 1e-12 * c1[4][(r, r)].abs().max(1e-30),
                "({r}, {c})"
            );
            assert_eq!(c3[0][(r, c)], c1[0][(r, c)]);
        }
    }
    // counts that do not fit
    let again = Identification::new(nominal, two_psd(), selection.clone(), &meas).unwrap();
    assert!(matches!(
        again.with_samples(&[1, 2]),
        Err(CalibrationError::Samples {
            counts: 2,
            poses: 20
        })
    ));
    let zero = Identification::new(nominal, two_psd(), selection, &meas).unwrap();
    assert!(matches!(
        zero.with_samples(&[0; 20]),
        Err(CalibrationError::Samples { .. })
    ));
}
