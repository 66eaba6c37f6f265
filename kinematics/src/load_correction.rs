//! Load-dependent set-point correction of an arm (beyond the paper).
//!
//! Inside an arm every hinge carries the wrench that balances the joint
//! stiffnesses (mostly the torsion link's torque), and at large angles the
//! hinges answer it nonlinearly, which the pivot shifts ε(θ), fitted on hinges
//! turned by a pure moment, do not contain. That wrench is a function of the
//! joint angles alone, and so is the set-point error it causes: Δr(θ1 … θ5),
//! fitted by the fitter (`flexfit_fitter::load_correction`) as a polynomial without
//! constant term in the scaled angles θ / s.
//!
//! With the actuator inside the strut the joints' lever arms depend on the
//! set-point as well, and the correction is Δr(θ1 … θ5, r): a correction whose
//! [`degree`](LoadCorrection::degree) carries [`LOAD_CORRECTION_SET_POINT`]
//! is a polynomial of total degree ≤ [`LOAD_CORRECTION_MAX_DEGREE_SET_POINT`]
//! in (θ1 … θ5, r) / s, r the chain's set-point (what the improved chain
//! needs, before the correction). The inverse adds Δr(θ, r) to the chain's r;
//! the forward solves r_chain = r_set − Δr(θ, r_chain) by a fixed number of
//! substitutions ([`LoadCorrection::set_point_correction`]).

use crate::Real;
use crate::lanes::{Num, P2};
use crate::monomials::monomials_up_to;
use crate::set_point_polynomial as sp;

/// Highest total degree of the correction polynomial in the angles alone.
pub const LOAD_CORRECTION_MAX_DEGREE: usize = 4;

/// Monomials of total degree 1 … [`LOAD_CORRECTION_MAX_DEGREE`] in five variables.
pub const LOAD_CORRECTION_TERMS: usize = 125;

/// Flag added to [`LoadCorrection::degree`] for a correction that takes the
/// arm's chain set-point r as a sixth variable besides θ1 … θ5: `degree =
/// LOAD_CORRECTION_SET_POINT + d` with the total degree d = 1 …
/// [`LOAD_CORRECTION_MAX_DEGREE_SET_POINT`].
pub const LOAD_CORRECTION_SET_POINT: usize = 16;

/// Highest total degree of a correction in (θ1 … θ5, r): C(3 + 6, 6) − 1 = 83
/// monomials, which fit the [`LOAD_CORRECTION_TERMS`] coefficients (degree 4
/// would need 209).
pub const LOAD_CORRECTION_MAX_DEGREE_SET_POINT: usize = sp::MAX_DEGREE;

/// Substitutions r_chain ← r_set − Δr(θ, r_chain) of the forward direction,
/// starting from r_chain = r_set: the error after them is |∂Δr/∂r|³ |Δr|,
/// below 1e-18 m for any correction with |∂Δr/∂r| < 1e-3 and |Δr| < 1 mm.
const SET_POINT_SUBSTITUTIONS: usize = 3;

/// Number of monomials of the correction whose [`LoadCorrection::degree`] is
/// `degree`: of total degree 1 … `degree` in five variables (capped at
/// [`LOAD_CORRECTION_MAX_DEGREE`]), or, with [`LOAD_CORRECTION_SET_POINT`]
/// added, of total degree 1 … d in six (capped at
/// [`LOAD_CORRECTION_MAX_DEGREE_SET_POINT`]).
pub const fn load_correction_terms(degree: usize) -> usize {
    if degree & LOAD_CORRECTION_SET_POINT != 0 {
        monomials_up_to(
            sp::VARIABLES,
            degree & !LOAD_CORRECTION_SET_POINT,
            sp::MAX_DEGREE,
        )
    } else {
        monomials_up_to(5, degree, LOAD_CORRECTION_MAX_DEGREE)
    }
}

