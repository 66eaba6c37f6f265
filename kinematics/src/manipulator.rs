//! The parameters of the six-arm manipulator: plain data, `const`-constructible.

use crate::{ArmSequence, Error, HingeShift, LoadCorrection, MAX_TERMS, Model, Real};

/// Geometry of one arm, global frame, SI units.
///
/// The arm is the serial chain
///
/// T(q) = [R_b, b] · J1(q1) · Tz(l1) · J2(q2) · Tz(l2) · … · J6(q6) · Tz(l6) ·
///        [R_aᵀ, −R_aᵀ p]
///
/// whose end is the mirror frame, with the joints J1 … J6 of `sequence`: the
/// actuator Tz(r), an x-hinge X(θ), a y-hinge Y(θ) or the torsion link
/// Rz(θ). q = (r, θ1 … θ5), r the actuator set-point, the angles numbered
/// in sequence order. For [`ArmSequence::REFERENCE`] (paper section 2.6,
/// figure 5) that is
///
/// T(q) = [R_b, b] · Tz(r + l1) · X(θ1) · Tz(l2) · Y(θ2) · Tz(l3) · Rz(θ3) ·
///        Tz(l4) · X(θ4) · Tz(l5) · Y(θ5) · Tz(l6) · [R_aᵀ, −R_aᵀ p].
///
/// R_a = `frame`, R_b = `base_frame` (equal in the design, so T(0) = I when
/// `base = attach − (l1 + … + l6) · z`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ArmParams<T = f64> {
    /// b: the base point, where the chain starts: the first joint's position
    /// at the neutral pose (the actuator output at r = 0 for the reference
    /// sequence), m.
    pub base: [T; 3],
    /// p: the attachment point on the mirror in the neutral pose, m.
    pub attach: [T; 3],
    /// R_a = [x y z], the arm frame as attached to the mirror, given by its
    /// columns: `frame[0]` = x, `frame[1]` = y, `frame[2]` = z (z along the
    /// arm toward the mirror, y = z × x). Orthonormal, dimensionless.
    pub frame: [[T; 3]; 3],
    /// R_b, the arm frame at the base (actuator mounting), columns like
    /// `frame`. Equal to `frame` unless calibration found a mounting rotation
    /// (R_b = R_a · Rx(mount_rx) · Ry(mount_ry)).
    pub base_frame: [[T; 3]; 3],
    /// l1 … l6: joint-to-joint lengths along the arm, m: `lengths[k]` from
    /// joint k + 1 to joint k + 2 of `sequence` (0-based k), `lengths[5]` from
    /// joint 6 to the attachment point (reference sequence: l1 from the base
    /// point to the first hinge pivot; the torsion joint θ3 sits between l3
    /// and l4).
    pub lengths: [T; 6],
    /// Pivot shifts of the four hinges in sequence order (reference
    /// sequence: θ1 (x), θ2 (y), θ4 (x), θ5 (y)), used by the improved D–H
    /// model only.
    pub hinges: [HingeShift<T>; 4],
    /// Load-dependent set-point correction Δr(θ1 … θ5), or Δr(θ1 … θ5, r)
    /// for an arm with the actuator inside the strut
    /// ([`LoadCorrection::has_set_point`]), m, added to r by the improved D–H
    /// model (its inverse adds it, its forward subtracts it before the chain);
    /// [`LoadCorrection::NONE`] for the pivot shifts alone.
    pub load_correction: LoadCorrection<T>,
    /// The order of the joints J1 … J6 ([`ArmSequence::REFERENCE`] for the
    /// paper's arm, which takes the specialised fast path).
    pub sequence: ArmSequence,
}

/// The whole manipulator: six arms, in the paper's order 1 … 6.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Manipulator<T = f64> {
    /// The arms; `arms[i]` is arm i + 1.
    pub arms: [ArmParams<T>; 6],
}

impl<T: Real> ArmParams<T> {
    /// l1 + … + l6, m (summed in this order).
    #[inline(always)]
    pub fn length(&self) -> T {
        let l = &self.lengths;
        l[0] + l[1] + l[2] + l[3] + l[4] + l[5]
    }

