//! What the test binaries share, and the benches and examples by `#[path]`: the
//! checked-in designs, the validation beam, and the checks of promptness and of files
//! too large to read.

// Every binary uses only some of these.
#![allow(dead_code)]

pub mod beam;

use flexfit_reference::geometry::{Geometry, HingeAxis};
use flexfit_reference::hinge::{HingeModel, HingeSample};
use flexfit_reference::mechanism::{Forward, ForwardResult, Inverse, InverseResult};
use flexfit_reference::solve::SolverOptions;
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

/// The checked-in reference design, `geometry/reference.toml`.
pub const REFERENCE_GEOMETRY: &str =
    concat!(env!("CARGO_MANIFEST_DIR"), "/../geometry/reference.toml");

/// The checked-in example problem, `reference/problems/cantilever.toml`.
pub const EXAMPLE_PROBLEM: &str = include_str!("../../problems/cantilever.toml");

/// The reference design, read from [`REFERENCE_GEOMETRY`].
pub fn reference() -> Geometry {
    Geometry::from_path(Path::new(REFERENCE_GEOMETRY)).unwrap()
}

/// Runs `f`, which must return within `limit`: a refusal that takes minutes is a hang.
pub fn within<T>(limit: Duration, f: impl FnOnce() -> T) -> T {
    let start = Instant::now();
    let out = f();
    assert!(start.elapsed() < limit, "{:?}", start.elapsed());
    out
}

/// A sparse file `name` of `len` bytes in `dir`: a file far beyond any read limit that
/// takes no room on the disk.
pub fn sparse_file(dir: &Path, name: &str, len: u64) -> PathBuf {
    let path = dir.join(name);
    std::fs::File::create(&path).unwrap().set_len(len).unwrap();
    path
}

/// Solves the x-hinge `name` of `g` at θ = 0.01 rad and checks the classic results for a
/// 90° midpoint crossing of leaves of bending stiffness `ei` (N m²) each, Wittrick's and
/// Haringx's small-angle limits: rotational stiffness 2EI/L and a pivot shift Lθ²/(6√2)
/// along the symmetry axis (the arm's z), both to 0.2 %, the lateral part below 1 % of
/// it (it is third order). Returns the solution for the design's own further checks.
pub fn assert_midpoint_crossing(g: &Geometry, name: &str, ei: f64) -> HingeSample {
    let l = g.hinge(name).unwrap().leaf_length();
    let mut hinge = HingeModel::build(g, name, HingeAxis::X, SolverOptions::default()).unwrap();
    let theta = 0.01;
    let s = hinge.solve_at(theta).unwrap();
    let k = s.moment / theta;
    assert!(
        (k / (2.0 * ei / l) - 1.0).abs() < 2e-3,
        "stiffness {k} vs 2EI/L {}",
        2.0 * ei / l
    );
    let shift = l * theta * theta / (6.0 * 2f64.sqrt());
    assert!(
        (s.eps[2] / shift - 1.0).abs() < 2e-3,
        "shift {} vs {shift}",
        s.eps[2]
    );
    assert!(s.eps[1].abs() < 0.01 * s.eps[2].abs());
    s
}

/// The inverse analysis of `g` at `pose` (m, rad), the mirror held, and the forward
/// analysis from its set-points, the mirror free: the pair whose difference is the arms'
/// compliance under the mirror's reaction.
pub fn inverse_then_forward(g: &Geometry, pose: &[f64; 6]) -> (InverseResult, ForwardResult) {
    let r = Inverse::new(g, SolverOptions::default())
        .unwrap()
        .solve(pose)
        .unwrap();
    let f = Forward::new(g, SolverOptions::default())
        .unwrap()
        .solve(&r.actuators)
        .unwrap();
    (r, f)
}
