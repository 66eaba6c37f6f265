//! What a flexure designer checks besides the kinematics (`flexfit design`): the
//! mirror's stiffness with the actuators held, each arm's actuation stiffness, the
//! actuator forces and the leaves' stresses over the comparison grid, each hinge type's
//! rotational stiffness, and the eigenfrequencies of the mirror on its arms.
//!
//! Every figure comes from the full flexure model: per pose of the grid
//! ([`crate::compare::grid`]) the reference inverse analysis gives the set-points and
//! the forward analysis at those set-points, with the mirror free, gives the actuator
//! forces, the member forces and the tangent.

pub mod hinge;
pub mod modes;
pub mod stiffness;
pub mod stress;

use crate::compare::grid;
use flexfit_reference::geometry::{Geometry, MaterialSpec};
use flexfit_reference::mechanism::{Forward, Inverse, MechanismError, MemberPart};
use flexfit_reference::solve::{SolverOptions, StiffnessError};
use hinge::{HingeStiffness, hinge_stiffness};
use modes::{Mode, ModesError, gyration, mass_matrix};
use serde::Serialize;
use stiffness::{PoseStiffness, at_pose};
use stress::{Shear, von_mises};

/// Set-point step of the central differences of the actuation stiffness, m: the force
/// is smooth on the scale of the stroke (mm), so the truncation error is about
/// (1e-7 / 1e-3)² = 1e-8 relative, and the solver's force round-off (1e-12 of the leaf
/// force scale) is far smaller than the force change.
pub const ACTUATION_STEP: f64 = 1e-7;

