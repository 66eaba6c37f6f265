//! A structure of rigid bodies joined by flexible members: what the solver solves.
//!
//! Every point where members meet is a body: a plain node is a rigid body with one
//! attachment point. A body has 6 DOF: the position of its reference point and its
//! rotation from the initial orientation (body frames start aligned with the global frame).

use crate::rod::Rod;
use crate::section::{Section, Stiffness};
use nalgebra::{Matrix3, Matrix6, SymmetricEigen, Vector3, Vector6};

/// Shortest member accepted, m: a shorter one is taken as two coincident points.
pub const MIN_MEMBER_LENGTH: f64 = 1e-12;

/// Relative precision a member's length must be known to from its end coordinates. The
/// solver converges positions to 1e-12 of the member length, so a length already
/// uncertain by more than 1e-6 of itself (coordinates a million times larger than the
/// member, to within rounding) is not a structure worth solving.
pub const LENGTH_PRECISION: f64 = 1e-6;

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

/// A prismatic joint between two bodies: body `b` may slide relative to body `a` along
/// the third column of `axes` (turning with `a`); the other two relative translations
/// and the three relative rotations are held. Its travel is either held to the value of
/// [`Actions::sliders`] (an actuator at a set-point) or free, carrying no axial force (an
/// actuator that follows the mechanism).
#[derive(Debug, Clone)]
pub struct Slider {
    /// The body the slide is fixed to.
    pub a: BodyId,
    /// The sliding body.
    pub b: BodyId,
    /// Axes of the joint in the initial configuration (columns, global; the third is
    /// the slide axis); they turn with body `a`.
    pub axes: Matrix3<f64>,
    /// Reference point of `b` relative to that of `a` at zero travel, initial
    /// configuration, global, m.
    pub offset: Vector3<f64>,
    /// Whether the travel is held (to [`Actions::sliders`]) or free.
    pub held: bool,
}

/// Index of a slider in a [`Structure`].
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct SliderId(pub usize);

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
    /// Per slider: its travel along its axis, m (ignored for a free slider).
    pub sliders: Vec<f64>,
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
    /// Prismatic joints between bodies.
    pub sliders: Vec<Slider>,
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
    /// The coordinates are so large that the member's length is lost to their rounding.
    #[error(
        "member from {from:?} to {to:?}: its length {length:e} m is not resolved by coordinates of magnitude {magnitude:e} m, whose rounding is {rounding:e} m; the coordinates are too large relative to the member length (place the structure nearer the origin)"
    )]
    LengthLostToRounding {
        /// Start point, m.
        from: [f64; 3],
        /// End point, m.
        to: [f64; 3],
        /// The length computed from them, m (0 when it is lost entirely).
        length: f64,
        /// The largest coordinate magnitude, m.
        magnitude: f64,
        /// The rounding of a coordinate of that magnitude, m.
        rounding: f64,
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
        let magnitude = from.amax().max(to.amax());
        let rounding = magnitude * f64::EPSILON;
        // a length known to worse than LENGTH_PRECISION of itself, or coordinates whose
        // rounding exceeds the shortest member (so a zero length may be rounding's), are
        // the coordinates' fault, not the member's
        let lost = if length > MIN_MEMBER_LENGTH {
            rounding > LENGTH_PRECISION * length
        } else {
            rounding >= MIN_MEMBER_LENGTH
        };
        if magnitude.is_finite() && lost {
            return Err(StructureError::LengthLostToRounding {
                from: from.into(),
                to: to.into(),
                length,
                magnitude,
                rounding,
            });
        }
        if !(length.is_finite() && length > MIN_MEMBER_LENGTH) {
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

    /// Adds a prismatic joint letting body `b` slide relative to body `a` along the third
    /// column of `axes` (global, initial; the columns must be orthonormal), its travel
    /// held to [`Actions::sliders`] when `held`, else free.
    pub fn add_slider(&mut self, a: BodyId, b: BodyId, axes: Matrix3<f64>, held: bool) -> SliderId {
        let offset = self.bodies[b.0].origin - self.bodies[a.0].origin;
        self.sliders.push(Slider {
            a,
            b,
            axes,
            offset,
            held,
        });
        SliderId(self.sliders.len() - 1)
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
            sliders: vec![0.0; self.sliders.len()],
        }
    }
}

