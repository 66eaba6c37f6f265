//! A soft design of the reference family (60 µm leaves, twice the torsion link's J):
//! the inverse analysis that once stopped with "Newton failed" at load factor 0.80,
//! solved and checked for equilibrium independently; the limit point of the path that
//! caused it (the compressed outer leaves buckle sideways under the link's torque, and
//! the post-buckled branch folds) reported as buckling, naming the leaf; an unstable
//! equilibrium refused.

#[path = "common/mod.rs"]
mod common;

use flexfit_reference::geometry::Geometry;
use flexfit_reference::mechanism::Inverse;
use flexfit_reference::pose::from_xyzabc;
use flexfit_reference::rotation;
use flexfit_reference::solve::{SolveError, Solver, SolverOptions};
use nalgebra::{Matrix3, Vector3};

/// The mirror pose of the failure (m, rad), arm 2 (index 1).
const POSE: [f64; 6] = [-1.598e-3, 1.283e-3, -2.97e-4, 30.7e-3, -47.5e-3, -0.41e-3];
const ARM: usize = 1;
const THICKNESS: f64 = 6.0e-5;

/// The reference geometry with 60 µm leaves and the link's J doubled.
fn soft() -> Geometry {
    let text = std::fs::read_to_string(common::REFERENCE_GEOMETRY).unwrap();
    let text = text
        .replace("thickness = 1.0e-4 ", "thickness = 6.0e-5 ")
        .replace("j = 7.2e-14 ", "j = 1.44e-13 ");
    let g = Geometry::from_str(&text, "soft.toml").unwrap();
    assert_eq!(g.hinge("tfch").unwrap().thickness, THICKNESS);
    assert_eq!(g.torsion_link().j, 1.44e-13);
    g
}

/// The sidesway buckling load π² E I / L² of an outer leaf (5 mm wide, t thick, its
/// length height / cos 45°), from the geometry's numbers: N.
fn outer_leaf_buckling_load() -> f64 {
    let e = 200.0e9;
    let i = 5.0e-3 * THICKNESS.powi(3) / 12.0;
    let l = 9.5e-3 / std::f64::consts::FRAC_PI_4.cos();
    std::f64::consts::PI.powi(2) * e * i / (l * l)
}

/// r' = (1 + N/EA) R e1, R' = R hat(κ), κ = C⁻¹ Rᵀ m, m(s) = m0 − r × n: the rod
/// written out here (rotation matrix, not the solver's quaternion), integrated by a
/// classical Runge–Kutta scheme at fixed step; returns r(L), R(L) in the start frame.
fn integrate_rod(
    l: f64,
    stiff: [f64; 4], // EA, GJ, EIy, EIz
    n: Vector3<f64>,
    m0: Vector3<f64>,
    steps: usize,
) -> (Vector3<f64>, Matrix3<f64>) {
    let rhs = |r: &Vector3<f64>, rot: &Matrix3<f64>| {
        let m = m0 - r.cross(&n);
        let ml = rot.transpose() * m;
        let kappa = Vector3::new(ml.x / stiff[1], ml.y / stiff[2], ml.z / stiff[3]);
        let t = rot.column(0).into_owned();
        let axial = t.dot(&n);
        let dr = t * (1.0 + axial / stiff[0]);
        let hat = Matrix3::new(
            0.0, -kappa.z, kappa.y, kappa.z, 0.0, -kappa.x, -kappa.y, kappa.x, 0.0,
        );
        (dr, rot * hat)
    };
    let h = l / steps as f64;
    let mut r = Vector3::zeros();
    let mut rot = Matrix3::identity();
    for _ in 0..steps {
        let (k1r, k1q) = rhs(&r, &rot);
        let (k2r, k2q) = rhs(&(r + k1r * (h / 2.0)), &(rot + k1q * (h / 2.0)));
        let (k3r, k3q) = rhs(&(r + k2r * (h / 2.0)), &(rot + k2q * (h / 2.0)));
        let (k4r, k4q) = rhs(&(r + k3r * h), &(rot + k3q * h));
        r += (k1r + k2r * 2.0 + k3r * 2.0 + k4r) * (h / 6.0);
        rot += (k1q + k2q * 2.0 + k3q * 2.0 + k4q) * (h / 6.0);
    }
    (r, rot)
}

