//! The mirror pose in the paper's parameterisation (eq. 6–7): translation (x, y, z) and
//! rotation angles (a, b, c) with Euler parameters λ1 = sin(a/2), λ2 = sin(b/2),
//! λ3 = sin(c/2), λ0 = √(1 − λ1² − λ2² − λ3²), i.e. the unit quaternion (λ0, λ1, λ2, λ3).

use nalgebra::{Quaternion, UnitQuaternion, Vector3};

/// A pose that has no rotation: λ1² + λ2² + λ3² > 1 or a non-finite number.
#[derive(Debug, Clone, Copy, PartialEq, thiserror::Error)]
#[error(
    "pose {0:?} (m, rad) is not finite or not a rotation (sin²(a/2) + sin²(b/2) + sin²(c/2) > 1)"
)]
pub struct PoseError(pub [f64; 6]);

/// Translation (m) and rotation of the mirror frame for the pose (x, y, z, a, b, c).
pub fn from_xyzabc(p: &[f64; 6]) -> Result<(Vector3<f64>, UnitQuaternion<f64>), PoseError> {
    if !p.iter().all(|v| v.is_finite()) {
        return Err(PoseError(*p));
    }
    let l1 = (0.5 * p[3]).sin();
    let l2 = (0.5 * p[4]).sin();
    let l3 = (0.5 * p[5]).sin();
    let s = l1 * l1 + l2 * l2 + l3 * l3;
    if s > 1.0 {
        return Err(PoseError(*p));
    }
    let q = UnitQuaternion::new_unchecked(Quaternion::new((1.0 - s).sqrt(), l1, l2, l3));
    Ok((Vector3::new(p[0], p[1], p[2]), q))
}

/// The pose (x, y, z, a, b, c) of a mirror frame (translation in m), with λ0 ≥ 0.
pub fn to_xyzabc(translation: &Vector3<f64>, rotation: &UnitQuaternion<f64>) -> [f64; 6] {
    let q = rotation.quaternion();
    let sign = if q.w < 0.0 { -1.0 } else { 1.0 };
    let angle = |l: f64| 2.0 * (sign * l).clamp(-1.0, 1.0).asin();
    [
        translation.x,
        translation.y,
        translation.z,
        angle(q.i),
        angle(q.j),
        angle(q.k),
    ]
}
