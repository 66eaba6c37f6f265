//! One arm's serial chain: its goal, its end pose, residual and Jacobian.
//!
//! Everything here is in the arm's local base frame [R_b, b], where the chain
//! is `Tz(r + l1) · X(θ1) · Tz(l2) · Y(θ2) · Tz(l3) · Rz(θ3) · Tz(l4) · X(θ4) ·
//! Tz(l5) · Y(θ5) · Tz(l6)` and must reach the goal
//! `[R_bᵀ R R_a, R_bᵀ (t + R p − b)]` for the mirror pose (R, t).
//!
//! Positions are carried as displacements from the neutral end point
//! (0, 0, L) and rotations as R − I, so that the neutral pose yields exact
//! zeros and small motions keep their full relative precision.

mod goal;
mod solver;
mod transform;
mod trig;

pub(crate) use goal::{Goal, Neutral, goal, goal_pair, pack_frames};
pub(crate) use solver::{ArmSolver, BLOCK_MIN_DET, Block, block_det};
pub(crate) use trig::{SIN_COS_MID, SIN_COS_SMALL, sin_cos, sin_cos_mid, sin_cos_small};

use crate::lanes::Num;
use crate::linalg::{V3, add, axpy, cross, mul_cols, scale, sub};
use crate::{ArmParams, HingeShift, Real};

/// θ1 … θ5 \[rad\] with their sines and cosines, kept consistent by updating
/// them with the angle-addition formulas so that Newton steps need no
/// transcendental calls.
#[derive(Clone, Copy)]
pub(crate) struct Angles<T> {
    pub th: [T; 5],
    pub s: [T; 5],
    pub c: [T; 5],
}

impl<T: Num> Angles<T> {
    pub fn zero() -> Self {
        Angles {
            th: [T::cst(0.0); 5],
            s: [T::cst(0.0); 5],
            c: [T::cst(1.0); 5],
        }
    }

    #[inline(always)]
    pub fn from_angles(th: [T; 5]) -> Self {
        let mut a = Self::zero();
        for k in 0..5 {
            let (s, c) = th[k].sin_cos();
            a.th[k] = th[k];
            a.s[k] = s;
            a.c[k] = c;
        }
        a
    }

    /// θ += d, with (sin, cos) rotated by d.
    #[inline(always)]
    pub fn step(&mut self, d: &[T; 5]) {
        for k in 0..5 {
            let (sd, cd) = d[k].sin_cos();
            let (s, c) = (self.s[k], self.c[k]);
            self.s[k] = s * cd + c * sd;
            self.c[k] = c * cd - s * sd;
            self.th[k] += d[k];
        }
    }

    /// θ += d, leaving (sin, cos) stale: for the last step of an iteration,
    /// after which only the angles are read.
    #[inline(always)]
    pub fn step_angles_only(&mut self, d: &[T; 5]) {
        for k in 0..5 {
            self.th[k] += d[k];
        }
    }
}

/// The chain evaluated at one joint vector, local base frame.
#[derive(Clone, Copy)]
pub(crate) struct Chain<T> {
    /// End point, m.
    pub end: V3<T>,
    /// End point minus (0, 0, L), m.
    pub disp: V3<T>,
    /// Columns of the end rotation.
    pub rot: [V3<T>; 3],
    /// Unit axis of joint θ1 … θ5.
    pub axis: [V3<T>; 5],
    /// Pivot of joint θ1 … θ5 (shifted), m.
    pub pivot: [V3<T>; 5],
    /// Velocity of the pivot itself, R · dε/dθ, m/rad (0 for θ3).
    pub dshift: [V3<T>; 5],
}

/// How the chain evaluates a hinge's pivot shift.
#[derive(Clone, Copy, PartialEq, Eq)]
pub(crate) enum Shift {
    /// Not at all: the basic model, or an ideal hinge (degree 0 and
    /// ε(0) = 0, e.g. [`HingeShift::IDEAL`]), skipped exactly as in the basic
    /// model so that the two run identical arithmetic.
    None,
    /// All three components.
    Full,
    /// Without the component along the hinge's own axis (ε_x of an x-hinge,
    /// ε_y of a y-hinge), which is identically zero.
    Reduced,
}

/// [`Shift`] of each hinge θ1, θ2, θ4, θ5 of `arm`; computed once per call.
/// `reduce` selects whether to look for a [`Shift::Reduced`] component
/// (a scan of the coefficients that only pays off with many evaluations).
#[inline(always)]
pub(crate) fn hinge_shifts<T: Real>(
    arm: &ArmParams<T>,
    pivot_shift: bool,
    reduce: bool,
) -> [Shift; 4] {
    let mode = |h: &HingeShift<T>, axis: usize| {
        if !pivot_shift || h.is_ideal() {
            Shift::None
        } else if reduce && h.is_zero(axis) {
            Shift::Reduced
        } else {
            Shift::Full
        }
    };
    let h = &arm.hinges;
    [
        mode(&h[0], 0),
        mode(&h[1], 1),
        mode(&h[2], 0),
        mode(&h[3], 1),
    ]
}