/// The correction Δr(θ) = Σ c_k m_k(θ1/s, …, θ5/s) of one arm, m, over the
/// monomials m_k in the order of [`LoadCorrection::monomials`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LoadCorrection<T = f64> {
    /// Coefficient of each monomial, m; those beyond [`terms`](Self::terms)
    /// are ignored.
    pub coefficients: [T; LOAD_CORRECTION_TERMS],
    /// Total degree, 0 (no correction) … [`LOAD_CORRECTION_MAX_DEGREE`] in
    /// θ1 … θ5; or [`LOAD_CORRECTION_SET_POINT`] + 1 …
    /// [`LOAD_CORRECTION_MAX_DEGREE_SET_POINT`] for a polynomial in θ1 … θ5
    /// and the set-point r.
    pub degree: usize,
    /// 1 / s, 1/rad: the angles are scaled by it before the monomials are
    /// formed (s is the largest angle of the fit's samples); the set-point r
    /// (m) is scaled by the same number, read as 1/m.
    pub inverse_scale: T,
}

impl<T: Real> LoadCorrection<T> {
    /// No correction (Δr ≡ 0).
    pub const NONE: Self = LoadCorrection {
        coefficients: [T::ZERO; LOAD_CORRECTION_TERMS],
        degree: 0,
        inverse_scale: T::ONE,
    };

    /// Number of monomials in use.
    pub const fn terms(&self) -> usize {
        load_correction_terms(self.degree)
    }

    /// Whether the set-point r is a variable ([`LOAD_CORRECTION_SET_POINT`]).
    #[inline(always)]
    pub const fn has_set_point(&self) -> bool {
        self.degree & LOAD_CORRECTION_SET_POINT != 0
    }

    /// The degree-4 polynomial in the angles alone that the fast paths
    /// evaluate block by block.
    #[inline(always)]
    const fn is_quartic(&self) -> bool {
        !self.has_set_point() && self.degree >= LOAD_CORRECTION_MAX_DEGREE
    }

    /// The scaled variables (θ1 … θ5, r) · inverse_scale.
    #[inline(always)]
    fn scaled6(&self, angles: &[T; 5], set_point: T) -> [T; 6] {
        core::array::from_fn(|i| {
            if i < 5 {
                angles[i % 5] * self.inverse_scale
            } else {
                set_point * self.inverse_scale
            }
        })
    }

    /// The monomials at the joint angles θ1 … θ5 \[rad\] and the chain's
    /// set-point r \[m\], in coefficient order: [`monomials`](Self::monomials)
    /// for a correction in the angles alone (r unused), else those of
    /// (θ, r) · inverse_scale of total degree 1 … d, depth first over
    /// i ≤ j ≤ k with r the last variable (formed exactly as
    /// [`correction_at`](Self::correction_at) forms them). Entries beyond
    /// [`terms`](Self::terms) are left alone.
    pub fn monomials_at(
        &self,
        angles: &[T; 5],
        set_point: T,
        out: &mut [T; LOAD_CORRECTION_TERMS],
    ) {
        if !self.has_set_point() {
            return self.monomials(angles, out);
        }
        let x = self.scaled6(angles, set_point);
        sp::monomials(self.degree & !LOAD_CORRECTION_SET_POINT, &x, out);
    }

    /// Δr, m, at the joint angles θ1 … θ5 \[rad\] and the chain's set-point r
    /// \[m\] (the improved chain's, before the correction): bit for bit
    /// [`correction`](Self::correction) for a correction in the angles alone;
    /// exactly 0 with [`NONE`](Self::NONE) or at θ = 0, r = 0.
    pub fn correction_at(&self, angles: &[T; 5], set_point: T) -> T {
        if !self.has_set_point() {
            return self.correction(angles);
        }
        let x = self.scaled6(angles, set_point);
        sp::value(
            self.degree & !LOAD_CORRECTION_SET_POINT,
            |k| self.coefficients[k % LOAD_CORRECTION_TERMS],
            &x,
        )
    }

