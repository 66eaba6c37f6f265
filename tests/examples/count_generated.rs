//! Calls one function of the generated crate N times over 64 workspace poses, for
//! instruction counting with callgrind (`--toggle-collect='count_generated::run'`, then
//! divide by N): `count_generated <inverse|forward|newton-inverse|newton-forward> <N>`.
//! `newton-*` are the model's Newton solutions the set-point map replaced (`PREPARED`,
//! `MANIPULATOR`), kept as the baseline.

use flexfit_generated::{Actuators, MANIPULATOR, Model, PREPARED, Pose};
use std::hint::black_box;

fn poses() -> Vec<Pose> {
    let half = [2.5e-3, 2.5e-3, 0.5e-3, 45e-3, 45e-3, 10e-3];
    let mut state = 0x9e37_79b9_7f4a_7c15u64;
    (0..64)
        .map(|_| {
            Pose::from_array(core::array::from_fn(|k| {
                state ^= state << 13;
                state ^= state >> 7;
                state ^= state << 17;
                half[k] * (2.0 * (state >> 11) as f64 / (1u64 << 53) as f64 - 1.0)
            }))
        })
        .collect()
}

#[inline(never)]
fn run(what: &str, n: usize, poses: &[Pose], setpoints: &[Actuators]) -> f64 {
    let mut acc = 0.0;
    for i in 0..n {
        let k = i % poses.len();
        acc += match what {
            "inverse" => flexfit_generated::inverse(black_box(&poses[k])).map_or(0.0, |r| r[0]),
            "forward" => flexfit_generated::forward(black_box(&setpoints[k])).map_or(0.0, |p| p.x),
            "newton-inverse" => PREPARED
                .inverse(Model::ImprovedDh, black_box(&poses[k]))
                .map_or(0.0, |r| r[0]),
            "newton-forward" => MANIPULATOR
                .forward(Model::ImprovedDh, black_box(&setpoints[k]))
                .map_or(0.0, |p| p.x),
            _ => 0.0,
        };
    }
    acc
}

fn main() {
    let mut args = std::env::args().skip(1);
    let what = args.next().unwrap_or_default();
    let n: usize = args.next().and_then(|s| s.parse().ok()).unwrap_or(640);
    let poses = poses();
    let setpoints: Vec<Actuators> = poses
        .iter()
        .map(|p| flexfit_generated::inverse(p).unwrap_or_default())
        .collect();
    println!("{:e}", run(&what, n, &poses, &setpoints));
}