/// Checks the solved state of `solver` member by member with [`integrate_rod`]: each
/// member's end, integrated from its start body with its start force and moment, meets
/// its end body (position relative to the length, rotation in rad), and every free body
/// is in force and moment balance (relative to the largest member force and moment).
/// Returns (compatibility, force balance, moment balance) errors.
fn independent_equilibrium(solver: &Solver) -> (f64, f64, f64) {
    let s = solver.structure();
    let st = solver.state();
    let mut compat: f64 = 0.0;
    let mut sums = vec![(Vector3::zeros(), Vector3::zeros()); s.bodies.len()];
    let (mut fmax, mut mmax): (f64, f64) = (0.0, 0.0);
    for (k, m) in s.members.iter().enumerate() {
        let pa = &st.bodies[m.start.body.0];
        let pb = &st.bodies[m.end.body.0];
        let ra = *pa.rotation.to_rotation_matrix().matrix();
        let rb = *pb.rotation.to_rotation_matrix().matrix();
        let start = ra * m.frame;
        let xa = pa.position + ra * m.start.offset;
        let xb = pb.position + rb * m.end.offset;
        let w = st.member_forces[k];
        let n = Vector3::new(w[0], w[1], w[2]);
        let m0 = Vector3::new(w[3], w[4], w[5]);
        let l = m.rod.length;
        let c = m.stiffness;
        let (r_end, rot_end) = integrate_rod(l, [c.ea, c.gj, c.eiy, c.eiz], n, m0, 4000);
        // the end body carries the member's end frame: R_b · frame in the start frame
        let want_pos = start.transpose() * (xb - xa);
        let want_rot = start.transpose() * rb * m.frame;
        compat = compat.max((want_pos - r_end).amax() / l);
        compat = compat.max((want_rot - rot_end).amax());
        // forces on the bodies, global: +n on the start body, −n on the end body
        let n_g = start * n;
        let m_end = start * (m0 - r_end.cross(&n));
        let ma = start * m0 + (xa - pa.position).cross(&n_g);
        let mb = -m_end - (xb - pb.position).cross(&n_g);
        sums[m.start.body.0].0 += n_g;
        sums[m.start.body.0].1 += ma;
        sums[m.end.body.0].0 -= n_g;
        sums[m.end.body.0].1 += mb;
        fmax = fmax.max(n.amax());
        mmax = mmax.max(m0.amax());
    }
    // the free bodies of an inverse arm: all but the mirror (0, held) and the slider
    // (1, free only along its slide, where the force must vanish)
    let (mut force, mut moment): (f64, f64) = (0.0, 0.0);
    for (b, (f, mo)) in sums.iter().enumerate().skip(2) {
        assert!(b < s.bodies.len());
        force = force.max(f.amax() / fmax);
        moment = moment.max(mo.amax() / mmax);
    }
    (compat, force, moment)
}

#[test]
fn the_formerly_failing_inverse_analysis_solves_in_equilibrium() {
    let g = soft();
    let mut inverse = Inverse::new(&g, SolverOptions::default()).unwrap();
    let r = inverse.solve(&POSE).unwrap();
    assert!(r.residual <= 1e-12, "residual {:e}", r.residual);
    let solver = inverse.arm_solver(ARM).unwrap();
    let (compat, force, moment) = independent_equilibrium(solver);
    eprintln!("compatibility {compat:e}, force balance {force:e}, moment balance {moment:e}");
    assert!(compat < 1e-9, "compatibility {compat:e}");
    assert!(force < 1e-9, "force balance {force:e}");
    assert!(moment < 1e-9, "moment balance {moment:e}");
    // the slider carries no force along its slide (a free actuator)
    let slide = g.arms()[ARM].base_rotation.column(2).into_owned();
    let st = solver.state();
    let s = solver.structure();
    let mut along = 0.0;
    for (k, m) in s.members.iter().enumerate() {
        let start = *st.bodies[m.start.body.0]
            .rotation
            .to_rotation_matrix()
            .matrix()
            * m.frame;
        let n = start
            * Vector3::new(
                st.member_forces[k][0],
                st.member_forces[k][1],
                st.member_forces[k][2],
            );
        if m.start.body.0 == 1 {
            along += slide.dot(&n);
        }
        if m.end.body.0 == 1 {
            along -= slide.dot(&n);
        }
    }
    assert!(along.abs() < 1e-9, "slider force {along:e} N");
}

