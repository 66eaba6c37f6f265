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

use crate::lanes::{Num, P2};
use crate::linalg::{Lu, M3, V3, add, axpy, cross, dot, mul_cols, mul_cols_t, mul_mv, scale, sub};
use crate::{ArmParams, Error, HingeShift, Joints, Real};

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

/// (sin x, cos x). Hinge angles and Newton steps are small, so Taylor
/// polynomials replace libm there: for |x| ≤ 0.01 to x⁷ / x⁸ (truncation
/// < 1e-21) by Horner's scheme in x², for |x| ≤ 0.25 to x¹³ / x¹⁴
/// (truncation < 3e-20) in powers of x² (Estrin) for a short dependency
/// chain; beyond that libm.
/// Plain arithmetic, so still bit-identical on every target.
#[inline(always)]
pub(crate) fn sin_cos<T: Real>(x: T) -> (T, T) {
    let ax = x.abs();
    if ax <= T::from_f64(SIN_COS_SMALL) {
        sin_cos_small(x)
    } else if ax <= T::from_f64(SIN_COS_MID) {
        sin_cos_mid(x)
    } else {
        (x.sin(), x.cos())
    }
}

/// Largest |x| of [`sin_cos_small`].
pub(crate) const SIN_COS_SMALL: f64 = 0.01;
/// Largest |x| of [`sin_cos_mid`].
pub(crate) const SIN_COS_MID: f64 = 0.25;

/// [`sin_cos`] for |x| ≤ [`SIN_COS_SMALL`]: Horner in x² with the Taylor
/// coefficients to x⁷ / x⁸.
#[inline(always)]
pub(crate) fn sin_cos_small<S: Num>(x: S) -> (S, S) {
    let f = S::cst;
    let z = x * x;
    let s = x + (x * z) * (f(-1.0 / 6.0) + z * (f(1.0 / 120.0) + z * f(-1.0 / 5040.0)));
    let c = f(1.0)
        + z * (f(-0.5) + z * (f(1.0 / 24.0) + z * (f(-1.0 / 720.0) + z * f(1.0 / 40_320.0))));
    (s, c)
}

/// [`sin_cos`] for |x| ≤ [`SIN_COS_MID`]: to x¹³ / x¹⁴ in powers of x²
/// (Estrin).
#[inline(always)]
pub(crate) fn sin_cos_mid<S: Num>(x: S) -> (S, S) {
    let f = S::cst;
    let one = f(1.0);
    let z = x * x;
    let z2 = z * z;
    let z4 = z2 * z2;
    // sin x / x = Σ (−z)^k / (2k+1)!, cos x = Σ (−z)^k / (2k)!, k ≤ 6 / 7.
    let s = (one - z * f(1.0 / 6.0))
        + z2 * (f(1.0 / 120.0) - z * f(1.0 / 5040.0))
        + z4 * ((f(1.0 / 362_880.0) - z * f(1.0 / 39_916_800.0)) + z2 * f(1.0 / 6_227_020_800.0));
    let c = (one - z * f(0.5))
        + z2 * (f(1.0 / 24.0) - z * f(1.0 / 720.0))
        + z4 * ((f(1.0 / 40_320.0) - z * f(1.0 / 3_628_800.0))
            + z2 * (f(1.0 / 479_001_600.0) - z * f(1.0 / 87_178_291_200.0)));
    (x * s, c)
}

/// Per-arm constants of the goal, computed once per call.
#[derive(Clone, Copy)]
pub(crate) struct Neutral<T> {
    /// l1 + … + l6, m.
    pub length: T,
    /// 1 / length, 1/m.
    pub inv_length: T,
    /// R_bᵀ (p − b) − (0, 0, L): the neutral end point's offset from the
    /// chain's neutral end point, m (zero for a consistent geometry).
    pub offset: V3<T>,
    /// R_bᵀ R_a − I (zero unless there is a mounting rotation).
    pub rot: M3<T>,
    /// Whether R_b ≠ R_a (else `rot` is zero).
    pub mounted: bool,
}

/// Zeroes what is only rounding noise of the parameters, so that a geometry
/// whose constants were rounded (base = attach − L z to within ulps) still
/// maps the neutral pose to exactly zero set-points. 32 ulps of the arm's
/// coordinate scale is far below any physical offset (≈ 1e-15 m here).
#[inline(always)]
fn snap<T: Real>(v: T, tol: T) -> T {
    if v.abs() <= tol { T::ZERO } else { v }
}

