//! Calls one kinematics function N times over 64 workspace poses of the
//! reference design, for instruction counting with callgrind:
//! `count <first|basic|improved|forward>[6][L][P] <N>` (6: degree-6 fits, L: with a
//! load correction, P: the inverse through `Prepared`); the difference of two runs
//! with different N is the cost of the extra calls.

use flexfit_kinematics::{Model, Prepared};
use std::hint::black_box;

// The reference design and the bench's poses, the same as the tests' and the bench's.
#[path = "../tests/common/mod.rs"]
mod common;

fn main() {
    let mut args = std::env::args().skip(1);
    let what = args.next().unwrap_or_default();
    let n: usize = args.next().and_then(|s| s.parse().ok()).unwrap_or(640);
    let prepared = what.ends_with('P');
    let what = what.trim_end_matches('P');
    // a trailing L adds a degree-4 load correction of realistic size
    let loaded = what.ends_with('L');
    let what = what.trim_end_matches('L');
    let mut m = if what.ends_with('6') {
        common::reference_tfch()
    } else {
        common::reference()
    };
    if loaded {
        m = common::with_load_correction(&m);
    }
    let what = what.trim_end_matches('6');
    let poses = common::bench_poses();
    let p = Prepared::new(&m);
    let setpoints: Vec<_> = poses
        .iter()
        .map(|p| m.inverse(Model::ImprovedDh, p).unwrap())
        .collect();
    let mut acc = 0.0;
    for i in 0..n {
        let k = i % poses.len();
        acc += match what {
            "first" => m.inverse(Model::FirstOrder, black_box(&poses[k])).unwrap()[0],
            "basic" => m.inverse(Model::BasicDh, black_box(&poses[k])).unwrap()[0],
            "improved" if prepared => {
                p.inverse(Model::ImprovedDh, black_box(&poses[k])).unwrap()[0]
            }
            "improved" => m.inverse(Model::ImprovedDh, black_box(&poses[k])).unwrap()[0],
            "forward" => {
                m.forward(Model::ImprovedDh, black_box(&setpoints[k]))
                    .unwrap()
                    .x
            }
            _ => 0.0,
        };
    }
    println!("{acc:e}");
}
