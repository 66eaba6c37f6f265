//! The free mirror's pose shift of one design, fitted now as the generator fits it,
//! against the full flexure model on the comparison grid (poses it was not fitted on):
//! each pose solved by the reference inverse analysis (mirror held) and its set-points by
//! the forward analysis (mirror free), as `fitter/tests/free_mirror.rs` checks the
//! reference design's generated shift.
//!
//! `cargo run --release -p flexfit-fitter --example free_mirror_grid -- geometry/cross-spring.toml`

use flexfit_fitter::compare::grid;
use flexfit_fitter::nominal::free_mirror::samples;
use flexfit_fitter::nominal::{Constants, ModelKind, build};
use flexfit_kinematics::Pose;
use flexfit_reference::geometry::GeometryFile;

fn main() {
    let path = std::env::args()
        .nth(1)
        .unwrap_or_else(|| "geometry/reference.toml".into());
    let file = GeometryFile::read(&path).unwrap_or_else(|e| panic!("{e}"));
    let g = &file.geometry;
    let nominal = build(
        g,
        file.hash,
        ModelKind::ImprovedDhLoadFree,
        Constants::Fit,
        None,
        false,
    )
    .unwrap_or_else(|e| panic!("{e}"));
    let fm = nominal
        .free_mirror
        .expect("the free mirror's shift is fitted");
    let poses: Vec<[f64; 6]> = grid(g).into_iter().map(|(p, _)| p).collect();
    let reference = samples(g, &poses).unwrap_or_else(|e| panic!("{e}"));
    let (mut shift, mut error) = ([0.0f64; 2], [0.0f64; 2]);
    for s in &reference {
        let d = fm
            .shift(&Pose::from_array(s.pose))
            .expect("the shift evaluates");
        for k in 0..6 {
            shift[k / 3] = shift[k / 3].max(s.shift[k].abs());
            error[k / 3] = error[k / 3].max((s.shift[k] - d[k]).abs());
        }
    }
    println!(
        "{path}: free mirror on the grid: shift up to {:.1} nm, {:.2} µrad; fit error {:.2} nm, {:.3} µrad (goal 30 nm, 3 µrad)",
        shift[0] * 1e9,
        shift[1] * 1e6,
        error[0] * 1e9,
        error[1] * 1e6
    );
}
