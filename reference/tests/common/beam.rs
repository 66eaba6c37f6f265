//! The validation beam: a steel strip of length [`L`] along +x from the origin.

use flexfit_reference::section::Section;
use flexfit_reference::solve::{BodyPose, Solver, SolverOptions};
use flexfit_reference::structure::{BodyId, Structure};
use nalgebra::Vector3;

/// Young's modulus of the strip, Pa.
pub const E: f64 = 2.0e11;
/// Shear modulus of the strip (Poisson's ratio 0.3), Pa.
pub const G: f64 = 2.0e11 / 2.6;
/// Length of the strip, m.
pub const L: f64 = 0.02;

/// Bodies `root` at the origin and `tip` at (L, 0, 0) joined by one member, a rectangle
/// `width` × `thickness` (m) with its local z (the thickness) along `z`; nothing held.
pub fn strip(width: f64, thickness: f64, z: Vector3<f64>) -> (Structure, BodyId, BodyId) {
    let mut m = Structure::new();
    let root = m.add_body(Vector3::zeros(), "root");
    let tip = m.add_body(Vector3::new(L, 0.0, 0.0), "tip");
    m.add_member(
        root,
        Vector3::zeros(),
        tip,
        Vector3::new(L, 0.0, 0.0),
        z,
        Section::rectangle(width, thickness),
        E,
        G,
        (width / 2.0, thickness / 2.0),
        None,
    )
    .unwrap();
    (m, root, tip)
}

/// The [`strip`] clamped at the root with a dead load at the tip, the structure's only
/// load (`actions.loads[0]`, zero as built).
pub fn cantilever(width: f64, thickness: f64, z: Vector3<f64>) -> (Structure, BodyId) {
    let (mut m, root, tip) = strip(width, thickness, z);
    m.add_constraint(root, [true; 6]);
    m.add_load(tip, Vector3::zeros());
    (m, tip)
}

/// The tip's pose of the [`cantilever`] under a dead tip `force` (N) and `moment` (N m),
/// solved from rest with the default options.
pub fn tip_pose(
    width: f64,
    thickness: f64,
    z: Vector3<f64>,
    force: Vector3<f64>,
    moment: Vector3<f64>,
) -> BodyPose {
    let (m, tip) = cantilever(width, thickness, z);
    let mut actions = m.zero_actions();
    actions.loads[0] = (force, moment);
    let mut solver = Solver::new(m, SolverOptions::default()).unwrap();
    solver.solve(&actions).unwrap();
    solver.state().bodies[tip.0]
}
