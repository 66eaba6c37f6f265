//! Profiling driver for the reference inverse analysis (perf / callgrind).

use flexfit_reference::geometry::Geometry;
use flexfit_reference::mechanism::Inverse;
use flexfit_reference::solve::SolverOptions;
use std::time::Instant;

fn main() {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../geometry/reference.toml");
    let g = Geometry::from_path(std::path::Path::new(path)).unwrap();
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
        let t = Instant::now();
        for k in 0..reps {
            let r = inv.solve(if k % 2 == 0 { &b } else { &a }).unwrap();
            if k < 2 {
                println!(
                    "next: iterations {:?} err {:e}",
                    r.iterations, r.discretisation_error
                );
                println!("  actuators {:?}", r.actuators);
            }
        }
        println!(
            "next pose: {:.3} ms",
            t.elapsed().as_secs_f64() * 1e3 / reps as f64
        );
    }
    if mode == "neutral" || mode == "both" {
        let t = Instant::now();
        for k in 0..reps {
            let mut inv = Inverse::new(&g, SolverOptions::default()).unwrap();
            let r = inv.solve(&corner).unwrap();
            if k == 0 {
                println!(
                    "neutral: iterations {:?} err {:e}",
                    r.iterations, r.discretisation_error
                );
                println!("  actuators {:?}", r.actuators);
            }
        }
        println!(
            "from neutral: {:.3} ms",
            t.elapsed().as_secs_f64() * 1e3 / reps as f64
        );
    }
}
