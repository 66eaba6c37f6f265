//! A wrong reading among the measurements: with robust reweighting the rank and the
//! estimate are those of the clean data; without it the reading is reported. And a
//! model that cannot explain the measurements never gets a standard deviation of zero.
//! The truth is the improved D-H model with injected errors, the noise the set-up's.

mod common;
use common::{improved, measure_improved, paper_sized_errors, two_psd};
use flexfit_fitter::calibration::procedure::{Outcome, Request, WARNING_SIGMAS, run};
use flexfit_fitter::calibration::{
    GeometricErrors, Identification, Measurement, Selection, paper_trajectory,
};
use flexfit_kinematics::Pose;

/// The ±2 mm, ±30 mrad pattern (20 poses).
fn poses() -> Vec<Pose> {
    paper_trajectory(2e-3, 0.03)
}

fn measure(poses: &[Pose], errors: &GeometricErrors) -> Vec<Measurement> {
    measure_improved(poses, errors, 3)
}

fn calibrate(meas: &[Measurement], selection: Selection, robust: bool) -> Outcome {
    let problem = Identification::new(improved(), two_psd(), selection, meas).unwrap();
    let request = Request { rank: None, robust };
    run(&problem, None, &request).unwrap()
}

/// `meas` with x1 of measurement 5 (line 7 of its file: the header is line 1) off by
/// `by` (m).
fn corrupted(meas: &[Measurement], by: f64) -> Vec<Measurement> {
    let mut out = meas.to_vec();
    out[5].readings[0] += by;
    out
}

#[test]
fn robust_rank_and_estimate_are_the_clean_ones_despite_a_millimetre_outlier() {
    let clean_meas = measure(&poses(), &paper_sized_errors());
    let clean = calibrate(&clean_meas, Selection::paper(), false);
    let bad = corrupted(&clean_meas, 1e-3);
    let robust = calibrate(&bad, Selection::paper(), true);
    assert_eq!(robust.chosen, clean.chosen, "rank");
    for id in &Selection::paper().0 {
        let (c, r) = (
            id.get(&clean.calibration.estimate),
            id.get(&robust.calibration.estimate),
        );
        let std = id.get(&clean.calibration.std);
        assert!(
            (r - c).abs() <= 3.0 * std,
            "{}: robust {r:e} vs clean {c:e} (std {std:e})",
            id.name()
        );
    }
    // the corrupted pose is the one flagged, far beyond the others
    assert_eq!(robust.outliers.len(), 1, "{:?}", robust.outliers);
    assert_eq!(robust.outliers[0].pose, 5);
    assert!(robust.outliers[0].standardized > 20.0);
}

#[test]
fn an_outlier_without_robust_reweighting_is_a_warning_naming_its_pose() {
    let clean_meas = measure(&poses(), &paper_sized_errors());
    assert!(
        calibrate(&clean_meas, Selection::paper(), false)
            .outliers
            .is_empty(),
        "clean data flag nothing"
    );
    for by in [1e-3, 1e-4] {
        let o = calibrate(&corrupted(&clean_meas, by), Selection::paper(), false);
        assert!(o.robust.is_none());
        assert_eq!(o.outliers.len(), 1, "{by}: {:?}", o.outliers);
        assert_eq!(o.outliers[0].pose, 5);
        assert!(o.outliers[0].standardized > WARNING_SIGMAS);
    }
}

#[test]
fn a_model_that_misses_the_data_gets_wide_intervals_not_zero_width_ones() {
    // twenty identical tilted poses; the truth has Δz errors, only Δl1 is estimated:
    // the residual is systematic and far beyond the noise
    let pose = Pose::new(2e-3, 2e-3, 0.0, 0.03, 0.0, 0.0);
    let meas = measure(&[pose; 20], &paper_sized_errors());
    let o = calibrate(&meas, Selection::from_keys(&["dl1"]).unwrap(), false);
    let std = o.calibration.std.dl1;
    assert!(std > 0.0 && std.is_finite(), "std {std}");
    assert!(
        o.calibration.noise_scale > 10.0,
        "{}",
        o.calibration.noise_scale
    );
    let i = o.interval.expect("80 equations for 1 parameter");
    assert!(i.high.dl1 - i.low.dl1 > 0.0);
}
