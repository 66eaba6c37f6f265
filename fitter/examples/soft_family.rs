//! The reference inverse analysis over the load correction's sample box for the corners
//! of the soft-design family: leaf thickness 50 / 100 / 150 µm × torsion link J 0.3 / 1 /
//! 3 times the reference's. Per design: how many of the 464 sample poses solve (in the
//! load correction's order, warm-started as it does), how the others fail, the worst
//! final scaled residual, the largest compression of a leaf relative to its sidesway
//! buckling load π²EI/L² (the stability margin), and the time per pose.
//!
//! `cargo run --release -p flexfit-fitter --example soft_family` (about 3 minutes).

use flexfit_fitter::nominal::load_correction::sample_poses;
use flexfit_reference::geometry::Geometry;
use flexfit_reference::mechanism::Inverse;
use flexfit_reference::solve::{SolveError, SolverOptions};
use std::time::Instant;

const REFERENCE: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../geometry/reference.toml");

/// The largest ratio of a member's axial compression to π² EI_min / L² over the six arms
/// of the last solved pose.
fn compression_ratio(inverse: &Inverse) -> f64 {
    let mut worst: f64 = 0.0;
    for arm in 0..6 {
        let Some(s) = inverse.arm_solver(arm) else {
            continue;
        };
        for (m, member) in s.structure().members.iter().enumerate() {
            let l = member.rod.length;
            let critical = std::f64::consts::PI.powi(2) * member.stiffness.min_bending() / (l * l);
            worst = worst.max(-s.state().member_forces[m][0] / critical);
        }
    }
    worst
}

fn main() {
    let text = std::fs::read_to_string(REFERENCE).expect("geometry/reference.toml");
    println!(
        "| leaf thickness | link J | poses solved | failures | worst residual | max leaf compression / (π²EI/L²) | time per pose |"
    );
    println!("|---|---|---|---|---|---|---|");
    for thickness in [50e-6, 100e-6, 150e-6] {
        for factor in [0.3, 1.0, 3.0] {
            let design = text
                .replace(
                    "thickness = 1.0e-4 ",
                    &format!("thickness = {thickness:e} "),
                )
                .replace("j = 7.2e-14 ", &format!("j = {:e} ", 7.2e-14 * factor));
            let g = Geometry::from_str(&design, "family").expect("a valid design");
            let poses = sample_poses(&g);
            let mut inverse = Inverse::new(&g, SolverOptions::default()).expect("arms");
            let (mut solved, mut residual, mut ratio) = (0, 0.0f64, 0.0f64);
            let (mut buckled, mut other) = (0, 0);
            let mut first_failure = None;
            let start = Instant::now();
            for p in &poses {
                match inverse.solve(p) {
                    Ok(r) => {
                        solved += 1;
                        residual = residual.max(r.residual);
                        ratio = ratio.max(compression_ratio(&inverse));
                    }
                    Err(e) => {
                        let is_buckling = matches!(
                            &e,
                            flexfit_reference::mechanism::MechanismError::Solve {
                                source: SolveError::Buckled(_),
                                ..
                            }
                        );
                        if is_buckling {
                            buckled += 1;
                        } else {
                            other += 1;
                        }
                        first_failure.get_or_insert(e.to_string());
                    }
                }
            }
            let per_pose = start.elapsed().as_secs_f64() / poses.len() as f64;
            println!(
                "| {:.0} µm | {factor} × | {solved} / {} | {} | {residual:.1e} | {ratio:.2} | {:.1} ms |",
                thickness * 1e6,
                poses.len(),
                if buckled + other == 0 {
                    "none".to_owned()
                } else {
                    format!("{buckled} buckling, {other} other")
                },
                per_pose * 1e3
            );
            if let Some(f) = first_failure {
                eprintln!("  first failure: {f}");
            }
        }
    }
}