    /// Δr (m) at (θ \[rad\], r \[m\]) as [`correction_at`](Self::correction_at)
    /// (the same bits), with ∂Δr/∂θ1 … ∂Δr/∂θ5 (m/rad) and ∂Δr/∂r
    /// (dimensionless; 0 for a correction in the angles alone).
    pub fn correction_and_gradient_at(&self, angles: &[T; 5], set_point: T) -> (T, [T; 5], T) {
        if !self.has_set_point() {
            let (v, g) = self.correction_and_gradient(angles);
            return (v, g, T::ZERO);
        }
        let x = self.scaled6(angles, set_point);
        let (v, g) = sp::value_and_gradient(
            self.degree & !LOAD_CORRECTION_SET_POINT,
            |k| self.coefficients[k % LOAD_CORRECTION_TERMS],
            &x,
        );
        let s = self.inverse_scale;
        (
            v,
            [g[0] * s, g[1] * s, g[2] * s, g[3] * s, g[4] * s],
            g[5] * s,
        )
    }

    /// The forward direction: the Δr (m) with r_chain = `set_point` − Δr
    /// and Δr = Δr(θ, r_chain) at the joint angles θ \[rad\], for the actuator
    /// at `set_point` \[m\]. Bit for bit [`correction`](Self::correction) for a
    /// correction in the angles alone; else from a fixed number of
    /// substitutions starting at r_chain = `set_point`.
    pub fn set_point_correction(&self, angles: &[T; 5], set_point: T) -> T {
        if !self.has_set_point() {
            return self.correction(angles);
        }
        let mut dr = T::ZERO;
        for _ in 0..SET_POINT_SUBSTITUTIONS {
            dr = self.correction_at(angles, set_point - dr);
        }
        dr
    }

    /// [`set_point_correction`](Self::set_point_correction) (the same bits)
    /// with its gradient ∂Δr/∂θ1 … ∂Δr/∂θ5 at a fixed set-point, m/rad:
    /// ∇_θΔr / (1 + ∂Δr/∂r) at r_chain. Bit for bit
    /// [`correction_and_gradient`](Self::correction_and_gradient) for a
    /// correction in the angles alone.
    pub fn set_point_correction_and_gradient(&self, angles: &[T; 5], set_point: T) -> (T, [T; 5]) {
        if !self.has_set_point() {
            return self.correction_and_gradient(angles);
        }
        let mut dr = T::ZERO;
        for _ in 0..SET_POINT_SUBSTITUTIONS - 1 {
            dr = self.correction_at(angles, set_point - dr);
        }
        let (v, g, dr_dr) = self.correction_and_gradient_at(angles, set_point - dr);
        let k = T::ONE / (T::ONE + dr_dr);
        (v, g.map(|d| d * k))
    }

    /// The monomials of the scaled angles x = θ · `inverse_scale` in
    /// coefficient order: depth first over i ≤ j ≤ k ≤ l, i.e. x_i, then
    /// x_i x_i, x_i x_i x_i, x_i x_i x_i x_i, x_i x_i x_i x_{i+1}, …, then
    /// x_i x_{i+1}, … (formed exactly as [`correction`](Self::correction)
    /// forms them); entries beyond
    /// [`terms`](Self::terms) are left alone. For a correction with the
    /// set-point ([`has_set_point`](Self::has_set_point)), those of
    /// [`monomials_at`](Self::monomials_at) at r = 0.
    pub fn monomials(&self, angles: &[T; 5], out: &mut [T; LOAD_CORRECTION_TERMS]) {
        if self.has_set_point() {
            return self.monomials_at(angles, T::ZERO, out);
        }
        let x: [T; 5] = core::array::from_fn(|i| angles[i] * self.inverse_scale);
        let b = basis(&x);
        for (n, (_, (p, q))) in factor_list(self.degree.min(LOAD_CORRECTION_MAX_DEGREE)).enumerate()
        {
            if let Some(slot) = out.get_mut(n) {
                *slot = b[p as usize & 31] * b[q as usize & 31];
            }
        }
    }

    /// Δr, m, at the joint angles θ1 … θ5 \[rad\]; exactly 0 with
    /// [`NONE`](Self::NONE) or at θ = 0. A correction with the set-point
    /// ([`has_set_point`](Self::has_set_point)) is evaluated at r = 0 here:
    /// use [`correction_at`](Self::correction_at) for it.
    pub fn correction(&self, angles: &[T; 5]) -> T {
        if self.degree == 0 {
            return T::ZERO;
        }
        let x: [T; 5] = core::array::from_fn(|i| angles[i] * self.inverse_scale);
        if self.has_set_point() {
            return self.correction_at(angles, T::ZERO);
        }
        if self.degree >= LOAD_CORRECTION_MAX_DEGREE {
            return quartic::<T, false>(
                &|k| self.coefficients[k % LOAD_CORRECTION_TERMS],
                &x,
                &mut [T::ZERO; 5],
            );
        }
        horner(self.degree, &x, |k| {
            self.coefficients[k % LOAD_CORRECTION_TERMS]
        })
    }