    /// Checks that the sequence is one actuator, one torsion link, two x- and
    /// two y-hinges ([`ArmSequence::defect`]), every number is finite, the lengths are positive, the
    /// frames are orthonormal and right-handed (to 1e-9 in f64, 1e-5 in f32),
    /// and each hinge's degree and range are usable. `arm` (1 ..= 6) is only
    /// used in the error.
    pub fn validate(&self, arm: u8) -> Result<(), Error> {
        let bad = |what| Err(Error::InvalidParameter { arm, what });
        if let Some(what) = self.sequence.defect() {
            return bad(what);
        }
        let finite = |v: &[T]| v.iter().all(|x| x.is_finite());
        if !finite(&self.base) {
            return bad("base point is not finite");
        }
        if !finite(&self.attach) {
            return bad("attachment point is not finite");
        }
        if !finite(&self.lengths) {
            return bad("a length is not finite");
        }
        if !self.lengths.iter().all(|&l| l > T::ZERO) {
            return bad("lengths l1 … l6 must be > 0");
        }
        let tol = T::from_f64(if T::EPSILON.to_f64() < 1e-10 {
            1e-9
        } else {
            1e-5
        });
        for (frame, name) in [
            (&self.frame, "frame is not orthonormal and right-handed"),
            (
                &self.base_frame,
                "base_frame is not orthonormal and right-handed",
            ),
        ] {
            if !frame.iter().all(|c| finite(c)) || !is_rotation(frame, tol) {
                return bad(name);
            }
        }
        for h in &self.hinges {
            if h.degree >= MAX_TERMS {
                return bad("a hinge's degree is ≥ MAX_TERMS");
            }
            if !h.coefficients.iter().all(|c| finite(c)) {
                return bad("a hinge coefficient is not finite");
            }
            if !(h.range[0] <= h.range[1]) {
                return bad("a hinge range is empty or NaN (need range[0] ≤ range[1])");
            }
            if h.parasitic.degree >= MAX_TERMS {
                return bad("a hinge's parasitic-rotation degree is ≥ MAX_TERMS");
            }
            if !h.parasitic.coefficients.iter().all(|c| finite(c)) {
                return bad("a hinge's parasitic-rotation coefficient is not finite");
            }
        }
        let s = &self.load_correction;
        let d = s.degree & !crate::LOAD_CORRECTION_SET_POINT;
        if s.has_set_point() {
            if d == 0 || d > crate::LOAD_CORRECTION_MAX_DEGREE_SET_POINT {
                return bad(
                    "a load correction with the set-point needs a degree of 1 … LOAD_CORRECTION_MAX_DEGREE_SET_POINT",
                );
            }
        } else if s.degree > crate::LOAD_CORRECTION_MAX_DEGREE {
            return bad("the load-correction degree is above LOAD_CORRECTION_MAX_DEGREE");
        }
        if !s.coefficients.iter().all(|c| c.is_finite()) || !s.inverse_scale.is_finite() {
            return bad("a load-correction coefficient or its scale is not finite");
        }
        Ok(())
    }
}

impl<T: Real> Manipulator<T> {
    /// Whether every arm has [`ArmSequence::REFERENCE`], so that the
    /// specialised path evaluates it (else every arm takes the general one).
    #[inline(always)]
    pub fn is_reference_sequence(&self) -> bool {
        self.arms.iter().all(|a| a.sequence.is_reference())
    }

    /// Whether a hinge of any arm has a parasitic rotation
    /// ([`ParasiticRotation::is_none`](crate::ParasiticRotation::is_none) is
    /// false for it).
    #[inline(always)]
    pub fn has_parasitic_rotation(&self) -> bool {
        self.arms
            .iter()
            .any(|a| a.hinges.iter().any(|h| !h.parasitic.is_none()))
    }

    /// Whether `model` takes the specialised path: every arm has
    /// [`ArmSequence::REFERENCE`] and, for the improved D–H model, no hinge
    /// has a parasitic rotation (which only the general path evaluates; the
    /// other models ignore it). Otherwise every arm takes the general path.
    #[inline(always)]
    pub fn takes_specialised_path(&self, model: Model) -> bool {
        self.is_reference_sequence() && !(model.pivot_shift() && self.has_parasitic_rotation())
    }

    /// [`ArmParams::validate`] for every arm. The kinematics never panics on
    /// invalid parameters (it returns an error or non-physical numbers), but
    /// call this once after building or perturbing parameters to learn why.
    pub fn validate(&self) -> Result<(), Error> {
        for (i, arm) in self.arms.iter().enumerate() {
            arm.validate(i as u8 + 1)?;
        }
        Ok(())
    }
}

fn is_rotation<T: Real>(cols: &[[T; 3]; 3], tol: T) -> bool {
    use crate::linalg::{cross, dot, sub};
    for i in 0..3 {
        for j in 0..3 {
            let expected = if i == j { T::ONE } else { T::ZERO };
            if !((dot(cols[i], cols[j]) - expected).abs() <= tol) {
                return false;
            }
        }
    }
    let d = sub(cross(cols[0], cols[1]), cols[2]);
    d.iter().all(|v| v.abs() <= tol)
}
