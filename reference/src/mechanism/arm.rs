//! One arm as a structure, from its validated layout: its joints in sequence order, each
//! hinge's leaves (of its type) and the torsion link between the bodies that the joints
//! separate, and where the actuator sits: a body-to-ground slide at the base, or a
//! body-to-body slider inside the strut.

use super::MechanismError;
use crate::geometry::{Geometry, HingeAxis, JointKind};
use crate::hinge::add_leaf;
use crate::rotation;
use crate::section::Section;
use crate::solve::Solver;
use crate::structure::{BodyId, SliderId, Structure};
use nalgebra::{Matrix3, Rotation3, Vector3};

/// How an arm's actuator is built.
#[derive(Debug, Clone, Copy)]
pub(super) enum Actuation {
    /// The actuator is the first joint: its slider body is held to the ground along the
    /// third column of `slide` (the mounting frame R_i'), by a constraint the analysis adds.
    Base {
        /// The slider body.
        slider: BodyId,
        /// The slide axes (columns: the mounting frame R_i').
        slide: Matrix3<f64>,
    },
    /// The actuator is inside the strut: the arm starts at a ground body, which the
    /// analysis holds in the mounting frame ([`Actuation::ground_values`]), and the
    /// actuator is the slider `slider` between two bodies of the arm.
    Strut {
        /// The ground body at the base point b_i.
        ground: BodyId,
        /// The slider.
        slider: SliderId,
    },
}

/// The bodies, members and joint axes of one arm.
#[derive(Debug, Clone)]
pub(super) struct ArmBodies {
    /// Per rotational joint θ1…θ5: the bodies before and after it.
    pub(super) pairs: [(BodyId, BodyId); 5],
    /// Members of the hinges (their leaves, in sequence order).
    pub(super) hinge_members: Vec<usize>,
    /// Joint axes (global, initial) of θ1…θ5: a hinge's x or y, the torsion link's z_i.
    pub(super) axes: [Vector3<f64>; 5],
    /// Where the actuator is.
    pub(super) actuation: Actuation,
}

/// Prescribed values of a strut arm's ground body: the translation dz·z_i and the
/// rotation vector of R_i Rx(mount_rx) Ry(mount_ry) R_iᵀ about b_i, so the arm's base
/// sits in the mounting frame [R_i', b_i'] of the kinematic chain.
pub(super) fn ground_values(g: &Geometry, i: usize) -> [f64; 6] {
    let arm = &g.arms()[i];
    let t = arm.base - arm.base_nominal;
    let turn = arm.base_rotation * arm.rotation.transpose();
    let q = nalgebra::UnitQuaternion::from_rotation_matrix(&Rotation3::from_matrix_unchecked(turn));
    let psi = rotation::log(&q);
    [t.x, t.y, t.z, psi.x, psi.y, psi.z]
}

