//! A structure of rigid bodies joined by flexible members: what the solver solves.
//!
//! Every point where members meet is a body: a plain node is a rigid body with one
//! attachment point. A body has 6 DOF: the position of its reference point and its
//! rotation from the initial orientation (body frames start aligned with the global frame).

use crate::rod::Rod;
use crate::section::{Section, Stiffness};
use nalgebra::{Matrix3, Vector3};

/// Index of a body in a [`Structure`].
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct BodyId(pub usize);

/// Index of a member in a [`Structure`].
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct MemberId(pub usize);

/// Index of a constraint in a [`Structure`].
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct ConstraintId(pub usize);

/// Index of a load in a [`Structure`].
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct LoadId(pub usize);

/// A rigid body (or a node): its reference point in the initial configuration, m.
#[derive(Debug, Clone)]
pub struct Body {
    /// Reference point, initial position, m.
    pub origin: Vector3<f64>,
    /// A name for messages.
    pub name: String,
}

/// Where a member end is fixed to a body.
#[derive(Debug, Clone, Copy)]
pub struct Attachment {
    /// The body.
    pub body: BodyId,
    /// The attachment point relative to the body's reference point, in the body frame, m.
    pub offset: Vector3<f64>,
}

/// A straight flexible member between two bodies.
#[derive(Debug, Clone)]
pub struct Member {
    /// Start (s = 0).
    pub start: Attachment,
    /// End (s = L).
    pub end: Attachment,
    /// Initial local frame: columns local x (start → end), y, z (section axes), global.
    pub frame: Matrix3<f64>,
    /// The rod equations of the member.
    pub rod: Rod,
    /// The stiffnesses.
    pub stiffness: Stiffness,
    /// Section (for stresses).
    pub section: Section,
    /// Young's modulus, Pa (for stresses).
    pub youngs_modulus: f64,
    /// Integration segments; `None` lets the solver choose and refine.
    pub segments: Option<usize>,
    /// Half-extents of the section along local y and z, m (outer fibre for stresses).
    pub half_extent: (f64, f64),
}

/// Which DOF of a body a constraint holds; the values are set per solve in [`Actions`].
///
/// Translations are the displacement of the reference point (global components).
/// Rotations are components of the body's rotation vector ψ = log(R) (global axes):
/// with all three held the rotation is exactly exp(ψ); with some held, those components
/// of ψ are held and the others are free (a reaction moment along the constraint normal).
#[derive(Debug, Clone)]
pub struct Constraint {
    /// The body.
    pub body: BodyId,
    /// Held DOF: ux, uy, uz, rx, ry, rz.
    pub dofs: [bool; 6],
    /// Axes of the translation components (columns, global): identity for global
    /// components; e.g. an actuator slides along the third column of its frame.
    pub axes: Matrix3<f64>,
}

/// A dead load on a body: fixed global direction and magnitude per solve (values in [`Actions`]).
#[derive(Debug, Clone)]
pub struct Load {
    /// The body.
    pub body: BodyId,
    /// Point of application relative to the body's reference point, body frame, m.
    pub offset: Vector3<f64>,
}

/// The loads and prescribed values of one solve, matched by index to the structure's
/// loads and constraints. The solver moves linearly from one `Actions` to the next.
#[derive(Debug, Clone, PartialEq)]
pub struct Actions {
    /// Per load: force (N) and moment (N m), global components.
    pub loads: Vec<(Vector3<f64>, Vector3<f64>)>,
    /// Per constraint: displacement (m) and rotation vector (rad) of the held DOF
    /// (the values of free DOF are ignored).
    pub prescribed: Vec<[f64; 6]>,
}

/// A structure to solve.
#[derive(Debug, Clone, Default)]
pub struct Structure {
    /// Bodies and nodes.
    pub bodies: Vec<Body>,
    /// Flexible members.
    pub members: Vec<Member>,
    /// Supports and prescribed motions.
    pub constraints: Vec<Constraint>,
    /// Dead loads.
    pub loads: Vec<Load>,
}

