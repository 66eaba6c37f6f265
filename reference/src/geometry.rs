//! The geometry file: one TOML document describing a whole six-arm flexure
//! manipulator, its serde schema, validation, and the quantities derived from it.
//!
//! Every later step (hinge sweeps, fits, code generation, the reference model,
//! calibration) reads the same file, so this module is the single place where
//! the file is parsed and checked. Downstream code receives a [`Geometry`],
//! which can only be obtained through validation, and never re-checks it.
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
//!   actuation direction pointing toward the mirror, `y_i = z_i × x_i`. Arm-local
//!   z = 0 is the actuator output (the base point `b_i`); the attachment point
//!   `p_i` on the mirror is at arm-local z = [`Geometry::arm_length`].
//! * **Chain** (issue 4): `T_i(q) = [R_i', b_i'] · Tz(r + l1) · X(θ1) · Tz(l2) ·
//!   Y(θ2) · Tz(l3) · Rz(θ3) · Tz(l4) · X(θ4) · Tz(l5) · Y(θ5) · Tz(l6) ·
//!   [R_iᵀ, −R_iᵀ p_i]`, where `[R_i', b_i']` is the *actuator mounting* frame
//!   ([`ArmPlacement::base_rotation`], [`ArmPlacement::base`]) and the last
//!   factor uses the *nominal* frame ([`ArmPlacement::rotation`],
//!   [`ArmPlacement::attachment`]): mounting errors move the actuator, not the
//!   attachment on the mirror. With zero offsets `T_i(0)` is the identity.
//! * **Mounting offsets** (calibration parameters, issue 6):
//!   `b_i' = b_i + dz·z_i` (nominal `z_i`) and
//!   `R_i' = R_i · Rx(mount_rx) · Ry(mount_ry)`, i.e. intrinsic rotations of the
//!   actuator frame about its own origin `b_i'`, first about the local x, then
//!   about the (once rotated) local y.
//! * **Hinge frame** of a TFCH: origin at the centre of the base clamp (the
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

use std::collections::BTreeMap;
use std::fmt;
use std::ops::Range;
use std::path::Path;

use nalgebra::{Matrix3, Rotation3, Vector3};
use serde::{Deserialize, Serialize};

/// Number of arms of the manipulator (a six-DOF parallel mechanism has six).
pub const ARM_COUNT: usize = 6;

/// Tolerance on the orthonormality of an arm frame as written in the file
/// (dimensionless): |x|, |z| within this of 1 and |x·z| below it.
pub const FRAME_TOLERANCE: f64 = 1e-9;

/// Largest polynomial degree a `[fit] max_degree` may ask for. The kinematics
/// crate stores the coefficients in fixed-capacity arrays, so the cap is finite.
pub const MAX_FIT_DEGREE_CAP: usize = 24;

// ---------------------------------------------------------------------------
// File schema (serde types)
// ---------------------------------------------------------------------------

/// The whole geometry file as written: the serde image of the TOML document.
///
/// It is plain data and may hold invalid values; turn it into a [`Geometry`]
/// with [`Geometry::new`] (or load a file with [`Geometry::from_path`]) to
/// validate it. Calibration edits a clone of [`Geometry::spec`] and validates
/// it again.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GeometrySpec {
    /// `[material]`: the default material of every flexible part.
    pub material: MaterialSpec,
    /// `[hinge.<name>]`: one entry per distinct TFCH type, keyed by name.
    pub hinge: BTreeMap<String, HingeSpec>,
    /// `[torsion_link]`: the torsionally compliant link in the middle of each arm.
    pub torsion_link: TorsionLinkSpec,
    /// `[arm]`: the element sequence of one arm (all six arms share it).
    pub arm: ArmLayoutSpec,
    /// `[[arms]]`: placement of the six arms, in arm order 1…6.
    pub arms: Vec<ArmSpec>,
    /// `[workspace]`: the commanded pose range.
    pub workspace: WorkspaceSpec,
    /// `[fit]`: settings of the pivot-shift sweep and polynomial fit.
    pub fit: FitSpec,
    /// `[measurement]`: the two-PSD measurement set-up (optional).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub measurement: Option<MeasurementSpec>,
}

/// An isotropic linear-elastic material.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MaterialSpec {
    /// Young's modulus E, Pa (> 0).
    pub youngs_modulus: f64,
    /// Poisson's ratio ν, dimensionless, in (−1, 0.5).
    pub poisson_ratio: f64,
}

impl MaterialSpec {
    /// Shear modulus G = E / (2 (1 + ν)), Pa.
    pub fn shear_modulus(&self) -> f64 {
        self.youngs_modulus / (2.0 * (1.0 + self.poisson_ratio))
    }
}

/// One three-flexure cross hinge (TFCH) type.
///
/// Three straight leaves of equal thickness join a base clamp to a moving
/// clamp: a centre leaf on one diagonal and two outer leaves on the other,
/// one on each side of the centre leaf along the rotation axis (hinge x). Seen
/// along x the leaves form an X whose crossing point is the pivot.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct HingeSpec {
    /// Clamp-to-clamp height H along the arm (hinge z), m.
    pub height: f64,
    /// Angle 2α between the two diagonals, degrees, in (0, 180). Each leaf is
    /// inclined by ±α to the hinge z axis.
    pub crossing_angle_deg: f64,
    /// Fraction f of the leaf length (equivalently of the height) from the base
    /// clamp at which the diagonals cross, in (0, 1). The pivot is at height f·H.
    pub crossing_fraction: f64,
    /// Leaf thickness t (in the plane of the X, normal to the leaf), m.
    pub thickness: f64,
    /// Width of the centre leaf along the rotation axis, m.
    pub centre_width: f64,
    /// Width of each of the two outer leaves along the rotation axis, m.
    pub outer_width: f64,
    /// Clear gap along the rotation axis between the centre leaf and each outer
    /// leaf, m (> 0, otherwise the two diagonals intersect at the crossing).
    pub gap: f64,
    /// Material of this hinge's leaves when it differs from `[material]`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub material: Option<MaterialSpec>,
}

/// Which leaf of a TFCH a [`Leaf`] is.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum LeafRole {
    /// The wide leaf on the rising diagonal (its top end is at +y), centred at x = 0.
    Centre,
    /// The outer leaf on the falling diagonal on the −x side.
    OuterMinusX,
    /// The outer leaf on the falling diagonal on the +x side.
    OuterPlusX,
}

