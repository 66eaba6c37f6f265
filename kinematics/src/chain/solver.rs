//! The factored reduced Jacobian of one arm's chain: block elimination, or LU when
//! the block pivot is small.

use crate::Real;
use crate::lanes::Num;
use crate::linalg::{Lu, V3, add, cross, dot, scale, sub};

/// A factored reduced Jacobian (rows x/L, y/L, ωx, ωy, ωz; columns θ1 … θ5).
///
/// Normally by blocks: the orientation rows restricted to θ1, θ2, θ3 form
/// U_a = [u1 u2 u3], whose determinant is cos θ2 for this chain, so
/// `A x = b` reduces to a 3×3 inverse (by cross products) and a 2×2 Schur
/// complement S = V_b − V_a U_a⁻¹ U_b; det A = det U_a · det S. That has a
/// short dependency chain (two divisions), where a 5×5 elimination is five
/// divisions deep. An LU with partial pivoting takes over when U_a is badly
/// conditioned (|det U_a| < 0.25, i.e. |θ2| > 75°).
pub(crate) enum ArmSolver<T> {
    Block(Block<T>),
    General(Lu<T, 5>),
}

/// The block factorisation of [`ArmSolver`], over a [`Real`] or a pair.
#[derive(Clone, Copy)]
pub(crate) struct Block<T> {
    /// Rows of U_a⁻¹.
    ua_inv: [V3<T>; 3],
    /// U_a⁻¹ U_b, 3×2.
    g: [[T; 2]; 3],
    /// V_a, 2×3.
    va: [V3<T>; 2],
    /// S⁻¹, 2×2.
    s_inv: [[T; 2]; 2],
    /// det A.
    pub det: T,
}

/// det U_a of the reduced Jacobian `a` (see [`ArmSolver`]): the block
/// factorisation is used when |det U_a| ≥ [`BLOCK_MIN_DET`].
#[inline(always)]
pub(crate) fn block_det<T: Num>(a: &[[T; 5]; 5]) -> T {
    a[3][1] * a[4][2] - a[4][1] * a[3][2]
}

/// Smallest |det U_a| of the block factorisation.
pub(crate) const BLOCK_MIN_DET: f64 = 0.25;

impl<T: Real> ArmSolver<T> {
    #[inline(always)]
    pub fn new(a: &[[T; 5]; 5]) -> Self {
        if !(block_det(a).abs() >= T::from_f64(BLOCK_MIN_DET)) {
            return ArmSolver::General(Lu::new(*a));
        }
        ArmSolver::Block(Block::new(a))
    }

    /// det A (non-dimensional: positions were divided by L).
    #[inline(always)]
    pub fn det(&self) -> T {
        match self {
            ArmSolver::Block(b) => b.det,
            ArmSolver::General(lu) => lu.det,
        }
    }

    /// Solves `A x = b`.
    #[inline(always)]
    pub fn solve(&self, b: &[T; 5]) -> [T; 5] {
        match self {
            ArmSolver::Block(f) => f.solve(b),
            ArmSolver::General(lu) => lu.solve(b),
        }
    }

    /// Solves `Aᵀ y = c`.
    #[inline(always)]
    pub fn solve_transposed(&self, c: &[T; 5]) -> [T; 5] {
        match self {
            ArmSolver::Block(f) => f.solve_transposed(c),
            ArmSolver::General(lu) => lu.solve_transposed(c),
        }
    }
}

