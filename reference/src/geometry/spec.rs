//! The serde schema of the geometry file: plain data as written, checked only by
//! [`Geometry::new`] and its callers.

use std::collections::BTreeMap;

use nalgebra::Vector3;
use serde::{Deserialize, Serialize};

#[cfg(doc)]
use super::{Geometry, MAX_FIT_DEGREE_CAP};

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
    /// `[mirror]`: the mirror's mass properties (optional; the eigenfrequencies of
    /// `flexfit design` need it).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub mirror: Option<MirrorSpec>,
}

/// `[mirror]`: the rigid mirror's mass properties, for its eigenfrequencies on the arms.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MirrorSpec {
    /// Mass, kg (> 0).
    pub mass: f64,
    /// Centre of mass in the global frame at the neutral pose, m.
    pub centre_of_mass: [f64; 3],
    /// Inertia tensor about the centre of mass, global axes, kg m² (rows; symmetric,
    /// positive definite, its principal moments satisfying the triangle inequality).
    pub inertia: [[f64; 3]; 3],
}

/// An isotropic linear-elastic material.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MaterialSpec {
    /// Young's modulus E, Pa (> 0).
    pub youngs_modulus: f64,
    /// Poisson's ratio ν, dimensionless, in (−1, 0.5).
    pub poisson_ratio: f64,
    /// Density, kg/m³ (optional, > 0): the arms' mass in `flexfit design`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub density: Option<f64>,
    /// Allowable (von Mises) stress, Pa (optional, > 0): the safety factors of
    /// `flexfit design`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub allowable_stress: Option<f64>,
}

impl MaterialSpec {
    /// Shear modulus G = E / (2 (1 + ν)), Pa.
    pub fn shear_modulus(&self) -> f64 {
        self.youngs_modulus / (2.0 * (1.0 + self.poisson_ratio))
    }
}

/// Which kind of flexure pivot a `[hinge.<name>]` table describes (its `type` key).
///
/// Each kind is one module of [`crate::hinge`], which gives its leaves, its pivot
/// and the keys it takes.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum HingeType {
    /// The three-flexure cross hinge (TFCH), the default: a centre leaf on one
    /// diagonal, two outer leaves on the other (keys `centre_width`, `outer_width`).
    #[default]
    Tfch,
    /// The classic two-leaf cross-spring pivot: one leaf on each diagonal, side by
    /// side along the rotation axis (key `width`).
    CrossSpring,
}

impl HingeType {
    /// Whether this is the default type (`type` may be left out).
    pub fn is_tfch(&self) -> bool {
        *self == HingeType::Tfch
    }

    /// The name as written after `type =` in the file.
    pub fn name(&self) -> &'static str {
        match self {
            HingeType::Tfch => "tfch",
            HingeType::CrossSpring => "cross_spring",
        }
    }
}

/// One flexure pivot type: `[hinge.<name>]`.
///
/// Every type has straight leaves of equal thickness joining a base clamp to a
/// moving clamp on the two diagonals of an X seen along the rotation axis (hinge
/// x); the crossing point of the diagonals is the pivot. [`HingeType::Tfch`] (the
/// default) has a centre leaf and two outer leaves ([`HingeSpec::centre_width`],
/// [`HingeSpec::outer_width`]); [`HingeType::CrossSpring`] two leaves of
/// [`HingeSpec::width`] side by side.
///
/// One flat struct for every type (rather than a serde enum) keeps toml's error
/// spans and `deny_unknown_fields` working; validation checks that exactly the
/// keys of the given type are present.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct HingeSpec {
    /// `type`: which kind of pivot (default `tfch`).
    #[serde(rename = "type", default, skip_serializing_if = "HingeType::is_tfch")]
    pub kind: HingeType,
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
    /// Width of the centre leaf along the rotation axis, m (TFCH only).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub centre_width: Option<f64>,
    /// Width of each of the two outer leaves along the rotation axis, m (TFCH only).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub outer_width: Option<f64>,
    /// Width of each of the two leaves along the rotation axis, m (cross-spring only).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub width: Option<f64>,
    /// Clear gap along the rotation axis between neighbouring leaves, m (> 0,
    /// otherwise the two diagonals intersect at the crossing): for a TFCH between
    /// the centre leaf and each outer leaf, for a cross-spring between its two leaves.
    pub gap: f64,
    /// Material of this hinge's leaves when it differs from `[material]`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub material: Option<MaterialSpec>,
}

/// Which leaf of a hinge a [`Leaf`] is.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum LeafRole {
    /// TFCH: the wide leaf on the rising diagonal (its top end is at +y), centred at x = 0.
    Centre,
    /// TFCH: the outer leaf on the falling diagonal on the −x side.
    OuterMinusX,
    /// TFCH: the outer leaf on the falling diagonal on the +x side.
    OuterPlusX,
    /// Cross-spring: the leaf on the rising diagonal, on the −x side.
    RisingMinusX,
    /// Cross-spring: the leaf on the falling diagonal, on the +x side.
    FallingPlusX,
}

/// Geometry of one leaf of a hinge in the hinge frame (see the module docs).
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
        Vector3::new(0.0, 0.0, crate::hinge::pivot_height(self))
    }

    /// Total extent of the leaves along the rotation axis, m: for a TFCH
    /// centre_width + 2 (gap + outer_width), for a cross-spring 2 width + gap.
    pub fn total_width(&self) -> f64 {
        crate::hinge::total_width(self)
    }

    /// Width-centre offset of a TFCH's outer leaves along the rotation axis,
    /// ±(centre_width/2 + gap + outer_width/2), m (this returns the + value);
    /// for a cross-spring the offset of its leaves, ±(width + gap)/2.
    pub fn outer_offset(&self) -> f64 {
        crate::hinge::outer_offset(self)
    }

    /// The leaves in the hinge frame: for a TFCH `[centre, outer −x, outer +x]`,
    /// for a cross-spring `[rising −x, falling +x]` (see [`crate::hinge`]).
    pub fn leaves(&self) -> Vec<Leaf> {
        crate::hinge::leaves(self)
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
    /// Torsion modulus W_t, m³ (optional, > 0): the largest shear stress of the section
    /// is T / W_t under a torque T; without it the link's stress is not assessed.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub torsion_modulus: Option<f64>,
    /// Material of the link when it differs from `[material]`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub material: Option<MaterialSpec>,
}

/// `[arm]`: the elements of one arm in order along its local z, from the
/// base point (z = 0) to the attachment point on the mirror; shared by every arm
/// whose `[[arms]]` entry has no `sequence` of its own.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ArmLayoutSpec {
    /// The element sequence: one actuator (first when left out), five rotational
    /// joints (hinges about x or y, one torsion link) whose screws are independent,
    /// and any number of rigid spacers before, between and after.
    pub sequence: Vec<ArmElementSpec>,
}

/// Kind of one element of `[arm] sequence`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ArmElementKind {
    /// The actuator: a prismatic joint along the arm's local z at that point of
    /// the chain (the set-point r; no other keys). A sequence without one has it
    /// first.
    Actuator,
    /// A rigid spacer (`length` required).
    Spacer,
    /// A flexure pivot of a `[hinge.<name>]` type (`hinge` and `axis` required).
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
    /// This arm's own element sequence, overriding `[arm] sequence` (same rules).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub sequence: Option<Vec<ArmElementSpec>>,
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

/// `[measurement]`: the two-PSD set-up used for calibration (paper section 3).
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