/// Geometry of one leaf of a TFCH in the hinge frame (see the module docs).
///
/// The leaf is a straight rectangular strip; `start` and `end` are the ends of
/// its centre line (mid-thickness, mid-width), at the base clamp (z = 0) and
/// at the moving clamp (z = H). The solver derives the section properties
/// (A = w t, I = w t³/12, …) from `width` and `thickness`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Leaf {
    /// Which leaf this is.
    pub role: LeafRole,
    /// Centre-line end at the base clamp, hinge frame, m.
    pub start: Vector3<f64>,
    /// Centre-line end at the moving clamp, hinge frame, m.
    pub end: Vector3<f64>,
    /// Unit vector from `start` to `end` (the leaf's long axis).
    pub direction: Vector3<f64>,
    /// Unit vector of the thickness direction, `direction × x̂` (in the y–z
    /// plane, normal to the leaf). Chosen so that (`direction`,
    /// `width_direction`, `thickness_direction`) is a right-handed beam frame
    /// with the width along local y and the thickness along local z.
    pub thickness_direction: Vector3<f64>,
    /// Unit vector of the width direction: the hinge x axis.
    pub width_direction: Vector3<f64>,
    /// Free length between the clamps, L = H / cos α, m.
    pub length: f64,
    /// Leaf width along the hinge x axis, m.
    pub width: f64,
    /// Hinge-x coordinate of the leaf's width centre, m (0 for the centre leaf).
    pub width_offset: f64,
    /// Leaf thickness, m.
    pub thickness: f64,
}

impl HingeSpec {
    /// Half crossing angle α = crossing_angle_deg / 2, rad: each leaf's
    /// inclination to the hinge z axis.
    pub fn half_angle(&self) -> f64 {
        0.5 * self.crossing_angle_deg.to_radians()
    }

    /// Free leaf length between the clamps, L = H / cos α, m (= H·√2 at 90°).
    pub fn leaf_length(&self) -> f64 {
        self.height / self.half_angle().cos()
    }

    /// The pivot (crossing point of the two diagonals' centre lines projected
    /// on the y–z plane) in the hinge frame: (0, 0, f·H), m.
    pub fn pivot(&self) -> Vector3<f64> {
        Vector3::new(0.0, 0.0, self.crossing_fraction * self.height)
    }

    /// Total extent of the three leaves along the rotation axis,
    /// centre_width + 2 (gap + outer_width), m.
    pub fn total_width(&self) -> f64 {
        self.centre_width + 2.0 * (self.gap + self.outer_width)
    }

    /// Width-centre offset of the outer leaves along the rotation axis,
    /// ±(centre_width/2 + gap + outer_width/2), m (this returns the + value).
    pub fn outer_offset(&self) -> f64 {
        0.5 * self.centre_width + self.gap + 0.5 * self.outer_width
    }

    /// The three leaves in the hinge frame: `[centre, outer −x, outer +x]`.
    ///
    /// Derivation: a leaf inclined by α to z rises H over a horizontal run of
    /// H·tan α, so L = H / cos α. Both diagonals must pass through the pivot
    /// (0, 0, f·H), so the rising (centre) diagonal runs from
    /// y = −f·H·tan α at z = 0 to y = +(1 − f)·H·tan α at z = H, and the
    /// falling (outer) diagonal is its mirror image in y. The base clamp is
    /// therefore centred on y = 0, which makes the hinge-frame origin the base
    /// clamp centre for every f.
    pub fn leaves(&self) -> [Leaf; 3] {
        let alpha = self.half_angle();
        let (s, c) = alpha.sin_cos();
        let h = self.height;
        let f = self.crossing_fraction;
        let run = h * alpha.tan();
        let x_hat = Vector3::x();
        let make = |role: LeafRole, sign: f64, x: f64, width: f64| {
            // sign = +1: rising diagonal (centre); −1: falling (outer).
            let start = Vector3::new(x, -sign * f * run, 0.0);
            let end = Vector3::new(x, sign * (1.0 - f) * run, h);
            let direction = Vector3::new(0.0, sign * s, c);
            Leaf {
                role,
                start,
                end,
                direction,
                thickness_direction: direction.cross(&x_hat),
                width_direction: x_hat,
                length: self.leaf_length(),
                width,
                width_offset: x,
                thickness: self.thickness,
            }
        };
        let off = self.outer_offset();
        [
            make(LeafRole::Centre, 1.0, 0.0, self.centre_width),
            make(LeafRole::OuterMinusX, -1.0, -off, self.outer_width),
            make(LeafRole::OuterPlusX, -1.0, off, self.outer_width),
        ]
    }
}

/// The torsion link: a straight beam along the arm with an explicitly given
/// cross-section (its cross shape is not modelled leaf by leaf).
///
/// Section axes follow the usual beam convention with the member axis called
/// x: `iy` is the second moment of area for bending about the section axis
/// parallel to the arm's local x, `iz` about the one parallel to the arm's
/// local y.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TorsionLinkSpec {
    /// Length along the arm, m. The torsion joint Rz(θ3) sits at its middle.
    pub length: f64,
    /// Cross-section area A, m².
    pub area: f64,
    /// Second moment of area about the section axis parallel to arm x, m⁴.
    pub iy: f64,
    /// Second moment of area about the section axis parallel to arm y, m⁴.
    pub iz: f64,
    /// Torsion constant J, m⁴.
    pub j: f64,
    /// Material of the link when it differs from `[material]`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub material: Option<MaterialSpec>,
}

/// `[arm]`: the elements of one arm in order along its local z, from the
/// actuator output (z = 0) to the attachment point on the mirror.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ArmLayoutSpec {
    /// The element sequence. The only accepted topology is
    /// `hinge(x) hinge(y) torsion_link hinge(x) hinge(y)` with any number of
    /// rigid spacers before, between and after.
    pub sequence: Vec<ArmElementSpec>,
}

/// Kind of one element of `[arm] sequence`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ArmElementKind {
    /// A rigid spacer (`length` required).
    Spacer,
    /// A TFCH (`hinge` and `axis` required).
    Hinge,
    /// The torsion link of `[torsion_link]` (no other keys).
    TorsionLink,
}

/// Rotation axis of a hinge in the arm frame.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum HingeAxis {
    /// About the arm's local x (the hinge frame is the arm frame).
    X,
    /// About the arm's local y (hinge frame = arm frame rotated Rz(+90°)).
    Y,
}

/// One element of `[arm] sequence`, e.g. `{ kind = "spacer", length = 5.0e-3 }`,
/// `{ kind = "hinge", hinge = "tfch", axis = "x" }` or `{ kind = "torsion_link" }`.
///
/// One flat struct (rather than a serde enum) keeps toml's error spans and
/// `deny_unknown_fields` working; [`Geometry::new`] checks that exactly the
/// keys of the given kind are present.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ArmElementSpec {
    /// What the element is.
    pub kind: ArmElementKind,
    /// Spacer length along the arm, m (spacers only).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub length: Option<f64>,
    /// Name of the `[hinge.<name>]` type (hinges only).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub hinge: Option<String>,
    /// Rotation axis in the arm frame (hinges only).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub axis: Option<HingeAxis>,
}