impl<T: Num> Block<T> {
    /// Factors `a`; only meaningful with |[`block_det`]| ≥ [`BLOCK_MIN_DET`].
    #[inline(always)]
    pub fn new(a: &[[T; 5]; 5]) -> Self {
        let zero = T::cst(0.0);
        let u = |k: usize| [a[2][k], a[3][k], a[4][k]];
        let (u2, u3) = (u(1), u(2));
        // u1 = e_x, the axis of θ1 (see `reduced_jacobian`): its crosses and
        // det U_a = u1 · (u2 × u3) with the zeros folded out.
        let n0 = cross(u2, u3);
        let n = [n0, [zero, u3[2], -u3[1]], [zero, -u2[2], u2[1]]];
        let det_a = n0[0];
        // Work with adj(U_a) = det_a · U_a⁻¹ and S' = det_a · S so that one
        // division, 1/(det_a · det S'), serves both inverses.
        let va = [[a[0][0], a[0][1], a[0][2]], [a[1][0], a[1][1], a[1][2]]];
        let mut g = [[zero; 2]; 3];
        let mut s = [
            [a[0][3] * det_a, a[0][4] * det_a],
            [a[1][3] * det_a, a[1][4] * det_a],
        ];
        for j in 0..2 {
            let uj = u(3 + j);
            let col = [
                dot(n[0], uj),
                n[1][1] * uj[1] + n[1][2] * uj[2],
                n[2][1] * uj[1] + n[2][2] * uj[2],
            ];
            for i in 0..3 {
                g[i][j] = col[i];
            }
            for (si, vi) in s.iter_mut().zip(&va) {
                si[j] -= dot(*vi, col);
            }
        }
        let det_s = s[0][0] * s[1][1] - s[0][1] * s[1][0];
        let inv = T::cst(1.0) / (det_a * det_s);
        // 1/det_a, and det_a / det S' for S⁻¹ = det_a · adj(S') / det S'.
        let inv_a = det_s * inv;
        let inv_s = det_a * det_a * inv;
        for row in g.iter_mut() {
            row[0] *= inv_a;
            row[1] *= inv_a;
        }
        Block {
            ua_inv: [scale(n[0], inv_a), scale(n[1], inv_a), scale(n[2], inv_a)],
            g,
            va,
            s_inv: [
                [s[1][1] * inv_s, -s[0][1] * inv_s],
                [-s[1][0] * inv_s, s[0][0] * inv_s],
            ],
            // det A = det_a · det S = det S' / det_a.
            det: det_s * inv_a,
        }
    }

    /// Solves `A x = b`.
    #[inline(always)]
    pub fn solve(&self, b: &[T; 5]) -> [T; 5] {
        let Block {
            ua_inv,
            g,
            va,
            s_inv,
            ..
        } = self;
        // Rows 1 and 2 of U_a⁻¹ start with a structural zero.
        let w = [
            dot(ua_inv[0], [b[2], b[3], b[4]]),
            ua_inv[1][1] * b[3] + ua_inv[1][2] * b[4],
            ua_inv[2][1] * b[3] + ua_inv[2][2] * b[4],
        ];
        let r = [b[0] - dot(va[0], w), b[1] - dot(va[1], w)];
        let x3 = s_inv[0][0] * r[0] + s_inv[0][1] * r[1];
        let x4 = s_inv[1][0] * r[0] + s_inv[1][1] * r[1];
        [
            w[0] - g[0][0] * x3 - g[0][1] * x4,
            w[1] - g[1][0] * x3 - g[1][1] * x4,
            w[2] - g[2][0] * x3 - g[2][1] * x4,
            x3,
            x4,
        ]
    }

    /// Solves `Aᵀ y = c`.
    #[inline(always)]
    pub fn solve_transposed(&self, c: &[T; 5]) -> [T; 5] {
        let Block {
            ua_inv,
            g,
            va,
            s_inv,
            ..
        } = self;
        // Sᵀ y_p = c_b − Gᵀ c_a, then U_aᵀ y_ω = c_a − V_aᵀ y_p.
        let ca = [c[0], c[1], c[2]];
        let rb = [
            c[3] - (g[0][0] * ca[0] + g[1][0] * ca[1] + g[2][0] * ca[2]),
            c[4] - (g[0][1] * ca[0] + g[1][1] * ca[1] + g[2][1] * ca[2]),
        ];
        let yp = [
            s_inv[0][0] * rb[0] + s_inv[1][0] * rb[1],
            s_inv[0][1] * rb[0] + s_inv[1][1] * rb[1],
        ];
        let z = sub(ca, add(scale(va[0], yp[0]), scale(va[1], yp[1])));
        // (U_a⁻¹)ᵀ z; rows 1 and 2 of U_a⁻¹ start with a structural zero.
        let yw = [
            ua_inv[0][0] * z[0],
            (ua_inv[0][1] * z[0] + ua_inv[1][1] * z[1]) + ua_inv[2][1] * z[2],
            (ua_inv[0][2] * z[0] + ua_inv[1][2] * z[1]) + ua_inv[2][2] * z[2],
        ];
        [yp[0], yp[1], yw[0], yw[1], yw[2]]
    }
}
