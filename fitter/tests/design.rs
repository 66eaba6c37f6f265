//! The design figures against independent values: the modes of a rigid body on a
//! massless cantilever (the 2 × 2 eigenproblem of the closed-form tip stiffness), a mass
//! on six symmetric springs (closed form), the stress of a leaf in pure bending
//! (M (t/2) / I), and the TFCH's rotational stiffness (Σ E I / L over its leaves).

use flexfit_fitter::design::hinge::hinge_stiffness;
use flexfit_fitter::design::modes::{mass_matrix, modes};
use flexfit_fitter::design::stress::{Shear, von_mises};
use flexfit_reference::geometry::{Geometry, MirrorSpec};
use flexfit_reference::section::{Section, rectangle_torsion_constant};
use flexfit_reference::solve::{Solver, SolverOptions};
use flexfit_reference::structure::Structure;
use nalgebra::{Matrix6, Vector3, Vector6};
use std::f64::consts::PI;

const E: f64 = 2.0e11;
const G: f64 = 2.0e11 / 2.6;
const L: f64 = 0.02;
const W: f64 = 5e-3;
const T: f64 = 2e-4;

/// A steel strip along x, clamped at the origin, its tip body at (L, 0, 0) free;
/// thickness along global z.
fn cantilever() -> (Solver, flexfit_reference::BodyId) {
    let mut s = Structure::new();
    let root = s.add_body(Vector3::zeros(), "root");
    let tip = s.add_body(Vector3::new(L, 0.0, 0.0), "tip");
    s.add_member(
        root,
        Vector3::zeros(),
        tip,
        Vector3::new(L, 0.0, 0.0),
        Vector3::z(),
        Section::rectangle(W, T),
        E,
        G,
        (W / 2.0, T / 2.0),
        None,
    )
    .unwrap();
    s.add_constraint(root, [true; 6]);
    s.add_load(tip, Vector3::zeros());
    let mut solver = Solver::new(s, SolverOptions::default()).unwrap();
    let zero = solver.structure().zero_actions();
    solver.solve(&zero).unwrap();
    (solver, tip)
}

#[test]
fn a_rigid_body_on_a_massless_cantilever_has_the_two_by_two_frequencies() {
    let (solver, tip) = cantilever();
    let k = solver.stiffness_at(tip, Vector3::new(L, 0.0, 0.0)).unwrap();
    // a body of mass m with its centre of mass at the tip, inertia J about z
    let (m, j) = (0.05, 2e-6);
    let mirror = MirrorSpec {
        mass: m,
        centre_of_mass: [L, 0.0, 0.0],
        inertia: [[1.5e-6, 0.0, 0.0], [0.0, 1.0e-6, 0.0], [0.0, 0.0, j]],
    };
    // the mode routine takes the mass matrix about the global origin; the stiffness is
    // at the tip, so move the mass properties there: centre of mass at the origin
    let at_tip = MirrorSpec {
        centre_of_mass: [0.0; 3],
        ..mirror
    };
    let found = modes(&k, &mass_matrix(&at_tip), 0.01).unwrap();
    // in-plane (x–y) bending: (uy, rz) with K = EIz/L³ [[12, −6L], [−6L, 4L²]] and
    // diag(m, J): det(K − ω² M) = 0, a quadratic in ω²
    let eiz = E * T * W.powi(3) / 12.0;
    let (k11, k12, k22) = (12.0 * eiz / L.powi(3), -6.0 * eiz / (L * L), 4.0 * eiz / L);
    let a = m * j;
    let b = -(k11 * j + k22 * m);
    let c = k11 * k22 - k12 * k12;
    let disc = (b * b - 4.0 * a * c).sqrt();
    let expected =
        [(-b - disc) / (2.0 * a), (-b + disc) / (2.0 * a)].map(|w2: f64| w2.sqrt() / (2.0 * PI));
    for f in expected {
        let nearest = found
            .iter()
            .map(|md| md.frequency)
            .min_by(|x, y| (x - f).abs().total_cmp(&(y - f).abs()))
            .unwrap();
        println!("in-plane mode: {nearest:.9} Hz against {f:.9} Hz");
        assert!((nearest - f).abs() < 1e-7 * f, "{nearest} against {f}");
    }
    // the point-mass formula alone would be wrong here
    let point = (3.0 * eiz / (m * L.powi(3))).sqrt() / (2.0 * PI);
    assert!((point - expected[0]).abs() > 1e-3 * expected[0]);
}

#[test]
fn a_mass_on_six_symmetric_springs_has_the_closed_form_frequencies() {
    // springs of stiffness k at ±a along each axis, each along the next axis (cyclic):
    // every translation meets two springs, every rotation two springs at arm a
    let (k, a, m, j) = (3.0e4, 0.02, 0.2, 4e-5);
    let mut stiffness = Matrix6::zeros();
    for axis in 0..3 {
        for sign in [1.0, -1.0] {
            let mut p = Vector3::zeros();
            p[axis] = sign * a;
            let mut n = Vector3::zeros();
            n[(axis + 1) % 3] = sign;
            // the spring's elongation per (u, φ): n · (u + φ × p) = n·u + (p × n)·φ
            let pn = p.cross(&n);
            let row = Vector6::new(n.x, n.y, n.z, pn.x, pn.y, pn.z);
            stiffness += row * row.transpose() * k;
        }
    }
    let mirror = MirrorSpec {
        mass: m,
        centre_of_mass: [0.0; 3],
        inertia: [[j, 0.0, 0.0], [0.0, j, 0.0], [0.0, 0.0, j]],
    };
    let found = modes(&stiffness, &mass_matrix(&mirror), (j / m).sqrt()).unwrap();
    let translation = (2.0 * k / m).sqrt() / (2.0 * PI);
    let rotation = a * (2.0 * k / j).sqrt() / (2.0 * PI);
    let mut expected = [
        translation,
        translation,
        translation,
        rotation,
        rotation,
        rotation,
    ];
    expected.sort_by(f64::total_cmp);
    for (md, f) in found.iter().zip(expected) {
        println!(
            "spring mode {}: {:.9} Hz against {f:.9} Hz",
            md.dominant, md.frequency
        );
        assert!((md.frequency - f).abs() < 1e-12 * f);
    }
}

