//! The joints of one arm from its element sequence: where the actuator, the hinges and
//! the torsion link sit along the arm's z, checked to make a six-DOF arm (one actuator,
//! five rotational joints, six independent joint screws at the neutral pose), and the
//! kinematic chain lengths derived from them.

use nalgebra::{Matrix6, SVD, Vector6};

use super::MAX_ARM_ELEMENTS;
use super::keypath::Seg;
use super::placement::{ArmHinge, TorsionPlacement};
use super::spec::{ArmElementKind, ArmElementSpec, GeometrySpec, HingeAxis};
use super::validate::{Issue, issue, length, sub};

/// Smallest ratio of the smallest to the largest singular value of an arm's joint
/// screw matrix (translations scaled by the arm length) that counts as independent.
/// Two parallel hinges 74 µm apart on a 74 mm arm give about 1e-3; coincident ones 0.
pub const MIN_SCREW_CONDITION: f64 = 1e-6;

/// What one joint of an arm is.
#[derive(Debug, Clone, PartialEq)]
pub enum JointKind {
    /// The actuator: a prismatic joint along the arm's z, the set-point r.
    Actuator,
    /// A hinge of type `name`, rotating about the arm's `axis`.
    Hinge {
        /// Name of its `[hinge.<name>]` type.
        name: String,
        /// Rotation axis in the arm frame.
        axis: HingeAxis,
    },
    /// The torsion link, rotating about the arm's z at its middle.
    TorsionLink,
}

/// One of the six joints of an arm at the neutral pose.
#[derive(Debug, Clone, PartialEq)]
pub struct ArmJoint {
    /// What the joint is.
    pub kind: JointKind,
    /// Arm-local z of the joint, m: a hinge's pivot, the torsion link's middle, the
    /// actuator's place in the sequence.
    pub z: f64,
    /// Index of its element in the arm's sequence; `None` for an actuator left out of
    /// the sequence (it is then first, at z = 0).
    pub element: Option<usize>,
}

/// The validated layout of one arm: its six joints in chain order and what the
/// kinematics derives from them.
///
/// Kinematic convention: in its base frame [R_b, b] the arm's chain is
/// `J1(q1)·Tz(l1)·J2(q2)·Tz(l2)·…·J6(q6)·Tz(l6)` followed by the attachment, where J is
/// the actuator Tz(r), an x-hinge X(θ), a y-hinge Y(θ) or the torsion link Rz(θ) (at its
/// middle), θ numbered 1…5 in sequence order over the rotational joints. The kinematic
/// base point is the first joint's position at the neutral pose, b_i + l0·z_i.
#[derive(Debug, Clone, PartialEq)]
pub struct ArmLayout {
    /// The six joints in chain order (base to mirror).
    pub joints: [ArmJoint; 6],
    /// The four hinges in sequence order.
    pub hinges: [ArmHinge; 4],
    /// The torsion link.
    pub torsion: TorsionPlacement,
    /// Which of the six joints is the actuator (0 when it is first).
    pub actuator: usize,
    /// Which of θ1…θ5 (0-based) are the four hinges, in sequence order; the remaining
    /// one is the torsion link.
    pub hinge_thetas: [usize; 4],
    /// Which of θ1…θ5 (0-based) is the torsion link.
    pub torsion_theta: usize,
    /// Arm-local z of the first joint, m (0 when the actuator is first).
    pub l0: f64,
    /// Chain lengths [l1, …, l6], m: l_k from joint k to joint k + 1, l6 from joint 6
    /// to the attachment point.
    pub chain: [f64; 6],
    /// Arm length from the base point (z = 0) to the attachment point, m: the sum of
    /// the sequence.
    pub length: f64,
}

impl ArmLayout {
    /// The chain lengths [l1, …, l6], m.
    pub fn chain_lengths(&self) -> [f64; 6] {
        self.chain
    }