/// One `[[arms]]` entry: where arm *i* sits and how its actuator is mounted.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ArmSpec {
    /// Attachment point p_i on the mirror in the global frame (neutral pose), m.
    pub attachment: [f64; 3],
    /// Unit vector x_i of the arm frame, global components.
    pub x: [f64; 3],
    /// Optional unit vector y_i; if given it must equal z_i × x_i (this is
    /// the right-handedness check). Omitted, it is computed.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub y: Option<[f64; 3]>,
    /// Unit vector z_i of the arm frame (actuation direction, toward the
    /// mirror), global components.
    pub z: [f64; 3],
    /// Optional explicit base point b_i (actuator output at zero set-point),
    /// global, m. Default: p_i − arm_length · z_i (a straight arm).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub base: Option<[f64; 3]>,
    /// Actuator frame offset Δz_i along z_i, m (calibration parameter).
    #[serde(default)]
    pub dz: f64,
    /// Actuator mounting rotation about the arm's local x, rad (calibration).
    #[serde(default)]
    pub mount_rx: f64,
    /// Actuator mounting rotation about the arm's local y, rad (calibration).
    #[serde(default)]
    pub mount_ry: f64,
}

/// `[workspace]`: symmetric half-ranges of the commanded pose
/// (|x| ≤ x, …, |c| ≤ c); a, b, c in the paper's Euler-parameter sense.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct WorkspaceSpec {
    /// Half-range of the translation x, m.
    pub x: f64,
    /// Half-range of the translation y, m.
    pub y: f64,
    /// Half-range of the translation z, m.
    pub z: f64,
    /// Half-range of the rotation a (about x), rad.
    pub a: f64,
    /// Half-range of the rotation b (about y), rad.
    pub b: f64,
    /// Half-range of the rotation c (about z), rad.
    pub c: f64,
}

impl WorkspaceSpec {
    /// The half-ranges as `[x, y, z, a, b, c]` (m, m, m, rad, rad, rad).
    pub fn half_ranges(&self) -> [f64; 6] {
        [self.x, self.y, self.z, self.a, self.b, self.c]
    }

    /// Whether the pose `[x, y, z, a, b, c]` (m, rad) lies inside the
    /// workspace (bounds inclusive; NaN is outside).
    pub fn contains(&self, pose: &[f64; 6]) -> bool {
        pose.iter()
            .zip(self.half_ranges())
            .all(|(v, h)| v.abs() <= h)
    }
}

/// `[fit]`: the hinge sweep and pivot-shift polynomial fit settings.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FitSpec {
    /// Half-range of the hinge rotation covered by the sweep and the fit,
    /// rad (the sweep runs over [−range, range]); in (0, π/2).
    pub range: f64,
    /// Number of sweep samples over [−range, range]; odd (so θ = 0 is a
    /// sample and the grid is symmetric) and at least 3.
    pub points: usize,
    /// Largest acceptable worst-case fit error over the range, m (> 0).
    pub max_error: f64,
    /// Highest polynomial degree the automatic degree choice may use, in
    /// 1..=[`MAX_FIT_DEGREE_CAP`] and below `points`.
    pub max_degree: usize,
}

/// `[measurement]`: the two-PSD set-up of issue 6 (paper section 3).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MeasurementSpec {
    /// Laser source position in the mirror frame, m (beam along mirror +z).
    pub laser_offset: [f64; 3],
    /// Optical path length from the laser to PSD 1, m (> 0).
    pub l1: f64,
    /// Optical path length from the laser to PSD 2, m (> l1).
    pub l2: f64,
    /// Rotation of PSD 1 about the beam axis, rad.
    pub phi_z1: f64,
    /// Rotation of PSD 2 about the beam axis, rad.
    pub phi_z2: f64,
    /// Half the side of each PSD's square active area, m (> 0).
    pub psd_half_size: f64,
    /// Standard deviation of PSD 1's reading noise per axis, m (≥ 0).
    pub noise_psd1: f64,
    /// Standard deviation of PSD 2's reading noise per axis, m (≥ 0).
    pub noise_psd2: f64,
    /// Actuator encoder resolution (quantisation step), m (≥ 0; 0 = none).
    pub encoder_resolution: f64,
}

// ---------------------------------------------------------------------------
// Derived, validated types
// ---------------------------------------------------------------------------

/// One of the four TFCHs of an arm, placed along the arm's local z.
#[derive(Debug, Clone, PartialEq)]
pub struct ArmHinge {
    /// Name of its `[hinge.<name>]` type.
    pub name: String,
    /// Rotation axis in the arm frame.
    pub axis: HingeAxis,
    /// Arm-local z of the base clamp (the hinge-frame origin), m.
    pub base_z: f64,
    /// Arm-local z of the pivot, base_z + f·H, m.
    pub pivot_z: f64,
    /// Arm-local z of the moving clamp, base_z + H, m.
    pub top_z: f64,
}

impl ArmHinge {
    /// Rotation from the hinge frame to the arm frame: identity for an
    /// x-hinge, Rz(+90°) for a y-hinge (columns: hinge x, y, z in arm axes).
    pub fn rotation(&self) -> Matrix3<f64> {
        match self.axis {
            HingeAxis::X => Matrix3::identity(),
            // Exact entries rather than Rotation3::from_axis_angle, whose
            // cos(π/2) ≈ 6e-17 would leak into every transformed point.
            HingeAxis::Y => Matrix3::new(0.0, -1.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 1.0),
        }
    }

    /// A point given in the hinge frame, in the arm frame, m.
    pub fn to_arm(&self, point: &Vector3<f64>) -> Vector3<f64> {
        self.rotation() * point + Vector3::new(0.0, 0.0, self.base_z)
    }
}

/// Where the torsion link sits along the arm.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TorsionPlacement {
    /// Arm-local z of the link's start (actuator side), m.
    pub start_z: f64,
    /// Arm-local z of the torsion joint Rz(θ3), the middle of the link, m.
    pub joint_z: f64,
    /// Arm-local z of the link's end (mirror side), m.
    pub end_z: f64,
}

