//! The geometry file: one TOML document describing a whole six-arm flexure
//! manipulator, its serde schema, validation, and the quantities derived from it.
//!
//! Every later step (hinge sweeps, fits, code generation, the reference model,
//! calibration) reads the same file, so this module is the single place where
//! the file is parsed and checked. Downstream code receives a [`Geometry`],
//! which can only be obtained through validation, and never re-checks it; code
//! that must also record which file it came from (the generated crate's
//! `GEOMETRY_HASH`) reads it with [`GeometryFile::read`], which hashes the same
//! bytes it validates.
//!
//! # Units
//! SI throughout: metres, radians, pascals. The single exception is
//! [`HingeSpec::crossing_angle_deg`], whose key ends in `_deg` because a
//! crossing angle is far easier to read in degrees.
//!
//! # Frames and conventions
//! * **Global frame**: mirror centre at the origin, mirror normal (and laser)
//!   along +z in the neutral pose.
//! * **Arm frame** of arm *i*: `R_i = [x_i y_i z_i]` (columns), `z_i` the
//!   arm's axis (the actuation direction) pointing toward the mirror,
//!   `y_i = z_i × x_i`. Arm-local z = 0 is the base point `b_i` (the actuator
//!   output when the actuator is first); the attachment point `p_i` on the mirror
//!   is at arm-local z = the arm's length ([`ArmLayout::length`]).
//! * **Chain** of an arm in general: see [`ArmLayout`]: in its base frame
//!   `J1(q1)·Tz(l1)·…·J6(q6)·Tz(l6)`, the joints in sequence order, from the first
//!   joint's place b_i + l0·z_i. For the reference topology (actuator first):
//!   `T_i(q) = [R_i', b_i'] · Tz(r + l1) · X(θ1) · Tz(l2) ·
//!   Y(θ2) · Tz(l3) · Rz(θ3) · Tz(l4) · X(θ4) · Tz(l5) · Y(θ5) · Tz(l6) ·
//!   [R_iᵀ, −R_iᵀ p_i]`, where `[R_i', b_i']` is the *actuator mounting* frame
//!   ([`ArmPlacement::base_rotation`], [`ArmPlacement::base`]) and the last
//!   factor uses the *nominal* frame ([`ArmPlacement::rotation`],
//!   [`ArmPlacement::attachment`]): mounting errors move the actuator, not the
//!   attachment on the mirror. With zero offsets `T_i(0)` is the identity.
//! * **Mounting offsets** (calibration parameters):
//!   `b_i' = b_i + dz·z_i` (nominal `z_i`) and
//!   `R_i' = R_i · Rx(mount_rx) · Ry(mount_ry)`, i.e. intrinsic rotations of the
//!   actuator frame about its own origin `b_i'`, first about the local x, then
//!   about the (once rotated) local y.
//! * **Hinge frame** of every hinge type: origin at the centre of the base clamp (the
//!   clamp nearer the actuator), z along the arm (clamp-to-clamp height), x the
//!   rotation axis (the leaf-width direction, normal to the plane of the X),
//!   y = z × x. An x-hinge's frame is the arm frame translated to the base clamp;
//!   a y-hinge's frame is additionally rotated by **Rz(+90°)** about the arm's z,
//!   so hinge x → arm y, hinge y → arm −x, hinge z → arm z. A pivot shift
//!   `ε_hinge` measured in the hinge frame is therefore `Rz(+90°)·ε_hinge` in the
//!   arm frame ([`ArmHinge::rotation`]); a positive hinge rotation is a positive
//!   rotation about the arm's x (x-hinge) or y (y-hinge).
//! * **Indices** in key paths are 0-based (`arms[3]` is the fourth `[[arms]]`
//!   entry, the paper's arm 4); messages also give the 1-based arm number.

mod error;
mod file;
mod hash;
mod keypath;
mod layout;
mod mirror;
mod placement;
mod spec;
mod validate;

