//! Rotation helpers on unit quaternions: exponential and logarithm maps
//! accurate to round-off at small and large angles (no Euler angles anywhere).

use nalgebra::{Matrix3, Quaternion, UnitQuaternion, Vector3};

/// The rotation by the rotation vector `psi` (axis × angle, rad).
pub fn exp(psi: &Vector3<f64>) -> UnitQuaternion<f64> {
    let angle = psi.norm();
    let half = 0.5 * angle;
    // sin(x)/x written so that it stays exact near zero
    let s = if angle < 1e-6 {
        0.5 * (1.0 - half * half / 6.0)
    } else {
        half.sin() / angle
    };
    UnitQuaternion::new_unchecked(Quaternion::new(half.cos(), s * psi.x, s * psi.y, s * psi.z))
}

/// The rotation vector of `q` (axis × angle, angle in [0, π], rad).
pub fn log(q: &UnitQuaternion<f64>) -> Vector3<f64> {
    let q = q.quaternion();
    let (w, v) = if q.w < 0.0 {
        (-q.w, -q.imag())
    } else {
        (q.w, q.imag())
    };
    let s = v.norm();
    if s < 1e-8 {
        // atan2(s, w) / s = (1/w)(1 − s²/(3w²) + …); the cubic term is below round-off here
        v * (2.0 / w) * (1.0 - s * s / (3.0 * w * w))
    } else {
        v * (2.0 * s.atan2(w) / s)
    }
}

/// The skew-symmetric matrix of `v`: hat(v) u = v × u.
pub fn hat(v: &Vector3<f64>) -> Matrix3<f64> {
    Matrix3::new(0.0, -v.z, v.y, v.z, 0.0, -v.x, -v.y, v.x, 0.0)
}

/// Unit quaternion as `[w, x, y, z]`.
pub fn to_wxyz(q: &UnitQuaternion<f64>) -> [f64; 4] {
    [q.w, q.i, q.j, q.k]
}