/// Placement of arm *i* in the global frame, with the mounting offsets applied.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ArmPlacement {
    /// Attachment point p_i on the mirror (neutral pose), global, m.
    pub attachment: Vector3<f64>,
    /// Nominal arm frame R_i = [x_i y_i z_i], y_i = z_i × x_i. x_i and z_i are
    /// the file's values bit for bit when those are orthonormal to 1e-15;
    /// otherwise (still within [`FRAME_TOLERANCE`]) they are Gram–Schmidt
    /// corrected, z_i kept in direction, so R_i is orthonormal to rounding.
    pub rotation: Matrix3<f64>,
    /// Base point before the offset: the explicit `base` or p_i − L·z_i, m.
    pub base_nominal: Vector3<f64>,
    /// Actuator output at zero set-point, b_i' = base_nominal + dz·z_i, m.
    pub base: Vector3<f64>,
    /// Actuator mounting frame R_i' = R_i · Rx(mount_rx) · Ry(mount_ry).
    pub base_rotation: Matrix3<f64>,
    /// Actuator frame offset along z_i, m (as in the file).
    pub dz: f64,
    /// Mounting rotation about the local x, rad (as in the file).
    pub mount_rx: f64,
    /// Mounting rotation about the local y, rad (as in the file).
    pub mount_ry: f64,
}

impl ArmPlacement {
    /// Unit vector x_i (first column of R_i).
    pub fn x(&self) -> Vector3<f64> {
        self.rotation.column(0).into_owned()
    }

    /// Unit vector y_i = z_i × x_i (second column of R_i).
    pub fn y(&self) -> Vector3<f64> {
        self.rotation.column(1).into_owned()
    }

    /// Unit vector z_i, the actuation direction (third column of R_i).
    pub fn z(&self) -> Vector3<f64> {
        self.rotation.column(2).into_owned()
    }
}

/// A validated manipulator geometry.
///
/// Obtainable only through validation ([`Geometry::new`], [`Geometry::from_str`],
/// [`Geometry::from_path`]), so every value in it satisfies the checks listed
/// on [`Geometry::new`]. Derived quantities are computed once, here.
#[derive(Debug, Clone, PartialEq)]
pub struct Geometry {
    spec: GeometrySpec,
    hinges: [ArmHinge; 4],
    torsion: TorsionPlacement,
    arm_length: f64,
    chain: [f64; 6],
    arms: [ArmPlacement; ARM_COUNT],
}

/// A 1-based line and column (in characters) in a geometry file.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Location {
    /// Line, 1-based.
    pub line: usize,
    /// Column in characters, 1-based.
    pub column: usize,
}

impl Location {
    /// The location of byte `offset` in `text` (clamped to the text's end).
    pub fn of_offset(text: &str, offset: usize) -> Location {
        let mut offset = offset.min(text.len());
        while !text.is_char_boundary(offset) {
            offset -= 1;
        }
        let before = &text[..offset];
        let line_start = before.rfind('\n').map_or(0, |i| i + 1);
        Location {
            line: before.matches('\n').count() + 1,
            column: before[line_start..].chars().count() + 1,
        }
    }
}

impl fmt::Display for Location {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}:{}", self.line, self.column)
    }
}

/// Why a geometry could not be loaded. Every message starts with the file
/// name, then `line:column` when known, then the key path (e.g. `arms[3].x`,
/// `hinge.tfch.gap`; 0-based indices), then what is wrong.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum GeometryError {
    /// The file could not be read.
    #[error("{file}: cannot read the geometry file: {source}")]
    Io {
        /// File name.
        file: String,
        /// The underlying error.
        #[source]
        source: std::io::Error,
    },
    /// The text is not valid TOML.
    #[error("{file}{}: malformed TOML{}: {message}", at(.location), near(.path))]
    Syntax {
        /// File name.
        file: String,
        /// Where the parser stopped.
        location: Option<Location>,
        /// Key path of the statement being parsed, when it could be found.
        path: Option<String>,
        /// The parser's message.
        message: String,
    },
    /// Valid TOML that does not fit the schema: unknown or missing key, wrong
    /// type, wrong array length, unknown enum value.
    #[error("{file}{}: {path}: {message}", at(.location))]
    Schema {
        /// File name.
        file: String,
        /// Key path of the offending key.
        path: String,
        /// Where in the file, when known.
        location: Option<Location>,
        /// What is wrong.
        message: String,
    },
    /// The schema fits but a value is out of range or inconsistent.
    #[error("{file}{}: {path}: {message}", at(.location))]
    Invalid {
        /// File name (`<in-memory geometry>` for [`Geometry::new`]).
        file: String,
        /// Key path of the offending key.
        path: String,
        /// Where in the file, when known.
        location: Option<Location>,
        /// What is wrong.
        message: String,
    },
}

fn at(location: &Option<Location>) -> String {
    location.map_or_else(String::new, |l| format!(":{l}"))
}

fn near(path: &Option<String>) -> String {
    path.as_ref()
        .map_or_else(String::new, |p| format!(" (in `{p}`)"))
}

impl GeometryError {
    /// The key path the error is about, if any.
    pub fn path(&self) -> Option<&str> {
        match self {
            GeometryError::Io { .. } => None,
            GeometryError::Syntax { path, .. } => path.as_deref(),
            GeometryError::Schema { path, .. } | GeometryError::Invalid { path, .. } => Some(path),
        }
    }

    /// The line and column the error is about, if known.
    pub fn location(&self) -> Option<Location> {
        match self {
            GeometryError::Io { .. } => None,
            GeometryError::Syntax { location, .. }
            | GeometryError::Schema { location, .. }
            | GeometryError::Invalid { location, .. } => *location,
        }
    }
}

/// Name used in messages for geometries validated from memory.
const IN_MEMORY: &str = "<in-memory geometry>";

