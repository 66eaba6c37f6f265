//! The well-conditioned internal problem: θ mapped onto [−1, 1], values scaled by a
//! power of two, the Chebyshev basis and its conversion to monomials.

use super::Parity;

/// Samples mapped to the well-conditioned internal problem.
pub(super) struct Scaled {
    /// t_k = (θ_k − theta_shift) / theta_scale ∈ [−1, 1].
    pub(super) t: Vec<f64>,
    /// u_k = ε_k / value_scale ∈ [−1, 1].
    pub(super) u: Vec<f64>,
    /// Centre of the θ interval [rad]; 0 under a parity, which needs θ = 0 ↔ t = 0.
    pub(super) theta_shift: f64,
    /// Half-width of the θ interval [rad] (1 if all θ coincide, which the
    /// rank check then rejects).
    pub(super) theta_scale: f64,
    /// Power of two ≥ max|ε_k| [m] (1 if all values are 0).
    pub(super) value_scale: f64,
}

impl Scaled {
    pub(super) fn new(theta: &[f64], values: &[f64], parity: Parity) -> Self {
        let (lo, hi) = theta
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), &v| {
                (lo.min(v), hi.max(v))
            });
        // Map the sampled interval onto [−1, 1], where the Chebyshev basis is
        // well conditioned. For the usual symmetric sweep the shift is exactly
        // 0; a one-sided range would otherwise use only half of [−1, 1] and
        // the sample matrix would be as ill-conditioned as monomials. Parity
        // is about θ = 0, so with Odd/Even the map must not shift.
        let (shift, half) = match parity {
            Parity::Any if !theta.is_empty() => (0.5 * (lo + hi), 0.5 * (hi - lo)),
            _ => (0.0, theta.iter().fold(0.0_f64, |m, v| m.max(v.abs()))),
        };
        let theta_scale = if half > 0.0 { half } else { 1.0 };
        let vmax = values.iter().fold(0.0_f64, |m, v| m.max(v.abs()));
        let value_scale = if vmax > 0.0 { pow2_at_least(vmax) } else { 1.0 };
        Self {
            t: theta
                .iter()
                .map(|&v| ((v - shift) / theta_scale).clamp(-1.0, 1.0))
                .collect(),
            u: values.iter().map(|&v| v / value_scale).collect(),
            theta_shift: shift,
            theta_scale,
            value_scale,
        }
    }
}

/// Smallest power of two ≥ `x` (x > 0, finite), so that dividing by it is exact.
pub(super) fn pow2_at_least(x: f64) -> f64 {
    let mut s = 2.0_f64.powi(x.log2().floor() as i32);
    while s < x {
        s *= 2.0;
    }
    while s / 2.0 >= x {
        s /= 2.0;
    }
    s
}

/// Chebyshev polynomials T_0 … T_degree at `t`.
pub(super) fn chebyshev_values(t: f64, degree: usize) -> Vec<f64> {
    let mut v = Vec::with_capacity(degree + 1);
    v.push(1.0);
    if degree >= 1 {
        v.push(t);
    }
    for j in 2..=degree {
        v.push(2.0 * t * v[j - 1] - v[j - 2]);
    }
    v
}

/// Σ_j a_j T_j(t) by Clenshaw's recurrence (stable for |t| ≤ 1).
pub(super) fn clenshaw(a: &[f64], t: f64) -> f64 {
    let (mut b1, mut b2) = (0.0, 0.0);
    for &aj in a.iter().skip(1).rev() {
        let b0 = aj + 2.0 * t * b1 - b2;
        b2 = b1;
        b1 = b0;
    }
    a.first().copied().unwrap_or(0.0) + t * b1 - b2
}

/// Monomial coefficients in t of Σ_j a_j T_j(t).
///
/// The coefficients of T_j are integers built by the three-term recurrence,
/// so they are exact and those of the wrong parity are exactly zero.
pub(super) fn chebyshev_to_monomial(a: &[f64]) -> Vec<f64> {
    let n = a.len();
    let mut out = vec![0.0; n];
    let mut prev: Vec<f64> = Vec::new(); // T_{j-1}
    let mut cur: Vec<f64> = vec![1.0]; // T_j
    for (j, &aj) in a.iter().enumerate() {
        if j > 0 {
            // T_j = 2 t T_{j-1} − T_{j-2}, with T_1 = t.
            let mut next = vec![0.0; j + 1];
            for (k, &c) in cur.iter().enumerate() {
                next[k + 1] += if j == 1 { c } else { 2.0 * c };
            }
            for (k, &c) in prev.iter().enumerate() {
                next[k] -= c;
            }
            prev = std::mem::replace(&mut cur, next);
        }
        if aj != 0.0 {
            for (k, &c) in cur.iter().enumerate() {
                out[k] += aj * c;
            }
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn chebyshev_conversion_matches_clenshaw() {
        let a = [0.3, -0.2, 0.7, 0.1, -0.05, 0.02, 0.4];
        let m = chebyshev_to_monomial(&a);
        for i in 0..=20 {
            let t = -1.0 + 0.1 * i as f64;
            let horner = m.iter().rev().fold(0.0, |acc, &c| acc * t + c);
            assert!((horner - clenshaw(&a, t)).abs() < 1e-14);
        }
        // T_4 = 8t^4 − 8t^2 + 1 exactly.
        assert_eq!(
            chebyshev_to_monomial(&[0.0, 0.0, 0.0, 0.0, 1.0]),
            [1.0, 0.0, -8.0, 0.0, 8.0]
        );
    }

    #[test]
    fn pow2_scale_is_tight() {
        assert_eq!(pow2_at_least(1.0), 1.0);
        assert_eq!(pow2_at_least(3.0), 4.0);
        assert_eq!(pow2_at_least(1.2e-4), 2.0_f64.powi(-13));
    }
}