impl<T: Real> Neutral<T> {
    #[inline(always)]
    pub fn of(arm: &ArmParams<T>) -> Self {
        let length = arm.length();
        let scale_ =
            length + crate::linalg::max_abs3(arm.attach) + crate::linalg::max_abs3(arm.base);
        let tol = T::from_f64(32.0) * T::EPSILON * scale_;
        let d = mul_cols_t(&arm.base_frame, sub(arm.attach, arm.base));
        let offset = [snap(d[0], tol), snap(d[1], tol), snap(d[2] - length, tol)];
        let mut rot = [[T::ZERO; 3]; 3];
        let mounted = arm.base_frame != arm.frame;
        if mounted {
            let tol = T::from_f64(32.0) * T::EPSILON;
            for (j, row) in rot.iter_mut().enumerate() {
                for (k, v) in row.iter_mut().enumerate() {
                    let id = if j == k { T::ONE } else { T::ZERO };
                    *v = snap(dot(arm.base_frame[j], arm.frame[k]) - id, tol);
                }
            }
        }
        Neutral {
            length,
            inv_length: T::ONE / length,
            offset,
            rot,
            mounted,
        }
    }
}

/// The chain's goal in the local base frame.
#[derive(Clone, Copy)]
pub(crate) struct Goal<T> {
    /// End point minus (0, 0, L), m.
    pub disp: V3<T>,
    /// End rotation minus I, row-major.
    pub k: M3<T>,
}

/// The goal of `arm` for the mirror pose with translation `t` \[m\],
/// rotation `rm1` = R − I and Euler parameters `q` (of R).
///
/// The rotation goal R_bᵀ R R_a − I = Q + N + Q N with N = R_bᵀ R_a − I
/// ([`Neutral::rot`]) and Q = R_bᵀ R R_b − I, the rotation of the Euler
/// parameters (λ0, R_bᵀ λ): a 3-vector rotated instead of two matrix products.
#[inline(always)]
pub(crate) fn goal<T: Real>(
    arm: &ArmParams<T>,
    n: &Neutral<T>,
    t: V3<T>,
    rm1: &M3<T>,
    q: &[T; 4],
) -> Goal<T> {
    let mut g = goal_unmounted(&arm.base_frame, arm.attach, n.offset, t, rm1, q);
    if n.mounted {
        g.k = mounted(&g.k, &n.rot);
    }
    g
}

/// [`goal`] of two arms, one per lane: lane for lane the same operations.
/// `frame` and `attach` are the arms' R_b and p, packed ([`pack_frames`]);
/// `t`, `rm1` and `q` are the pose's, the same in both lanes.
#[inline(always)]
pub(crate) fn goal_pair<T: Real>(
    frame: &[V3<P2<T>>; 3],
    attach: V3<P2<T>>,
    n: [&Neutral<T>; 2],
    t: V3<P2<T>>,
    rm1: &M3<P2<T>>,
    q: &[P2<T>; 4],
) -> Goal<P2<T>> {
    let offset = core::array::from_fn(|k| P2([n[0].offset[k], n[1].offset[k]]));
    let mut g = goal_unmounted(frame, attach, offset, t, rm1, q);
    for (l, n) in n.into_iter().enumerate() {
        if n.mounted {
            let k = mounted(&g.k.map(|row| row.map(|v| v.0[l])), &n.rot);
            for (row, kr) in g.k.iter_mut().zip(k) {
                for (v, kv) in row.iter_mut().zip(kr) {
                    v.0[l] = kv;
                }
            }
        }
    }
    g
}

/// The base frames R_b and attachment points p of two arms, lane by lane.
#[inline(always)]
pub(crate) fn pack_frames<T: Real>(arms: [&ArmParams<T>; 2]) -> ([V3<P2<T>>; 3], V3<P2<T>>) {
    let [a, b] = arms;
    let pack3 = |x: V3<T>, y: V3<T>| [P2([x[0], y[0]]), P2([x[1], y[1]]), P2([x[2], y[2]])];
    let frame = [
        pack3(a.base_frame[0], b.base_frame[0]),
        pack3(a.base_frame[1], b.base_frame[1]),
        pack3(a.base_frame[2], b.base_frame[2]),
    ];
    (frame, pack3(a.attach, b.attach))
}

/// [`goal`] without the mounting rotation: `frame` = R_b (columns),
/// `attach` = p, `offset` = [`Neutral::offset`].
#[inline(always)]
fn goal_unmounted<N: Num>(
    frame: &[V3<N>; 3],
    attach: V3<N>,
    offset: V3<N>,
    t: V3<N>,
    rm1: &M3<N>,
    q: &[N; 4],
) -> Goal<N> {
    let moved = add(t, mul_mv(rm1, attach));
    let disp = add(offset, mul_cols_t(frame, moved));
    let v = mul_cols_t(frame, [q[1], q[2], q[3]]);
    let k = crate::pose::rotation_minus_identity(&[q[0], v[0], v[1], v[2]]);
    Goal { disp, k }
}

