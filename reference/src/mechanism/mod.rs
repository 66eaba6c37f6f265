//! The full flexure structure of the manipulator (paper section 2.2): six arms, each
//! built from its element sequence (an actuator, four hinges of their types' leaves and
//! the torsion link joined by rigid spacers), all clamped to one rigid mirror; for the
//! reference design 6 × 13 = 78 flexible members.
//!
//! Two analyses. Inverse: the mirror pose is prescribed, each actuator slides freely (no
//! axial force) and the arms decouple, so each arm is solved on its own, in parallel.
//! Forward: the actuator travels are prescribed and the mirror is free and unloaded.
//! Both continue from their previous solution (warm start along a trajectory).
//!
//! An actuator first in its arm is a slider body held to the ground along its slide
//! axis; one inside the strut is a body-to-body prismatic joint
//! ([`crate::structure::Slider`]) between the bodies on either side of it, the arm then
//! starting at a ground body held at the base point.
//!
//! Arms are built in their nominal place (attachment at p_i). For a base actuator a
//! calibration offset dz moves the actuator's zero: the reported set-point is the
//! slider's travel from its nominal position minus dz, and mounting rotations tilt the
//! slide axis (R_i' e_z). For a strut actuator the arm's ground body is held in the
//! mounting frame [R_i', b_i'] and the set-point is the slider's travel.

mod arm;
mod design;

use crate::geometry::Geometry;
use crate::hinge::peak_stress;
use crate::pose::{PoseError, from_xyzabc, to_xyzabc};
use crate::rotation;
use crate::solve::{Report, SolveError, Solver, SolverOptions, State};
use crate::structure::Actions;
use crate::structure::{BodyId, Structure, StructureError};
use arm::{Actuation, ArmBodies, add_arm, ground_values, joints};
pub use design::{MemberPart, MemberRole};
use nalgebra::Vector3;
use rayon::prelude::*;

/// Why an analysis failed.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum MechanismError {
    /// The pose is not finite or not a rotation.
    #[error(transparent)]
    Pose(#[from] PoseError),
    /// A set-point is not finite.
    #[error("actuator set-point {arm} is not finite: {value}")]
    Setpoint {
        /// Arm 1..=6.
        arm: usize,
        /// The value, m.
        value: f64,
    },
    /// A pose coordinate beyond what the mechanism could reach: a translation beyond
    /// the arm length or an angle beyond ±π.
    #[error(
        "pose {coordinate} = {value:e} {unit} is far outside anything the mechanism can reach (|{coordinate}| must be at most {limit} {unit}: {why})"
    )]
    PoseOutOfRange {
        /// x, y, z, a, b or c.
        coordinate: &'static str,
        /// The value, m or rad.
        value: f64,
        /// The bound, m or rad.
        limit: f64,
        /// m or rad.
        unit: &'static str,
        /// Where the bound comes from.
        why: &'static str,
    },
    /// A set-point beyond the arm length.
    #[error(
        "actuator set-point {arm} = {value:e} m is far outside anything the mechanism can reach (at most the arm length, {limit} m, in magnitude)"
    )]
    SetpointOutOfRange {
        /// Arm 1..=6.
        arm: usize,
        /// The value, m.
        value: f64,
        /// The arm length, m.
        limit: f64,
    },
    /// An arm names a hinge type the geometry does not define (a geometry edited
    /// without validation).
    #[error("arm {arm}: no hinge type '{name}' in the geometry")]
    UnknownHinge {
        /// Arm 1..=6.
        arm: usize,
        /// The name.
        name: String,
    },
    /// An arm's layout does not have one actuator and five rotational joints (a
    /// geometry edited without validation).
    #[error("arm {arm}: the layout does not have one actuator and five rotational joints")]
    Layout {
        /// Arm 1..=6.
        arm: usize,
    },
    /// A member could not be built (a geometry that cannot assemble).
    #[error("arm {arm}: {source}")]
    Build {
        /// Arm 1..=6.
        arm: usize,
        /// Cause.
        source: StructureError,
    },
    /// The statics could not be solved (unreachable pose, solver failure).
    #[error("{what}: {source}")]
    Solve {
        /// Which analysis / arm.
        what: String,
        /// Cause.
        source: SolveError,
    },
}

