//! Do the reported 95 % intervals cover the injected errors? Over many noise seeds, with
//! the improved D-H model as the truth (the nominal model with the errors applied, so no
//! model error is in play), each parameter's interval must contain the injected value
//! in about 95 % of the runs: between 90 % and 99 % (100 runs: a binomial 95 % has a
//! standard deviation of 2.2 %, so [90, 99] is a ±2.3σ band).

mod common;
use common::{improved, measure_improved, paper_sized_errors, two_psd};
use flexfit_fitter::calibration::procedure::{Request, run};
use flexfit_fitter::calibration::{Identification, Selection, paper_trajectory};
use flexfit_kinematics::Pose;

/// The ±2 mm, ±30 mrad pattern: the four xy corners, each level and tilted ±30 mrad
/// about x and about y (20 poses).
fn twenty() -> Vec<Pose> {
    paper_trajectory(2e-3, 0.03)
}

/// Three tilted poses: 12 equations for the 8 parameters.
fn three() -> Vec<Pose> {
    vec![
        Pose::new(2e-3, 2e-3, 0.0, 0.03, -0.02, 0.0),
        Pose::new(-2e-3, 2e-3, 0.0, -0.02, 0.03, 0.0),
        Pose::new(2e-3, -2e-3, 0.0, 0.01, 0.03, 0.01),
    ]
}

/// Per parameter of the paper's selection, the fraction of `runs` seeds whose 95 %
/// interval covers the injected value; and the ranks chosen.
fn coverage(poses: &[Pose], runs: u64) -> (Vec<(String, f64)>, Vec<usize>) {
    let setup = two_psd();
    let selection = Selection::paper();
    let truth = paper_sized_errors();
    let mut covered = vec![0usize; selection.len()];
    let mut ranks = vec![];
    for seed in 1..=runs {
        let meas = measure_improved(poses, &truth, seed);
        let problem = Identification::new(improved(), setup, selection.clone(), &meas).unwrap();
        let o = run(&problem, None, &Request::default()).unwrap();
        ranks.push(o.chosen);
        let interval = o.interval.expect("12 or more equations for 8 parameters");
        for (j, id) in selection.0.iter().enumerate() {
            let (lo, hi) = (id.get(&interval.low), id.get(&interval.high));
            if lo <= id.get(&truth) && id.get(&truth) <= hi {
                covered[j] += 1;
            }
        }
    }
    (
        selection
            .0
            .iter()
            .zip(covered)
            .map(|(id, c)| (id.name(), c as f64 / runs as f64))
            .collect(),
        ranks,
    )
}

fn check(name: &str, poses: &[Pose]) {
    let (cov, ranks) = coverage(poses, 100);
    eprintln!("{name}: coverage {cov:?}; ranks {ranks:?}");
    for (p, c) in &cov {
        assert!(
            (0.90..=0.99).contains(c),
            "{name}, {p}: covered in {c} of the runs"
        );
    }
}

#[test]
fn intervals_cover_the_injected_errors_with_twenty_poses() {
    check("20 poses", &twenty());
}

#[test]
fn intervals_cover_the_injected_errors_with_three_poses() {
    check("3 poses", &three());
}
