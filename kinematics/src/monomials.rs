//! Sizes of the polynomials without constant term that the load correction and
//! the free mirror's pose shift are fitted as.

/// Number of monomials of total degree 1 … d in `vars` variables,
/// d = min(`degree`, `max_degree`): C(d + vars, vars) − 1.
pub(crate) const fn monomials_up_to(vars: usize, degree: usize, max_degree: usize) -> usize {
    let d = if degree > max_degree {
        max_degree
    } else {
        degree
    };
    // C(d + k, k) = C(d + k − 1, k − 1) · (d + k) / k, an exact division at
    // every step
    let mut c = 1;
    let mut k = 1;
    while k <= vars {
        c = c * (d + k) / k;
        k += 1;
    }
    c - 1
}