use std::collections::BTreeMap;
use std::path::Path;

pub use crate::input::MAX_FILE_BYTES;
pub use error::{GeometryError, Location};
pub use file::GeometryFile;
pub use hash::fnv1a64;
pub use layout::{ArmJoint, ArmLayout, JointKind, MIN_SCREW_CONDITION};
pub use placement::{ArmHinge, ArmPlacement, TorsionPlacement};
pub use spec::{
    ArmElementKind, ArmElementSpec, ArmLayoutSpec, ArmSpec, FitSpec, GeometrySpec, HingeAxis,
    HingeSpec, HingeType, Leaf, LeafRole, MaterialSpec, MeasurementSpec, MirrorSpec,
    TorsionLinkSpec, WorkspaceSpec,
};

use keypath::{Seg, display_path, field_named_in, path_at, span_of, syntax_error};

/// Number of arms of the manipulator (a six-DOF parallel mechanism has six).
pub const ARM_COUNT: usize = 6;

/// Tolerance on the orthonormality of an arm frame as written in the file
/// (dimensionless): |x|, |z| within this of 1 and |x·z| below it.
pub const FRAME_TOLERANCE: f64 = 1e-9;

/// Most sweep samples a `[fit] points` may ask for (odd, like every accepted value):
/// the same bound as `flexfit hinge --points`. Each sample is a solve of the hinge and
/// the fit's least-squares matrix grows with the count, so a larger value is a typo
/// (it would run for days or exhaust memory), not a finer fit.
pub const MAX_FIT_POINTS: usize = 100_001;

/// Most elements an `[arm] sequence` may have. The topology has five joints; 64 leaves
/// room for any number of spacers anyone would draw between them.
pub const MAX_ARM_ELEMENTS: usize = 64;

/// Largest length, width, height, thickness, coordinate or offset a geometry file may
/// give, m. The manipulators this crate models are centimetres across; a value beyond
/// 10 m is a mistake, and far beyond it sums along an arm lose the other parts to
/// rounding (1e300 + 0.01 − 1e300 = 0).
pub const MAX_LENGTH: f64 = 10.0;

/// Smallest length, width, height or thickness a geometry file may give, m (1 µm). A
/// thinner leaf is not a machined flexure, and the solver's tangent cannot resolve the
/// stiffness ratios of a much thinner one.
pub const MIN_LENGTH: f64 = 1e-6;

/// Largest Young's modulus a geometry file may give, Pa (10 TPa; diamond has 1.2 TPa).
pub const MAX_YOUNGS_MODULUS: f64 = 1e13;

/// Highest polynomial degree `[fit] max_degree` may allow: what the kinematics crate's
/// pivot-shift polynomials hold (its `MAX_TERMS` = 16 coefficients, degree 15; a test
/// of the fitter checks that the two agree), so that a geometry that validates can
/// always be generated.
pub const MAX_FIT_DEGREE_CAP: usize = 15;

/// A validated manipulator geometry.
///
/// Obtainable only through validation ([`Geometry::new`], [`Geometry::from_str`],
/// [`Geometry::from_path`]), so every value in it satisfies the checks listed
/// on [`Geometry::new`]. Derived quantities are computed once, here.
#[derive(Debug, Clone, PartialEq)]
pub struct Geometry {
    spec: GeometrySpec,
    layouts: [ArmLayout; ARM_COUNT],
    arms: [ArmPlacement; ARM_COUNT],
}

/// The joints of `layout` in words, e.g. `actuator hinge(x) hinge(y) torsion_link …`.
fn describe_joints(layout: &ArmLayout) -> String {
    layout
        .joints
        .iter()
        .map(|j| match &j.kind {
            JointKind::Actuator => "actuator",
            JointKind::TorsionLink => "torsion_link",
            JointKind::Hinge {
                axis: HingeAxis::X, ..
            } => "hinge(x)",
            JointKind::Hinge {
                axis: HingeAxis::Y, ..
            } => "hinge(y)",
        })
        .collect::<Vec<_>>()
        .join(" ")
}