/// The result of an inverse analysis of one pose, SI units.
#[derive(Debug, Clone, PartialEq)]
pub struct InverseResult {
    /// Actuator set-points r1 … r6, m.
    pub actuators: [f64; 6],
    /// Per arm (r, θ1, …, θ5), m and rad.
    pub joints: [[f64; 6]; 6],
    /// Peak leaf stress per arm, Pa.
    pub stress: [f64; 6],
    /// Newton iterations per arm.
    pub iterations: [usize; 6],
    /// Largest estimated discretisation error over the members.
    pub discretisation_error: f64,
    /// Largest final scaled residual over the arms (max norm, see
    /// [`SolverOptions::tolerance`]).
    pub residual: f64,
}

/// Per arm: the solver report, the joints and the peak leaf stress.
type ArmOutcome = (Report, [f64; 6], f64);

struct ArmSolver {
    solver: Solver,
    /// The undeformed state, where a failed warm start starts again.
    neutral: State,
    bodies: ArmBodies,
    /// A strut arm's ground body's prescribed values (constraint 0).
    ground: Option<[f64; 6]>,
    dz: f64,
}

/// `solver.solve(actions)`, continuing from the last solution; if that path fails, once
/// more from `neutral` (the undeformed state). Warm starting is only a shortcut: near a
/// limit of the design (very thin leaves close to buckling under the torsion link's
/// torque) the path from a neighbouring pose can fail where the path from the
/// undeformed state succeeds. The error is that of the cold start.
fn solve_or_restart(
    solver: &mut Solver,
    neutral: &State,
    actions: &Actions,
) -> Result<Report, SolveError> {
    let warm = solver.state().actions != neutral.actions;
    match solver.solve(actions) {
        Ok(r) => Ok(r),
        Err(_) if warm => {
            solver.set_state(neutral.clone());
            solver.solve(actions)
        }
        Err(e) => Err(e),
    }
}

/// The inverse analysis: six independent arm problems with the mirror prescribed.
pub struct Inverse {
    arms: Vec<ArmSolver>,
    /// The arm length, m: the bound of a pose's translation.
    reach: f64,
}

/// Refuses a pose whose translation exceeds `reach` (m) or whose angles exceed ±π:
/// flexure hinges cannot move the mirror by a whole arm length, and beyond ±π the angles
/// are not those of the parameterisation (sin(a/2) repeats).
fn check_pose(pose: &[f64; 6], reach: f64) -> Result<(), MechanismError> {
    const NAMES: [&str; 6] = ["x", "y", "z", "a", "b", "c"];
    for (k, &value) in pose.iter().enumerate() {
        let (limit, unit, why) = if k < 3 {
            (
                reach,
                "m",
                "the arm length; flexure hinges cannot move the mirror that far",
            )
        } else {
            (
                std::f64::consts::PI,
                "rad",
                "pi; beyond it the angle is not one of the parameterisation's",
            )
        };
        // NaN and infinity are the pose error's (not a rotation or not finite)
        if value.is_finite() && value.abs() > limit {
            return Err(MechanismError::PoseOutOfRange {
                coordinate: NAMES[k],
                value,
                limit,
                unit,
                why,
            });
        }
    }
    Ok(())
}

impl Inverse {
    /// The solver of arm `i` (0-based): its structure and the state of the last solve.
    pub fn arm_solver(&self, i: usize) -> Option<&Solver> {
        self.arms.get(i).map(|a| &a.solver)
    }

    /// Per arm, the largest ratio of a member's compression to its sidesway buckling load
    /// in the last solve ([`Solver::compression_ratio`]).
    pub fn compression_ratios(&self) -> [f64; 6] {
        core::array::from_fn(|i| self.arm_solver(i).map_or(0.0, Solver::compression_ratio))
    }

