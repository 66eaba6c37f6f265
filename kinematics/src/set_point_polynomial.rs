//! The load correction's polynomial when the arm's set-point is one of its
//! variables: with the actuator inside the strut the joints' lever arms change
//! with r, and so does the wrench the hinges carry, so Δr = Δr(θ1 … θ5, r).
//!
//! The six variables are x = (θ1 … θ5, r) · inverse_scale (the set-point, in
//! m, scaled by the same number as the angles), the monomials those of total
//! degree 1 … 3 (83 of them, which fit the 125 coefficients of
//! [`crate::LoadCorrection`]), in the order depth first over i ≤ j ≤ k: x_i,
//! x_i x_i, x_i x_i x_i, x_i x_i x_{i+1}, …, x_i x_{i+1}, … Each monomial is a
//! product of two entries of the basis b = (1, x_0 … x_5, x_i x_j for i ≤ j),
//! as for the angles alone, and the sum runs over them in that order, so the
//! value is the same bits on every target.

use crate::Real;
use crate::monomials::monomials_up_to;

/// Variables: θ1 … θ5 and r.
pub(crate) const VARIABLES: usize = 6;

/// Highest total degree with the set-point as a variable.
pub(crate) const MAX_DEGREE: usize = 3;

/// Monomials of total degree 1 … [`MAX_DEGREE`] in six variables.
pub(crate) const TERMS: usize = monomials_up_to(VARIABLES, MAX_DEGREE, MAX_DEGREE);

/// Entries of the basis: 1, six variables, 21 products.
const BASIS: usize = 1 + VARIABLES + VARIABLES * (VARIABLES + 1) / 2;

// the basis is padded to 32 entries and indexed through `& 31`, and the
// coefficients live in the 125 of `LoadCorrection`
const _: () = assert!(BASIS <= 32 && TERMS <= crate::LOAD_CORRECTION_TERMS);

/// Index of q_ij (i ≤ j) in the basis.
const fn q_index(i: usize, j: usize) -> usize {
    1 + VARIABLES + i * VARIABLES - i * (i + 1) / 2 + j
}

/// The two basis indices of each monomial, in coefficient order.
const FACTORS: [(u8, u8); TERMS] = factors();

const fn factors() -> [(u8, u8); TERMS] {
    let mut out = [(0u8, 0u8); TERMS];
    let mut n = 0;
    let mut i = 0;
    while i < VARIABLES {
        out[n] = (0, 1 + i as u8);
        n += 1;
        let mut j = i;
        while j < VARIABLES {
            out[n] = (0, q_index(i, j) as u8);
            n += 1;
            let mut k = j;
            while k < VARIABLES {
                out[n] = (q_index(i, j) as u8, 1 + k as u8);
                n += 1;
                k += 1;
            }
            j += 1;
        }
        i += 1;
    }
    out
}

/// Total degree of a basis entry.
const fn entry_degree(f: u8) -> usize {
    if f == 0 {
        0
    } else if (f as usize) <= VARIABLES {
        1
    } else {
        2
    }
}

/// The basis (1, x, q), padded to 32 so that an index masked with 31 needs no
/// bounds check.
#[inline(always)]
fn basis<T: Real>(x: &[T; VARIABLES]) -> [T; 32] {
    let mut b = [T::ZERO; 32];
    b[0] = T::ONE;
    b[1..1 + VARIABLES].copy_from_slice(x);
    let mut n = 1 + VARIABLES;
    for i in 0..VARIABLES {
        for j in i..VARIABLES {
            b[n & 31] = x[i] * x[j];
            n += 1;
        }
    }
    b
}

/// The monomials of total degree ≤ `degree` (capped at [`MAX_DEGREE`]), in
/// coefficient order, as (position among them, factor pair).
#[inline(always)]
fn factor_list(degree: usize) -> impl Iterator<Item = (usize, (u8, u8))> {
    let degree = if degree > MAX_DEGREE {
        MAX_DEGREE
    } else {
        degree
    };
    FACTORS
        .iter()
        .copied()
        .filter(move |(a, b)| entry_degree(*a) + entry_degree(*b) <= degree)
        .enumerate()
}

/// Writes the monomials of degree ≤ `degree` at `x` into `out` in coefficient
/// order (formed exactly as [`value`] forms them); entries beyond their count,
/// or beyond `out`, are left alone.
pub(crate) fn monomials<T: Real>(degree: usize, x: &[T; VARIABLES], out: &mut [T]) {
    let b = basis(x);
    for (n, (p, q)) in factor_list(degree) {
        if let Some(slot) = out.get_mut(n) {
            *slot = b[p as usize & 31] * b[q as usize & 31];
        }
    }
}

/// Σ c(n) m_n(x) over the monomials of degree ≤ `degree`, summed in
/// coefficient order starting from +0.
pub(crate) fn value<T: Real>(degree: usize, c: impl Fn(usize) -> T, x: &[T; VARIABLES]) -> T {
    let b = basis(x);
    let mut sum = T::ZERO;
    for (n, (p, q)) in factor_list(degree) {
        sum += c(n) * (b[p as usize & 31] * b[q as usize & 31]);
    }
    sum
}

/// [`value`] (the same bits) and its gradient ∂/∂x_0 … ∂/∂x_5, by the
/// adjoint of the basis.
pub(crate) fn value_and_gradient<T: Real>(
    degree: usize,
    c: impl Fn(usize) -> T,
    x: &[T; VARIABLES],
) -> (T, [T; VARIABLES]) {
    let b = basis(x);
    let mut sum = T::ZERO;
    let mut adj = [T::ZERO; 32];
    for (n, (p, q)) in factor_list(degree) {
        let (p, q) = (p as usize & 31, q as usize & 31);
        let cn = c(n);
        sum += cn * (b[p] * b[q]);
        adj[p] += cn * b[q];
        adj[q] += cn * b[p];
    }
    let mut g = [T::ZERO; VARIABLES];
    for i in 0..VARIABLES {
        g[i] += adj[1 + i];
    }
    let mut n = 1 + VARIABLES;
    for i in 0..VARIABLES {
        for j in i..VARIABLES {
            let a = adj[n & 31];
            g[i] += a * x[j];
            g[j] += a * x[i];
            n += 1;
        }
    }
    (sum, g)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_sizes_are_the_binomial_counts() {
        assert_eq!(TERMS, 83);
        assert_eq!(BASIS, 28);
        assert_eq!(q_index(5, 5), BASIS - 1);
        assert_eq!(factor_list(1).count(), 6);
        assert_eq!(factor_list(2).count(), 27);
        assert_eq!(factor_list(3).count(), 83);
    }
}