/// Name used in messages for geometries validated from memory.
const IN_MEMORY: &str = "<in-memory geometry>";

impl Geometry {
    /// Reads and validates the geometry file at `path`. Messages name the
    /// file as given.
    ///
    /// # Errors
    /// As [`GeometryFile::read`], which also gives the hash of the file's bytes.
    pub fn from_path(path: &Path) -> Result<Geometry, GeometryError> {
        GeometryFile::read(path).map(|f| f.geometry)
    }

    /// Parses and validates geometry TOML `text`; `name` (usually the file
    /// name) prefixes every error message.
    ///
    /// # Errors
    /// [`GeometryError::Syntax`] for malformed TOML, [`GeometryError::Schema`]
    /// for an unknown, missing or mistyped key, [`GeometryError::Invalid`]
    /// for a value failing the checks of [`Geometry::new`]; each with the key
    /// path and line:column.
    pub fn from_str(text: &str, name: &str) -> Result<Geometry, GeometryError> {
        // Parse once without serde to get the spanned document: it turns
        // toml's byte spans into key paths and validation key paths into
        // line:column.
        let doc = match toml::de::DeTable::parse(text) {
            Ok(doc) => doc,
            Err(e) => return Err(syntax_error(text, name, &e)),
        };
        let spec: GeometrySpec = toml::from_str(text).map_err(|e| {
            let mut path = e
                .span()
                .map(|s| path_at(doc.get_ref(), s.start))
                .unwrap_or_default();
            // serde reports a missing or unknown key on the enclosing table;
            // name the key itself.
            if let Some(field) = field_named_in(e.message())
                && path.last() != Some(&Seg::Key(field.clone()))
            {
                path.push(Seg::Key(field));
            }
            GeometryError::Schema {
                file: name.to_owned(),
                path: display_path(&path),
                location: e.span().map(|s| Location::of_offset(text, s.start)),
                message: e.message().trim().to_owned(),
            }
        })?;
        Geometry::validate(spec).map_err(|issue| GeometryError::Invalid {
            file: name.to_owned(),
            location: span_of(doc.get_ref(), &issue.path)
                .map(|s| Location::of_offset(text, s.start)),
            path: display_path(&issue.path),
            message: issue.message,
        })
    }

    /// Validates a spec built or edited in memory (e.g. a calibrated copy).
    ///
    /// Checks: every length, width, thickness, section property and modulus
    /// finite and > 0; lengths, widths, heights and thicknesses in
    /// [[`MIN_LENGTH`], [`MAX_LENGTH`]] m, areas and second moments within the
    /// squares and fourth powers of those bounds, every coordinate, offset and
    /// measurement length at most [`MAX_LENGTH`] m in magnitude, Young's modulus
    /// at most [`MAX_YOUNGS_MODULUS`]; at most [`MAX_ARM_ELEMENTS`] elements in
    /// the arm; ν in (−1, 0.5); crossing angle in (0°, 180°); crossing
    /// fraction in (0, 1); gap > 0 and ≥ the leaf thickness; thickness below
    /// both leaf widths and at most a tenth of the leaf length (slender
    /// leaves), and exactly the keys of the hinge's type; every hinge type used
    /// and every used type defined; per arm one actuator and five rotational
    /// joints whose screws are independent at the neutral pose (condition at
    /// least [`MIN_SCREW_CONDITION`]); exactly six arms; each frame orthonormal to
    /// [`FRAME_TOLERANCE`] and, if `y` is given, right-handed; an explicit
    /// base within 10 % of the arm length of p_i − L·z_i (catches unit slips);
    /// offsets finite; workspace half-ranges > 0; fit range in (0, π/2),
    /// points odd and in 3..=[`MAX_FIT_POINTS`], max_error > 0, max_degree in
    /// 1..=[`MAX_FIT_DEGREE_CAP`] and < points; measurement l1 > 0, l2 > l1,
    /// PSD half-size > 0, noises and encoder resolution ≥ 0, all finite.
    ///
    /// # Errors
    /// [`GeometryError::Invalid`] naming the first offending key (no
    /// location: there is no file).
    pub fn new(spec: GeometrySpec) -> Result<Geometry, GeometryError> {
        Geometry::validate(spec).map_err(|issue| GeometryError::Invalid {
            file: IN_MEMORY.to_owned(),
            path: display_path(&issue.path),
            location: None,
            message: issue.message,
        })
    }