    /// Whether the arm is the reference topology: the actuator first, then the
    /// rotational joints x-hinge, y-hinge, torsion link, x-hinge, y-hinge.
    pub fn is_reference_topology(&self) -> bool {
        self.actuator == 0
            && self.torsion_theta == 2
            && self.hinges.iter().map(|h| h.axis).eq([
                HingeAxis::X,
                HingeAxis::Y,
                HingeAxis::X,
                HingeAxis::Y,
            ])
    }

    /// The six joint screws at the neutral pose in the arm frame, one per column:
    /// (ω, v) with v = p × ω at the pivot p = (0, 0, z); translations divided by
    /// `scale` (m) so both halves are dimensionless.
    pub fn screws(&self, scale: f64) -> Matrix6<f64> {
        let cols: Vec<Vector6<f64>> = self.joints.iter().map(|j| screw(j, scale)).collect();
        Matrix6::from_columns(&cols)
    }
}

fn screw(joint: &ArmJoint, scale: f64) -> Vector6<f64> {
    let z = joint.z / scale;
    match &joint.kind {
        // (ω, v) = (0, e_z)
        JointKind::Actuator => Vector6::new(0.0, 0.0, 0.0, 0.0, 0.0, 1.0),
        // ω = e_x at (0, 0, z): v = z e_z × e_x = z e_y
        JointKind::Hinge {
            axis: HingeAxis::X, ..
        } => Vector6::new(1.0, 0.0, 0.0, 0.0, z, 0.0),
        // ω = e_y: v = z e_z × e_y = −z e_x
        JointKind::Hinge {
            axis: HingeAxis::Y, ..
        } => Vector6::new(0.0, 1.0, 0.0, -z, 0.0, 0.0),
        JointKind::TorsionLink => Vector6::new(0.0, 0.0, 1.0, 0.0, 0.0, 0.0),
    }
}

/// Describes an element for messages: `hinge(x)`, `spacer`, …
fn describe(e: &ArmElementSpec) -> String {
    match e.kind {
        ArmElementKind::Actuator => "actuator".to_owned(),
        ArmElementKind::Spacer => "spacer".to_owned(),
        ArmElementKind::TorsionLink => "torsion_link".to_owned(),
        ArmElementKind::Hinge => match e.axis {
            Some(HingeAxis::X) => "hinge(x)".to_owned(),
            Some(HingeAxis::Y) => "hinge(y)".to_owned(),
            None => "hinge(?)".to_owned(),
        },
    }
}

fn element_path(seq_path: &[Seg], i: usize) -> Vec<Seg> {
    let mut p = seq_path.to_vec();
    p.push(Seg::Index(i));
    p
}

