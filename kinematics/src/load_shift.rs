//! Load-dependent set-point correction of an arm (beyond the paper).
//!
//! Inside an arm every hinge carries the wrench that balances the joint
//! stiffnesses (mostly the torsion link's torque), and at large angles the
//! hinges answer it nonlinearly, which the pivot shifts ε(θ), fitted on hinges
//! turned by a pure moment, do not contain. That wrench is a function of the
//! joint angles alone, and so is the set-point error it causes: Δr(θ1 … θ5),
//! fitted by the fitter (`flexfit_fitter::load_shift`) as a polynomial without
//! constant term in the scaled angles θ / s.

use crate::Real;

/// Highest total degree of the correction polynomial.
pub const LOAD_SHIFT_MAX_DEGREE: usize = 4;

/// Monomials of total degree 1 … [`LOAD_SHIFT_MAX_DEGREE`] in five variables.
pub const LOAD_SHIFT_TERMS: usize = 125;

/// Number of monomials of total degree 1 … `degree` in five variables.
pub const fn load_shift_terms(degree: usize) -> usize {
    // C(degree + 5, 5) − 1
    let d = if degree > LOAD_SHIFT_MAX_DEGREE {
        LOAD_SHIFT_MAX_DEGREE
    } else {
        degree
    };
    (d + 1) * (d + 2) * (d + 3) * (d + 4) * (d + 5) / 120 - 1
}

/// For each monomial (graded order: degree 1, 2, …; within a degree, each
/// monomial of the degree below times x_j, j from its last variable on), the
/// monomial it extends (`u8::MAX` for degree 1) and the variable it multiplies.
const RECIPE: [(u8, u8); LOAD_SHIFT_TERMS] = recipe();

const fn recipe() -> [(u8, u8); LOAD_SHIFT_TERMS] {
    let mut out = [(0u8, 0u8); LOAD_SHIFT_TERMS];
    let mut n = 0;
    while n < 5 {
        out[n] = (u8::MAX, n as u8);
        n += 1;
    }
    let (mut start, mut end) = (0, 5);
    let mut degree = 2;
    while degree <= LOAD_SHIFT_MAX_DEGREE {
        let mut m = start;
        while m < end {
            let mut j = out[m].1 as usize;
            while j < 5 {
                out[n] = (m as u8, j as u8);
                n += 1;
                j += 1;
            }
            m += 1;
        }
        start = end;
        end = n;
        degree += 1;
    }
    out
}

/// The correction Δr(θ) = Σ c_k m_k(θ1/s, …, θ5/s) of one arm, m, over the
/// monomials m_k in the order of [`LoadShift::monomials`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LoadShift<T = f64> {
    /// Coefficient of each monomial, m; those beyond [`terms`](Self::terms)
    /// are ignored.
    pub coefficients: [T; LOAD_SHIFT_TERMS],
    /// Total degree, 0 (no correction) … [`LOAD_SHIFT_MAX_DEGREE`].
    pub degree: usize,
    /// 1 / s, 1/rad: the angles are scaled by it before the monomials are
    /// formed (s is the largest angle of the fit's samples).
    pub inverse_scale: T,
}

impl<T: Real> LoadShift<T> {
    /// No correction (Δr ≡ 0).
    pub const NONE: Self = LoadShift {
        coefficients: [T::ZERO; LOAD_SHIFT_TERMS],
        degree: 0,
        inverse_scale: T::ONE,
    };

    /// Number of monomials in use.
    pub const fn terms(&self) -> usize {
        load_shift_terms(self.degree)
    }

    /// The monomials of the scaled angles θ / s (rad / rad), in coefficient
    /// order; entries beyond [`terms`](Self::terms) are left alone.
    pub fn monomials(&self, angles: &[T; 5], out: &mut [T; LOAD_SHIFT_TERMS]) {
        let x: [T; 5] = core::array::from_fn(|i| angles[i] * self.inverse_scale);
        let n = self.terms();
        for (k, &(from, var)) in RECIPE.iter().enumerate().take(n) {
            let v = x[var as usize % 5];
            out[k] = if from == u8::MAX {
                v
            } else {
                out[from as usize % LOAD_SHIFT_TERMS] * v
            };
        }
    }

    /// Δr, m, at the joint angles θ1 … θ5 \[rad\]; exactly 0 with
    /// [`NONE`](Self::NONE) or at θ = 0.
    pub fn correction(&self, angles: &[T; 5]) -> T {
        let mut m = [T::ZERO; LOAD_SHIFT_TERMS];
        self.monomials(angles, &mut m);
        let mut sum = T::ZERO;
        for k in 0..self.terms() {
            sum += self.coefficients[k] * m[k];
        }
        sum
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn term_counts() {
        assert_eq!(load_shift_terms(1), 5);
        assert_eq!(load_shift_terms(2), 20);
        assert_eq!(load_shift_terms(3), 55);
        assert_eq!(load_shift_terms(4), LOAD_SHIFT_TERMS);
    }

    #[test]
    fn monomials_are_distinct_products_of_the_right_degree() {
        // with x = (2, 3, 5, 7, 11) every monomial is a distinct integer whose prime
        // factors give its exponents
        let s = LoadShift::<f64> {
            degree: 4,
            ..LoadShift::NONE
        };
        let mut m = [0.0; LOAD_SHIFT_TERMS];
        s.monomials(&[2.0, 3.0, 5.0, 7.0, 11.0], &mut m);
        let mut seen = [0u64; LOAD_SHIFT_TERMS];
        for k in 0..LOAD_SHIFT_TERMS {
            let mut v = m[k] as u64;
            assert_eq!(v as f64, m[k]);
            let mut degree = 0;
            for p in [2, 3, 5, 7, 11] {
                while v.is_multiple_of(p) {
                    v /= p;
                    degree += 1;
                }
            }
            assert_eq!(v, 1);
            let expected = match k {
                0..5 => 1,
                5..20 => 2,
                20..55 => 3,
                _ => 4,
            };
            assert_eq!(degree, expected, "monomial {k}");
            assert!(!seen.contains(&(m[k] as u64)), "monomial {k} repeated");
            seen[k] = m[k] as u64;
        }
    }

    #[test]
    fn none_and_neutral_are_exactly_zero() {
        assert_eq!(
            LoadShift::<f64>::NONE.correction(&[0.1, -0.2, 0.3, 0.0, 1.0]),
            0.0
        );
        let s = LoadShift::<f64> {
            coefficients: [1e-6; LOAD_SHIFT_TERMS],
            degree: 4,
            inverse_scale: 5.0,
        };
        assert_eq!(s.correction(&[0.0; 5]), 0.0);
    }
}
