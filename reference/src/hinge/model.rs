//! One hinge as a structure: its type's leaves between a fixed base clamp and a moving
//! clamp, rotated about the hinge axis by a prescribed angle with its other five DOF free
//! and unloaded (a pure moment, as inside an arm). This is what the fitter sweeps.

use crate::geometry::{Geometry, HingeAxis, Leaf, MaterialSpec};
use crate::rod::{Station, stations_lanes};
use crate::rotation;
use crate::section::Section;
use crate::solve::{SolveError, Solver, SolverOptions};
use crate::structure::{BodyId, MemberId, Structure, StructureError};
use nalgebra::{Matrix3, Vector3};
use serde::Serialize;

/// One solved angle of a hinge sweep, SI units, in the hinge base frame (aligned with the
/// arm frame: for a y-hinge the axes are the arm's, not the hinge type's own).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct HingeSample {
    /// Prescribed rotation about the hinge axis (rotation-vector component), rad.
    pub theta: f64,
    /// Displacement of the moving clamp's material point that coincides with the pivot at
    /// θ = 0, base frame, m.
    pub eps: [f64; 3],
    /// Parasitic rotations about the two other axes (rotation-vector components, in axis
    /// order: y, z for an x-hinge; x, z for a y-hinge), rad.
    pub parasitic: [f64; 2],
    /// Moment needed about the hinge axis, N m.
    pub moment: f64,
    /// Peak stress in the leaves (bending about both section axes plus axial, at the
    /// outer fibre), Pa.
    pub stress: f64,
}

/// A hinge as a structure with its solver, ready to be swept; solves continue from the
/// previous angle.
pub struct HingeModel {
    solver: Solver,
    axis: HingeAxis,
    moving: BodyId,
    /// Free length of the leaves, m.
    pub leaf_length: f64,
    /// Name of the hinge type in the geometry.
    pub name: String,
}

/// Why a hinge cannot be built or solved.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum HingeError {
    /// The geometry has no such hinge type.
    #[error("the geometry has no hinge type '{0}' (see its [hinge.*] tables)")]
    UnknownHinge(String),
    /// Building or solving failed.
    #[error("hinge '{name}': {source}")]
    Solve {
        /// Hinge type.
        name: String,
        /// Cause.
        source: SolveError,
    },
    /// A leaf could not be built.
    #[error("hinge '{name}': {message}")]
    Build {
        /// Hinge type.
        name: String,
        /// Cause.
        message: String,
    },
}

fn axis_index(axis: HingeAxis) -> usize {
    match axis {
        HingeAxis::X => 0,
        HingeAxis::Y => 1,
    }
}

/// Rotation from the hinge type's own frame (rotation axis x) to the base frame of a
/// hinge about `axis`: identity, or Rz(+90°) for a y-hinge (hinge x → arm y).
pub fn orientation(axis: HingeAxis) -> Matrix3<f64> {
    match axis {
        HingeAxis::X => Matrix3::identity(),
        HingeAxis::Y => Matrix3::new(0.0, -1.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 1.0),
    }
}

impl HingeModel {
    /// Builds hinge type `name` of `geometry` oriented about `axis`.
    pub fn build(
        geometry: &Geometry,
        name: &str,
        axis: HingeAxis,
        options: SolverOptions,
    ) -> Result<Self, HingeError> {
        let spec = geometry
            .hinge(name)
            .ok_or_else(|| HingeError::UnknownHinge(name.to_string()))?;
        let material = geometry
            .hinge_material(name)
            .ok_or_else(|| HingeError::UnknownHinge(name.to_string()))?;
        let rot = orientation(axis);
        let mut structure = Structure::new();
        let base = structure.add_body(Vector3::zeros(), format!("{name} base clamp"));
        let moving = structure.add_body(rot * spec.pivot(), format!("{name} moving clamp"));
        for leaf in spec.leaves() {
            add_leaf(&mut structure, base, moving, &leaf, material, &rot, |p| {
                rot * p
            })
            .map_err(|e| HingeError::Build {
                name: name.to_string(),
                message: e.to_string(),
            })?;
        }
        structure.add_constraint(base, [true; 6]);
        let mut dofs = [false; 6];
        dofs[3 + axis_index(axis)] = true;
        structure.add_constraint(moving, dofs);
        let solver = Solver::new(structure, options).map_err(|source| HingeError::Solve {
            name: name.to_string(),
            source,
        })?;
        Ok(HingeModel {
            solver,
            axis,
            moving,
            leaf_length: spec.leaf_length(),
            name: name.to_string(),
        })
    }

