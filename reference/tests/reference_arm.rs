//! The reference arm as it was built before arms were built from their sequences,
//! written out here with the public structure API (the slider body, four bodies at the
//! pivots and the torsion link's end, each TFCH's three leaves in chain order, the
//! torsion link last). The inverse analysis of `reference::mechanism`, which now builds
//! every arm from its layout, must give the same set-points bit for bit.

mod common;

use common::reference;
use flexfit_reference::geometry::{Geometry, HingeAxis};
use flexfit_reference::hinge::add_leaf;
use flexfit_reference::mechanism::Inverse;
use flexfit_reference::pose::from_xyzabc;
use flexfit_reference::rotation;
use flexfit_reference::section::Section;
use flexfit_reference::solve::{Solver, SolverOptions};
use flexfit_reference::structure::Structure;
use nalgebra::Vector3;

/// Arm `i` of `g` with the mirror prescribed, as the former builder made it; returns the
/// solver and the slider body.
fn former_arm(g: &Geometry, i: usize) -> (Solver, usize) {
    let mut s = Structure::new();
    let mirror = s.add_body(Vector3::zeros(), "mirror");
    let arm = &g.arms()[i];
    let r = arm.rotation;
    let b = arm.base_nominal;
    let to_global = |p: &Vector3<f64>| b + r * p;
    let hinges = g.arm_hinges();
    let tl = g.torsion_placement();
    let link = g.torsion_link();
    let lm = g.torsion_link_material();
    let slider = s.add_body(b, "slider");
    let pivot = |k: usize| to_global(&Vector3::new(0.0, 0.0, hinges[k].pivot_z));
    let b1 = s.add_body(pivot(0), "b1");
    let b2 = s.add_body(pivot(1), "b2");
    let b3 = s.add_body(to_global(&Vector3::new(0.0, 0.0, tl.end_z)), "b3");
    let b4 = s.add_body(pivot(2), "b4");
    let ends = [(slider, b1), (b1, b2), (b3, b4), (b4, mirror)];
    for (k, h) in hinges.iter().enumerate() {
        assert!(matches!(
            (k, h.axis),
            (0 | 2, HingeAxis::X) | (1 | 3, HingeAxis::Y)
        ));
        let spec = g.hinge(&h.name).unwrap();
        let material = g.hinge_material(&h.name).unwrap();
        let rot = r * h.rotation();
        for leaf in spec.leaves().iter() {
            let (from, to) = ends[k];
            add_leaf(&mut s, from, to, leaf, material, &rot, |p| {
                to_global(&h.to_arm(p))
            })
            .unwrap();
        }
    }
    let section = Section {
        area: link.area,
        iy: link.iy,
        iz: link.iz,
        j: link.j,
    };
    s.add_member(
        b2,
        to_global(&Vector3::new(0.0, 0.0, tl.start_z)),
        b3,
        to_global(&Vector3::new(0.0, 0.0, tl.end_z)),
        r * Vector3::y(),
        section,
        lm.youngs_modulus,
        lm.shear_modulus(),
        (
            0.5 * (12.0 * link.iz / link.area).sqrt(),
            0.5 * (12.0 * link.iy / link.area).sqrt(),
        ),
        None,
    )
    .unwrap();
    s.add_constraint_along(
        slider,
        [true, true, false, true, true, true],
        arm.base_rotation,
    );
    s.add_constraint(mirror, [true; 6]);
    (Solver::new(s, SolverOptions::default()).unwrap(), slider.0)
}

#[test]
fn reference_set_points_are_those_of_the_former_arm_builder_bit_for_bit() {
    let g = reference();
    let poses = [
        [2.5e-3, 2.5e-3, -5e-4, -45e-3, 45e-3, -1e-2],
        [-1e-3, 2e-3, 3e-4, 2e-2, -1e-2, 5e-3],
    ];
    let mut inv = Inverse::new(&g, SolverOptions::default()).unwrap();
    let mut former: Vec<(Solver, usize)> = (0..6).map(|i| former_arm(&g, i)).collect();
    for pose in poses {
        let now = inv.solve(&pose).unwrap();
        let (t, q) = from_xyzabc(&pose).unwrap();
        let psi = rotation::log(&q);
        for (i, (solver, slider)) in former.iter_mut().enumerate() {
            let mut actions = solver.structure().zero_actions();
            actions.prescribed[1] = [t.x, t.y, t.z, psi.x, psi.y, psi.z];
            solver.solve(&actions).unwrap();
            let moved =
                solver.state().bodies[*slider].position - solver.structure().bodies[*slider].origin;
            let travel = g.arms()[i].base_rotation.column(2).dot(&moved) - g.arms()[i].dz;
            assert_eq!(
                now.actuators[i].to_bits(),
                travel.to_bits(),
                "arm {}: {} vs {travel}",
                i + 1,
                now.actuators[i]
            );
        }
    }
}