    /// Δr (m) and its gradient ∂Δr/∂θ1 … ∂Δr/∂θ5 (m/rad) at `angles`
    /// \[rad\]; the value is bit for bit [`correction`](Self::correction)'s
    /// (at r = 0 for a correction with the set-point).
    pub fn correction_and_gradient(&self, angles: &[T; 5]) -> (T, [T; 5]) {
        if self.degree == 0 {
            return (T::ZERO, [T::ZERO; 5]);
        }
        let x: [T; 5] = core::array::from_fn(|i| angles[i] * self.inverse_scale);
        if self.has_set_point() {
            let (v, g, _) = self.correction_and_gradient_at(angles, T::ZERO);
            return (v, g);
        }
        if self.degree >= LOAD_CORRECTION_MAX_DEGREE {
            let mut g = [T::ZERO; 5];
            let v = quartic::<T, true>(
                &|k| self.coefficients[k % LOAD_CORRECTION_TERMS],
                &x,
                &mut g,
            );
            return (v, g.map(|d| d * self.inverse_scale));
        }
        // lower degrees (not what the fitter makes): central differences,
        // exact to ~1e-10 relative in f64
        let h = T::from_f64(1e-5);
        let g = core::array::from_fn(|v| {
            let (mut up, mut down) = (*angles, *angles);
            up[v] += h;
            down[v] -= h;
            (self.correction(&up) - self.correction(&down)) / (h + h)
        });
        (self.correction(angles), g)
    }
}

/// Δr (m) of two arms at their joint angles θ1 … θ5 \[rad\] and chain
/// set-points r \[m\], one per lane: lane for lane bit for bit
/// [`LoadCorrection::correction_at`], with the degree-4 polynomials in the
/// angles alone of both arms evaluated side by side.
// Out of line: inlined into the inverse solver, its 250 coefficient pairs
// compete with the solver's state for registers and it spills more.
#[inline(never)]
pub(crate) fn correction_pair<T: Real>(
    shifts: [&LoadCorrection<T>; 2],
    angles: &[P2<T>; 5],
    set_points: P2<T>,
) -> P2<T> {
    let [a, b] = shifts;
    let c = |k: usize| {
        let k = k % LOAD_CORRECTION_TERMS;
        P2([a.coefficients[k], b.coefficients[k]])
    };
    if let Some(dr) = quartic_pair(shifts, angles, c) {
        return dr;
    }
    P2(core::array::from_fn(|l| {
        shifts[l].correction_at(&angles.map(|v| v.0[l]), set_points.0[l])
    }))
}

/// [`correction_pair`] with both arms' coefficients read from `interleaved`
/// (their copy, lane by lane, in [`crate::PairConstants::load_correction`]): the
/// same numbers, one load per coefficient pair.
#[inline(never)]
pub(crate) fn correction_pair_interleaved<T: Real>(
    shifts: [&LoadCorrection<T>; 2],
    interleaved: &crate::PairConstants<T>,
    angles: &[P2<T>; 5],
    set_points: P2<T>,
) -> P2<T> {
    let c = |k: usize| interleaved.load_correction[k % LOAD_CORRECTION_TERMS];
    if let Some(dr) = quartic_pair(shifts, angles, c) {
        return dr;
    }
    correction_pair(shifts, angles, set_points)
}

