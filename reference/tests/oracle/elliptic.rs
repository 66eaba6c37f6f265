//! Elliptic integrals (Carlson's symmetric forms; AGM for the complete ones).

use super::*;

/// Carlson's duplication: moves the arguments `xyz` and their mean `a0` towards each other
/// until the deviations, at most `q` at the start, are small enough that the 5th-order
/// Taylor expansion in them is exact to double precision. `step` sees each step's 4⁻ⁿ,
/// √z, z and λ before the step is taken. Returns the final mean and 4⁻ⁿ.
fn duplicate(
    xyz: [f64; 3],
    a0: f64,
    q: f64,
    mut step: impl FnMut(f64, f64, f64, f64),
) -> (f64, f64) {
    let [mut x, mut y, mut z] = xyz;
    let mut a = a0;
    let mut pow4 = 1.0;
    while pow4 * q >= a.abs() {
        let (sx, sy, sz) = (x.sqrt(), y.sqrt(), z.sqrt());
        let lam = sx * sy + sy * sz + sz * sx;
        step(pow4, sz, z, lam);
        a = 0.25 * (a + lam);
        x = 0.25 * (x + lam);
        y = 0.25 * (y + lam);
        z = 0.25 * (z + lam);
        pow4 *= 0.25;
    }
    (a, pow4)
}

/// Carlson's symmetric elliptic integral of the first kind
/// R_F(x, y, z) = ½∫₀^∞ dt / sqrt((t+x)(t+y)(t+z)), for x, y, z ≥ 0 with
/// at most one zero. Duplication algorithm (Carlson 1995), relative error
/// below 1e-16 before round-off.
pub fn carlson_rf(x: f64, y: f64, z: f64) -> f64 {
    assert!(
        x >= 0.0 && y >= 0.0 && z >= 0.0,
        "carlson_rf: negative argument"
    );
    let a0 = (x + y + z) / 3.0;
    // Carlson's bound for R_F: once 4⁻ⁿ q < |a| the series below is exact to double
    // precision.
    let q =
        (3.0 * 1e-17_f64).powf(-1.0 / 6.0) * (a0 - x).abs().max((a0 - y).abs()).max((a0 - z).abs());
    let (a, pow4) = duplicate([x, y, z], a0, q, |_, _, _, _| {});
    let xx = (a0 - x) * pow4 / a;
    let yy = (a0 - y) * pow4 / a;
    let zz = -xx - yy;
    let e2 = xx * yy - zz * zz;
    let e3 = xx * yy * zz;
    (1.0 - e2 / 10.0 + e3 / 14.0 + e2 * e2 / 24.0 - 3.0 * e2 * e3 / 44.0) / a.sqrt()
}

/// Carlson's symmetric elliptic integral of the second kind
/// R_D(x, y, z) = (3/2)∫₀^∞ dt / ((t+z) sqrt((t+x)(t+y)(t+z))), for
/// x, y ≥ 0 (not both zero) and z > 0. Duplication algorithm.
pub fn carlson_rd(x: f64, y: f64, z: f64) -> f64 {
    assert!(x >= 0.0 && y >= 0.0 && z > 0.0, "carlson_rd: bad argument");
    let a0 = (x + y + 3.0 * z) / 5.0;
    let q = (0.25 * 1e-17_f64).powf(-1.0 / 6.0)
        * (a0 - x).abs().max((a0 - y).abs()).max((a0 - z).abs());
    let mut sum = 0.0;
    let (a, pow4) = duplicate([x, y, z], a0, q, |pow4, sz, z, lam| {
        sum += pow4 / (sz * (z + lam));
    });
    let xx = (a0 - x) * pow4 / a;
    let yy = (a0 - y) * pow4 / a;
    let zz = -(xx + yy) / 3.0;
    let xy = xx * yy;
    let z2 = zz * zz;
    let e2 = xy - 6.0 * z2;
    let e3 = (3.0 * xy - 8.0 * z2) * zz;
    let e4 = 3.0 * (xy - z2) * z2;
    let e5 = xy * z2 * zz;
    let series = 1.0 - 3.0 * e2 / 14.0 + e3 / 6.0 + 9.0 * e2 * e2 / 88.0
        - 3.0 * e4 / 22.0
        - 9.0 * e2 * e3 / 52.0
        + 3.0 * e5 / 26.0;
    pow4 * series / (a * a.sqrt()) + 3.0 * sum
}

