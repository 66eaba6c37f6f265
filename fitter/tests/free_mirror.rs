//! The generated crate's free-mirror pose shift against the full flexure model on poses
//! it was not fitted on: the comparison grid of `flexfit compare` (67 poses over the
//! workspace). Each pose is solved by the reference inverse analysis (mirror held,
//! sliders free) and its set-points by the forward analysis (sliders held, mirror free);
//! their difference is what the shift must reproduce.

use flexfit_fitter::compare::grid;
use flexfit_fitter::nominal::free_mirror::samples;
use flexfit_generated::{FREE_MIRROR, Pose};
use flexfit_reference::geometry::Geometry;
use std::path::Path;

const GEOMETRY: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../geometry/reference.toml");

#[test]
fn pose_shift_matches_the_flexure_model_off_its_samples() {
    let g = Geometry::from_path(Path::new(GEOMETRY)).unwrap();
    let poses: Vec<[f64; 6]> = grid(&g).into_iter().map(|(p, _)| p).collect();
    let reference = samples(&g, &poses).unwrap();
    let (mut shift, mut error) = ([0.0f64; 2], [0.0f64; 2]);
    for s in &reference {
        let d = FREE_MIRROR.shift(&Pose::from_array(s.pose)).unwrap();
        for k in 0..6 {
            shift[k / 3] = shift[k / 3].max(s.shift[k].abs());
            error[k / 3] = error[k / 3].max((s.shift[k] - d[k]).abs());
        }
    }
    eprintln!(
        "free mirror on the grid: shift up to {:.1} nm, {:.2} µrad; fit error {:.2} nm, {:.3} µrad",
        shift[0] * 1e9,
        shift[1] * 1e6,
        error[0] * 1e9,
        error[1] * 1e6
    );
    // The shift matters: far above the set-up's resolution (35 µrad of angular noise per
    // pose, averaged over 20 poses: 8 µrad).
    assert!(shift[1] > 20e-6, "{shift:?}");
    // The fit leaves less than 2 µrad and 30 nm: below a quarter of that averaged noise,
    // so it cannot bias a calibration by more than a fraction of its standard deviation.
    assert!(error[0] < 30e-9, "{error:?}");
    assert!(error[1] < 2e-6, "{error:?}");
}
