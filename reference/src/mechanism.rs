//! The full flexure structure of the manipulator (paper section 2.2): six arms, each an
//! actuator slider, four TFCHs of three leaves and the torsion link joined by rigid
//! spacers, all clamped to one rigid mirror: 6 × 13 = 78 flexible members.
//!
//! Two analyses. Inverse: the mirror pose is prescribed, each actuator slides freely (no
//! axial force) and the arms decouple, so each arm is solved on its own, in parallel.
//! Forward: the actuator travels are prescribed and the mirror is free and unloaded.
//! Both continue from their previous solution (warm start along a trajectory).
//!
//! Arms are built in their nominal place (attachment at p_i). A calibration offset dz
//! moves the actuator's zero: the reported set-point is the slider's travel from its
//! nominal position minus dz. Mounting rotations tilt the slide axis (R_i' e_z).

use crate::geometry::{Geometry, HingeAxis};
use crate::hinge::{add_leaf, peak_stress};
use crate::pose::{PoseError, from_xyzabc, to_xyzabc};
use crate::rotation;
use crate::section::Section;
use crate::solve::{Report, SolveError, Solver, SolverOptions, State};
use crate::structure::Actions;
use crate::structure::{BodyId, Structure, StructureError};
use nalgebra::{Matrix3, Vector3};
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

/// The bodies of one arm in chain order: slider, the four inner bodies, mirror.
#[derive(Debug, Clone, Copy)]
struct ArmBodies {
    chain: [BodyId; 6],
    /// Members of the four hinges (3 each) and the torsion link, in chain order.
    hinge_members: [[usize; 3]; 4],
    /// Hinge axes (global, initial), for the hinge angles θ1, θ2, θ4, θ5; θ3 about z_i.
    axes: [Vector3<f64>; 5],
    /// The slide axes (columns: the mounting frame R_i').
    slide: Matrix3<f64>,
}