#[test]
fn an_offset_centre_of_mass_couples_translation_and_rotation_as_the_closed_form() {
    // a point-like mass m at height c above a support that is stiff in rotation only
    // about y and in translation only along x: the pendulum-like 2 × 2 problem
    // (ux, ry) with M = [[m, m c], [m c, m c² + J]]
    let (kx, kr, m, c, j) = (1.0e4, 2.0, 0.1, 0.01, 1e-6);
    let mut stiffness = Matrix6::identity() * 1e12;
    stiffness[(0, 0)] = kx;
    stiffness[(4, 4)] = kr;
    let mirror = MirrorSpec {
        mass: m,
        centre_of_mass: [0.0, 0.0, c],
        inertia: [[j, 0.0, 0.0], [0.0, j, 0.0], [0.0, 0.0, j]],
    };
    let found = modes(&stiffness, &mass_matrix(&mirror), 0.01).unwrap();
    // the centre of mass moves by ux + c·ry along x: M = [[m, m c], [m c, m c² + J]]
    let (m11, m12, m22) = (m, m * c, m * c * c + j);
    let a = m11 * m22 - m12 * m12;
    let b = -(kx * m22 + kr * m11);
    let cc = kx * kr;
    let disc = (b * b - 4.0 * a * cc).sqrt();
    for w2 in [(-b - disc) / (2.0 * a), (-b + disc) / (2.0 * a)] {
        let f = w2.sqrt() / (2.0 * PI);
        let nearest = found
            .iter()
            .map(|md| md.frequency)
            .min_by(|x, y| (x - f).abs().total_cmp(&(y - f).abs()))
            .unwrap();
        println!("offset centre of mass: {nearest:.9} Hz against {f:.9} Hz");
        assert!((nearest - f).abs() < 1e-9 * f);
    }
}

#[test]
fn a_leaf_in_pure_bending_has_the_stress_m_t_over_2i() {
    let (mut solver, _tip) = cantilever();
    let iy = W * T.powi(3) / 12.0;
    // a moment about y bends the thin direction: curvature M/EIy, a tenth of a turn
    let moment = 0.1 * 2.0 * PI * E * iy / L;
    let mut actions = solver.structure().zero_actions();
    actions.loads[0] = (Vector3::zeros(), Vector3::new(0.0, moment, 0.0));
    solver.solve(&actions).unwrap();
    let sigma = von_mises(&solver, 0, Shear::ThinStrip(T));
    let expected = moment * (T / 2.0) / iy;
    println!("pure bending: {sigma:.6e} Pa against {expected:.6e} Pa");
    assert!((sigma - expected).abs() < 1e-9 * expected);
    // and pure torsion: τ = T t / J, von Mises √3 τ
    let (solver2, _) = cantilever();
    let mut solver2 = solver2;
    let torque = 1e-3;
    let mut actions = solver2.structure().zero_actions();
    actions.loads[0] = (Vector3::zeros(), Vector3::new(torque, 0.0, 0.0));
    solver2.solve(&actions).unwrap();
    let sigma = von_mises(&solver2, 0, Shear::ThinStrip(T));
    let expected = 3f64.sqrt() * torque * T / rectangle_torsion_constant(W, T);
    println!("pure torsion: {sigma:.6e} Pa against {expected:.6e} Pa");
    assert!((sigma - expected).abs() < 1e-9 * expected);
}

#[test]
fn the_tfch_rotational_stiffness_is_the_sum_of_ei_over_l_of_its_leaves() {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../geometry/reference.toml");
    let geometry = Geometry::from_path(std::path::Path::new(path)).unwrap();
    let found = hinge_stiffness(&geometry, SolverOptions::default()).unwrap();
    let spec = geometry.hinge("tfch").unwrap();
    // the reference file's numbers, written out: E = 200 GPa, t = 0.1 mm, leaf widths
    // 10 mm and 2 × 5 mm, L = 9.5 mm / cos 45°
    let (e, t): (f64, f64) = (200.0e9, 1.0e-4);
    let length = 9.5e-3 / (PI / 4.0).cos();
    let expected: f64 = [1.0e-2, 5.0e-3, 5.0e-3]
        .iter()
        .map(|w| e * w * t.powi(3) / 12.0 / length)
        .sum();
    assert_eq!(spec.leaves().len(), 3);
    let k = found.iter().find(|h| h.name == "tfch").unwrap().rotational;
    println!("TFCH rotational stiffness: {k:.9e} N m/rad against {expected:.9e} N m/rad");
    assert!(
        (k - expected).abs() < 1e-7 * expected,
        "{k} against {expected}"
    );
}
