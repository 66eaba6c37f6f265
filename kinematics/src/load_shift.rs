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
use crate::lanes::{Num, P2};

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

    /// The monomials of the scaled angles x = θ · `inverse_scale` in
    /// coefficient order: depth first over i ≤ j ≤ k ≤ l, i.e. x_i, then
    /// x_i x_i, x_i x_i x_i, x_i x_i x_i x_i, x_i x_i x_i x_{i+1}, …, then
    /// x_i x_{i+1}, … (the order of the nested Horner scheme of
    /// [`correction`](Self::correction)); entries beyond
    /// [`terms`](Self::terms) are left alone.
    pub fn monomials(&self, angles: &[T; 5], out: &mut [T; LOAD_SHIFT_TERMS]) {
        let x: [T; 5] = core::array::from_fn(|i| angles[i] * self.inverse_scale);
        let d = self.degree;
        let mut n = 0;
        let mut put = |v: T| {
            if let Some(slot) = out.get_mut(n) {
                *slot = v;
            }
            n += 1;
        };
        for i in 0..5 {
            put(x[i]);
            if d < 2 {
                continue;
            }
            for j in i..5 {
                let xij = x[i] * x[j];
                put(xij);
                if d < 3 {
                    continue;
                }
                for k in j..5 {
                    let xijk = xij * x[k];
                    put(xijk);
                    if d < 4 {
                        continue;
                    }
                    for l in k..5 {
                        put(xijk * x[l]);
                    }
                }
            }
        }
    }

    /// Δr, m, at the joint angles θ1 … θ5 \[rad\]; exactly 0 with
    /// [`NONE`](Self::NONE) or at θ = 0.
    pub fn correction(&self, angles: &[T; 5]) -> T {
        if self.degree == 0 {
            return T::ZERO;
        }
        let x: [T; 5] = core::array::from_fn(|i| angles[i] * self.inverse_scale);
        horner(self.degree, &x, |k| self.coefficients[k % LOAD_SHIFT_TERMS])
    }
}

/// The corrections of two arms at once (two-wide arithmetic), each lane
/// exactly [`LoadShift::correction`] of its arm; arms whose degrees differ
/// are done one at a time.
#[inline(always)]
pub(crate) fn correction_pair<T: Real>(s: [&LoadShift<T>; 2], angles: [&[T; 5]; 2]) -> [T; 2] {
    if s[0].degree != s[1].degree || s[0].degree == 0 {
        return [s[0].correction(angles[0]), s[1].correction(angles[1])];
    }
    let x: [P2<T>; 5] = core::array::from_fn(|i| {
        P2([
            angles[0][i] * s[0].inverse_scale,
            angles[1][i] * s[1].inverse_scale,
        ])
    });
    let c = |k: usize| {
        let k = k % LOAD_SHIFT_TERMS;
        P2([s[0].coefficients[k], s[1].coefficients[k]])
    };
    horner(s[0].degree, &x, c).0
}

/// Σ c_k m_k(x) by the nested Horner scheme x_i (c_i + Σ_j x_j (c_ij +
/// Σ_k x_k (c_ijk + Σ_l x_l c_ijkl))), one multiply-add per coefficient.
#[inline(always)]
fn horner<N: Num>(degree: usize, x: &[N; 5], c: impl Fn(usize) -> N) -> N {
    let mut n = 0;
    let mut total = N::cst(0.0);
    for i in 0..5 {
        let mut si = c(n);
        n += 1;
        if degree >= 2 {
            for j in i..5 {
                let mut sj = c(n);
                n += 1;
                if degree >= 3 {
                    for k in j..5 {
                        let mut sk = c(n);
                        n += 1;
                        if degree >= 4 {
                            for l in k..5 {
                                sk += x[l] * c(n);
                                n += 1;
                            }
                        }
                        sj += x[k] * sk;
                    }
                }
                si += x[j] * sj;
            }
        }
        total += x[i] * si;
    }
    total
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
        let mut counts = [0; 4];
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
            assert!((1..=4).contains(&degree), "monomial {k}");
            counts[degree - 1] += 1;
            assert!(!seen.contains(&(m[k] as u64)), "monomial {k} repeated");
            seen[k] = m[k] as u64;
        }
        // C(d + 4, 4) monomials of each degree d
        assert_eq!(counts, [5, 15, 35, 70]);
    }

    #[test]
    fn horner_equals_the_sum_over_the_monomials() {
        for degree in 1..=4 {
            let mut s = LoadShift::<f64> {
                degree,
                inverse_scale: 4.0,
                ..LoadShift::NONE
            };
            for (k, c) in s.coefficients.iter_mut().enumerate() {
                *c = 1e-7 * (1.0 + k as f64).sin();
            }
            let th = [0.11, -0.07, 0.05, 0.2, -0.13];
            let mut m = [0.0; LOAD_SHIFT_TERMS];
            s.monomials(&th, &mut m);
            let direct: f64 = (0..s.terms()).map(|k| s.coefficients[k] * m[k]).sum();
            let h = s.correction(&th);
            assert!(
                (h - direct).abs() <= 1e-15 * direct.abs().max(1e-7),
                "{degree}: {h} {direct}"
            );
            let pair = correction_pair([&s, &s], [&th, &[0.0; 5]]);
            assert_eq!(pair[0].to_bits(), h.to_bits());
            assert_eq!(pair[1], 0.0);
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
