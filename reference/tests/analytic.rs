//! Validation of the solver against closed-form solutions of the extensible Kirchhoff rod
//! (exact, not approximate, for these load cases) and linear theory in the small-load limit.

mod common;

use common::beam::{E, G, L, strip, tip_pose};
use flexfit_reference::solve::{Solver, SolverOptions};
use nalgebra::{UnitQuaternion, Vector3};
use std::f64::consts::PI;

const W: f64 = 0.005;
const T: f64 = 0.0001;

fn ei_weak() -> f64 {
    E * W * T.powi(3) / 12.0
}

fn solve_with_tip_load(
    force: Vector3<f64>,
    moment: Vector3<f64>,
) -> (Vector3<f64>, UnitQuaternion<f64>) {
    // weak axis about local y: bending in x–z
    let pose = tip_pose(W, T, Vector3::z(), force, moment);
    (pose.position, pose.rotation)
}

#[test]
fn end_moment_rolls_the_leaf_into_exact_circular_arcs_past_a_full_circle() {
    let ei = ei_weak();
    for turns in [0.05, 0.25, 0.5, 0.9, 1.0, 1.25] {
        let phi = 2.0 * PI * turns;
        let moment = ei * phi / L;
        // bending about −y rolls the tip towards +z
        let (p, q) = solve_with_tip_load(Vector3::zeros(), Vector3::new(0.0, -moment, 0.0));
        let rho = L / phi;
        let expected = Vector3::new(rho * phi.sin(), 0.0, rho * (1.0 - phi.cos()));
        let err = (p - expected).norm() / L;
        assert!(err < 1e-10, "turns {turns}: tip error {err:e} of L");
        let expected_q = UnitQuaternion::from_axis_angle(&-Vector3::y_axis(), phi);
        assert!(
            q.angle_to(&expected_q) < 1e-10,
            "turns {turns}: rotation error {}",
            q.angle_to(&expected_q)
        );
    }
}

#[test]
fn axial_load_elongates_by_fl_over_ea_and_torsion_twists_by_ml_over_gj() {
    let ea = E * W * T;
    let f = 50.0;
    let (p, q) = solve_with_tip_load(Vector3::new(f, 0.0, 0.0), Vector3::zeros());
    assert!(
        (p.x - (L + f * L / ea)).abs() < 1e-14 * L,
        "elongation {}",
        p.x - L
    );
    assert!(q.angle() < 1e-14);
    let gj = G * flexfit_reference::section::rectangle_torsion_constant(W, T);
    let mt = 2e-4;
    let (p, q) = solve_with_tip_load(Vector3::zeros(), Vector3::new(mt, 0.0, 0.0));
    let expected = UnitQuaternion::from_axis_angle(&Vector3::x_axis(), mt * L / gj);
    assert!(
        q.angle_to(&expected) < 1e-12,
        "twist error {}",
        q.angle_to(&expected)
    );
    assert!((p - Vector3::new(L, 0.0, 0.0)).norm() < 1e-14);
}

#[test]
fn small_loads_agree_with_linear_euler_bernoulli_theory() {
    let ei = ei_weak();
    // load parameter PL²/EI = 1e-4: the nonlinear correction is O(1e-8) relative
    let p = 1e-4 * ei / (L * L);
    let (tip, q) = solve_with_tip_load(Vector3::new(0.0, 0.0, p), Vector3::zeros());
    let v = p * L.powi(3) / (3.0 * ei);
    let phi = p * L * L / (2.0 * ei);
    assert!(
        (tip.z - v).abs() < 1e-7 * v,
        "deflection {} vs {}",
        tip.z,
        v
    );
    assert!((q.angle() - phi).abs() < 1e-7 * phi);
}

#[test]
fn prescribed_rotation_of_the_tip_body_bends_the_leaf_into_an_arc() {
    let ei = ei_weak();
    for partial in [false, true] {
        let (mut m, root, tip) = strip(W, T, Vector3::z());
        m.add_constraint(root, [true; 6]);
        // all three rotation components held, or only ry (rx, rz free)
        let dofs = if partial {
            [false, false, false, false, true, false]
        } else {
            [false, false, false, true, true, true]
        };
        m.add_constraint(tip, dofs);
        let phi = 1.2;
        let mut actions = m.zero_actions();
        actions.prescribed[1] = [0.0, 0.0, 0.0, 0.0, -phi, 0.0];
        let mut solver = Solver::new(m, SolverOptions::default()).unwrap();
        solver.solve(&actions).unwrap();
        let pose = solver.state().bodies[tip.0];
        let rho = L / phi;
        let expected = Vector3::new(rho * phi.sin(), 0.0, rho * (1.0 - phi.cos()));
        assert!(
            (pose.position - expected).norm() < 1e-10 * L,
            "partial {partial}"
        );
        // the root reaction is the arc's bending moment EI φ / L about +y
        let reactions = solver.reactions();
        let (_, root_reaction) = reactions.iter().find(|(b, _)| *b == root).unwrap();
        let expected_moment = ei * phi / L;
        assert!(
            (root_reaction[4] - expected_moment).abs() < 1e-9 * expected_moment,
            "partial {partial}: {:?}",
            root_reaction
        );
    }
}

#[test]
fn an_unrestrained_structure_is_reported_not_solved() {
    let (mut m, _, tip) = strip(W, T, Vector3::z());
    m.add_load(tip, Vector3::zeros());
    let mut actions = m.zero_actions();
    actions.loads[0].0 = Vector3::new(0.0, 0.0, 1e-3);
    let mut solver = Solver::new(m, SolverOptions::default()).unwrap();
    let err = solver.solve(&actions).unwrap_err();
    assert!(err.to_string().contains("not restrained"), "{err}");
}