/// The layout of the arm whose sequence is `sequence` at key path `seq_path`
/// (`arm.sequence` or `arms[3].sequence`); `arm` names it in messages.
pub(super) fn arm_layout(
    spec: &GeometrySpec,
    sequence: &[ArmElementSpec],
    seq_path: &[Seg],
    arm: &str,
) -> Result<ArmLayout, Issue> {
    let found = || sequence.iter().map(describe).collect::<Vec<_>>().join(" ");
    if sequence.len() > MAX_ARM_ELEMENTS {
        return Err(issue(
            seq_path,
            format!(
                "{arm}: the arm has {} elements; at most {MAX_ARM_ELEMENTS} are accepted (MAX_ARM_ELEMENTS)",
                sequence.len()
            ),
        ));
    }
    let mut z = 0.0_f64;
    let mut joints: Vec<ArmJoint> = Vec::with_capacity(6);
    let mut hinges: Vec<ArmHinge> = Vec::with_capacity(4);
    let mut torsion: Vec<(usize, TorsionPlacement)> = Vec::with_capacity(1);
    let mut actuator: Option<usize> = None;
    for (i, e) in sequence.iter().enumerate() {
        let at = element_path(seq_path, i);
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
                length(&sub(&at, "length"), len, "spacer length (m)")?;
                z += len;
            }
            ArmElementKind::Actuator => {
                forbid("length", e.length.is_some())?;
                forbid("hinge", e.hinge.is_some())?;
                forbid("axis", e.axis.is_some())?;
                if let Some(first) = actuator {
                    return Err(issue(
                        &at,
                        format!(
                            "{arm}: a second actuator (the first is element {first}); an arm has exactly one actuator, found: {}",
                            found()
                        ),
                    ));
                }
                actuator = Some(i);
                joints.push(ArmJoint {
                    kind: JointKind::Actuator,
                    z,
                    element: Some(i),
                });
            }
            ArmElementKind::TorsionLink => {
                forbid("length", e.length.is_some())?;
                forbid("hinge", e.hinge.is_some())?;
                forbid("axis", e.axis.is_some())?;
                let len = spec.torsion_link.length;
                let placement = TorsionPlacement {
                    start_z: z,
                    joint_z: z + 0.5 * len,
                    end_z: z + len,
                };
                joints.push(ArmJoint {
                    kind: JointKind::TorsionLink,
                    z: placement.joint_z,
                    element: Some(i),
                });
                torsion.push((i, placement));
                z += len;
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
                        "a hinge element needs `axis` (\"x\" or \"y\"; a rotation about the arm's own axis is the torsion link's)".to_owned(),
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
                let hinge = ArmHinge {
                    name: name.clone(),
                    axis,
                    base_z: z,
                    pivot_z: z + crate::hinge::pivot_height(h),
                    top_z: z + h.height,
                };
                joints.push(ArmJoint {
                    kind: JointKind::Hinge {
                        name: name.clone(),
                        axis,
                    },
                    z: hinge.pivot_z,
                    element: Some(i),
                });
                hinges.push(hinge);
                z += h.height;
            }
        }
    }
    if actuator.is_none() {
        // a sequence without an actuator has it first, at the base point
        joints.insert(
            0,
            ArmJoint {
                kind: JointKind::Actuator,
                z: 0.0,
                element: None,
            },
        );
    }
    let rotational = joints.len() - 1;
    if rotational < 5 {
        return Err(issue(
            seq_path,
            format!(
                "{arm}: {rotational} rotational joints; a six-DOF arm has five (four hinges and a torsion link) besides its actuator. Arms with fewer joints make a mechanism with fewer than six DOF (a tip-tilt-piston mount, a planar stage), which is not supported yet: its constrained coordinates' parasitic motion must be solved from elastic equilibrium. Found: {}",
                found()
            ),
        ));
    }
    if rotational > 5 {
        let sixth = joints[6].element.unwrap_or(0);
        return Err(issue(
            &element_path(seq_path, sixth),
            format!(
                "{arm}: a sixth rotational joint; an arm has exactly five (with its actuator, six joints for six DOF), found: {}",
                found()
            ),
        ));
    }
    check_independent(&joints, seq_path, arm, z)?;
    // independence leaves exactly two x-hinges, two y-hinges and one torsion link
    let (Ok(hinges), [(_, torsion)]) = (<[ArmHinge; 4]>::try_from(hinges), torsion.as_slice())
    else {
        return Err(issue(
            seq_path,
            format!(
                "{arm}: internal layout error: independent joints but not four hinges and a torsion link"
            ),
        ));
    };
    let Ok(joints) = <[ArmJoint; 6]>::try_from(joints) else {
        return Err(issue(seq_path, format!("{arm}: internal layout error")));
    };
    let actuator = joints
        .iter()
        .position(|j| j.kind == JointKind::Actuator)
        .unwrap_or(0);
    let mut hinge_thetas = [0usize; 4];
    let mut torsion_theta = 0;
    let mut next_hinge = 0;
    for (theta, j) in joints
        .iter()
        .filter(|j| j.kind != JointKind::Actuator)
        .enumerate()
    {
        match j.kind {
            JointKind::TorsionLink => torsion_theta = theta,
            _ => {
                hinge_thetas[next_hinge] = theta;
                next_hinge += 1;
            }
        }
    }
    let l0 = joints[0].z;
    let chain = std::array::from_fn(|k| {
        if k < 5 {
            joints[k + 1].z - joints[k].z
        } else {
            z - joints[5].z
        }
    });
    Ok(ArmLayout {
        joints,
        hinges,
        torsion: *torsion,
        actuator,
        hinge_thetas,
        torsion_theta,
        l0,
        chain,
        length: z,
    })
}