/// What the chain evaluation needs of an arm (or of a pair of arms).
pub(crate) trait Links<S> {
    /// l1 … l6, m.
    fn lengths(&self) -> [S; 6];
    /// Pivot shift of hinge `k` (0 … 3 for θ1, θ2, θ4, θ5) at `theta`:
    /// (ε, dε/dθ, reduced), `reduced` when the component along the hinge's
    /// own axis is identically zero (and returned as zero); `None` when the
    /// hinge is evaluated as ideal.
    fn shift(&self, k: usize, theta: S) -> Option<(V3<S>, V3<S>, bool)>;
}

/// One arm with its [`hinge_shifts`]; `REDUCE` selects whether
/// [`Shift::Reduced`] skips the zero component.
pub(crate) struct ArmLinks<'a, T, const REDUCE: bool> {
    pub arm: &'a ArmParams<T>,
    pub shifts: &'a [Shift; 4],
}

impl<T: Real, const REDUCE: bool> Links<T> for ArmLinks<'_, T, REDUCE> {
    #[inline(always)]
    fn lengths(&self) -> [T; 6] {
        self.arm.lengths
    }
    #[inline(always)]
    fn shift(&self, k: usize, theta: T) -> Option<(V3<T>, V3<T>, bool)> {
        let h = &self.arm.hinges[k];
        match self.shifts[k] {
            Shift::None => None,
            Shift::Reduced if REDUCE => {
                let (e, de) = if k & 1 == 0 {
                    h.eval_without::<0>(theta)
                } else {
                    h.eval_without::<1>(theta)
                };
                Some((e, de, true))
            }
            Shift::Full | Shift::Reduced => {
                let (e, de) = h.eval(theta);
                Some((e, de, false))
            }
        }
    }
}

/// Evaluates the chain at (r, θ) in the local base frame, with the pivot
/// shifts of the hinges as `shifts` says (see [`hinge_shifts`]).
#[inline(always)]
pub(crate) fn eval<T: Real, const REDUCE: bool>(
    arm: &ArmParams<T>,
    shifts: &[Shift; 4],
    length: T,
    r: T,
    a: &Angles<T>,
) -> Chain<T> {
    eval_links(&ArmLinks::<T, REDUCE> { arm, shifts }, length, r, a)
}

