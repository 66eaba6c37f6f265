//! The solver against the independent oracle (tests/oracle: DOP853 shooting and Legendre
//! elliptic integrals): planar elastica, 3D dead moments and forces on an anisotropic
//! section, and a rigid body carried by two members. Requirement: converged to 1e-8 of
//! the member length at the default discretisation; asserted here at 1e-9.

mod common;
mod oracle;

use common::beam::{E, G, L, tip_pose};
use flexfit_reference::section::{Section, rectangle_torsion_constant};
use flexfit_reference::solve::{Solver, SolverOptions};
use flexfit_reference::structure::Structure;
use nalgebra::{Matrix3, Vector3};

const TOL: f64 = 1e-9;

struct Bar {
    width: f64,
    thickness: f64,
}

impl Bar {
    fn section(&self) -> Section {
        Section::rectangle(self.width, self.thickness)
    }
    fn ea(&self) -> f64 {
        E * self.width * self.thickness
    }
    fn eiy(&self) -> f64 {
        E * self.width * self.thickness.powi(3) / 12.0
    }
    fn eiz(&self) -> f64 {
        E * self.thickness * self.width.powi(3) / 12.0
    }
    fn gj(&self) -> f64 {
        G * rectangle_torsion_constant(self.width, self.thickness)
    }
}

/// Cantilever along +x from the origin, section local z along `z`; dead tip load.
fn solve_cantilever(
    bar: &Bar,
    z: Vector3<f64>,
    force: Vector3<f64>,
    moment: Vector3<f64>,
) -> (Vector3<f64>, Matrix3<f64>) {
    let pose = tip_pose(bar.width, bar.thickness, z, force, moment);
    (pose.position, *pose.rotation.to_rotation_matrix().matrix())
}

fn as_matrix(r: &[[f64; 3]; 3]) -> Matrix3<f64> {
    Matrix3::new(
        r[0][0], r[0][1], r[0][2], r[1][0], r[1][1], r[1][2], r[2][0], r[2][1], r[2][2],
    )
}

#[test]
fn planar_cantilever_with_dead_tip_load_matches_the_elastica() {
    let leaf = Bar {
        width: 0.005,
        thickness: 0.0001,
    };
    // thickness along global y, so the weak axis bends the leaf in the x–y plane
    for k in [0.5, 1.0, 2.0, 3.0, 5.0, 7.5, 10.0] {
        let p = k * leaf.eiy() / (L * L);
        let (u, v, phi) = oracle::planar_elastica_tip_load(L, leaf.eiy(), leaf.ea(), p);
        let (tip, rot) = solve_cantilever(
            &leaf,
            Vector3::y(),
            Vector3::new(0.0, p, 0.0),
            Vector3::zeros(),
        );
        assert!(
            ((L - tip.x) - u).abs() < TOL * L,
            "PL²/EI = {k}: u {} vs {u}",
            L - tip.x
        );
        assert!(
            (tip.y - v).abs() < TOL * L,
            "PL²/EI = {k}: v {} vs {v}",
            tip.y
        );
        assert!(tip.z.abs() < 1e-15);
        let angle = rot[(1, 0)].atan2(rot[(0, 0)]);
        assert!(
            (angle - phi).abs() < TOL,
            "PL²/EI = {k}: φ {angle} vs {phi}"
        );
    }
}

#[test]
fn anisotropic_cantilever_under_a_dead_3d_end_moment_matches_the_initial_value_problem() {
    // Iz = 4 Iy; the moment has components on all three axes and bends and twists the
    // bar by well over 60°
    let bar = Bar {
        width: 0.002,
        thickness: 0.001,
    };
    for scale in [0.3, 1.0, 1.6] {
        let m = Vector3::new(0.6, -1.2, 0.9) * (scale * bar.eiy() / L);
        let exact = oracle::rod_3d_pure_moment(L, bar.gj(), bar.eiy(), bar.eiz(), m.into());
        let (tip, rot) = solve_cantilever(&bar, Vector3::z(), Vector3::zeros(), m);
        let r_exact = as_matrix(&exact.rotation);
        let angle = nalgebra::Rotation3::from_matrix_unchecked(r_exact).angle();
        assert!(
            scale < 1.0 || angle > 60f64.to_radians(),
            "the case must rotate past 60°: {angle}"
        );
        let err = (tip - Vector3::from(exact.position)).norm();
        assert!(err < TOL * L, "scale {scale}: tip error {err:e} m");
        let rot_err = (rot - r_exact).abs().max();
        assert!(rot_err < TOL, "scale {scale}: rotation error {rot_err:e}");
    }
}