/// A structure that cannot be built.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum StructureError {
    /// Zero or non-finite length.
    #[error("member from {from:?} to {to:?} has zero or non-finite length")]
    ZeroLength {
        /// Start point, m.
        from: [f64; 3],
        /// End point, m.
        to: [f64; 3],
    },
    /// Section orientation parallel to the member.
    #[error("the section's local z direction {z:?} is parallel to the member axis or not finite")]
    BadOrientation {
        /// The given direction.
        z: [f64; 3],
    },
    /// A section property or modulus that is not positive and finite.
    #[error("{what} must be positive and finite, got {value}")]
    NotPositive {
        /// The property.
        what: &'static str,
        /// The value.
        value: f64,
    },
}

impl Structure {
    /// An empty structure.
    pub fn new() -> Self {
        Structure::default()
    }

    /// Adds a body (or node) with reference point `origin` (m).
    pub fn add_body(&mut self, origin: Vector3<f64>, name: impl Into<String>) -> BodyId {
        self.bodies.push(Body {
            origin,
            name: name.into(),
        });
        BodyId(self.bodies.len() - 1)
    }

    /// Adds a straight member from the global point `from` on body `a` to `to` on body `b`
    /// (both in the initial configuration, m); `z` is the direction of the section's local z.
    #[allow(clippy::too_many_arguments)]
    pub fn add_member(
        &mut self,
        a: BodyId,
        from: Vector3<f64>,
        b: BodyId,
        to: Vector3<f64>,
        z: Vector3<f64>,
        section: Section,
        youngs_modulus: f64,
        shear_modulus: f64,
        half_extent: (f64, f64),
        segments: Option<usize>,
    ) -> Result<MemberId, StructureError> {
        let axis = to - from;
        let length = axis.norm();
        if !(length.is_finite() && length > 1e-12) {
            return Err(StructureError::ZeroLength {
                from: from.into(),
                to: to.into(),
            });
        }
        for (what, value) in [
            ("area A", section.area),
            ("Iy", section.iy),
            ("Iz", section.iz),
            ("torsion constant J", section.j),
            ("Young's modulus E", youngs_modulus),
            ("shear modulus G", shear_modulus),
        ] {
            if !(value.is_finite() && value > 0.0) {
                return Err(StructureError::NotPositive { what, value });
            }
        }
        let x = axis / length;
        let zp = z - x * x.dot(&z);
        if !(zp.norm().is_finite() && zp.norm() > 1e-9 * z.norm()) {
            return Err(StructureError::BadOrientation { z: z.into() });
        }
        let zz = zp.normalize();
        let y = zz.cross(&x);
        let stiffness = Stiffness {
            ea: youngs_modulus * section.area,
            gj: shear_modulus * section.j,
            eiy: youngs_modulus * section.iy,
            eiz: youngs_modulus * section.iz,
        };
        let oa = self.bodies[a.0].origin;
        let ob = self.bodies[b.0].origin;
        self.members.push(Member {
            start: Attachment {
                body: a,
                offset: from - oa,
            },
            end: Attachment {
                body: b,
                offset: to - ob,
            },
            frame: Matrix3::from_columns(&[x, y, zz]),
            rod: Rod::new(length, &stiffness),
            stiffness,
            section,
            youngs_modulus,
            segments,
            half_extent,
        });
        Ok(MemberId(self.members.len() - 1))
    }

    /// Holds the DOF `dofs` (ux, uy, uz, rx, ry, rz) of body `body`.
    pub fn add_constraint(&mut self, body: BodyId, dofs: [bool; 6]) -> ConstraintId {
        self.add_constraint_along(body, dofs, Matrix3::identity())
    }

    /// Holds the DOF `dofs` of body `body` with the translation components taken along the
    /// columns of the rotation `axes` (the rotation components stay global).
    pub fn add_constraint_along(
        &mut self,
        body: BodyId,
        dofs: [bool; 6],
        axes: Matrix3<f64>,
    ) -> ConstraintId {
        self.constraints.push(Constraint { body, dofs, axes });
        ConstraintId(self.constraints.len() - 1)
    }

    /// Adds a dead load on `body` at `offset` from its reference point (m).
    pub fn add_load(&mut self, body: BodyId, offset: Vector3<f64>) -> LoadId {
        self.loads.push(Load { body, offset });
        LoadId(self.loads.len() - 1)
    }

    /// Actions with every load and prescribed value zero.
    pub fn zero_actions(&self) -> Actions {
        Actions {
            loads: vec![(Vector3::zeros(), Vector3::zeros()); self.loads.len()],
            prescribed: vec![[0.0; 6]; self.constraints.len()],
        }
    }
}
