//! Where the parts of an arm sit: the hinges and the torsion link along the arm's z (found
//! by [`super::layout`]), and each arm's frames in the global frame, derived from the file
//! while checking them.

use nalgebra::{Matrix3, Rotation3, Vector3};

use super::FRAME_TOLERANCE;
use super::keypath::Seg;
use super::spec::{ArmSpec, HingeAxis};
use super::validate::{Issue, coordinate, coordinate3, finite, finite3, issue, sub};

/// One of the four hinges of an arm, placed along the arm's local z.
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

pub(super) fn empty_placement() -> ArmPlacement {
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

pub(super) fn check_arm(i: usize, a: &ArmSpec, arm_length: f64) -> Result<ArmPlacement, Issue> {
    let at = [Seg::key("arms"), Seg::Index(i)];
    let arm_no = i + 1;
    coordinate3(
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
            coordinate3(&sub(&at, "base"), b, "base point b_i (m)")?;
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
    coordinate(&sub(&at, "dz"), a.dz, "dz (m)")?;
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
