//! A flexure Gough–Stewart hexapod (inclined struts of ~80 mm) with arms of
//! any joint sequence, and the chain of any sequence as an independent
//! product of 4×4 matrices.

use super::{M4, mat4_mul, rx, ry, rz, trans, tz, x_hinge, y_hinge};
use flexfit_kinematics::{
    ArmParams, ArmSequence, HingeShift, Joint, LoadCorrection, Manipulator, Pose,
};

use Joint::{Actuator as A, HingeX as X, HingeY as Y, Torsion as T};

/// The actuator inside the strut, between two universal joints: x, y at the
/// base, the actuator, the torsion link, x, y at the top.
pub const STRUT_XY: ArmSequence = ArmSequence {
    joints: [X, Y, A, T, X, Y],
};
/// hinge(y) before hinge(x), the torsion link below the actuator.
pub const STRUT_YX: ArmSequence = ArmSequence {
    joints: [Y, X, T, A, Y, X],
};
/// The actuator at the base, hinge(y) before hinge(x).
pub const BASE_YX: ArmSequence = ArmSequence {
    joints: [A, Y, X, T, Y, X],
};

/// Half-ranges of the hexapod's workspace: x, y, z [m], a, b, c [rad].
pub const HEXAPOD_WORKSPACE: [f64; 6] = [1e-3, 1e-3, 0.5e-3, 10e-3, 10e-3, 10e-3];

/// Lengths between the joints as fractions of the strut: a short universal
/// joint (2 mm between its hinges) at each end.
fn lengths(seq: &ArmSequence, total: f64) -> [f64; 6] {
    // where each joint sits: the universal joints' hinges 2 mm apart, the
    // middle joints spread along the strut
    let mut l = match seq.actuator() {
        0 => [3e-3, 2e-3, 30e-3, 30e-3, 2e-3, 0.0],
        _ => [2e-3, 30e-3, 15e-3, 15e-3, 2e-3, 0.0],
    };
    let used: f64 = l.iter().sum();
    l[5] = total - used;
    l
}

/// The hexapod's arm `i` with the joint sequence `seq`: base points on a
/// 45 mm circle at z = −75 mm, attachment points on a 30 mm circle at z = 0,
/// in pairs; z along the strut, x horizontal.
pub fn hexapod_arm(i: usize, seq: ArmSequence) -> ArmParams {
    let pair = (i / 2) as f64 * 120f64.to_radians();
    let side = if i & 1 == 0 { -1.0 } else { 1.0 };
    let (sb, cb) = (pair + side * 12f64.to_radians()).sin_cos();
    let (st, ct) = (pair + side * 48f64.to_radians()).sin_cos();
    let base = [45e-3 * cb, 45e-3 * sb, -75e-3];
    let attach = [30e-3 * ct, 30e-3 * st, 0.0];
    let d: [f64; 3] = core::array::from_fn(|k| attach[k] - base[k]);
    let len = (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]).sqrt();
    let z = d.map(|v| v / len);
    let h = (z[0] * z[0] + z[1] * z[1]).sqrt();
    let x = [-z[1] / h, z[0] / h, 0.0];
    let y = super::cross(z, x);
    // the four hinges in sequence order, each with the pivot shift of its axis
    let axes = seq.hinge_axes();
    let hinges: [HingeShift; 4] =
        core::array::from_fn(|k| if axes[k] == 0 { x_hinge() } else { y_hinge() });
    let l = lengths(&seq, len);
    ArmParams {
        base,
        attach,
        frame: [x, y, z],
        base_frame: [x, y, z],
        lengths: l,
        hinges,
        load_correction: LoadCorrection::NONE,
        sequence: seq,
    }
}

/// The hexapod with every arm of sequence `seq`.
pub fn hexapod(seq: ArmSequence) -> Manipulator {
    Manipulator {
        arms: core::array::from_fn(|i| hexapod_arm(i, seq)),
    }
}

/// A pose from fractions u ∈ [−1, 1]⁶ of the hexapod's workspace.
pub fn hexapod_pose(u: [f64; 6]) -> Pose {
    Pose::from_array(core::array::from_fn(|k| u[k] * HEXAPOD_WORKSPACE[k]))
}

/// T(q) = [R_b, b] · J1(q1) Tz(l1) · … · J6(q6) Tz(l6) · [R_aᵀ, −R_aᵀ p] for
/// the arm's sequence, q = (r, θ1 … θ5) with the angles in sequence order,
/// X(θ) = Trans(ε(θ)) Rx(θ) and Y(θ) = Trans(ε(θ)) Ry(θ) when `shift`
/// (the hinges' shifts in sequence order), written out from the definition.
pub fn sequence_4x4(arm: &ArmParams, shift: bool, q: &[f64; 6]) -> M4 {
    let f = &arm.frame;
    let fb = &arm.base_frame;
    let mut t: M4 = [
        [fb[0][0], fb[1][0], fb[2][0], arm.base[0]],
        [fb[0][1], fb[1][1], fb[2][1], arm.base[1]],
        [fb[0][2], fb[1][2], fb[2][2], arm.base[2]],
        [0.0, 0.0, 0.0, 1.0],
    ];
    let (mut angle, mut hinge) = (1, 0);
    for (k, joint) in arm.sequence.joints.iter().enumerate() {
        let j = match joint {
            A => tz(q[0]),
            T => {
                angle += 1;
                rz(q[angle - 1])
            }
            X | Y => {
                let th = q[angle];
                angle += 1;
                let h = &arm.hinges[hinge];
                hinge += 1;
                let e = if shift {
                    trans(core::array::from_fn(|c| {
                        super::poly(&h.coefficients[c], h.degree, th)
                    }))
                } else {
                    trans([0.0; 3])
                };
                let rot = if *joint == X { rx(th) } else { ry(th) };
                mat4_mul(&e, &rot)
            }
        };
        t = mat4_mul(&mat4_mul(&t, &j), &tz(arm.lengths[k]));
    }
    let rtp: [f64; 3] =
        core::array::from_fn(|k| -(0..3).map(|j| f[k][j] * arm.attach[j]).sum::<f64>());
    let end: M4 = [
        [f[0][0], f[0][1], f[0][2], rtp[0]],
        [f[1][0], f[1][1], f[1][2], rtp[1]],
        [f[2][0], f[2][1], f[2][2], rtp[2]],
        [0.0, 0.0, 0.0, 1.0],
    ];
    mat4_mul(&t, &end)
}