/// Q + N + Q N for the rotation goal Q (minus I) and the mounting rotation N
/// (minus I) of [`goal`].
#[inline(always)]
fn mounted<T: Real>(qm: &M3<T>, rot: &M3<T>) -> M3<T> {
    let mut k = *qm;
    for (j, row) in k.iter_mut().enumerate() {
        for (kk, x) in row.iter_mut().enumerate() {
            let qn = qm[j][0] * rot[0][kk] + qm[j][1] * rot[1][kk] + qm[j][2] * rot[2][kk];
            *x = (*x + rot[j][kk]) + qn;
        }
    }
    k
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

impl<T: Real> ArmParams<T> {
    /// T(q) of this arm's chain in the global frame: the mirror-frame pose
    /// (rotation row-major, translation \[m\]) the arm reaches at the joint
    /// vector `joints` = (r \[m\], θ1 … θ5 \[rad\]). `pivot_shift` selects the
    /// improved (true) or the basic (false) D–H joints.
    pub fn chain_transform(
        &self,
        pivot_shift: bool,
        joints: &Joints<T>,
    ) -> Result<([[T; 3]; 3], [T; 3]), Error> {
        const NAMES: [&str; 6] = [
            "joints[0]",
            "joints[1]",
            "joints[2]",
            "joints[3]",
            "joints[4]",
            "joints[5]",
        ];
        for (v, what) in joints.iter().zip(NAMES) {
            if !v.is_finite() {
                return Err(Error::NotFinite { what });
            }
        }
        let th = [joints[1], joints[2], joints[3], joints[4], joints[5]];
        let ch = eval::<_, false>(
            self,
            &hinge_shifts(self, pivot_shift, false),
            self.length(),
            joints[0],
            &Angles::from_angles(th),
        );
        // Global rotation R_b Rc R_aᵀ, column j = R_b Rc (row j of R_a).
        let mut rot = [[T::ZERO; 3]; 3];
        for j in 0..3 {
            let ra_row = [self.frame[0][j], self.frame[1][j], self.frame[2][j]];
            let col = mul_cols(&self.base_frame, mul_cols(&ch.rot, ra_row));
            for (i, row) in rot.iter_mut().enumerate() {
                row[j] = col[i];
            }
        }
        let end = add(self.base, mul_cols(&self.base_frame, ch.end));
        let t = sub(end, mul_mv(&rot, self.attach));
        for v in rot.iter().flatten().chain(t.iter()) {
            if !v.is_finite() {
                return Err(Error::Overflow { arm: None });
            }
        }
        Ok((rot, t))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{HingeShift, LoadShift};

    /// An arm along `z` from `base` with the mounting frame turned by `tilt` rad about
    /// x (0: none).
    fn arm(base: V3<f64>, tilt: f64) -> ArmParams<f64> {
        let frame = [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]];
        let (s, c) = tilt.sin_cos();
        let lengths = [9.75e-3, 12.5e-3, 14.75e-3, 14.75e-3, 12.5e-3, 9.75e-3];
        let l: f64 = lengths.iter().sum();
        ArmParams {
            base,
            // a 3 µm offset from the chain's neutral end, so that `offset` is not zero
            attach: [base[0] + 3e-6, base[1], base[2] + l],
            frame: [frame[0], [0.0, c, s], [0.0, -s, c]],
            base_frame: frame,
            lengths,
            hinges: [HingeShift::IDEAL; 4],
            load_shift: LoadShift::NONE,
        }
    }

    #[test]
    fn the_pair_goal_is_the_scalar_goal_lane_for_lane() {
        let q = crate::Pose::new(1e-3, -2e-3, 3e-4, 0.02, -0.03, 0.01)
            .lambda()
            .unwrap()
            .q;
        let rm1 = crate::pose::rotation_minus_identity(&q);
        let t = [1e-3, -2e-3, 3e-4];
        let arms = [
            arm([0.025, 0.0, -0.074], 0.0),
            arm([0.0, 0.02, -0.07], 2e-3),
        ];
        let n = arms.map(|a| Neutral::of(&a));
        assert!(!n[0].mounted && n[1].mounted && n[0].offset[0] != 0.0);
        let s3 = |x: V3<f64>| x.map(P2::splat);
        for (a, b) in [(0, 1), (1, 0), (0, 0), (1, 1)] {
            let (frame, attach) = pack_frames([&arms[a], &arms[b]]);
            let g = goal_pair(
                &frame,
                attach,
                [&n[a], &n[b]],
                s3(t),
                &rm1.map(s3),
                &q.map(P2::splat),
            );
            for (lane, i) in [(0, a), (1, b)] {
                let s = goal(&arms[i], &n[i], t, &rm1, &q);
                for k in 0..3 {
                    assert_eq!(g.disp[k].0[lane].to_bits(), s.disp[k].to_bits());
                    for j in 0..3 {
                        assert_eq!(g.k[k][j].0[lane].to_bits(), s.k[k][j].to_bits());
                    }
                }
            }
        }
    }
}