/// Why a design report cannot be made.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum DesignError {
    /// The mechanism could not be built or a pose of the grid not solved.
    #[error(transparent)]
    Mechanism(#[from] MechanismError),
    /// The tangent at a pose is singular.
    #[error("the mirror's stiffness at pose {pose:?}: {source}")]
    Stiffness {
        /// The pose, m and rad.
        pose: [f64; 6],
        /// Cause.
        source: StiffnessError,
    },
    /// A hinge type's stiffness could not be computed.
    #[error("{0}")]
    Hinge(String),
    /// The modes could not be computed.
    #[error("eigenfrequencies: {0}")]
    Modes(#[from] ModesError),
}

/// The mirror's stiffness at the neutral pose and at the workspace corners.
#[derive(Debug, Clone, Serialize)]
pub struct StiffnessReport {
    /// At the neutral pose.
    pub neutral: PoseStiffness,
    /// At every workspace corner of the grid: poses whose coordinates are each 0 or at
    /// ± the half-range, at least three non-zero (the translation box's 8 corners and
    /// the rotation grid's poses).
    pub corners: Vec<PoseStiffness>,
    /// How the matrices are computed and how accurate they are.
    pub method: &'static str,
}

/// One arm's actuation stiffness.
#[derive(Debug, Clone, Serialize)]
pub struct ActuationStiffness {
    /// Arm 1..=6.
    pub arm: usize,
    /// Axial force per metre of set-point with the mirror free and the other actuators
    /// held, N/m (central differences with [`ACTUATION_STEP`]).
    pub value: f64,
    /// The change of the value when the step is doubled, relative: an estimate of the
    /// truncation error (the error itself is about a quarter of it).
    pub step_sensitivity: f64,
}

/// The largest force of one actuator over the grid.
#[derive(Debug, Clone, Serialize)]
pub struct ArmForce {
    /// Arm 1..=6.
    pub arm: usize,
    /// The force of largest magnitude, signed (positive pushes the mirror), N.
    pub force: f64,
    /// The pose where it occurs, m and rad.
    pub pose: [f64; 6],
}

/// The actuator forces over the grid.
#[derive(Debug, Clone, Serialize)]
pub struct ActuatorForces {
    /// Per pose of the grid, per arm, N.
    pub per_pose: Vec<[f64; 6]>,
    /// Per arm, its largest.
    pub per_arm: Vec<ArmForce>,
    /// The largest of all.
    pub max: ArmForce,
}

/// The largest stress of one member over the grid.
#[derive(Debug, Clone, Serialize)]
pub struct MemberStress {
    /// Arm 1..=6.
    pub arm: usize,
    /// `leaf` or `torsion_link`.
    pub part: &'static str,
    /// The hinge's place among the arm's hinges, 1-based (leaves only).
    pub hinge: Option<usize>,
    /// The hinge type (leaves only).
    pub hinge_type: Option<String>,
    /// The leaf's place in its hinge, 1-based (leaves only).
    pub leaf: Option<usize>,
    /// The largest von Mises stress, Pa.
    pub stress: f64,
    /// The pose where it occurs, m and rad.
    pub pose: [f64; 6],
    /// The material's allowable stress, Pa, if given.
    pub allowable: Option<f64>,
    /// allowable / stress, if the allowable is given.
    pub safety_factor: Option<f64>,
}

/// The stresses over the grid.
#[derive(Debug, Clone, Serialize)]
pub struct StressReport {
    /// Per member (every leaf, and the torsion links when their section's torsion
    /// modulus is given), its largest over the grid; arm by arm in sequence order.
    pub members: Vec<MemberStress>,
    /// The member with the largest stress.
    pub max: MemberStress,
    /// The member with the smallest safety factor, when any allowable is given.
    pub min_safety: Option<MemberStress>,
    /// Per pose of the grid, the largest stress over the members, Pa.
    pub per_pose: Vec<f64>,
    /// Whether the torsion links are included (`[torsion_link] torsion_modulus` given).
    pub torsion_link_assessed: bool,
}

/// The masses, kg.
#[derive(Debug, Clone, Serialize)]
pub struct Masses {
    /// The mirror's (`[mirror] mass`).
    pub mirror: Option<f64>,
    /// The six arms' flexible members (leaves and torsion links; the rigid spacers have
    /// no section in the geometry and are not counted), from the materials' `density`.
    pub arms: Option<f64>,
    /// arms / mirror: the modes assume massless arms, which holds while this is small.
    pub ratio: Option<f64>,
}

/// Everything `flexfit design` reports, SI units.
#[derive(Debug, Clone, Serialize)]
pub struct Design {
    /// The mirror's stiffness with the actuators held.
    pub stiffness: StiffnessReport,
    /// Per arm.
    pub actuation_stiffness: Vec<ActuationStiffness>,
    /// Over the grid.
    pub actuator_forces: ActuatorForces,
    /// Over the grid.
    pub stress: StressReport,
    /// The six eigenfrequencies of the mirror on massless arms at the neutral pose,
    /// ascending, Hz (`None` without `[mirror]`).
    pub eigenfrequencies: Option<Vec<f64>>,
    /// Their mode shapes, in the same order.
    pub modes: Option<Vec<Mode>>,
    /// The masses.
    pub mass: Masses,
    /// Each hinge type's stiffness at rest.
    pub hinges: Vec<HingeStiffness>,
    /// The grid, m and rad.
    pub grid: Vec<[f64; 6]>,
    /// What could not be reported and why.
    pub notes: Vec<String>,
}

/// Whether `pose` is a workspace corner: every coordinate 0 or at ± its half-range and
/// at least three of them non-zero (the corners of the translation box, and the poses
/// of the rotation grid, not the box's edge and face centres).
fn is_corner(pose: &[f64; 6], half: &[f64; 6]) -> bool {
    let at_bound = pose
        .iter()
        .zip(half)
        .all(|(v, h)| *v == 0.0 || v.abs() == *h);
    at_bound && pose.iter().filter(|v| **v != 0.0).count() >= 3
}

/// The design report of `geometry`.
///
/// # Errors
/// [`DesignError`] when a pose of the grid cannot be solved or a tangent is singular.
pub fn analyse(geometry: &Geometry, options: SolverOptions) -> Result<Design, DesignError> {
    let half = geometry.workspace().half_ranges();
    let poses: Vec<[f64; 6]> = grid(geometry).into_iter().map(|(p, _)| p).collect();
    let mut inverse = Inverse::new(geometry, options)?;
    let mut forward = Forward::new(geometry, options)?;
    let roles = forward.member_roles(geometry);
    let link = geometry.torsion_link();
    let link_shear = link.torsion_modulus.map(Shear::Modulus);
    let assessed: Vec<(usize, Shear)> = roles
        .iter()
        .filter_map(|r| {
            let shear = match r.part {
                MemberPart::Leaf { .. } => {
                    let (_, hz) = forward.solver().structure().members[r.member].half_extent;
                    Some(Shear::ThinStrip(2.0 * hz))
                }
                MemberPart::TorsionLink => link_shear,
            }?;
            Some((r.member, shear))
        })
        .collect();
    let mut peak: Vec<(f64, usize)> = vec![(0.0, 0); assessed.len()];
    let mut per_pose_stress = Vec::with_capacity(poses.len());
    let mut per_pose_force = Vec::with_capacity(poses.len());
    let mut neutral = None;
    let mut neutral_setpoints = [0.0; 6];
    let mut corners = Vec::new();
    for (p, pose) in poses.iter().enumerate() {
        let setpoints = inverse.solve(pose)?.actuators;
        forward.solve(&setpoints)?;
        per_pose_force.push(forward.actuator_forces());
        let mut worst: f64 = 0.0;
        for (k, (m, shear)) in assessed.iter().enumerate() {
            let s = von_mises(forward.solver(), *m, *shear);
            worst = worst.max(s);
            if s > peak[k].0 {
                peak[k] = (s, p);
            }
        }
        per_pose_stress.push(worst);
        let corner = is_corner(pose, &half);
        let centre = pose.iter().all(|v| *v == 0.0);
        if corner || centre {
            let k = forward
                .mirror_stiffness()
                .map_err(|source| DesignError::Stiffness {
                    pose: *pose,
                    source,
                })?;
            if centre {
                neutral = Some(at_pose(*pose, &k));
                neutral_setpoints = setpoints;
            } else {
                corners.push(at_pose(*pose, &k));
            }
        }
    }
    let neutral = match neutral {
        Some(n) => n,
        None => {
            let zero = [0.0; 6];
            neutral_setpoints = inverse.solve(&zero)?.actuators;
            forward.solve(&neutral_setpoints)?;
            let k = forward
                .mirror_stiffness()
                .map_err(|source| DesignError::Stiffness { pose: zero, source })?;
            at_pose(zero, &k)
        }
    };
    let actuation_stiffness = actuation(&mut forward, &neutral_setpoints)?;
    let actuator_forces = forces(&per_pose_force, &poses);
    let stress = stresses(geometry, &roles, &assessed, &peak, &poses, per_pose_stress);
    let hinges = hinge_stiffness(geometry, options).map_err(DesignError::Hinge)?;
    let mass = masses(geometry, &forward, &roles);
    let mut notes = Vec::new();
    if link.torsion_modulus.is_none() {
        notes.push("the torsion links' stress is not assessed: give `[torsion_link] torsion_modulus` (m^3)".to_owned());
    }
    let (eigenfrequencies, modes) = match geometry.mirror() {
        Some(mirror) => {
            let k = nalgebra::Matrix6::from_fn(|i, j| neutral.matrix[i][j]);
            let modes = modes::modes(&k, &mass_matrix(mirror), gyration(mirror))?;
            (
                Some(modes.iter().map(|m| m.frequency).collect()),
                Some(modes),
            )
        }
        None => {
            notes.push("the eigenfrequencies need the mirror's mass properties: add a `[mirror]` table (mass, centre_of_mass, inertia)".to_owned());
            (None, None)
        }
    };
    if mass.arms.is_none() {
        notes.push("the arms' mass needs `density` (kg/m^3) in the materials of the leaves and the torsion link".to_owned());
    }
    if stress.min_safety.is_none() {
        notes.push(
            "no safety factor: give `allowable_stress` (Pa) in the material tables".to_owned(),
        );
    }
    Ok(Design {
        stiffness: StiffnessReport {
            neutral,
            corners,
            method: "static condensation of the assembled tangent of the full flexure model, member blocks by fourth-order central differences of the exact shooting map (relative accuracy about 1e-9 in bending, 1e-7 in a slender leaf's axial direction)",
        },
        actuation_stiffness,
        actuator_forces,
        stress,
        eigenfrequencies,
        modes,
        mass,
        hinges,
        grid: poses,
        notes,
    })
}

/// Each arm's actuation stiffness at `setpoints` by central differences of the forward
/// analysis, with the doubled step's value for the error estimate.
fn actuation(
    forward: &mut Forward,
    setpoints: &[f64; 6],
) -> Result<Vec<ActuationStiffness>, DesignError> {
    let mut out = Vec::with_capacity(6);
    for i in 0..6 {
        let mut slope = |h: f64| -> Result<f64, DesignError> {
            let mut plus = *setpoints;
            plus[i] += h;
            let mut minus = *setpoints;
            minus[i] -= h;
            forward.solve(&plus)?;
            let fp = forward.actuator_forces()[i];
            forward.solve(&minus)?;
            let fm = forward.actuator_forces()[i];
            Ok((fp - fm) / (2.0 * h))
        };
        let k = slope(ACTUATION_STEP)?;
        let k2 = slope(2.0 * ACTUATION_STEP)?;
        out.push(ActuationStiffness {
            arm: i + 1,
            value: k,
            step_sensitivity: ((k2 - k) / k).abs(),
        });
    }
    forward.solve(setpoints)?;
    Ok(out)
}

fn forces(per_pose: &[[f64; 6]], poses: &[[f64; 6]]) -> ActuatorForces {
    let per_arm: Vec<ArmForce> = (0..6)
        .map(|i| {
            let (p, f) = per_pose
                .iter()
                .enumerate()
                .map(|(p, f)| (p, f[i]))
                .max_by(|a, b| a.1.abs().total_cmp(&b.1.abs()))
                .unwrap_or((0, 0.0));
            ArmForce {
                arm: i + 1,
                force: f,
                pose: poses.get(p).copied().unwrap_or([0.0; 6]),
            }
        })
        .collect();
    let max = per_arm
        .iter()
        .max_by(|a, b| a.force.abs().total_cmp(&b.force.abs()))
        .cloned()
        .unwrap_or(ArmForce {
            arm: 1,
            force: 0.0,
            pose: [0.0; 6],
        });
    ActuatorForces {
        per_pose: per_pose.to_vec(),
        per_arm,
        max,
    }
}

/// The stress report from each assessed member's peak (stress, grid pose index).
fn stresses(
    geometry: &Geometry,
    roles: &[flexfit_reference::mechanism::MemberRole],
    assessed: &[(usize, Shear)],
    peak: &[(f64, usize)],
    poses: &[[f64; 6]],
    per_pose: Vec<f64>,
) -> StressReport {
    let members: Vec<MemberStress> = assessed
        .iter()
        .zip(peak)
        .filter_map(|((m, _), (stress, p))| {
            let role = roles.iter().find(|r| r.member == *m)?;
            let (part, hinge, hinge_type, leaf, material): (_, _, _, _, &MaterialSpec) =
                match &role.part {
                    MemberPart::Leaf {
                        hinge, name, leaf, ..
                    } => (
                        "leaf",
                        Some(*hinge),
                        Some(name.clone()),
                        Some(*leaf),
                        geometry.hinge_material(name)?,
                    ),
                    MemberPart::TorsionLink => (
                        "torsion_link",
                        None,
                        None,
                        None,
                        geometry.torsion_link_material(),
                    ),
                };
            let allowable = material.allowable_stress;
            Some(MemberStress {
                arm: role.arm,
                part,
                hinge,
                hinge_type,
                leaf,
                stress: *stress,
                pose: poses.get(*p).copied().unwrap_or([0.0; 6]),
                allowable,
                safety_factor: allowable.map(|a| a / stress),
            })
        })
        .collect();
    let max = members
        .iter()
        .max_by(|a, b| a.stress.total_cmp(&b.stress))
        .cloned()
        .unwrap_or(MemberStress {
            arm: 1,
            part: "leaf",
            hinge: None,
            hinge_type: None,
            leaf: None,
            stress: 0.0,
            pose: [0.0; 6],
            allowable: None,
            safety_factor: None,
        });
    let min_safety = members
        .iter()
        .filter(|m| m.safety_factor.is_some())
        .min_by(|a, b| {
            a.safety_factor
                .unwrap_or(f64::INFINITY)
                .total_cmp(&b.safety_factor.unwrap_or(f64::INFINITY))
        })
        .cloned();
    StressReport {
        torsion_link_assessed: members.iter().any(|m| m.part == "torsion_link"),
        members,
        max,
        min_safety,
        per_pose,
    }
}

fn masses(
    geometry: &Geometry,
    forward: &Forward,
    roles: &[flexfit_reference::mechanism::MemberRole],
) -> Masses {
    let structure = forward.solver().structure();
    let arms: Option<f64> = roles
        .iter()
        .map(|r| {
            let density = match &r.part {
                MemberPart::Leaf { name, .. } => geometry.hinge_material(name)?.density,
                MemberPart::TorsionLink => geometry.torsion_link_material().density,
            }?;
            let m = &structure.members[r.member];
            Some(density * m.section.area * m.rod.length)
        })
        .sum();
    let mirror = geometry.mirror().map(|m| m.mass);
    Masses {
        mirror,
        arms,
        ratio: arms.zip(mirror).map(|(a, m)| a / m),
    }
}