    /// The solver of arm `i` (0-based), to follow a load path of one's own (as the
    /// tests of its stability limit do); [`Inverse::solve`] continues from its state.
    pub fn arm_solver_mut(&mut self, i: usize) -> Option<&mut Solver> {
        self.arms.get_mut(i).map(|a| &mut a.solver)
    }
    /// Builds the six arm structures of `geometry` at the neutral pose.
    pub fn new(geometry: &Geometry, options: SolverOptions) -> Result<Self, MechanismError> {
        let mut arms = Vec::with_capacity(6);
        for i in 0..6 {
            let mut structure = Structure::new();
            let mirror = structure.add_body(Vector3::zeros(), "mirror");
            let bodies = add_arm(&mut structure, geometry, i, mirror, false)?;
            match bodies.actuation {
                // the slider slides along its axis only
                Actuation::Base { slider, slide } => {
                    structure.add_constraint_along(
                        slider,
                        [true, true, false, true, true, true],
                        slide,
                    );
                }
                Actuation::Strut { ground, .. } => {
                    structure.add_constraint(ground, [true; 6]);
                }
            }
            // the mirror is constraint 1 of every arm
            structure.add_constraint(mirror, [true; 6]);
            let solver =
                Solver::new(structure, options).map_err(|source| MechanismError::Solve {
                    what: format!("arm {}", i + 1),
                    source,
                })?;
            arms.push(ArmSolver {
                neutral: solver.state().clone(),
                solver,
                ground: match bodies.actuation {
                    Actuation::Base { .. } => None,
                    Actuation::Strut { .. } => Some(ground_values(geometry, i)),
                },
                bodies,
                dz: geometry.arms()[i].dz,
            });
        }
        Ok(Inverse {
            arms,
            reach: geometry.max_arm_length(),
        })
    }

    /// Set-points for the mirror pose (x, y, z, a, b, c) (m, rad), continuing from the last
    /// solved pose.
    ///
    /// # Errors
    /// At once, without solving: [`MechanismError::Pose`] for a non-finite pose or one that
    /// is not a rotation, [`MechanismError::PoseOutOfRange`] for a translation beyond the
    /// arm length ([`Geometry::arm_length`]) or an angle beyond ±π. Otherwise
    /// [`MechanismError::Solve`] when an arm cannot be solved.
    pub fn solve(&mut self, pose: &[f64; 6]) -> Result<InverseResult, MechanismError> {
        let (t, q) = from_xyzabc(pose)?;
        check_pose(pose, self.reach)?;
        let psi = rotation::log(&q);
        let target = [t.x, t.y, t.z, psi.x, psi.y, psi.z];
        let results: Vec<Result<ArmOutcome, MechanismError>> =
            self.arms
                .par_iter_mut()
                .enumerate()
                .map(|(i, arm)| {
                    let mut actions = arm.solver.structure().zero_actions();
                    if let Some(ground) = arm.ground {
                        actions.prescribed[0] = ground;
                    }
                    actions.prescribed[1] = target;
                    let report = solve_or_restart(&mut arm.solver, &arm.neutral, &actions)
                        .map_err(|source| MechanismError::Solve {
                            what: format!("inverse analysis of arm {} at pose {pose:?}", i + 1),
                            source,
                        })?;
                    Ok((
                        report,
                        joints(&arm.solver, &arm.bodies, arm.dz),
                        peak_stress(&arm.solver, &arm.bodies.hinge_members),
                    ))
                })
                .collect();
        let mut out = InverseResult {
            actuators: [0.0; 6],
            joints: [[0.0; 6]; 6],
            stress: [0.0; 6],
            iterations: [0; 6],
            discretisation_error: 0.0,
            residual: 0.0,
        };
        for (i, r) in results.into_iter().enumerate() {
            let (report, q, stress) = r?;
            out.actuators[i] = q[0];
            out.joints[i] = q;
            out.stress[i] = stress;
            out.iterations[i] = report.iterations;
            out.discretisation_error = out.discretisation_error.max(report.discretisation_error);
            out.residual = out.residual.max(report.residual);
        }
        Ok(out)
    }
}

/// The result of a forward analysis, SI units.
#[derive(Debug, Clone, PartialEq)]
pub struct ForwardResult {
    /// Mirror pose (x, y, z, a, b, c), m and rad.
    pub pose: [f64; 6],
    /// Per arm (r, θ1, …, θ5), m and rad.
    pub joints: [[f64; 6]; 6],
    /// Newton iterations.
    pub iterations: usize,
}