/// The actions of arm `ARM` at `fraction` of the way to [`POSE`].
fn toward_pose(solver: &Solver, fraction: f64) -> flexfit_reference::Actions {
    let (t, q) = from_xyzabc(&POSE).unwrap();
    let psi = rotation::log(&q);
    let target = [t.x, t.y, t.z, psi.x, psi.y, psi.z];
    let mut a = solver.structure().zero_actions();
    a.prescribed[1] = std::array::from_fn(|k| target[k] * fraction);
    a
}

#[test]
fn the_limit_point_of_the_post_buckled_path_is_named() {
    let g = soft();
    let mut inverse = Inverse::new(&g, SolverOptions::default()).unwrap();
    let solver = inverse.arm_solver_mut(ARM).unwrap();
    // follow the path in small steps: the outer leaves buckle near 0.5 of the way and
    // the post-buckled branch folds near 0.8
    let mut failure = None;
    for k in 1..=40 {
        let a = toward_pose(solver, k as f64 / 40.0);
        if let Err(e) = solver.solve(&a) {
            failure = Some((k, e));
            break;
        }
    }
    let (k, e) = failure.expect("the path has a limit point before the pose");
    assert!((30..=36).contains(&k), "failed at step {k}");
    let critical = outer_leaf_buckling_load();
    match &e {
        SolveError::Buckled(b) => {
            assert!(
                b.from.starts_with("arm 2") && b.to.starts_with("arm 2"),
                "{e}"
            );
            assert!(
                (b.critical / critical - 1.0).abs() < 1e-9,
                "{} vs {critical}",
                b.critical
            );
            assert!(b.compression >= critical && b.ratio >= 1.0, "{e}");
            assert_eq!(b.unstable_directions, Some(0), "{e}");
        }
        other => panic!("expected buckling, got {other}"),
    }
    assert!(e.to_string().contains("sidesway buckling load"), "{e}");
}

#[test]
fn a_large_step_does_not_end_on_the_unstable_branch() {
    let g = soft();
    // one call from neutral to 0.6 of the way: its first attempt lands on the straight
    // branch, unstable there (one negative stiffness per hinge), and is redone in small
    // steps, which follow the stable post-buckled branch
    let mut direct = Inverse::new(&g, SolverOptions::default()).unwrap();
    let solver = direct.arm_solver_mut(ARM).unwrap();
    let a = toward_pose(solver, 0.6);
    solver.solve(&a).unwrap();
    // the same point reached along the path in 40 steps of 0.015
    let mut path = Inverse::new(&g, SolverOptions::default()).unwrap();
    let along = path.arm_solver_mut(ARM).unwrap();
    for k in 1..=40 {
        let a = toward_pose(along, 0.6 * k as f64 / 40.0);
        along.solve(&a).unwrap();
    }
    let (d, p) = (solver.state(), along.state());
    let mut gap: f64 = 0.0;
    for (x, y) in d.bodies.iter().zip(&p.bodies) {
        gap = gap.max((x.position - y.position).amax());
        gap = gap.max(x.rotation.angle_to(&y.rotation) * 0.074);
    }
    assert!(gap < 1e-12, "the two differ by {gap:e} m");
    let (compat, force, moment) = independent_equilibrium(solver);
    assert!(compat < 1e-9 && force < 1e-9 && moment < 1e-9);
}