/// Builds arm `i` of `g` into `structure`, attached to the body `mirror`; an actuator
/// inside the strut becomes a slider whose travel is held when `held_slider`.
///
/// Bodies and members are created in chain order (a body after each joint: at a hinge's
/// pivot, at the torsion link's end, at the actuator's place), hinge leaves as their
/// hinge comes and the torsion link last, so the reference arm is built exactly as it
/// always was.
pub(super) fn add_arm(
    structure: &mut Structure,
    g: &Geometry,
    i: usize,
    mirror: BodyId,
    held_slider: bool,
) -> Result<ArmBodies, MechanismError> {
    let arm = &g.arms()[i];
    let layout = g.arm_layout(i);
    let r = arm.rotation;
    let b = arm.base_nominal;
    let to_global = |p: &Vector3<f64>| b + r * p;
    let link = g.torsion_link();
    let link_material = g.torsion_link_material();
    let err = |source| MechanismError::Build { arm: i + 1, source };
    let n = i + 1;
    let (mut current, mut actuation) = if layout.actuator == 0 {
        let slider = structure.add_body(b, format!("arm {n} actuator slider"));
        (
            slider,
            Some(Actuation::Base {
                slider,
                slide: arm.base_rotation,
            }),
        )
    } else {
        (structure.add_body(b, format!("arm {n} base clamp")), None)
    };
    let ground = current;
    let mut pairs = Vec::with_capacity(5);
    let mut axes = Vec::with_capacity(5);
    let mut hinge_members = Vec::new();
    let mut links = Vec::new();
    let mut hinge_no = 0;
    for (j, joint) in layout.joints.iter().enumerate() {
        let last = j == 5;
        match &joint.kind {
            JointKind::Actuator if j == 0 => {}
            JointKind::Actuator => {
                let to = if last {
                    mirror
                } else {
                    structure.add_body(
                        to_global(&Vector3::new(0.0, 0.0, joint.z)),
                        format!("arm {n} actuator output"),
                    )
                };
                let slider = structure.add_slider(current, to, r, held_slider);
                actuation = Some(Actuation::Strut { ground, slider });
                current = to;
            }
            JointKind::Hinge { name, axis } => {
                let h = &layout.hinges[hinge_no];
                hinge_no += 1;
                let to = if last {
                    mirror
                } else {
                    structure.add_body(
                        to_global(&Vector3::new(0.0, 0.0, h.pivot_z)),
                        format!("arm {n} body after hinge {hinge_no} ({name})"),
                    )
                };
                let spec = g.hinge(name).ok_or_else(|| MechanismError::UnknownHinge {
                    arm: n,
                    name: name.clone(),
                })?;
                let material =
                    g.hinge_material(name)
                        .ok_or_else(|| MechanismError::UnknownHinge {
                            arm: n,
                            name: name.clone(),
                        })?;
                let rot = r * h.rotation();
                for leaf in spec.leaves() {
                    let id = add_leaf(structure, current, to, &leaf, material, &rot, |p| {
                        to_global(&h.to_arm(p))
                    })
                    .map_err(err)?;
                    hinge_members.push(id.0);
                }
                pairs.push((current, to));
                axes.push(
                    r * match axis {
                        HingeAxis::X => Vector3::x(),
                        HingeAxis::Y => Vector3::y(),
                    },
                );
                current = to;
            }
            JointKind::TorsionLink => {
                let tl = layout.torsion;
                let to = if last {
                    mirror
                } else {
                    structure.add_body(
                        to_global(&Vector3::new(0.0, 0.0, tl.end_z)),
                        format!("arm {n} body after the torsion link"),
                    )
                };
                links.push((current, to, tl));
                pairs.push((current, to));
                axes.push(r * Vector3::z());
                current = to;
            }
        }
    }
    let section = Section {
        area: link.area,
        iy: link.iy,
        iz: link.iz,
        j: link.j,
    };
    for (from, to, tl) in links {
        // local y of the link along the arm's x (iy is about the arm's x), local z along its y
        structure
            .add_member(
                from,
                to_global(&Vector3::new(0.0, 0.0, tl.start_z)),
                to,
                to_global(&Vector3::new(0.0, 0.0, tl.end_z)),
                r * Vector3::y(),
                section,
                link_material.youngs_modulus,
                link_material.shear_modulus(),
                (
                    0.5 * (12.0 * link.iz / link.area).sqrt(),
                    0.5 * (12.0 * link.iy / link.area).sqrt(),
                ),
                None,
            )
            .map_err(err)?;
    }
    let (Ok(pairs), Ok(axes), Some(actuation)) = (
        <[(BodyId, BodyId); 5]>::try_from(pairs),
        <[Vector3<f64>; 5]>::try_from(axes),
        actuation,
    ) else {
        return Err(MechanismError::Layout { arm: n });
    };
    Ok(ArmBodies {
        pairs,
        hinge_members,
        axes,
        actuation,
    })
}

/// Joint values of one arm from a solved state: set-point r (m) and θ1…θ5 (rad, relative
/// rotation of the bodies across each joint about its axis). A base actuator's set-point
/// is the slider's travel from its nominal position minus dz; a strut actuator's is its
/// slider's travel (its base already sits in the mounting frame).
pub(super) fn joints(solver: &Solver, arm: &ArmBodies, dz: f64) -> [f64; 6] {
    let state = solver.state();
    let structure = solver.structure();
    let r = match arm.actuation {
        Actuation::Base { slider, slide } => {
            let travel = slide
                .column(2)
                .dot(&(state.bodies[slider.0].position - structure.bodies[slider.0].origin));
            travel - dz
        }
        Actuation::Strut { slider, .. } => {
            let s = &structure.sliders[slider.0];
            let (pa, pb) = (&state.bodies[s.a.0], &state.bodies[s.b.0]);
            let ra = pa.rotation.to_rotation_matrix();
            let axis = ra.matrix() * s.axes.column(2);
            axis.dot(&(pb.position - pa.position - ra * s.offset))
        }
    };
    let mut q = [r, 0.0, 0.0, 0.0, 0.0, 0.0];
    for k in 0..5 {
        let (a, b) = (arm.pairs[k].0.0, arm.pairs[k].1.0);
        let relative = state.bodies[b].rotation * state.bodies[a].rotation.inverse();
        // the axis moves with the body before the joint
        let axis = state.bodies[a].rotation * arm.axes[k];
        q[k + 1] = rotation::log(&relative).dot(&axis);
    }
    q
}
