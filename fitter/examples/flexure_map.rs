//! The set-point map fitted to the full flexure model of one design
//! (`fitter::nominal::set_point_map::flexure_model`): every candidate tried with its
//! worst error on the checks, the chosen map's error over the comparison grid, the
//! improved model with its load correction on the same grid, the largest leaf
//! compression and the times.
//!
//! `cargo run --release -p flexfit-fitter --example flexure_map -- geometry/cross-spring.toml`

use flexfit_fitter::compare::grid;
use flexfit_fitter::nominal::set_point_map::flexure_model::{self, FLEXURE_MAP_MAX_ERROR};
use flexfit_fitter::nominal::{Constants, ModelKind, build};
use flexfit_kinematics::Pose;
use flexfit_reference::geometry::GeometryFile;
use flexfit_reference::mechanism::Inverse;
use flexfit_reference::solve::SolverOptions;
use std::time::Instant;

fn main() {
    let path = std::env::args()
        .nth(1)
        .unwrap_or_else(|| "geometry/reference.toml".into());
    let file = GeometryFile::read(&path).unwrap_or_else(|e| panic!("{e}"));
    let g = &file.geometry;
    let t0 = Instant::now();
    let nominal = build(
        g,
        file.hash,
        ModelKind::ImprovedDhLoad,
        Constants::Fit,
        None,
        false,
    )
    .unwrap_or_else(|e| panic!("{e}"));
    let t_build = t0.elapsed().as_secs_f64();
    let t1 = Instant::now();
    let mut inverse = Inverse::new(g, SolverOptions::default()).expect("arms");
    let solved: Vec<([f64; 6], [f64; 6])> = grid(g)
        .iter()
        .map(|(p, _)| {
            (
                *p,
                inverse.solve(p).unwrap_or_else(|e| panic!("{e}")).actuators,
            )
        })
        .collect();
    let t_grid = t1.elapsed().as_secs_f64();
    let improved = solved.iter().fold(0.0f64, |w, (p, r)| {
        let q = nominal.inverse(&Pose::from_array(*p)).expect("improved");
        (0..6).fold(w, |w, i| w.max((q[i] - r[i]).abs()))
    });
    let t2 = Instant::now();
    let f = flexure_model::fit(g, &nominal.manipulator, &solved).unwrap_or_else(|e| panic!("{e}"));
    let t_fit = t2.elapsed().as_secs_f64();
    println!(
        "{path}: improved-dh+load {:.1} nm over the grid (build {t_build:.1} s, grid {t_grid:.1} s)",
        improved * 1e9
    );
    for c in &f.tried {
        println!(
            "  weights {:?} degree {} terms {}: {:.2} nm",
            c.weights,
            c.degree,
            c.terms,
            c.max_error * 1e9
        );
    }
    let best = f.best.as_ref().expect("a candidate");
    println!(
        "map {} (target {:.0} nm): {} terms, checks {:.2} nm (RMS {:.3}), grid {:.2} nm; start degree {} within {:.1e}; {} solves in {t_fit:.1} s; compression {:.3} at arm {} {:?}; path dependence {:?}",
        if f.map.is_some() {
            "found"
        } else {
            "NOT found"
        },
        FLEXURE_MAP_MAX_ERROR * 1e9,
        best.coefficients.len(),
        best.max_error * 1e9,
        best.rms_error * 1e9,
        f.grid_error * 1e9,
        best.start.degree,
        best.start.max_error,
        f.solves,
        f.compression.ratio,
        f.compression.arm,
        f.compression.pose,
        f.path_dependence
    );
}