/// Both arms' degree-4 polynomials side by side, with the coefficient pair
/// `c(k)` of monomial k; `None` unless both arms have one (of degree ≥ 4, in
/// the angles alone).
#[inline(always)]
fn quartic_pair<T: Real>(
    shifts: [&LoadCorrection<T>; 2],
    angles: &[P2<T>; 5],
    c: impl Fn(usize) -> P2<T>,
) -> Option<P2<T>> {
    let [a, b] = shifts;
    if a.is_quartic() && b.is_quartic() {
        let s = P2([a.inverse_scale, b.inverse_scale]);
        let x: [P2<T>; 5] = core::array::from_fn(|i| angles[i] * s);
        return Some(quartic::<_, false>(&c, &x, &mut [P2::splat(T::ZERO); 5]));
    }
    None
}

/// Start in [`children`] of the children of x_k (x_k, then q_kk … q_k4).
const CHILD_START: [usize; 5] = [0, 6, 11, 15, 18];

/// Index of the coefficient c_ij of the block of the pair (i, j), i ≤ j, in
/// coefficient order: row i (c_i, then its blocks j = i … 4) follows the
/// rows before it, and a block is c_ij and its 20 − start(j) products.
const fn block_start(i: usize, j: usize) -> usize {
    let mut n = 0;
    let mut r = 0;
    while r <= i {
        n += 1; // c_r
        let mut k = r;
        while k < 5 && !(r == i && k == j) {
            n += 21 - CHILD_START[k];
            k += 1;
        }
        r += 1;
    }
    n
}

/// Index of the coefficient c_i of x_i.
const fn row_start(i: usize) -> usize {
    block_start(i, i) - 1
}

/// The degree-4 polynomial, block by block. In coefficient order (depth first
/// over i ≤ j ≤ k ≤ l) the block of the pair (i, j) is c_ij followed by the
/// coefficients of q_ij times each entry of [`children`] from x_j on, so
///
/// Δr = Σ_i c_i x_i + Σ_{i ≤ j} q_ij (c_ij + C_ij · V[start(j)..])
///
/// with V = (x_0, q_00 … q_04, x_1, q_11 … q_14, …, x_4, q_44): fifteen dot
/// products of fixed length over contiguous coefficients. With `G` it also
/// accumulates ∂Δr/∂x into `gradient` (the adjoint of V, by the same blocks).
///
/// Generic over [`Num`] so that a pair of arms ([`crate::lanes::P2`]) runs
/// lane for lane the scalar operations; `c(k)` is coefficient k. Every block
/// is its own instantiation, so all indices are constants and no bounds are
/// checked.
#[inline(always)]
fn quartic<N: Num, const G: bool>(c: &impl Fn(usize) -> N, x: &[N; 5], gradient: &mut [N; 5]) -> N {
    let v = children(x);
    let zero = N::cst(0.0);
    let mut adj = [zero; 20];
    let mut gx = [zero; 5];
    let mut total = zero;
    // A loop over the rows, each a straight-line arm of the `match`: one
    // basic block per row keeps the scheduler from interleaving all fifteen
    // blocks' loads (which spills most of them).
    macro_rules! rows {
        ($($i:literal: $($j:literal)+;)+) => {
            for i in 0..5 {
                match i {$(
                    $i => {
                        let ci = c(const { row_start($i) });
                        total += ci * x[$i];
                        if G {
                            gx[$i] += ci;
                        }
                        $(
                            let qij = x[$i] * x[$j];
                            let s = block::<N, G, { block_start($i, $j) }, { 20 - CHILD_START[$j] }>(
                                c, &v, qij, &mut adj,
                            );
                            total += qij * s;
                            if G {
                                gx[$i] += s * x[$j];
                                gx[$j] += s * x[$i];
                            }
                        )+
                    }
                )+
                    _ => {}
                }
            }
        };
    }
    rows!(0: 0 1 2 3 4; 1: 1 2 3 4; 2: 2 3 4; 3: 3 4; 4: 4;);
    if G {
        for k in 0..5 {
            let start = CHILD_START[k];
            gx[k] += adj[start];
            for l in k..5 {
                let a = adj[(start + 1 + (l - k)) % 20];
                gx[k] += a * x[l];
                gx[l] += a * x[k];
            }
        }
        *gradient = gx;
    }
    total
}