impl Geometry {
    /// Reads and validates the geometry file at `path`. Messages name the
    /// file as given.
    ///
    /// # Errors
    /// [`GeometryError::Io`] if the file cannot be read, otherwise as
    /// [`Geometry::from_str`].
    pub fn from_path(path: &Path) -> Result<Geometry, GeometryError> {
        let file = path.display().to_string();
        let text = std::fs::read_to_string(path).map_err(|source| GeometryError::Io {
            file: file.clone(),
            source,
        })?;
        Geometry::from_str(&text, &file)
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
    /// finite and > 0; ν in (−1, 0.5); crossing angle in (0°, 180°); crossing
    /// fraction in (0, 1); gap > 0 and ≥ the leaf thickness; thickness below
    /// both leaf widths and at most a tenth of the leaf length (slender
    /// leaves); every hinge type used and every used type defined; the arm
    /// topology; exactly six arms; each frame orthonormal to
    /// [`FRAME_TOLERANCE`] and, if `y` is given, right-handed; an explicit
    /// base within 10 % of the arm length of p_i − L·z_i (catches unit slips);
    /// offsets finite; workspace half-ranges > 0; fit range in (0, π/2),
    /// points odd and ≥ 3, max_error > 0, max_degree in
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

    /// The four TFCHs of an arm in chain order (TFCH1…TFCH4: x, y, x, y).
    pub fn arm_hinges(&self) -> &[ArmHinge; 4] {
        &self.hinges
    }

    /// The distinct (hinge type, axis) pairs of the arm, in first-use order:
    /// what the fitter must sweep and fit. The reference design gives
    /// `[("tfch", X), ("tfch", Y)]`.
    pub fn distinct_hinges(&self) -> Vec<(&str, HingeAxis)> {
        let mut out: Vec<(&str, HingeAxis)> = Vec::new();
        for h in &self.hinges {
            let key = (h.name.as_str(), h.axis);
            if !out.contains(&key) {
                out.push(key);
            }
        }
        out
    }

    /// Where the torsion link and its joint sit along the arm.
    pub fn torsion_placement(&self) -> TorsionPlacement {
        self.torsion
    }

    /// Arm length L from the actuator output to the attachment point along
    /// the arm's z, m (the sum of the sequence; 0.074 for the reference).
    pub fn arm_length(&self) -> f64 {
        self.arm_length
    }

    /// Pivot-to-pivot chain lengths `[l1, …, l6]` of issue 4's chain, m:
    /// l1 actuator output → pivot 1, l2 pivot 1 → pivot 2, l3 pivot 2 →
    /// torsion joint, l4 torsion joint → pivot 3, l5 pivot 3 → pivot 4,
    /// l6 pivot 4 → attachment point. They sum to [`Geometry::arm_length`].
    pub fn chain_lengths(&self) -> [f64; 6] {
        self.chain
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

    /// A stable 64-bit FNV-1a hash of [`Geometry::to_toml_string`]: equal
    /// geometries hash equal whatever the comments or layout of their files.
    /// (Hash the raw file bytes with [`fnv1a64`] to track the file itself.)
    pub fn content_hash(&self) -> u64 {
        fnv1a64(self.to_toml_string().as_bytes())
    }

    fn validate(spec: GeometrySpec) -> Result<Geometry, Issue> {
        check_material(&spec.material, &["material"])?;
        for (name, h) in &spec.hinge {
            check_hinge(name, h)?;
        }
        check_torsion(&spec.torsion_link)?;
        let (hinges, torsion, arm_length, chain) = check_layout(&spec)?;
        if spec.arms.len() != ARM_COUNT {
            return Err(issue(
                &[Seg::key("arms")],
                format!(
                    "expected exactly {ARM_COUNT} [[arms]] entries, found {}",
                    spec.arms.len()
                ),
            ));
        }
        let mut arms = [empty_placement(); ARM_COUNT];
        for (i, (a, out)) in spec.arms.iter().zip(arms.iter_mut()).enumerate() {
            *out = check_arm(i, a, arm_length)?;
        }
        check_workspace(&spec.workspace)?;
        check_fit(&spec.fit)?;
        if let Some(m) = &spec.measurement {
            check_measurement(m)?;
        }
        Ok(Geometry {
            spec,
            hinges,
            torsion,
            arm_length,
            chain,
            arms,
        })
    }
}

/// 64-bit FNV-1a hash of `bytes` (stable across platforms and releases).
pub fn fnv1a64(bytes: &[u8]) -> u64 {
    bytes.iter().fold(0xcbf2_9ce4_8422_2325, |h, &b| {
        (h ^ u64::from(b)).wrapping_mul(0x0000_0100_0000_01b3)
    })
}

// ---------------------------------------------------------------------------
// Validation
// ---------------------------------------------------------------------------

/// One segment of a key path.
#[derive(Debug, Clone, PartialEq, Eq)]
enum Seg {
    Key(String),
    Index(usize),
}

impl Seg {
    fn key(k: &str) -> Seg {
        Seg::Key(k.to_owned())
    }
}

fn display_path(path: &[Seg]) -> String {
    let mut s = String::new();
    for seg in path {
        match seg {
            Seg::Key(k) => {
                if !s.is_empty() {
                    s.push('.');
                }
                // Quote keys that are not bare TOML keys, so the path stays readable.
                if !k.is_empty()
                    && k.chars()
                        .all(|c| c.is_ascii_alphanumeric() || c == '_' || c == '-')
                {
                    s.push_str(k);
                } else {
                    s.push_str(&format!("{k:?}"));
                }
            }
            Seg::Index(i) => s.push_str(&format!("[{i}]")),
        }
    }
    if s.is_empty() {
        s.push_str("(document)");
    }
    s
}

/// A validation failure: where (key path) and what.
struct Issue {
    path: Vec<Seg>,
    message: String,
}

fn issue(path: &[Seg], message: String) -> Issue {
    Issue {
        path: path.to_vec(),
        message,
    }
}

fn sub(path: &[Seg], key: &str) -> Vec<Seg> {
    let mut p = path.to_vec();
    p.push(Seg::key(key));
    p
}

fn keys(path: &[&str]) -> Vec<Seg> {
    path.iter().map(|k| Seg::key(k)).collect()
}

/// `v` must be finite and > 0.
fn positive(path: &[Seg], v: f64, what: &str) -> Result<(), Issue> {
    if v.is_finite() && v > 0.0 {
        Ok(())
    } else {
        Err(issue(
            path,
            format!("{what} must be finite and > 0, got {v:?}"),
        ))
    }
}

/// `v` must be finite and ≥ 0.
fn non_negative(path: &[Seg], v: f64, what: &str) -> Result<(), Issue> {
    if v.is_finite() && v >= 0.0 {
        Ok(())
    } else {
        Err(issue(
            path,
            format!("{what} must be finite and >= 0, got {v:?}"),
        ))
    }
}

fn finite(path: &[Seg], v: f64, what: &str) -> Result<(), Issue> {
    if v.is_finite() {
        Ok(())
    } else {
        Err(issue(path, format!("{what} must be finite, got {v:?}")))
    }
}

fn finite3(path: &[Seg], v: &[f64; 3], what: &str) -> Result<(), Issue> {
    if v.iter().all(|c| c.is_finite()) {
        Ok(())
    } else {
        Err(issue(
            path,
            format!("{what} must have finite components, got {v:?}"),
        ))
    }
}

fn check_material(m: &MaterialSpec, at: &[&str]) -> Result<(), Issue> {
    let at = keys(at);
    positive(
        &sub(&at, "youngs_modulus"),
        m.youngs_modulus,
        "Young's modulus (Pa)",
    )?;
    let nu = m.poisson_ratio;
    if !(nu > -1.0 && nu < 0.5) {
        return Err(issue(
            &sub(&at, "poisson_ratio"),
            format!("Poisson's ratio must lie in (-1, 0.5), got {nu:?}"),
        ));
    }
    Ok(())
}

fn check_hinge(name: &str, h: &HingeSpec) -> Result<(), Issue> {
    let at = [Seg::key("hinge"), Seg::key(name)];
    for (key, v) in [
        ("height", h.height),
        ("thickness", h.thickness),
        ("centre_width", h.centre_width),
        ("outer_width", h.outer_width),
    ] {
        positive(&sub(&at, key), v, "length (m)")?;
    }
    let angle = h.crossing_angle_deg;
    if !(angle > 0.0 && angle < 180.0) {
        return Err(issue(
            &sub(&at, "crossing_angle_deg"),
            format!("crossing angle must lie in (0, 180) degrees, got {angle:?}"),
        ));
    }
    let f = h.crossing_fraction;
    if !(f > 0.0 && f < 1.0) {
        return Err(issue(
            &sub(&at, "crossing_fraction"),
            format!(
                "crossing fraction must lie in (0, 1) (the crossing point must lie between the clamps), got {f:?}"
            ),
        ));
    }
    if !(h.gap.is_finite() && h.gap > 0.0) {
        return Err(issue(
            &sub(&at, "gap"),
            format!(
                "gap must be finite and > 0, got {:?}: the centre leaf and the outer leaves would intersect where the diagonals cross",
                h.gap
            ),
        ));
    }
    if h.gap < h.thickness {
        return Err(issue(
            &sub(&at, "gap"),
            format!(
                "gap {:?} m is smaller than the leaf thickness {:?} m: neighbouring leaves would touch under the small out-of-plane deflections the model ignores, and such a slot cannot be cut",
                h.gap, h.thickness
            ),
        ));
    }
    let min_width = h.centre_width.min(h.outer_width);
    if h.thickness >= min_width {
        return Err(issue(
            &sub(&at, "thickness"),
            format!(
                "leaf thickness {:?} m must be smaller than the leaf widths (narrowest {:?} m), else it is not a leaf",
                h.thickness, min_width
            ),
        ));
    }
    let length = h.leaf_length();
    if !(length.is_finite() && h.thickness <= 0.1 * length) {
        return Err(issue(
            &sub(&at, "thickness"),
            format!(
                "leaf thickness {:?} m exceeds a tenth of the leaf length {:?} m: the slender-beam model does not apply",
                h.thickness, length
            ),
        ));
    }
    if let Some(m) = &h.material {
        check_material(m, &["hinge", name, "material"])?;
    }
    Ok(())
}

fn check_torsion(t: &TorsionLinkSpec) -> Result<(), Issue> {
    let at = keys(&["torsion_link"]);
    positive(&sub(&at, "length"), t.length, "length (m)")?;
    positive(&sub(&at, "area"), t.area, "section area (m^2)")?;
    positive(&sub(&at, "iy"), t.iy, "second moment of area (m^4)")?;
    positive(&sub(&at, "iz"), t.iz, "second moment of area (m^4)")?;
    positive(&sub(&at, "j"), t.j, "torsion constant (m^4)")?;
    if let Some(m) = &t.material {
        check_material(m, &["torsion_link", "material"])?;
    }
    Ok(())
}

/// What the topology check expects next.
const TOPOLOGY: &str = "[spacer...] hinge(x) [spacer...] hinge(y) [spacer...] torsion_link \
                        [spacer...] hinge(x) [spacer...] hinge(y) [spacer...]";

type Layout = ([ArmHinge; 4], TorsionPlacement, f64, [f64; 6]);

fn check_layout(spec: &GeometrySpec) -> Result<Layout, Issue> {
    let seq_path = keys(&["arm", "sequence"]);
    // The joints in the required order; `None` stands for the torsion link.
    const JOINTS: [Option<HingeAxis>; 5] = [
        Some(HingeAxis::X),
        Some(HingeAxis::Y),
        None,
        Some(HingeAxis::X),
        Some(HingeAxis::Y),
    ];
    let describe = |e: &ArmElementSpec| match e.kind {
        ArmElementKind::Spacer => "spacer".to_owned(),
        ArmElementKind::TorsionLink => "torsion_link".to_owned(),
        ArmElementKind::Hinge => match e.axis {
            Some(HingeAxis::X) => "hinge(x)".to_owned(),
            Some(HingeAxis::Y) => "hinge(y)".to_owned(),
            None => "hinge(?)".to_owned(),
        },
    };
    let found = || {
        spec.arm
            .sequence
            .iter()
            .map(describe)
            .collect::<Vec<_>>()
            .join(" ")
    };
    let topology_error = |at: &[Seg], what: String| {
        issue(
            at,
            format!(
                "{what}; the arm must be {TOPOLOGY} (any dimensions), found: {}",
                found()
            ),
        )
    };

    let mut z = 0.0_f64;
    let mut hinges: Vec<ArmHinge> = Vec::with_capacity(4);
    let mut torsion = None;
    let mut next_joint = 0_usize;
    for (i, e) in spec.arm.sequence.iter().enumerate() {
        let at = {
            let mut p = seq_path.clone();
            p.push(Seg::Index(i));
            p
        };
        let forbid = |key: &str, present: bool| {
            if present {
                Err(issue(
                    &sub(&at, key),
                    format!("key `{key}` does not apply to a `{}` element", describe(e)),
                ))
            } else {
                Ok(())
            }
        };
        match e.kind {
            ArmElementKind::Spacer => {
                forbid("hinge", e.hinge.is_some())?;
                forbid("axis", e.axis.is_some())?;
                let Some(len) = e.length else {
                    return Err(issue(
                        &sub(&at, "length"),
                        "a spacer needs `length` (m)".to_owned(),
                    ));
                };
                positive(&sub(&at, "length"), len, "spacer length (m)")?;
                z += len;
            }
            ArmElementKind::TorsionLink => {
                forbid("length", e.length.is_some())?;
                forbid("hinge", e.hinge.is_some())?;
                forbid("axis", e.axis.is_some())?;
                if JOINTS.get(next_joint) != Some(&None) {
                    return Err(topology_error(
                        &at,
                        format!("unexpected torsion_link at element {i}"),
                    ));
                }
                let len = spec.torsion_link.length;
                torsion = Some(TorsionPlacement {
                    start_z: z,
                    joint_z: z + 0.5 * len,
                    end_z: z + len,
                });
                z += len;
                next_joint += 1;
            }
            ArmElementKind::Hinge => {
                forbid("length", e.length.is_some())?;
                let Some(name) = &e.hinge else {
                    return Err(issue(
                        &sub(&at, "hinge"),
                        "a hinge element needs `hinge` (the name of a [hinge.<name>] table)"
                            .to_owned(),
                    ));
                };
                let Some(axis) = e.axis else {
                    return Err(issue(
                        &sub(&at, "axis"),
                        "a hinge element needs `axis` (\"x\" or \"y\")".to_owned(),
                    ));
                };
                let Some(h) = spec.hinge.get(name) else {
                    let known: Vec<&str> = spec.hinge.keys().map(String::as_str).collect();
                    return Err(issue(
                        &sub(&at, "hinge"),
                        format!(
                            "no hinge type `{name}` (defined: {})",
                            if known.is_empty() {
                                "none".to_owned()
                            } else {
                                known.join(", ")
                            }
                        ),
                    ));
                };
                if JOINTS.get(next_joint) != Some(&Some(axis)) {
                    return Err(topology_error(
                        &at,
                        format!("unexpected {} at element {i}", describe(e)),
                    ));
                }
                hinges.push(ArmHinge {
                    name: name.clone(),
                    axis,
                    base_z: z,
                    pivot_z: z + h.crossing_fraction * h.height,
                    top_z: z + h.height,
                });
                z += h.height;
                next_joint += 1;
            }
        }
    }
    if next_joint != JOINTS.len() {
        return Err(topology_error(
            &seq_path,
            format!("the sequence ends after {next_joint} of the 5 joints"),
        ));
    }
    for name in spec.hinge.keys() {
        if !hinges.iter().any(|h| &h.name == name) {
            return Err(issue(
                &[Seg::key("hinge"), Seg::key(name)],
                format!("hinge type `{name}` is not used by [arm] sequence; remove it"),
            ));
        }
    }
    let (Ok(hinges), Some(torsion)) = (<[ArmHinge; 4]>::try_from(hinges), torsion) else {
        // Unreachable: next_joint == 5 means four hinges and the link were seen.
        return Err(topology_error(
            &seq_path,
            "internal topology error".to_owned(),
        ));
    };
    let [h1, h2, h3, h4] = &hinges;
    let chain = [
        h1.pivot_z,
        h2.pivot_z - h1.pivot_z,
        torsion.joint_z - h2.pivot_z,
        h3.pivot_z - torsion.joint_z,
        h4.pivot_z - h3.pivot_z,
        z - h4.pivot_z,
    ];
    Ok((hinges, torsion, z, chain))
}

fn empty_placement() -> ArmPlacement {
    ArmPlacement {
        attachment: Vector3::zeros(),
        rotation: Matrix3::identity(),
        base_nominal: Vector3::zeros(),
        base: Vector3::zeros(),
        base_rotation: Matrix3::identity(),
        dz: 0.0,
        mount_rx: 0.0,
        mount_ry: 0.0,
    }
}

fn check_arm(i: usize, a: &ArmSpec, arm_length: f64) -> Result<ArmPlacement, Issue> {
    let at = [Seg::key("arms"), Seg::Index(i)];
    let arm_no = i + 1;
    finite3(
        &sub(&at, "attachment"),
        &a.attachment,
        "attachment point p_i (m)",
    )?;
    finite3(&sub(&at, "x"), &a.x, "x_i")?;
    finite3(&sub(&at, "z"), &a.z, "z_i")?;
    let x = Vector3::from(a.x);
    let z = Vector3::from(a.z);
    for (key, v) in [("x", &x), ("z", &z)] {
        let n = v.norm();
        if (n - 1.0).abs() > FRAME_TOLERANCE {
            return Err(issue(
                &sub(&at, key),
                format!(
                    "arm {arm_no}: frame not orthonormal: |{key}| = {n:?}, must be 1 within {FRAME_TOLERANCE:e}"
                ),
            ));
        }
    }
    let dot = x.dot(&z);
    if dot.abs() > FRAME_TOLERANCE {
        return Err(issue(
            &sub(&at, "x"),
            format!(
                "arm {arm_no}: frame not orthonormal: x·z = {dot:?}, must be 0 within {FRAME_TOLERANCE:e}"
            ),
        ));
    }
    // Values already orthonormal to rounding (as the reference file's
    // correctly rounded numbers are) are kept bit for bit, so generated
    // constants equal the file's literals. Anything looser, up to the file
    // tolerance, is Gram–Schmidt-corrected (z kept, the actuation direction;
    // x made orthogonal), so R_i is always orthonormal to rounding.
    const ROUNDING: f64 = 1e-15;
    let (x, z) = if (x.norm() - 1.0).abs() <= ROUNDING
        && (z.norm() - 1.0).abs() <= ROUNDING
        && dot.abs() <= ROUNDING
    {
        (x, z)
    } else {
        let z = z.normalize();
        ((x - z * x.dot(&z)).normalize(), z)
    };
    let y = z.cross(&x);
    if let Some(given) = &a.y {
        finite3(&sub(&at, "y"), given, "y_i")?;
        let given = Vector3::from(*given);
        let err = (given - y).amax();
        if err > FRAME_TOLERANCE {
            let handed = if (given + y).amax() <= FRAME_TOLERANCE {
                "left-handed frame: y = -(z × x)".to_owned()
            } else {
                "frame not orthonormal".to_owned()
            };
            return Err(issue(
                &sub(&at, "y"),
                format!(
                    "arm {arm_no}: {handed}; y must equal z × x = {:?} within {FRAME_TOLERANCE:e}, got {:?}",
                    [y.x, y.y, y.z],
                    [given.x, given.y, given.z]
                ),
            ));
        }
    }
    let rotation = Matrix3::from_columns(&[x, y, z]);
    let attachment = Vector3::from(a.attachment);
    let straight_base = attachment - z * arm_length;
    let base_nominal = match &a.base {
        None => straight_base,
        Some(b) => {
            finite3(&sub(&at, "base"), b, "base point b_i (m)")?;
            let b = Vector3::from(*b);
            let off = (b - straight_base).norm();
            if off > 0.1 * arm_length {
                return Err(issue(
                    &sub(&at, "base"),
                    format!(
                        "arm {arm_no}: base is {off:?} m from p_i - L z_i (L = {arm_length:?} m); more than 10 % of the arm length is surely a unit or sign slip"
                    ),
                ));
            }
            b
        }
    };
    finite(&sub(&at, "dz"), a.dz, "dz (m)")?;
    finite(&sub(&at, "mount_rx"), a.mount_rx, "mount_rx (rad)")?;
    finite(&sub(&at, "mount_ry"), a.mount_ry, "mount_ry (rad)")?;
    let base_rotation = rotation
        * Rotation3::from_axis_angle(&Vector3::x_axis(), a.mount_rx).into_inner()
        * Rotation3::from_axis_angle(&Vector3::y_axis(), a.mount_ry).into_inner();
    Ok(ArmPlacement {
        attachment,
        rotation,
        base_nominal,
        base: base_nominal + z * a.dz,
        base_rotation,
        dz: a.dz,
        mount_rx: a.mount_rx,
        mount_ry: a.mount_ry,
    })
}

fn check_workspace(w: &WorkspaceSpec) -> Result<(), Issue> {
    let at = keys(&["workspace"]);
    for (key, v, unit) in [
        ("x", w.x, "m"),
        ("y", w.y, "m"),
        ("z", w.z, "m"),
        ("a", w.a, "rad"),
        ("b", w.b, "rad"),
        ("c", w.c, "rad"),
    ] {
        positive(&sub(&at, key), v, &format!("workspace half-range ({unit})"))?;
    }
    Ok(())
}

fn check_fit(f: &FitSpec) -> Result<(), Issue> {
    let at = keys(&["fit"]);
    let r = f.range;
    if !(r > 0.0 && r < std::f64::consts::FRAC_PI_2) {
        return Err(issue(
            &sub(&at, "range"),
            format!("fit range must lie in (0, pi/2) rad, got {r:?}"),
        ));
    }
    if f.points < 3 || f.points.is_multiple_of(2) {
        return Err(issue(
            &sub(&at, "points"),
            format!(
                "points must be odd and >= 3 (theta = 0 must be a sample of the symmetric grid), got {}",
                f.points
            ),
        ));
    }
    positive(&sub(&at, "max_error"), f.max_error, "max_error (m)")?;
    if f.max_degree == 0 || f.max_degree > MAX_FIT_DEGREE_CAP || f.max_degree >= f.points {
        return Err(issue(
            &sub(&at, "max_degree"),
            format!(
                "max_degree must lie in 1..={MAX_FIT_DEGREE_CAP} and be below points ({}), got {}",
                f.points, f.max_degree
            ),
        ));
    }
    Ok(())
}

fn check_measurement(m: &MeasurementSpec) -> Result<(), Issue> {
    let at = keys(&["measurement"]);
    finite3(
        &sub(&at, "laser_offset"),
        &m.laser_offset,
        "laser offset (m)",
    )?;
    positive(&sub(&at, "l1"), m.l1, "path length l1 (m)")?;
    positive(&sub(&at, "l2"), m.l2, "path length l2 (m)")?;
    if m.l2 <= m.l1 {
        return Err(issue(
            &sub(&at, "l2"),
            format!(
                "l2 must exceed l1 (the angles follow from the spot difference over l2 - l1), got l1 = {:?}, l2 = {:?}",
                m.l1, m.l2
            ),
        ));
    }
    finite(&sub(&at, "phi_z1"), m.phi_z1, "phi_z1 (rad)")?;
    finite(&sub(&at, "phi_z2"), m.phi_z2, "phi_z2 (rad)")?;
    positive(
        &sub(&at, "psd_half_size"),
        m.psd_half_size,
        "PSD half-size (m)",
    )?;
    non_negative(&sub(&at, "noise_psd1"), m.noise_psd1, "noise (m)")?;
    non_negative(&sub(&at, "noise_psd2"), m.noise_psd2, "noise (m)")?;
    non_negative(
        &sub(&at, "encoder_resolution"),
        m.encoder_resolution,
        "encoder resolution (m)",
    )?;
    Ok(())
}

// ---------------------------------------------------------------------------
// Spans ↔ key paths
// ---------------------------------------------------------------------------

type DeTable<'i> = toml::de::DeTable<'i>;
type DeValue<'i> = toml::de::DeValue<'i>;

/// The key path of the deepest key or value whose span contains `offset`.
fn path_at(table: &DeTable<'_>, offset: usize) -> Vec<Seg> {
    let mut out = Vec::new();
    descend_table(table, offset, &mut out);
    out
}

fn descend_table(table: &DeTable<'_>, offset: usize, out: &mut Vec<Seg>) {
    // A key's own span first: a header `[hinge.tfch]` spans only its keys.
    for (k, v) in table.iter() {
        if k.span().contains(&offset) {
            out.push(Seg::Key(k.get_ref().to_string()));
            return;
        }
        if v.span().contains(&offset) {
            out.push(Seg::Key(k.get_ref().to_string()));
            descend_value(v.get_ref(), offset, out);
            return;
        }
    }
    // Tables opened by a header have their entries elsewhere in the file;
    // look inside every child table.
    for (k, v) in table.iter() {
        let mut inner = Vec::new();
        descend_value(v.get_ref(), offset, &mut inner);
        if !inner.is_empty() {
            out.push(Seg::Key(k.get_ref().to_string()));
            out.extend(inner);
            return;
        }
    }
}

fn descend_value(value: &DeValue<'_>, offset: usize, out: &mut Vec<Seg>) {
    match value {
        DeValue::Table(t) => descend_table(t, offset, out),
        DeValue::Array(items) => {
            for (i, item) in items.iter().enumerate() {
                if item.span().contains(&offset) {
                    out.push(Seg::Index(i));
                    descend_value(item.get_ref(), offset, out);
                    return;
                }
            }
            for (i, item) in items.iter().enumerate() {
                let mut inner = Vec::new();
                descend_value(item.get_ref(), offset, &mut inner);
                if !inner.is_empty() {
                    out.push(Seg::Index(i));
                    out.extend(inner);
                    return;
                }
            }
        }
        _ => {}
    }
}

/// The span of the value at `path`, or of its deepest existing ancestor
/// (defaulted keys have no span of their own). For tables the key's span is
/// used, so the location points at the `[table]` header line.
fn span_of(table: &DeTable<'_>, path: &[Seg]) -> Option<Range<usize>> {
    let mut best = None;
    let mut current: Option<&DeValue<'_>> = None;
    let mut table = Some(table);
    for seg in path {
        match (seg, table, current) {
            (Seg::Key(k), Some(t), _) => {
                let Some((key, value)) = t.get_key_value(k.as_str()) else {
                    break;
                };
                best = Some(match value.get_ref() {
                    DeValue::Table(_) | DeValue::Array(_) => key.span(),
                    _ => value.span(),
                });
                current = Some(value.get_ref());
            }
            (Seg::Index(i), _, Some(DeValue::Array(items))) => {
                let Some(item) = items.get(*i) else {
                    break;
                };
                best = Some(item.span());
                current = Some(item.get_ref());
            }
            _ => break,
        }
        table = match current {
            Some(DeValue::Table(t)) => Some(t),
            _ => None,
        };
    }
    best
}

/// The field named in serde's "missing field `x`" / "unknown field `x`".
fn field_named_in(message: &str) -> Option<String> {
    let rest = message
        .strip_prefix("missing field `")
        .or_else(|| message.strip_prefix("unknown field `"))?;
    rest.split('`').next().map(str::to_owned)
}

fn syntax_error(text: &str, name: &str, e: &toml::de::Error) -> GeometryError {
    let offset = e.span().map(|s| s.start);
    // Best effort: the recovering parser usually still has the keys up to
    // the error, which names the statement being parsed.
    let path = offset.and_then(|off| {
        let (doc, _) = toml::de::DeTable::parse_recoverable(text);
        let p = path_at(doc.get_ref(), off);
        (!p.is_empty()).then(|| display_path(&p))
    });
    GeometryError::Syntax {
        file: name.to_owned(),
        location: offset.map(|o| Location::of_offset(text, o)),
        path,
        message: e.message().trim().to_owned(),
    }
}
