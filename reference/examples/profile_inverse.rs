//! Profiling driver for the reference inverse analysis (perf / callgrind).

#[path = "../tests/common/mod.rs"]
mod common;

use flexfit_reference::mechanism::{Inverse, InverseResult};
use flexfit_reference::solve::SolverOptions;
use std::time::Instant;

/// Runs `solve` for repetitions 0..`reps`, prints what the first `shown` of them solved
/// and the mean time per repetition.
fn profile(
    label: &str,
    title: &str,
    reps: usize,
    shown: usize,
    mut solve: impl FnMut(usize) -> InverseResult,
) {
    let t = Instant::now();
    for k in 0..reps {
        let r = solve(k);
        if k < shown {
            println!(
                "{label}: iterations {:?} err {:e}",
                r.iterations, r.discretisation_error
            );
            println!("  actuators {:?}", r.actuators);
        }
    }
    println!(
        "{title}: {:.3} ms",
        t.elapsed().as_secs_f64() * 1e3 / reps as f64
    );
}

fn main() {
    let g = common::reference();
    let mode = std::env::args().nth(1).unwrap_or_else(|| "both".into());
    let reps: usize = std::env::args()
        .nth(2)
        .and_then(|s| s.parse().ok())
        .unwrap_or(10);
    let a = [2.40e-3, -2.40e-3, 4.0e-4, 44e-3, -44e-3, 9e-3];
    let b = [2.45e-3, -2.45e-3, 4.5e-4, 45e-3, -45e-3, 1e-2];
    let corner = [2.5e-3, -2.5e-3, 5e-4, 45e-3, -45e-3, 1e-2];
    if mode == "next" || mode == "both" {
        let mut inv = Inverse::new(&g, SolverOptions::default()).unwrap();
        inv.solve(&a).unwrap();
        profile("next", "next pose", reps, 2, |k| {
            inv.solve(if k % 2 == 0 { &b } else { &a }).unwrap()
        });
    }
    if mode == "neutral" || mode == "both" {
        profile("neutral", "from neutral", reps, 1, |_| {
            let mut inv = Inverse::new(&g, SolverOptions::default()).unwrap();
            inv.solve(&corner).unwrap()
        });
    }
}