fn add_arm(
    structure: &mut Structure,
    g: &Geometry,
    i: usize,
    mirror: BodyId,
) -> Result<ArmBodies, MechanismError> {
    let arm = &g.arms()[i];
    let r = arm.rotation;
    let b = arm.base_nominal;
    let to_global = |p: &Vector3<f64>| b + r * p;
    let hinges = g.arm_hinges();
    let tl = g.torsion_placement();
    let link = g.torsion_link();
    let link_material = g.torsion_link_material();
    let slider = structure.add_body(b, format!("arm {} actuator slider", i + 1));
    let pivot = |k: usize| to_global(&Vector3::new(0.0, 0.0, hinges[k].pivot_z));
    let b1 = structure.add_body(
        pivot(0),
        format!("arm {} body between TFCH1 and TFCH2", i + 1),
    );
    let b2 = structure.add_body(
        pivot(1),
        format!("arm {} body between TFCH2 and the torsion link", i + 1),
    );
    let b3 = structure.add_body(
        to_global(&Vector3::new(0.0, 0.0, tl.end_z)),
        format!("arm {} body between the torsion link and TFCH3", i + 1),
    );
    let b4 = structure.add_body(
        pivot(2),
        format!("arm {} body between TFCH3 and TFCH4", i + 1),
    );
    let chain = [slider, b1, b2, b3, b4, mirror];
    // hinge k joins these bodies; the torsion link joins b2 and b3
    let ends = [(slider, b1), (b1, b2), (b3, b4), (b4, mirror)];
    let err = |source| MechanismError::Build { arm: i + 1, source };
    let mut hinge_members = [[0usize; 3]; 4];
    let mut axes = [Vector3::zeros(); 5];
    for (k, h) in hinges.iter().enumerate() {
        let spec = g
            .hinge(&h.name)
            .expect("validated geometry names its hinges");
        let material = g
            .hinge_material(&h.name)
            .expect("validated geometry names its hinges");
        let rot = r * h.rotation();
        for (n, leaf) in spec.leaves().iter().enumerate() {
            let (from, to) = ends[k];
            let id = add_leaf(structure, from, to, leaf, material, &rot, |p| {
                to_global(&h.to_arm(p))
            })
            .map_err(err)?;
            hinge_members[k][n] = id.0;
        }
        let slot = [0, 1, 3, 4][k];
        axes[slot] = r * match h.axis {
            HingeAxis::X => Vector3::x(),
            HingeAxis::Y => Vector3::y(),
        };
    }
    axes[2] = r * Vector3::z();
    let section = Section {
        area: link.area,
        iy: link.iy,
        iz: link.iz,
        j: link.j,
    };
    // local y of the link along the arm's x (iy is about the arm's x), local z along its y
    structure
        .add_member(
            b2,
            to_global(&Vector3::new(0.0, 0.0, tl.start_z)),
            b3,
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
    Ok(ArmBodies {
        chain,
        hinge_members,
        axes,
        slide: arm.base_rotation,
    })
}

/// Joint values of one arm from a solved state: set-point r (m) and hinge angles θ1…θ5
/// (rad, relative rotation of the bodies across each joint about its axis).
fn joints(solver: &Solver, arm: &ArmBodies, dz: f64) -> [f64; 6] {
    let state = solver.state();
    let slider = arm.chain[0].0;
    let travel = arm
        .slide
        .column(2)
        .dot(&(state.bodies[slider].position - solver.structure().bodies[slider].origin));
    let mut q = [travel - dz, 0.0, 0.0, 0.0, 0.0, 0.0];
    for k in 0..5 {
        let (a, b) = (arm.chain[k].0, arm.chain[k + 1].0);
        let relative = state.bodies[b].rotation * state.bodies[a].rotation.inverse();
        // the axis moves with the body before the joint
        let axis = state.bodies[a].rotation * arm.axes[k];
        q[k + 1] = rotation::log(&relative).dot(&axis);
    }
    q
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
}

/// Per arm: the solver report, the joints and the peak leaf stress.
type ArmOutcome = (Report, [f64; 6], f64);

struct ArmSolver {
    solver: Solver,
    /// The undeformed state, where a failed warm start starts again.
    neutral: State,
    bodies: ArmBodies,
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
    /// Builds the six arm structures of `geometry` at the neutral pose.
    pub fn new(geometry: &Geometry, options: SolverOptions) -> Result<Self, MechanismError> {
        let mut arms = Vec::with_capacity(6);
        for i in 0..6 {
            let mut structure = Structure::new();
            let mirror = structure.add_body(Vector3::zeros(), "mirror");
            let bodies = add_arm(&mut structure, geometry, i, mirror)?;
            // the slider slides along its axis only
            structure.add_constraint_along(
                bodies.chain[0],
                [true, true, false, true, true, true],
                bodies.slide,
            );
            structure.add_constraint(mirror, [true; 6]);
            let solver =
                Solver::new(structure, options).map_err(|source| MechanismError::Solve {
                    what: format!("arm {}", i + 1),
                    source,
                })?;
            arms.push(ArmSolver {
                neutral: solver.state().clone(),
                solver,
                bodies,
                dz: geometry.arms()[i].dz,
            });
        }
        Ok(Inverse {
            arms,
            reach: geometry.arm_length(),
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
                    actions.prescribed[1] = target;
                    let report = solve_or_restart(&mut arm.solver, &arm.neutral, &actions)
                        .map_err(|source| MechanismError::Solve {
                            what: format!("inverse analysis of arm {} at pose {pose:?}", i + 1),
                            source,
                        })?;
                    let members: Vec<usize> =
                        arm.bodies.hinge_members.iter().flatten().copied().collect();
                    Ok((
                        report,
                        joints(&arm.solver, &arm.bodies, arm.dz),
                        peak_stress(&arm.solver, &members),
                    ))
                })
                .collect();
        let mut out = InverseResult {
            actuators: [0.0; 6],
            joints: [[0.0; 6]; 6],
            stress: [0.0; 6],
            iterations: [0; 6],
            discretisation_error: 0.0,
        };
        for (i, r) in results.into_iter().enumerate() {
            let (report, q, stress) = r?;
            out.actuators[i] = q[0];
            out.joints[i] = q;
            out.stress[i] = stress;
            out.iterations[i] = report.iterations;
            out.discretisation_error = out.discretisation_error.max(report.discretisation_error);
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
    mirror: BodyId,
    dz: [f64; 6],
    /// The arm length, m: the bound of a set-point.
    reach: f64,
}

impl Forward {
    /// Builds the full structure of `geometry` (78 members) at the neutral pose.
    pub fn new(geometry: &Geometry, options: SolverOptions) -> Result<Self, MechanismError> {
        let mut structure = Structure::new();
        let mirror = structure.add_body(Vector3::zeros(), "mirror");
        let mut arms = vec![];
        for i in 0..6 {
            let bodies = add_arm(&mut structure, geometry, i, mirror)?;
            structure.add_constraint_along(bodies.chain[0], [true; 6], bodies.slide);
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
            mirror,
            dz,
            reach: geometry.arm_length(),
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
            actions.prescribed[i][2] = r + self.dz[i];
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
