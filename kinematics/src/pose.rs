//! The mirror pose and its rotation parameterisation (paper eq. 6–7).

use crate::linalg::M3;
use crate::{Error, Real};

/// Pose of the mirror frame in the global frame.
///
/// `x, y, z` \[m\] translate the mirror centre; `a, b, c` \[rad\] parameterise the
/// rotation by Euler parameters (paper eq. 6–7): λ1 = sin(a/2),
/// λ2 = sin(b/2), λ3 = sin(c/2), λ0 = √(1 − λ1² − λ2² − λ3²) ≥ 0, i.e. the unit
/// quaternion (λ0, λ1, λ2, λ3). For small angles a, b, c are the rotations
/// about the global x, y, z axes. The neutral pose is all zeros.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Pose<T = f64> {
    /// Translation along global x, m.
    pub x: T,
    /// Translation along global y, m.
    pub y: T,
    /// Translation along global z, m.
    pub z: T,
    /// Rotation parameter a = 2 asin(λ1), rad.
    pub a: T,
    /// Rotation parameter b = 2 asin(λ2), rad.
    pub b: T,
    /// Rotation parameter c = 2 asin(λ3), rad.
    pub c: T,
}

/// Euler parameters of a pose with what the Jacobians need.
pub(crate) struct Lambda<T> {
    /// (λ0, λ1, λ2, λ3).
    pub q: [T; 4],
    /// (cos(a/2), cos(b/2), cos(c/2)).
    pub half_cos: [T; 3],
}

impl<T: Real> Pose<T> {
    /// The neutral pose (all zeros).
    pub const NEUTRAL: Self = Pose {
        x: T::ZERO,
        y: T::ZERO,
        z: T::ZERO,
        a: T::ZERO,
        b: T::ZERO,
        c: T::ZERO,
    };

    /// A pose from its translation \[m\] and rotation parameters \[rad\].
    pub const fn new(x: T, y: T, z: T, a: T, b: T, c: T) -> Self {
        Pose { x, y, z, a, b, c }
    }

    /// A pose from `[x, y, z, a, b, c]` (m, rad).
    pub const fn from_array(v: [T; 6]) -> Self {
        Pose {
            x: v[0],
            y: v[1],
            z: v[2],
            a: v[3],
            b: v[4],
            c: v[5],
        }
    }

    /// `[x, y, z, a, b, c]` (m, rad).
    pub const fn to_array(&self) -> [T; 6] {
        [self.x, self.y, self.z, self.a, self.b, self.c]
    }

    /// The translation `[x, y, z]`, m.
    pub const fn translation(&self) -> [T; 3] {
        [self.x, self.y, self.z]
    }

    /// `Err(NotFinite)` naming the first field that is NaN or ±∞.
    pub fn check_finite(&self) -> Result<(), Error> {
        const NAMES: [&str; 6] = ["pose.x", "pose.y", "pose.z", "pose.a", "pose.b", "pose.c"];
        for (v, what) in self.to_array().iter().zip(NAMES) {
            if !v.is_finite() {
                return Err(Error::NotFinite { what });
            }
        }
        Ok(())
    }

    /// Euler parameters (λ0, λ1, λ2, λ3), dimensionless, λ0 ≥ 0 (paper eq. 6–7).
    ///
    /// Fails if a field is not finite or λ1² + λ2² + λ3² > 1.
    pub fn euler_parameters(&self) -> Result<[T; 4], Error> {
        self.check_finite()?;
        Ok(self.lambda()?.q)
    }

    /// Rotation matrix of the pose, row-major (`r[row][col]`), dimensionless.
    pub fn rotation(&self) -> Result<[[T; 3]; 3], Error> {
        self.check_finite()?;
        let m = rotation_minus_identity(&self.lambda()?.q);
        let mut r = m;
        for (i, row) in r.iter_mut().enumerate() {
            row[i] += T::ONE;
        }
        Ok(r)
    }

    /// The pose with translation `translation` \[m\] and the rotation of the
    /// quaternion `lambda` = (λ0, λ1, λ2, λ3). `lambda` is normalised; its
    /// sign is chosen so that λ0 ≥ 0.
    pub fn from_euler_parameters(translation: [T; 3], lambda: [T; 4]) -> Result<Self, Error> {
        for v in translation {
            if !v.is_finite() {
                return Err(Error::NotFinite {
                    what: "translation",
                });
            }
        }
        let n2 = lambda[0] * lambda[0]
            + lambda[1] * lambda[1]
            + lambda[2] * lambda[2]
            + lambda[3] * lambda[3];
        if !n2.is_finite() {
            return Err(Error::NotFinite {
                what: "euler parameters",
            });
        }
        if !(n2 > T::ZERO) {
            return Err(Error::NotARotation);
        }
        let mut inv = T::ONE / n2.sqrt();
        if lambda[0] < T::ZERO {
            inv = -inv;
        }
        let two = T::ONE + T::ONE;
        let angle = |l: T| {
            let mut s = l * inv;
            if s > T::ONE {
                s = T::ONE;
            }
            if s < -T::ONE {
                s = -T::ONE;
            }
            two * s.asin()
        };
        Ok(Pose {
            x: translation[0],
            y: translation[1],
            z: translation[2],
            a: angle(lambda[1]),
            b: angle(lambda[2]),
            c: angle(lambda[3]),
        })
    }

