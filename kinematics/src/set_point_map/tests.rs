//! The Horner schemes against the polynomial written term by term, and the
//! gradient against the exponents' derivative written out.

use super::horner::{for_each_exponent, lane, term_count, value, value_and_gradient};
use crate::P2;

/// C(n, k).
fn binomial(n: usize, k: usize) -> usize {
    (0..k).fold(1, |acc, i| acc * (n - i) / (i + 1))
}

fn coefficients(weights: [u8; 6], degree: u8) -> (Vec<[u8; 6]>, Vec<[P2<f64>; 3]>) {
    let mut exps = Vec::new();
    for_each_exponent(weights, degree, |e| exps.push(e));
    let c = (0..exps.len())
        .map(|j| {
            core::array::from_fn(|p| {
                P2(core::array::from_fn(|l| {
                    libm::sin(1.3 * j as f64 + 0.7 * (2 * p + l) as f64)
                }))
            })
        })
        .collect();
    (exps, c)
}

extern crate std;
use std::vec::Vec;

#[test]
fn term_counts_are_the_binomials_of_the_total_degree() {
    for d in 0..=6u8 {
        assert_eq!(term_count([1; 6], d), binomial(6 + d as usize, d as usize));
    }
    // weight 2 on z and c: count the exponent vectors directly
    let mut n = 0;
    for e in 0..(7u32.pow(6)) {
        let x: [u32; 6] = core::array::from_fn(|k| (e / 7u32.pow(k as u32)) % 7);
        if x[0] + x[1] + 2 * x[2] + x[3] + x[4] + 2 * x[5] <= 6 {
            n += 1;
        }
    }
    assert_eq!(term_count([1, 1, 2, 1, 1, 2], 6), n);
    let mut seen = Vec::new();
    for_each_exponent([1, 1, 2, 1, 1, 2], 6, |e| seen.push(e));
    let len = seen.len();
    seen.sort();
    seen.dedup();
    assert_eq!(seen.len(), len, "every exponent vector once");
}

#[test]
fn horner_is_the_sum_of_its_terms_and_its_gradient_their_derivative() {
    for (weights, degree) in [
        ([1; 6], 4),
        ([1, 1, 2, 1, 1, 2], 6),
        ([2, 1, 3, 1, 2, 1], 5),
    ] {
        let (exps, c) = coefficients(weights, degree);
        let u = [0.31, -0.77, 0.52, -0.18, 0.93, -0.64];
        let pw = |k: usize, e: u8| libm::pow(u[k], e as f64);
        let pairs: [Vec<P2<f64>>; 3] = core::array::from_fn(|p| c.iter().map(|s| s[p]).collect());
        let tables = [&pairs[0][..], &pairs[1][..], &pairs[2][..]];
        let v = value(tables, &u, &weights, degree);
        let d = value_and_gradient(tables, &u, &weights, degree);
        for arm in 0..6 {
            let mut want = 0.0;
            let mut grad = [0.0; 6];
            let mut scale = 0.0;
            for (e, cj) in exps.iter().zip(&c) {
                let cj = lane(cj, arm);
                let term: f64 = (0..6).map(|k| pw(k, e[k])).product();
                want += cj * term;
                scale += (cj * term).abs();
                for k in 0..6 {
                    if e[k] > 0 {
                        let dk: f64 = (0..6)
                            .map(|q| {
                                if q == k {
                                    e[q] as f64 * pw(q, e[q] - 1)
                                } else {
                                    pw(q, e[q])
                                }
                            })
                            .product();
                        grad[k] += cj * dk;
                    }
                }
            }
            let tol = 1e-14 * scale.max(1.0) * exps.len() as f64;
            assert!((lane(&v, arm) - want).abs() <= tol, "value {arm}");
            assert_eq!(
                lane(&v, arm),
                lane(&d.v, arm),
                "the dual's value is the value"
            );
            for k in 0..6 {
                assert!(
                    (lane(&d.d[k], arm) - grad[k]).abs() <= 10.0 * tol,
                    "d/du{k} of arm {arm}: {} against {}",
                    lane(&d.d[k], arm),
                    grad[k]
                );
            }
        }
    }
}