    /// The file contents this geometry was validated from (or built with).
    pub fn spec(&self) -> &GeometrySpec {
        &self.spec
    }

    /// Gives the spec back, e.g. to edit it and validate it again.
    pub fn into_spec(self) -> GeometrySpec {
        self.spec
    }

    /// The default material (`[material]`).
    pub fn material(&self) -> &MaterialSpec {
        &self.spec.material
    }

    /// All hinge types by name, in name order.
    pub fn hinge_types(&self) -> &BTreeMap<String, HingeSpec> {
        &self.spec.hinge
    }

    /// The hinge type `name`, if defined.
    pub fn hinge(&self, name: &str) -> Option<&HingeSpec> {
        self.spec.hinge.get(name)
    }

    /// The material of hinge type `name`'s leaves: its override or
    /// `[material]`. `None` if no such hinge type.
    pub fn hinge_material(&self, name: &str) -> Option<&MaterialSpec> {
        self.hinge(name)
            .map(|h| h.material.as_ref().unwrap_or(&self.spec.material))
    }

    /// The torsion link (`[torsion_link]`).
    pub fn torsion_link(&self) -> &TorsionLinkSpec {
        &self.spec.torsion_link
    }

    /// The torsion link's material: its override or `[material]`.
    pub fn torsion_link_material(&self) -> &MaterialSpec {
        self.spec
            .torsion_link
            .material
            .as_ref()
            .unwrap_or(&self.spec.material)
    }

    /// The validated layout of arm `i` (0…5): its six joints, chain lengths and
    /// hinges.
    ///
    /// # Panics
    /// If `i` ≥ [`ARM_COUNT`].
    pub fn arm_layout(&self, i: usize) -> &ArmLayout {
        &self.layouts[i]
    }

    /// The six arms' layouts, in arm order.
    pub fn arm_layouts(&self) -> &[ArmLayout; ARM_COUNT] {
        &self.layouts
    }

    /// Whether every arm has the same layout (no `[[arms]] sequence` differs from
    /// `[arm] sequence`): then the single-arm accessors ([`Geometry::arm_hinges`],
    /// [`Geometry::chain_lengths`], [`Geometry::torsion_placement`],
    /// [`Geometry::arm_length`]) describe every arm.
    pub fn arms_share_layout(&self) -> bool {
        self.layouts.iter().all(|l| *l == self.layouts[0])
    }

    /// Whether every arm is the reference topology: the actuator first, then
    /// hinge(x), hinge(y), torsion link, hinge(x), hinge(y) (any dimensions and
    /// hinge types). The kinematic models of the fitter are wired for it only.
    pub fn is_reference_topology(&self) -> bool {
        self.layouts.iter().all(ArmLayout::is_reference_topology)
    }

    /// The first reference-topology violation: the 1-based arm number and its
    /// joints in words, e.g. `(3, "hinge(y) hinge(x) actuator torsion_link …")`.
    pub fn non_reference_arm(&self) -> Option<(usize, String)> {
        self.layouts
            .iter()
            .position(|l| !l.is_reference_topology())
            .map(|i| (i + 1, describe_joints(&self.layouts[i])))
    }