/// One block of [`quartic`]: c_ij + C_ij · V[20 − L..] for the block whose
/// c_ij is coefficient `S`, the products summed in four interleaved partial
/// sums (a short dependency chain); with `G`, adds q_ij C_ij to the adjoint
/// of V[20 − L..].
#[inline(always)]
fn block<N: Num, const G: bool, const S: usize, const L: usize>(
    c: &impl Fn(usize) -> N,
    v: &[N; 20],
    qij: N,
    adj: &mut [N; 20],
) -> N {
    let term = |t: usize| c(S + 1 + t) * v[(20 - L + t) % 20];
    // Started at the first products rather than at zero: that only changes
    // the sign of a zero partial sum, which `total` (a sum started at +0)
    // cannot see, and saves an addition each.
    let mut acc = [N::cst(0.0); 4];
    for t in 0..L {
        acc[t % 4] = if t < 4 { term(t) } else { acc[t % 4] + term(t) };
    }
    if G {
        for t in 0..L {
            adj[(20 - L + t) % 20] += qij * c(S + 1 + t);
        }
    }
    c(S) + ((acc[0] + acc[1]) + (acc[2] + acc[3]))
}

/// V of [`quartic`]: for each k, x_k and then q_kl = x_k x_l for l ≥ k.
#[inline(always)]
fn children<N: Num>(x: &[N; 5]) -> [N; 20] {
    let mut v = [N::cst(0.0); 20];
    let mut n = 0;
    for k in 0..5 {
        v[n % 20] = x[k];
        n += 1;
        for l in k..5 {
            v[n % 20] = x[k] * x[l];
            n += 1;
        }
    }
    v
}

/// Every monomial is a product of two entries of the basis
/// b = (1, x_0 … x_4, x_i x_j for i ≤ j): x_i = 1 · x_i, x_i x_j = 1 · q_ij,
/// x_i x_j x_k = q_ij · x_k, x_i x_j x_k x_l = q_ij · q_kl. `FACTORS[k]` are
/// the two basis indices of monomial k in coefficient order (depth first over
/// i ≤ j ≤ k ≤ l).
const FACTORS: [(u8, u8); LOAD_CORRECTION_TERMS] = factors();

/// Index of q_ij (i ≤ j) in the basis.
const fn q_index(i: usize, j: usize) -> usize {
    // 6 + position of (i, j) among the pairs i ≤ j in row order
    6 + i * 5 - i * (i + 1) / 2 + j
}

const fn factors() -> [(u8, u8); LOAD_CORRECTION_TERMS] {
    let mut out = [(0u8, 0u8); LOAD_CORRECTION_TERMS];
    let mut n = 0;
    let mut i = 0;
    while i < 5 {
        out[n] = (0, 1 + i as u8);
        n += 1;
        let mut j = i;
        while j < 5 {
            out[n] = (0, q_index(i, j) as u8);
            n += 1;
            let mut k = j;
            while k < 5 {
                out[n] = (q_index(i, j) as u8, 1 + k as u8);
                n += 1;
                let mut l = k;
                while l < 5 {
                    out[n] = (q_index(i, j) as u8, q_index(k, l) as u8);
                    n += 1;
                    l += 1;
                }
                k += 1;
            }
            j += 1;
        }
        i += 1;
    }
    out
}

/// The basis (1, x, q) of [`FACTORS`], padded to 32 so that an index masked
/// with 31 needs no bounds check.
#[inline(always)]
fn basis<N: Num>(x: &[N; 5]) -> [N; 32] {
    let mut b = [N::cst(0.0); 32];
    b[0] = N::cst(1.0);
    b[1..6].copy_from_slice(x);
    let mut n = 6;
    for i in 0..5 {
        for j in i..5 {
            b[n & 31] = x[i] * x[j];
            n += 1;
        }
    }
    b
}

/// Monomials of total degree 1 … `degree`, in coefficient order, as factor
/// pairs: the same set for every degree up to 4, since a degree-d list is the
/// degree-4 list with the higher-degree entries left out.
#[inline(always)]
fn factor_list(degree: usize) -> impl Iterator<Item = (usize, (u8, u8))> {
    FACTORS
        .iter()
        .copied()
        .enumerate()
        .filter(move |(_, (a, b))| {
            let d = |f: u8| match f {
                0 => 0,
                1..=5 => 1,
                _ => 2,
            };
            d(*a) + d(*b) <= degree
        })
}

