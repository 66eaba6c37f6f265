//! The tangent stiffness at a node (`Solver::stiffness_at`) against independent values:
//! the straight cantilever's closed form, and central differences of the solver's own
//! equilibria under a large load.

mod common;

use common::beam::{E, G, L, cantilever};
use flexfit_reference::section::rectangle_torsion_constant;
use flexfit_reference::solve::{Solver, SolverOptions};
use flexfit_reference::structure::Actions;
use nalgebra::{Matrix6, Vector3};

const W: f64 = 2e-3;
const T: f64 = 1e-3;

/// The largest entry error relative to the geometric mean of the two diagonal entries it
/// couples (a units-free measure of a stiffness matrix's error).
fn relative_error(k: &Matrix6<f64>, expected: &Matrix6<f64>) -> f64 {
    let mut worst: f64 = 0.0;
    for i in 0..6 {
        for j in 0..6 {
            let scale = (expected[(i, i)] * expected[(j, j)]).sqrt();
            worst = worst.max((k[(i, j)] - expected[(i, j)]).abs() / scale);
        }
    }
    worst
}

#[test]
fn the_tip_stiffness_of_a_straight_cantilever_is_the_closed_form() {
    let (structure, tip) = cantilever(W, T, Vector3::z());
    let mut solver = Solver::new(structure, SolverOptions::default()).unwrap();
    let zero = solver.structure().zero_actions();
    solver.solve(&zero).unwrap();
    let k = solver.stiffness_at(tip, Vector3::new(L, 0.0, 0.0)).unwrap();
    // local y = global y carries the width: Iz = t w³/12 (bending in x–y), Iy = w t³/12
    let (ea, gj) = (E * W * T, G * rectangle_torsion_constant(W, T));
    let (eiy, eiz) = (E * W * T.powi(3) / 12.0, E * T * W.powi(3) / 12.0);
    let mut expected = Matrix6::zeros();
    expected[(0, 0)] = ea / L;
    expected[(1, 1)] = 12.0 * eiz / L.powi(3);
    expected[(2, 2)] = 12.0 * eiy / L.powi(3);
    expected[(3, 3)] = gj / L;
    expected[(4, 4)] = 4.0 * eiy / L;
    expected[(5, 5)] = 4.0 * eiz / L;
    // a tip force along y needs a moment about −z to keep the tip straight, and a
    // force along z one about +y
    expected[(1, 5)] = -6.0 * eiz / (L * L);
    expected[(5, 1)] = -6.0 * eiz / (L * L);
    expected[(2, 4)] = 6.0 * eiy / (L * L);
    expected[(4, 2)] = 6.0 * eiy / (L * L);
    let err = relative_error(&k, &expected);
    println!("straight cantilever: largest relative error {err:.2e}");
    assert!(err < 1e-8, "error {err:e}\n{k}\nexpected\n{expected}");
}

/// Tip displacement and spatial rotation under the dead tip load `w` (force N, moment
/// N m about the tip), continuing from the solver's last solution.
fn tip_motion(
    solver: &mut Solver,
    tip: usize,
    w: &[f64; 6],
) -> (Vector3<f64>, nalgebra::UnitQuaternion<f64>) {
    let mut actions: Actions = solver.structure().zero_actions();
    actions.loads[0] = (
        Vector3::new(w[0], w[1], w[2]),
        Vector3::new(w[3], w[4], w[5]),
    );
    solver.solve(&actions).unwrap();
    let pose = solver.state().bodies[tip];
    (pose.position, pose.rotation)
}

#[test]
fn under_a_large_load_the_tangent_matches_central_differences_of_the_equilibria() {
    let (structure, tip) = cantilever(W, T, Vector3::z());
    let eiy = E * W * T.powi(3) / 12.0;
    // P L²/EI = 2 across the weak axis plus an axial pull and a twist: a strongly bent
    // tip, whose tangent is far from the straight one and not symmetric
    let scale = eiy / (L * L);
    let load = [
        0.3 * scale,
        0.1 * scale,
        2.0 * scale,
        0.05 * scale * L,
        0.0,
        0.0,
    ];
    let mut solver = Solver::new(structure, SolverOptions::default()).unwrap();
    tip_motion(&mut solver, tip.0, &load);
    let compliance = solver
        .compliance_at(tip, Vector3::new(L, 0.0, 0.0))
        .unwrap();
    let k = solver.stiffness_at(tip, Vector3::new(L, 0.0, 0.0)).unwrap();
    let base = solver.state().clone();
    // central differences: force steps 1e-4 of the force scale, moment steps 1e-4 of
    // the force scale times L (truncation ~1e-8, solver round-off ~1e-8)
    let mut fd = Matrix6::zeros();
    for j in 0..6 {
        let h = if j < 3 {
            1e-4 * scale
        } else {
            1e-4 * scale * L
        };
        let mut plus = load;
        plus[j] += h;
        let mut minus = load;
        minus[j] -= h;
        solver.set_state(base.clone());
        let (p1, q1) = tip_motion(&mut solver, tip.0, &plus);
        solver.set_state(base.clone());
        let (p0, q0) = tip_motion(&mut solver, tip.0, &minus);
        let du = (p1 - p0) / (2.0 * h);
        let dphi = flexfit_reference::rotation::log(&(q1 * q0.inverse())) / (2.0 * h);
        for i in 0..3 {
            fd[(i, j)] = du[i];
            fd[(3 + i, j)] = dphi[i];
        }
    }
    let mut worst: f64 = 0.0;
    for i in 0..6 {
        for j in 0..6 {
            let s = (fd[(i, i)] * fd[(j, j)]).abs().sqrt();
            worst = worst.max((compliance[(i, j)] - fd[(i, j)]).abs() / s);
        }
    }
    println!("loaded cantilever: compliance against central differences {worst:.2e}");
    assert!(worst < 1e-8, "error {worst:e}\n{compliance}\nfd\n{fd}");
    // and the tangent is far from the straight cantilever's: the test is not trivial
    let straight = 12.0 * eiy / L.powi(3);
    println!(
        "loaded cantilever: K(uz, uz) = {:.4e} N/m against {straight:.4e} N/m straight",
        k[(2, 2)]
    );
    assert!((k[(2, 2)] - straight).abs() > 0.1 * straight);
}