/// The six joint screws at the neutral pose must be independent; if not, names the
/// joints that are dependent.
fn check_independent(
    joints: &[ArmJoint],
    seq_path: &[Seg],
    arm: &str,
    arm_length: f64,
) -> Result<(), Issue> {
    let scale = arm_length.max(f64::MIN_POSITIVE);
    let cols: Vec<Vector6<f64>> = joints.iter().map(|j| screw(j, scale)).collect();
    let m = Matrix6::from_columns(&cols);
    let sv = SVD::new(m, false, false).singular_values;
    let (max, min) = (sv.max(), sv.min());
    let condition = min / max;
    if condition >= MIN_SCREW_CONDITION {
        return Ok(());
    }
    // Which joints: the screws fall into independent blocks, {ω_x, v_y} of the
    // x-hinges, {ω_y, v_x} of the y-hinges, {ω_z} of the torsion links, {v_z} of the
    // actuator; each block needs exactly its dimension of joints, and two parallel
    // hinges must sit at different places.
    let name = |j: &ArmJoint| match &j.kind {
        JointKind::Actuator => "actuator".to_owned(),
        JointKind::TorsionLink => "torsion_link".to_owned(),
        JointKind::Hinge { axis, .. } => match axis {
            HingeAxis::X => "hinge(x)".to_owned(),
            HingeAxis::Y => "hinge(y)".to_owned(),
        },
    };
    let at_element = |j: &ArmJoint| element_path(seq_path, j.element.unwrap_or(0));
    let list = |js: &[&ArmJoint]| {
        js.iter()
            .map(|j| match j.element {
                Some(e) => format!("{} (element {e}, pivot at z = {:?} m)", name(j), j.z),
                None => "actuator (first)".to_owned(),
            })
            .collect::<Vec<_>>()
            .join(", ")
    };
    let of = |pred: &dyn Fn(&JointKind) -> bool| {
        joints.iter().filter(|j| pred(&j.kind)).collect::<Vec<_>>()
    };
    let xs = of(&|k| {
        matches!(
            k,
            JointKind::Hinge {
                axis: HingeAxis::X,
                ..
            }
        )
    });
    let ys = of(&|k| {
        matches!(
            k,
            JointKind::Hinge {
                axis: HingeAxis::Y,
                ..
            }
        )
    });
    let ts = of(&|k| *k == JointKind::TorsionLink);
    let head = format!(
        "{arm}: the six joint screws are dependent at the neutral pose (condition {condition:.1e} < {MIN_SCREW_CONDITION:e}), so the arm is singular"
    );
    let too_many = |js: &[&ArmJoint], what: &str, most: usize, why: &str| {
        let mut at = at_element(js[most]);
        if matches!(js[most].kind, JointKind::Hinge { .. }) {
            at.push(Seg::key("axis"));
        }
        issue(
            &at,
            format!(
                "{head}: {} {what} ({}); at most {most} are independent: {why}",
                js.len(),
                list(js)
            ),
        )
    };
    if ts.len() > 1 {
        return Err(too_many(
            &ts,
            "torsion links",
            1,
            "they all rotate about the arm's own axis",
        ));
    }
    for (js, what) in [(&xs, "x-hinges"), (&ys, "y-hinges")] {
        if js.len() > 2 {
            return Err(too_many(
                js,
                what,
                2,
                "parallel axes in one plane give one rotation and one translation",
            ));
        }
    }
    for (js, what) in [(&xs, "x-hinges"), (&ys, "y-hinges")] {
        if let [a, b] = js.as_slice()
            && ((a.z - b.z) / scale).abs() < MIN_SCREW_CONDITION.sqrt()
        {
            return Err(issue(
                &at_element(b),
                format!(
                    "{head}: two {what} at (nearly) the same place ({}): their screws coincide; move them apart along the arm",
                    list(&[a, b])
                ),
            ));
        }
    }
    Err(issue(
        seq_path,
        format!(
            "{head}: it needs two x-hinges at different places, two y-hinges at different places and one torsion link besides the actuator"
        ),
    ))
}