/// [`eval`] over any [`Links`].
///
/// The structural zeros of the first two rotations (Rx(θ1) and
/// Rx(θ1) Ry(θ2)) are folded out of the arithmetic.
#[inline(always)]
pub(crate) fn eval_links<S: Num, L: Links<S>>(
    links: &L,
    length: S,
    r: S,
    a: &Angles<S>,
) -> Chain<S> {
    let l = links.lengths();
    let zero = [S::cst(0.0); 3];
    let mut axis = [zero; 5];
    let mut pivot = [zero; 5];
    let mut dshift = [zero; 5];

    // Tz(r + l1), then X(θ1) with R = I.
    let mut o = [S::cst(0.0), S::cst(0.0), r + l[0]];
    if let Some((e, de, _)) = links.shift(0, a.th[0]) {
        o = add(o, e);
        dshift[0] = de;
    }
    axis[0] = [S::cst(1.0), S::cst(0.0), S::cst(0.0)];
    pivot[0] = o;
    let (s1, c1) = (a.s[0], a.c[0]);
    // Rx(θ1) = [e_x, (0, c1, s1), (0, −s1, c1)].
    o = [o[0], o[1] - s1 * l[1], o[2] + c1 * l[1]];

    // Y(θ2): Rx(θ1) e, in full or with e_y ≡ 0.
    if let Some((e, de, reduced)) = links.shift(1, a.th[1]) {
        let (e, de) = if reduced {
            let rx = |v: V3<S>| [v[0], -(v[2] * s1), v[2] * c1];
            (rx(e), rx(de))
        } else {
            let rx = |v: V3<S>| [v[0], v[1] * c1 - v[2] * s1, v[1] * s1 + v[2] * c1];
            (rx(e), rx(de))
        };
        o = add(o, e);
        dshift[1] = de;
    }
    axis[1] = [S::cst(0.0), c1, s1];
    pivot[1] = o;
    let (s2, c2) = (a.s[1], a.c[1]);
    // Rx(θ1) Ry(θ2): x = (c2, s1 s2, −c1 s2), y = (0, c1, s1), z = (s2, −s1 c2, c1 c2).
    let mut rc = [
        [c2, s1 * s2, -(c1 * s2)],
        [S::cst(0.0), c1, s1],
        [s2, -(s1 * c2), c1 * c2],
    ];
    o = axpy(o, rc[2], l[2]);

    // Rz(θ3): the torsion link has no pivot shift.
    axis[2] = rc[2];
    pivot[2] = o;
    let (s, c) = (a.s[2], a.c[2]);
    let c0 = [
        rc[0][0] * c,
        rc[0][1] * c + rc[1][1] * s,
        rc[0][2] * c + rc[1][2] * s,
    ];
    rc[1] = [
        -(rc[0][0] * s),
        rc[1][1] * c - rc[0][1] * s,
        rc[1][2] * c - rc[0][2] * s,
    ];
    rc[0] = c0;
    o = axpy(o, rc[2], l[3]);

    // X(θ4).
    if let Some((e, de, reduced)) = links.shift(2, a.th[3]) {
        let (e, de) = if reduced {
            let m = |v: V3<S>| axpy(scale(rc[1], v[1]), rc[2], v[2]);
            (m(e), m(de))
        } else {
            (mul_cols(&rc, e), mul_cols(&rc, de))
        };
        o = add(o, e);
        dshift[3] = de;
    }
    axis[3] = rc[0];
    pivot[3] = o;
    let (s, c) = (a.s[3], a.c[3]);
    let c1 = add(scale(rc[1], c), scale(rc[2], s));
    rc[2] = sub(scale(rc[2], c), scale(rc[1], s));
    rc[1] = c1;
    o = axpy(o, rc[2], l[4]);

    // Y(θ5).
    if let Some((e, de, reduced)) = links.shift(3, a.th[4]) {
        let (e, de) = if reduced {
            let m = |v: V3<S>| axpy(scale(rc[0], v[0]), rc[2], v[2]);
            (m(e), m(de))
        } else {
            (mul_cols(&rc, e), mul_cols(&rc, de))
        };
        o = add(o, e);
        dshift[4] = de;
    }
    axis[4] = rc[1];
    pivot[4] = o;
    let (s, c) = (a.s[4], a.c[4]);
    let c0 = sub(scale(rc[0], c), scale(rc[2], s));
    rc[2] = add(scale(rc[0], s), scale(rc[2], c));
    rc[0] = c0;
    o = axpy(o, rc[2], l[5]);

    Chain {
        end: o,
        disp: [o[0], o[1], o[2] - length],
        rot: rc,
        axis,
        pivot,
        dshift,
    }
}

/// Residual chain − goal: position \[m\] then orientation
/// ½ vee(R Rgᵀ − Rg Rᵀ) \[rad\] (≈ the rotation vector of R Rgᵀ).
#[inline(always)]
pub(crate) fn residual<T: Num>(ch: &Chain<T>, g: &Goal<T>) -> [T; 6] {
    let dp = sub(ch.disp, g.disp);
    let r = &ch.rot;
    // Σ_k (e_k + K e_k) × R e_k, the I part written out.
    let mut e = [r[1][2] - r[2][1], r[2][0] - r[0][2], r[0][1] - r[1][0]];
    for k in 0..3 {
        e = add(e, cross([g.k[0][k], g.k[1][k], g.k[2][k]], r[k]));
    }
    let h = T::cst(0.5);
    [dp[0], dp[1], dp[2], e[0] * h, e[1] * h, e[2] * h]
}

/// The chain Jacobian without the prismatic column and the z-position row
/// (which only they share): rows x/L, y/L, ωx, ωy, ωz over θ1 … θ5, and the
/// dropped z row `vz` \[m/rad\]. det of the full 6×6 Jacobian with positions
/// non-dimensionalised by L equals det of this matrix.
#[inline(always)]
pub(crate) fn reduced_jacobian<T: Num>(ch: &Chain<T>, inv_len: T) -> ([[T; 5]; 5], [T; 5]) {
    let mut a = [[T::cst(0.0); 5]; 5];
    let mut vz = [T::cst(0.0); 5];
    for k in 0..5 {
        let w = sub(ch.end, ch.pivot[k]);
        let u = ch.axis[k];
        // axis × w, with the structural zeros of axis θ1 = e_x and axis
        // θ2 = (0, c1, s1) folded out.
        let m = match k {
            0 => [T::cst(0.0), -w[2], w[1]],
            1 => [u[1] * w[2] - u[2] * w[1], u[2] * w[0], -(u[1] * w[0])],
            _ => cross(u, w),
        };
        let v = add(m, ch.dshift[k]);
        a[0][k] = v[0] * inv_len;
        a[1][k] = v[1] * inv_len;
        a[2][k] = ch.axis[k][0];
        a[3][k] = ch.axis[k][1];
        a[4][k] = ch.axis[k][2];
        vz[k] = v[2];
    }
    (a, vz)
}