#[test]
fn anisotropic_cantilever_under_dead_force_and_moment_matches_the_shooting_oracle() {
    let bar = Bar {
        width: 0.002,
        thickness: 0.001,
    };
    let f = Vector3::new(-0.3, 0.8, 1.1) * (bar.eiy() / (L * L));
    let m = Vector3::new(0.4, 0.2, -0.5) * (bar.eiy() / L);
    let exact = oracle::rod_3d_tip_loads(
        L,
        bar.ea(),
        bar.gj(),
        bar.eiy(),
        bar.eiz(),
        f.into(),
        m.into(),
    );
    let (tip, rot) = solve_cantilever(&bar, Vector3::z(), f, m);
    assert!((tip - Vector3::from(exact.position)).norm() < TOL * L);
    assert!((rot - as_matrix(&exact.rotation)).abs().max() < TOL);
}

#[test]
fn rigid_body_carried_by_two_members_is_two_antisymmetric_half_cantilevers() {
    // Two leaves clamped at x = 0 and x = 2L + g carry a rigid body (x in [L, L + g]) loaded
    // at its centre across the leaves. The second clamp slides along x, so the leaves carry
    // no axial force; by the mirror symmetry the body does not rotate, so each leaf is
    // guided and has an inflection point at its middle: two cantilevers of length L/2
    // under P/2 each.
    let leaf = Bar {
        width: 0.005,
        thickness: 0.0001,
    };
    let g = 0.01;
    for k in [0.5, 2.0, 6.4] {
        let p = k * leaf.eiy() / (L * L);
        let mut m = Structure::new();
        let a = m.add_body(Vector3::zeros(), "clamp a");
        let body = m.add_body(Vector3::new(L + 0.5 * g, 0.0, 0.0), "rigid body");
        let b = m.add_body(Vector3::new(2.0 * L + g, 0.0, 0.0), "clamp b");
        let (sec, half) = (leaf.section(), (leaf.width / 2.0, leaf.thickness / 2.0));
        m.add_member(
            a,
            Vector3::zeros(),
            body,
            Vector3::new(L, 0.0, 0.0),
            Vector3::y(),
            sec,
            E,
            G,
            half,
            None,
        )
        .unwrap();
        m.add_member(
            body,
            Vector3::new(L + g, 0.0, 0.0),
            b,
            Vector3::new(2.0 * L + g, 0.0, 0.0),
            Vector3::y(),
            sec,
            E,
            G,
            half,
            None,
        )
        .unwrap();
        m.add_constraint(a, [true; 6]);
        m.add_constraint(b, [false, true, true, true, true, true]);
        m.add_load(body, Vector3::zeros());
        let mut actions = m.zero_actions();
        actions.loads[0].0 = Vector3::new(0.0, p, 0.0);
        let mut solver = Solver::new(m, SolverOptions::default()).unwrap();
        solver.solve(&actions).unwrap();
        let (u, v, _) = oracle::planar_elastica_tip_load(0.5 * L, leaf.eiy(), leaf.ea(), 0.5 * p);
        let pose = solver.state().bodies[body.0];
        assert!(
            (pose.position.y - 2.0 * v).abs() < TOL * L,
            "PL²/EI = {k}: {} vs {}",
            pose.position.y,
            2.0 * v
        );
        assert!((pose.position.x - (L + 0.5 * g - 2.0 * u)).abs() < TOL * L);
        assert!(pose.rotation.angle() < 1e-12);
        let clamp_b = solver.state().bodies[b.0];
        assert!((clamp_b.position.x - (2.0 * L + g - 4.0 * u)).abs() < TOL * L);
    }
}