/// A rigid motion of part of a structure that no support or prescribed DOF resists.
#[derive(Debug, Clone, PartialEq)]
pub struct FreeMotion {
    /// The body that moves most in it.
    pub body: BodyId,
    /// Translation of that body's reference point, unit-free direction (global).
    pub translation: [f64; 3],
    /// Rotation, unit-free direction (global axes).
    pub rotation: [f64; 3],
    /// A body whose reference point stays put in the motion (the pivot of a rotation),
    /// if the motion has one.
    pub pivot: Option<BodyId>,
}

impl Structure {
    /// The free motion in words, e.g. "rotate about (0, 1, 0) through the reference
    /// point of body 'root'" or "translate along (1, 0, 0)".
    pub fn describe(&self, motion: &FreeMotion) -> String {
        let show = |v: [f64; 3]| {
            let v = v.map(|c| (c * 1e3).round() / 1e3 + 0.0);
            format!("({}, {}, {})", v[0], v[1], v[2])
        };
        let t = Vector3::from(motion.translation).norm();
        let r = Vector3::from(motion.rotation).norm();
        match motion.pivot {
            Some(p) if r >= 1e-3 => format!(
                "rotate about {} through the reference point of body '{}'",
                show(motion.rotation),
                self.bodies[p.0].name
            ),
            _ if r < 1e-3 => format!("translate along {}", show(motion.translation)),
            _ if t < 1e-3 => format!("rotate about {}", show(motion.rotation)),
            _ => format!(
                "translate along {} while rotating about {}",
                show(motion.translation),
                show(motion.rotation)
            ),
        }
    }