    /// The pose with translation `translation` \[m\] and rotation matrix
    /// `rotation` (row-major). The matrix must be orthonormal to within 1e-6
    /// (f64) or 1e-3 (f32), else `Err(NotARotation)`.
    pub fn from_rotation(translation: [T; 3], rotation: &[[T; 3]; 3]) -> Result<Self, Error> {
        let r = rotation;
        for row in r {
            for v in row {
                if !v.is_finite() {
                    return Err(Error::NotFinite { what: "rotation" });
                }
            }
        }
        // RᵀR = I within a tolerance that still accepts a rotation rounded to
        // the type's precision.
        let tol = T::from_f64(if T::EPSILON.to_f64() < 1e-10 {
            1e-6
        } else {
            1e-3
        });
        for i in 0..3 {
            for j in 0..3 {
                let g = r[0][i] * r[0][j] + r[1][i] * r[1][j] + r[2][i] * r[2][j];
                let expected = if i == j { T::ONE } else { T::ZERO };
                if !((g - expected).abs() <= tol) {
                    return Err(Error::NotARotation);
                }
            }
        }
        let det = r[0][0] * (r[1][1] * r[2][2] - r[1][2] * r[2][1])
            - r[0][1] * (r[1][0] * r[2][2] - r[1][2] * r[2][0])
            + r[0][2] * (r[1][0] * r[2][1] - r[1][1] * r[2][0]);
        if !(det > T::ZERO) {
            return Err(Error::NotARotation);
        }
        Self::from_euler_parameters(translation, quaternion_of(r))
    }

    /// Euler parameters and half-angle cosines; fields assumed finite.
    #[inline(always)]
    pub(crate) fn lambda(&self) -> Result<Lambda<T>, Error> {
        let half = T::from_f64(0.5);
        let (sa, ca) = crate::chain::sin_cos(self.a * half);
        let (sb, cb) = crate::chain::sin_cos(self.b * half);
        let (sc, cc) = crate::chain::sin_cos(self.c * half);
        let l = [sa, sb, sc];
        let s = l[0] * l[0] + l[1] * l[1] + l[2] * l[2];
        if !(s <= T::ONE) {
            return Err(Error::NotRepresentable {
                sum_of_squares: s.to_f64(),
            });
        }
        Ok(Lambda {
            q: [(T::ONE - s).sqrt(), l[0], l[1], l[2]],
            half_cos: [ca, cb, cc],
        })
    }
}

/// R − I of the unit quaternion `q` = (λ0, λ1, λ2, λ3), row-major. Formed
/// directly (not as R then − I) so that small rotations keep full relative
/// precision and the neutral pose gives exact zeros.
#[inline(always)]
pub(crate) fn rotation_minus_identity<T: crate::lanes::Num>(q: &[T; 4]) -> M3<T> {
    let [l0, l1, l2, l3] = *q;
    let two = T::cst(1.0) + T::cst(1.0);
    [
        [
            -two * (l2 * l2 + l3 * l3),
            two * (l1 * l2 - l0 * l3),
            two * (l1 * l3 + l0 * l2),
        ],
        [
            two * (l1 * l2 + l0 * l3),
            -two * (l1 * l1 + l3 * l3),
            two * (l2 * l3 - l0 * l1),
        ],
        [
            two * (l1 * l3 - l0 * l2),
            two * (l2 * l3 + l0 * l1),
            -two * (l1 * l1 + l2 * l2),
        ],
    ]
}

/// Unit quaternion of a rotation matrix by Shepperd's method: the paper's
/// eq. 6 when the trace dominates, another diagonal element otherwise, so
/// that no branch divides by a small number.
fn quaternion_of<T: Real>(r: &[[T; 3]; 3]) -> [T; 4] {
    let one = T::ONE;
    let quarter = T::from_f64(0.25);
    let half = T::from_f64(0.5);
    let tr = r[0][0] + r[1][1] + r[2][2];
    if tr >= r[0][0] && tr >= r[1][1] && tr >= r[2][2] {
        let l0 = half * (one + tr).sqrt();
        let k = quarter / l0;
        [
            l0,
            (r[2][1] - r[1][2]) * k,
            (r[0][2] - r[2][0]) * k,
            (r[1][0] - r[0][1]) * k,
        ]
    } else if r[0][0] >= r[1][1] && r[0][0] >= r[2][2] {
        let l1 = half * (one + r[0][0] - r[1][1] - r[2][2]).sqrt();
        let k = quarter / l1;
        [
            (r[2][1] - r[1][2]) * k,
            l1,
            (r[0][1] + r[1][0]) * k,
            (r[0][2] + r[2][0]) * k,
        ]
    } else if r[1][1] >= r[2][2] {
        let l2 = half * (one - r[0][0] + r[1][1] - r[2][2]).sqrt();
        let k = quarter / l2;
        [
            (r[0][2] - r[2][0]) * k,
            (r[0][1] + r[1][0]) * k,
            l2,
            (r[1][2] + r[2][1]) * k,
        ]
    } else {
        let l3 = half * (one - r[0][0] - r[1][1] + r[2][2]).sqrt();
        let k = quarter / l3;
        [
            (r[1][0] - r[0][1]) * k,
            (r[0][2] + r[2][0]) * k,
            (r[1][2] + r[2][1]) * k,
            l3,
        ]
    }
}