    /// The four hinges of arm 1 in chain order (TFCH1…TFCH4: x, y, x, y for the
    /// reference). Every arm's when [`Geometry::arms_share_layout`]; otherwise see
    /// [`Geometry::arm_layout`].
    pub fn arm_hinges(&self) -> &[ArmHinge; 4] {
        &self.layouts[0].hinges
    }

    /// The distinct (hinge type, axis) pairs over all arms, in first-use order (arm
    /// order, then sequence order): what the fitter must sweep and fit. The
    /// reference design gives `[("tfch", X), ("tfch", Y)]`.
    pub fn distinct_hinges(&self) -> Vec<(&str, HingeAxis)> {
        let mut out: Vec<(&str, HingeAxis)> = Vec::new();
        for h in self.layouts.iter().flat_map(|l| l.hinges.iter()) {
            let key = (h.name.as_str(), h.axis);
            if !out.contains(&key) {
                out.push(key);
            }
        }
        out
    }

    /// Where the torsion link and its joint sit along arm 1 (every arm's when
    /// [`Geometry::arms_share_layout`]).
    pub fn torsion_placement(&self) -> TorsionPlacement {
        self.layouts[0].torsion
    }

    /// Arm length L of arm 1 from the base point to the attachment point along
    /// the arm's z, m (the sum of the sequence; 0.074 for the reference; every
    /// arm's when [`Geometry::arms_share_layout`]).
    pub fn arm_length(&self) -> f64 {
        self.layouts[0].length
    }

    /// The longest arm length, m: the bound of a pose's translation.
    pub fn max_arm_length(&self) -> f64 {
        self.layouts.iter().map(|l| l.length).fold(0.0, f64::max)
    }

    /// Chain lengths `[l1, …, l6]` of arm 1's kinematic chain, m (every arm's when
    /// [`Geometry::arms_share_layout`]; see [`ArmLayout`] for the convention). For the
    /// reference topology: l1 actuator output → pivot 1, l2 pivot 1 → pivot 2, l3
    /// pivot 2 → torsion joint, l4 torsion joint → pivot 3, l5 pivot 3 → pivot 4, l6
    /// pivot 4 → attachment point. With the actuator first they sum to
    /// [`Geometry::arm_length`].
    pub fn chain_lengths(&self) -> [f64; 6] {
        self.layouts[0].chain
    }

    /// The six arm placements, in arm order 1…6 (index 0…5).
    pub fn arms(&self) -> &[ArmPlacement; ARM_COUNT] {
        &self.arms
    }

    /// The workspace (`[workspace]`).
    pub fn workspace(&self) -> &WorkspaceSpec {
        &self.spec.workspace
    }

    /// The fit settings (`[fit]`).
    pub fn fit(&self) -> &FitSpec {
        &self.spec.fit
    }

    /// The measurement set-up (`[measurement]`), if the file has one.
    pub fn measurement(&self) -> Option<&MeasurementSpec> {
        self.spec.measurement.as_ref()
    }

    /// The `[mirror]` mass properties, if the file gives them.
    pub fn mirror(&self) -> Option<&MirrorSpec> {
        self.spec.mirror.as_ref()
    }

    /// The geometry as a TOML document that [`Geometry::from_str`] reads back
    /// to an equal `Geometry`: f64 values are written in shortest round-trip
    /// form, so nothing is lost. Comments and layout of the original file
    /// are not kept (the `[arm] sequence` becomes `[[arm.sequence]]` tables).
    ///
    /// # Panics
    /// Never for a validated geometry: its spec holds only types toml can
    /// always write.
    pub fn to_toml_string(&self) -> String {
        let body = toml::to_string(&self.spec)
            // Cannot fail: the spec has only structs, finite floats, strings,
            // string-keyed maps and arrays without `None` elements.
            .expect("a validated geometry always serialises");
        format!(
            "# flexfit geometry file (SI units: m, rad, Pa; crossing_angle_deg in degrees).\n\
             # Written by flexfit; see geometry/reference.toml for the commented layout.\n\n{body}"
        )
    }
}