    /// A rigid motion that the constraints leave free, if any: bodies joined by members
    /// move as one (a member is stiff in all six DOF), so each group of joined bodies
    /// needs constraints that hold all six of its rigid motions. Judged on the initial
    /// configuration, from the structure alone: no numbers of a solve enter it.
    pub fn free_motion(&self) -> Option<FreeMotion> {
        let nb = self.bodies.len();
        // groups of bodies joined by members (union–find)
        let mut group: Vec<usize> = (0..nb).collect();
        fn root(group: &mut [usize], mut b: usize) -> usize {
            while group[b] != b {
                group[b] = group[group[b]];
                b = group[b];
            }
            b
        }
        for m in &self.members {
            let (a, b) = (m.start.body.0, m.end.body.0);
            if a < nb && b < nb {
                let (ra, rb) = (root(&mut group, a), root(&mut group, b));
                group[ra] = rb;
            }
        }
        // a held slider joins its bodies rigidly; a free one leaves the travel to the
        // rest of the structure, so its bodies stay apart here (conservative)
        for sl in self.sliders.iter().filter(|s| s.held) {
            let (a, b) = (sl.a.0, sl.b.0);
            if a < nb && b < nb {
                let (ra, rb) = (root(&mut group, a), root(&mut group, b));
                group[ra] = rb;
            }
        }
        let roots: Vec<usize> = (0..nb).map(|b| root(&mut group, b)).collect();
        let mut seen = vec![false; nb];
        for first in 0..nb {
            let r = roots[first];
            if seen[r] {
                continue;
            }
            seen[r] = true;
            let members: Vec<usize> = (0..nb).filter(|&b| roots[b] == r).collect();
            // rotations are scaled by the group's size, so both halves of a motion are
            // lengths and the rank test is independent of units
            let centre = members
                .iter()
                .fold(Vector3::zeros(), |c, &b| c + self.bodies[b].origin)
                / members.len() as f64;
            let size = members
                .iter()
                .map(|&b| (self.bodies[b].origin - centre).norm())
                .chain(
                    self.members
                        .iter()
                        .filter(|m| roots[m.start.body.0] == r)
                        .map(|m| m.rod.length),
                )
                .fold(0.0f64, f64::max)
                .max(f64::MIN_POSITIVE);
            let mut normal = Matrix6::<f64>::zeros();
            for c in &self.constraints {
                let b = c.body.0;
                if b >= nb || roots[b] != r {
                    continue;
                }
                let arm = (self.bodies[b].origin - centre) / size;
                for k in 0..6 {
                    if !c.dofs[k] {
                        continue;
                    }
                    let row = if k < 3 {
                        let a = c.axes.column(k).into_owned();
                        let w = arm.cross(&a);
                        Vector6::new(a.x, a.y, a.z, w.x, w.y, w.z)
                    } else {
                        let mut e = Vector6::zeros();
                        e[k] = 1.0;
                        e
                    };
                    normal += row * row.transpose();
                }
            }
            let eigen = SymmetricEigen::new(normal);
            let (i, smallest) = eigen.eigenvalues.iter().copied().enumerate().fold(
                (0, f64::INFINITY),
                |best, (i, v)| if v < best.1 { (i, v) } else { best },
            );
            // a held set spans all six motions with eigenvalues of order one (unit rows);
            // a missing one leaves an eigenvalue at round-off
            if smallest > 1e-9 {
                continue;
            }
            let v = eigen.eigenvectors.column(i).into_owned();
            let t = Vector3::new(v[0], v[1], v[2]);
            let w = Vector3::new(v[3], v[4], v[5]);
            let motion = |b: usize| t + w.cross(&((self.bodies[b].origin - centre) / size));
            let body = members
                .iter()
                .copied()
                .max_by(|&a, &b| motion(a).norm().total_cmp(&motion(b).norm()))
                .unwrap_or(first);
            let translation = motion(body);
            let scale = translation.norm().max(w.norm());
            let pivot = members
                .iter()
                .copied()
                .min_by(|&a, &b| motion(a).norm().total_cmp(&motion(b).norm()))
                .filter(|&b| motion(b).norm() <= 1e-9 * scale);
            return Some(FreeMotion {
                body: BodyId(body),
                translation: (translation / scale).into(),
                rotation: (w / scale).into(),
                pivot: pivot.map(BodyId),
            });
        }
        None
    }

    /// The largest ratio of a member's stiffnesses, max(EA·L², EIy, EIz, GJ) /
    /// min(EIy, EIz, GJ), and the member with it: how far apart the responses are that
    /// the solver's tangent must resolve at once (`None` without members).
    pub fn stiffness_ratio(&self) -> Option<(MemberId, f64)> {
        self.members
            .iter()
            .enumerate()
            .map(|(i, m)| {
                let k = &m.stiffness;
                let l = m.rod.length;
                let high = (k.ea * l * l).max(k.eiy).max(k.eiz).max(k.gj);
                let low = k.eiy.min(k.eiz).min(k.gj);
                (MemberId(i), high / low)
            })
            .max_by(|a, b| a.1.total_cmp(&b.1))
    }

    /// The size of the structure, m: the largest distance of a body's reference point or
    /// a member end from the first body's, or the longest member.
    pub fn extent(&self) -> f64 {
        let Some(first) = self.bodies.first() else {
            return 0.0;
        };
        let points = self
            .bodies
            .iter()
            .map(|b| b.origin)
            .chain(self.members.iter().flat_map(|m| {
                [
                    self.bodies[m.start.body.0].origin + m.start.offset,
                    self.bodies[m.end.body.0].origin + m.end.offset,
                ]
            }));
        points
            .map(|p| (p - first.origin).norm())
            .chain(self.members.iter().map(|m| m.rod.length))
            .fold(0.0f64, f64::max)
    }
}