/// Σ c_k m_k(x) over the monomials in coefficient order, each m_k one product
/// of two basis entries, summed in four interleaved partial sums: no long
/// dependency chain (a nested Horner scheme is one 125-long chain of
/// multiply-adds).
#[inline(always)]
fn horner<N: Num>(degree: usize, x: &[N; 5], c: impl Fn(usize) -> N) -> N {
    let b = basis(x);
    if degree >= LOAD_CORRECTION_MAX_DEGREE {
        let term = |k: usize| {
            let (p, q) = FACTORS[k];
            c(k) * (b[p as usize & 31] * b[q as usize & 31])
        };
        let mut acc = [N::cst(0.0); 4];
        let mut k = 0;
        while k + 4 <= LOAD_CORRECTION_TERMS {
            acc[0] += term(k);
            acc[1] += term(k + 1);
            acc[2] += term(k + 2);
            acc[3] += term(k + 3);
            k += 4;
        }
        while k < LOAD_CORRECTION_TERMS {
            acc[0] += term(k);
            k += 1;
        }
        return (acc[0] + acc[1]) + (acc[2] + acc[3]);
    }
    // lower degrees (not used by the generated crate): the same monomials in
    // the same order, one partial sum
    let mut sum = N::cst(0.0);
    for (n, (_, (p, q))) in factor_list(degree).enumerate() {
        sum += c(n) * (b[p as usize & 31] * b[q as usize & 31]);
    }
    sum
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn term_counts() {
        assert_eq!(load_correction_terms(1), 5);
        assert_eq!(load_correction_terms(2), 20);
        assert_eq!(load_correction_terms(3), 55);
        assert_eq!(load_correction_terms(4), LOAD_CORRECTION_TERMS);
    }

    #[test]
    fn monomials_are_distinct_products_of_the_right_degree() {
        // with x = (2, 3, 5, 7, 11) every monomial is a distinct integer whose prime
        // factors give its exponents
        let s = LoadCorrection::<f64> {
            degree: 4,
            ..LoadCorrection::NONE
        };
        let mut m = [0.0; LOAD_CORRECTION_TERMS];
        s.monomials(&[2.0, 3.0, 5.0, 7.0, 11.0], &mut m);
        let mut seen = [0u64; LOAD_CORRECTION_TERMS];
        let mut counts = [0; 4];
        for k in 0..LOAD_CORRECTION_TERMS {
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
    fn a_pair_is_lane_for_lane_the_scalar_correction() {
        let mut a = LoadCorrection::<f64> {
            degree: 4,
            inverse_scale: 4.0,
            ..LoadCorrection::NONE
        };
        let mut b = a;
        for k in 0..LOAD_CORRECTION_TERMS {
            a.coefficients[k] = 1e-7 * (1.0 + k as f64).sin();
            b.coefficients[k] = 3e-7 * (0.5 * k as f64).cos();
        }
        b.inverse_scale = 5.0;
        let ta = [0.11, -0.07, 0.05, 0.2, -0.13];
        let tb = [-0.21, 0.03, -0.15, 0.01, 0.3];
        let angles = core::array::from_fn(|i| P2([ta[i], tb[i]]));
        for (x, y) in [
            (a, b),
            (a, LoadCorrection::NONE),
            (LoadCorrection { degree: 2, ..b }, a),
        ] {
            let p = correction_pair([&x, &y], &angles, P2([1e-3, -2e-3]));
            assert_eq!(p.0[0].to_bits(), x.correction(&ta).to_bits());
            assert_eq!(p.0[1].to_bits(), y.correction(&tb).to_bits());
        }
    }

    #[test]
    fn none_and_neutral_are_exactly_zero() {
        assert_eq!(
            LoadCorrection::<f64>::NONE.correction(&[0.1, -0.2, 0.3, 0.0, 1.0]),
            0.0
        );
        let s = LoadCorrection::<f64> {
            coefficients: [1e-6; LOAD_CORRECTION_TERMS],
            degree: 4,
            inverse_scale: 5.0,
        };
        assert_eq!(s.correction(&[0.0; 5]), 0.0);
    }
}