/// The forward analysis: the whole mechanism with prescribed actuator travels.
pub struct Forward {
    solver: Solver,
    /// The undeformed state, where a failed warm start starts again.
    neutral: State,
    arms: Vec<ArmBodies>,
    /// Per arm, a strut arm's ground body's prescribed values (its constraint's).
    ground: [Option<[f64; 6]>; 6],
    mirror: BodyId,
    dz: [f64; 6],
    /// The arm length, m: the bound of a set-point.
    reach: f64,
}

impl Forward {
    /// Builds the full structure of `geometry` (78 members for the reference) at the
    /// neutral pose.
    pub fn new(geometry: &Geometry, options: SolverOptions) -> Result<Self, MechanismError> {
        let mut structure = Structure::new();
        let mirror = structure.add_body(Vector3::zeros(), "mirror");
        let mut arms = vec![];
        let mut ground = [None; 6];
        for (i, g) in ground.iter_mut().enumerate() {
            let bodies = add_arm(&mut structure, geometry, i, mirror, true)?;
            // constraint i belongs to arm i
            match bodies.actuation {
                Actuation::Base { slider, slide } => {
                    structure.add_constraint_along(slider, [true; 6], slide);
                }
                Actuation::Strut { ground, .. } => {
                    structure.add_constraint(ground, [true; 6]);
                }
            }
            if let Actuation::Strut { .. } = bodies.actuation {
                *g = Some(ground_values(geometry, i));
            }
            arms.push(bodies);
        }
        let solver = Solver::new(structure, options).map_err(|source| MechanismError::Solve {
            what: "forward structure".into(),
            source,
        })?;
        let dz = std::array::from_fn(|i| geometry.arms()[i].dz);
        // the undeformed state is the as-built one: sliders at travel 0, i.e. set-points −dz
        Ok(Forward {
            neutral: solver.state().clone(),
            solver,
            arms,
            ground,
            mirror,
            dz,
            reach: geometry.max_arm_length(),
        })
    }

    fn actions(&self, actuators: &[f64; 6]) -> Result<crate::structure::Actions, MechanismError> {
        let mut actions = self.solver.structure().zero_actions();
        for (i, r) in actuators.iter().enumerate() {
            if !r.is_finite() {
                return Err(MechanismError::Setpoint {
                    arm: i + 1,
                    value: *r,
                });
            }
            if r.abs() > self.reach {
                return Err(MechanismError::SetpointOutOfRange {
                    arm: i + 1,
                    value: *r,
                    limit: self.reach,
                });
            }
            match (self.arms[i].actuation, self.ground[i]) {
                (Actuation::Strut { slider, .. }, Some(ground)) => {
                    actions.prescribed[i] = ground;
                    actions.sliders[slider.0] = *r;
                }
                _ => actions.prescribed[i][2] = r + self.dz[i],
            }
        }
        Ok(actions)
    }

    /// The mirror pose for the set-points `actuators` (m), continuing from the last solution.
    ///
    /// # Errors
    /// At once, without solving: [`MechanismError::Setpoint`] for a non-finite set-point,
    /// [`MechanismError::SetpointOutOfRange`] for one beyond the arm length. Otherwise
    /// [`MechanismError::Solve`] when the mechanism cannot be solved.
    pub fn solve(&mut self, actuators: &[f64; 6]) -> Result<ForwardResult, MechanismError> {
        let actions = self.actions(actuators)?;
        let report =
            solve_or_restart(&mut self.solver, &self.neutral, &actions).map_err(|source| {
                MechanismError::Solve {
                    what: format!("forward analysis at set-points {actuators:?}"),
                    source,
                }
            })?;
        let m = self.solver.state().bodies[self.mirror.0];
        let joints = std::array::from_fn(|i| joints(&self.solver, &self.arms[i], self.dz[i]));
        Ok(ForwardResult {
            pose: to_xyzabc(&m.position, &m.rotation),
            joints,
            iterations: report.iterations,
        })
    }
}