    /// The hinge's rotation axis.
    pub fn axis(&self) -> HingeAxis {
        self.axis
    }

    /// The underlying solver (for its state and report).
    pub fn solver(&self) -> &Solver {
        &self.solver
    }

    /// Back to the undeformed hinge.
    pub fn reset(&mut self) {
        let structure = self.solver.structure().clone();
        let options = *self.solver.options();
        self.solver = Solver::new(structure, options).expect("the structure was accepted before");
    }

    /// Solves the hinge at rotation `theta` (rad), continuing from the last solution.
    pub fn solve_at(&mut self, theta: f64) -> Result<HingeSample, HingeError> {
        let k = axis_index(self.axis);
        let mut actions = self.solver.structure().zero_actions();
        actions.prescribed[1][3 + k] = theta;
        self.solver
            .solve(&actions)
            .map_err(|source| HingeError::Solve {
                name: self.name.clone(),
                source,
            })?;
        Ok(self.sample(theta))
    }

    fn sample(&self, theta: f64) -> HingeSample {
        let state = self.solver.state();
        let pose = state.bodies[self.moving.0];
        let origin = self.solver.structure().bodies[self.moving.0].origin;
        let eps = pose.position - origin;
        let psi = rotation::log(&pose.rotation);
        let k = axis_index(self.axis);
        let others: Vec<usize> = (0..3).filter(|&i| i != k).collect();
        let members: Vec<usize> = (0..self.solver.structure().members.len()).collect();
        let stress = peak_stress(&self.solver, &members);
        HingeSample {
            theta,
            eps: eps.into(),
            parasitic: [psi[others[0]], psi[others[1]]],
            moment: state.multipliers[0],
            stress,
        }
    }
}

/// Adds `leaf` of a hinge to `structure` as a member from body `base` to body `moving`:
/// `place` takes a point of the hinge frame to the global frame (m), `rotation` turns the
/// hinge frame's directions into global ones. The member is the leaf's rectangle of
/// `material`, with its outer fibre at the rectangle's corners.
pub fn add_leaf(
    structure: &mut Structure,
    base: BodyId,
    moving: BodyId,
    leaf: &Leaf,
    material: &MaterialSpec,
    rotation: &Matrix3<f64>,
    place: impl Fn(&Vector3<f64>) -> Vector3<f64>,
) -> Result<MemberId, StructureError> {
    structure.add_member(
        base,
        place(&leaf.start),
        moving,
        place(&leaf.end),
        rotation * leaf.thickness_direction,
        Section::rectangle(leaf.width, leaf.thickness),
        material.youngs_modulus,
        material.shear_modulus(),
        (0.5 * leaf.width, 0.5 * leaf.thickness),
        None,
    )
}

/// Peak stress (Pa) over the stations of `members`: axial plus bending about both section
/// axes at the outer fibre, the conservative corner value of a rectangle.
pub fn peak_stress(solver: &Solver, members: &[usize]) -> f64 {
    /// Members integrated side by side (the result is the same as one by one).
    const LANES: usize = 4;
    let state = solver.state();
    let mut stress: f64 = 0.0;
    for chunk in members.chunks(LANES) {
        // a short chunk repeats its last member in the spare lanes
        let pick = |l: usize| chunk[l.min(chunk.len() - 1)];
        let rods = std::array::from_fn(|l| &solver.structure().members[pick(l)].rod);
        let w = std::array::from_fn(|l| state.member_forces[pick(l)]);
        let stations: [Vec<Station>; LANES] = stations_lanes(rods, 32, &w);
        for (&m, stations) in chunk.iter().zip(stations) {
            let member = &solver.structure().members[m];
            let (hy, hz) = member.half_extent;
            for s in stations {
                let sigma = s.force_local.x.abs() / member.section.area
                    + s.moment_local.y.abs() * hz / member.section.iy
                    + s.moment_local.z.abs() * hy / member.section.iz;
                stress = stress.max(sigma);
            }
        }
    }
    stress
}
