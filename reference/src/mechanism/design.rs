//! What a designer reads off a solved forward analysis besides the mirror pose: the
//! force each actuator delivers, the mirror's tangent stiffness, and which part of
//! which arm each member is (for its stresses).

use super::Forward;
use super::arm::Actuation;
use crate::geometry::{Geometry, LeafRole};
use crate::solve::{Solver, StiffnessError};
use crate::structure::BodyId;
use nalgebra::{Matrix6, Vector3};

/// What part of an arm a member of the forward structure is.
#[derive(Debug, Clone, PartialEq)]
pub enum MemberPart {
    /// A leaf of one of the arm's hinges.
    Leaf {
        /// The hinge's place among the arm's hinges, 1-based in sequence order.
        hinge: usize,
        /// The hinge type's name (`[hinge.<name>]`).
        name: String,
        /// The leaf's place in its hinge type's leaves, 1-based.
        leaf: usize,
        /// Which leaf it is.
        role: LeafRole,
    },
    /// The torsion link.
    TorsionLink,
}

/// One member of the forward structure: its index, its arm and its part.
#[derive(Debug, Clone, PartialEq)]
pub struct MemberRole {
    /// Index of the member in [`Forward::solver`]'s structure.
    pub member: usize,
    /// Arm 1..=6.
    pub arm: usize,
    /// Which part of the arm.
    pub part: MemberPart,
}

impl Forward {
    /// The solver of the whole mechanism, at the last solution.
    pub fn solver(&self) -> &Solver {
        &self.solver
    }

    /// The mirror body (its reference point is the mirror centre, the global origin at
    /// the neutral pose).
    pub fn mirror(&self) -> BodyId {
        self.mirror
    }

    /// The axial force each actuator delivers at the last solution, N: the force along
    /// the arm's actuation axis z_i (turned with the actuator's mount) that the actuator
    /// exerts on the part of the arm towards the mirror; positive pushes the mirror.
    pub fn actuator_forces(&self) -> [f64; 6] {
        let state = self.solver.state();
        let reactions = self.solver.reactions();
        std::array::from_fn(|i| match self.arms[i].actuation {
            Actuation::Base { slider, slide } => reactions
                .iter()
                .find(|(b, _)| *b == slider)
                .map(|(_, g)| slide.column(2).dot(&Vector3::new(g[0], g[1], g[2])))
                .unwrap_or(0.0),
            Actuation::Strut { slider, .. } => state.slider_forces[slider.0][2],
        })
    }

    /// The 6 × 6 tangent stiffness of the mirror at its centre with the actuators held,
    /// at the last solution: force (N) and moment (N m) per displacement (m) and spatial
    /// rotation increment (rad), order (ux, uy, uz, rx, ry, rz); see
    /// [`Solver::stiffness_at`].
    ///
    /// # Errors
    /// [`StiffnessError::Singular`] at a limit point.
    pub fn mirror_stiffness(&self) -> Result<Matrix6<f64>, StiffnessError> {
        let centre = self.solver.structure().bodies[self.mirror.0].origin;
        self.solver.stiffness_at(self.mirror, centre)
    }

    /// Every flexible member of the structure with its arm and part; `geometry` must be
    /// the one the structure was built from.
    pub fn member_roles(&self, geometry: &Geometry) -> Vec<MemberRole> {
        let mut out = Vec::new();
        for (i, arm) in self.arms.iter().enumerate() {
            let layout = geometry.arm_layout(i);
            let mut leaves = arm.hinge_members.iter().copied();
            for (h, hinge) in layout.hinges.iter().enumerate() {
                let Some(spec) = geometry.hinge(&hinge.name) else {
                    continue;
                };
                for (l, leaf) in spec.leaves().iter().enumerate() {
                    if let Some(member) = leaves.next() {
                        out.push(MemberRole {
                            member,
                            arm: i + 1,
                            part: MemberPart::Leaf {
                                hinge: h + 1,
                                name: hinge.name.clone(),
                                leaf: l + 1,
                                role: leaf.role,
                            },
                        });
                    }
                }
            }
            // the arm's torsion link is built right after its leaves
            if let Some(&last) = arm.hinge_members.last() {
                out.push(MemberRole {
                    member: last + 1,
                    arm: i + 1,
                    part: MemberPart::TorsionLink,
                });
            }
        }
        out
    }
}