/// (F(φ, k), E(φ, k)) from sin φ, cos φ, k² and k'² = 1 − k², which the
/// callers pass separately so that nothing cancels when cos φ or k' is
/// tiny: F = s R_F(c², Δ², 1), E = F − (k²/3) s³ R_D(c², Δ², 1) with
/// Δ² = 1 − k² s² = c² + k'² s².
pub(super) fn legendre_fe(sin_phi: f64, cos_phi: f64, k2: f64, kp2: f64) -> (f64, f64) {
    let (s, c) = (sin_phi, cos_phi);
    let delta2 = c * c + kp2 * s * s;
    let f = s * carlson_rf(c * c, delta2, 1.0);
    (f, f - k2 * s * s * s * carlson_rd(c * c, delta2, 1.0) / 3.0)
}

/// Incomplete elliptic integral of the first kind
/// F(φ, k) = ∫₀^φ dψ / sqrt(1 − k² sin²ψ), for |φ| ≤ π/2 and 0 ≤ k ≤ 1
/// (k = 1 requires |φ| < π/2).
pub fn elliptic_f(phi: f64, k: f64) -> f64 {
    let (s, c) = phi.sin_cos();
    legendre_fe(s, c, k * k, (1.0 - k) * (1.0 + k)).0
}

/// Incomplete elliptic integral of the second kind
/// E(φ, k) = ∫₀^φ sqrt(1 − k² sin²ψ) dψ, for |φ| ≤ π/2 and 0 ≤ k ≤ 1.
pub fn elliptic_e(phi: f64, k: f64) -> f64 {
    let (s, c) = phi.sin_cos();
    legendre_fe(s, c, k * k, (1.0 - k) * (1.0 + k)).1
}

/// Complete elliptic integral of the first kind K(k), 0 ≤ k < 1, by the
/// arithmetic–geometric mean (independent of the Carlson routines).
pub fn complete_elliptic_k(k: f64) -> f64 {
    complete_elliptic_ke(k).0
}

/// Complete elliptic integral of the second kind E(k), 0 ≤ k ≤ 1, by the
/// arithmetic–geometric mean.
pub fn complete_elliptic_e(k: f64) -> f64 {
    if k == 1.0 {
        return 1.0;
    }
    complete_elliptic_ke(k).1
}

/// (K(k), E(k)) by the AGM: K = π / (2 AGM(1, k')),
/// E = K (1 − Σ 2^(n−1) c_n²) with c₀ = k, c_{n+1} = (a_n − b_n)/2.
pub(super) fn complete_elliptic_ke(k: f64) -> (f64, f64) {
    assert!((0.0..1.0).contains(&k), "complete elliptic: need 0 ≤ k < 1");
    let mut a = 1.0;
    let mut b = ((1.0 - k) * (1.0 + k)).sqrt();
    let mut pow2 = 0.5;
    let mut sum = pow2 * k * k;
    for _ in 0..64 {
        let c = 0.5 * (a - b);
        // Stop once c_n is at round-off level: the next term would be
        // O(ε²)·2ⁿ, whereas continuing would keep adding 2ⁿ·(rounding noise)².
        if c.abs() <= f64::EPSILON * a {
            break;
        }
        let an = 0.5 * (a + b);
        b = (a * b).sqrt();
        a = an;
        pow2 *= 2.0;
        sum += pow2 * c * c;
    }
    let kk = PI / (2.0 * a);
    (kk, kk * (1.0 - sum))
}
