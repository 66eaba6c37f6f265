//! The map's correction polynomial by nested Horner schemes, six arms at once.
//!
//! The polynomial is Σ c_e u^e over the exponent vectors e with Σ w_k e_k ≤ D
//! (weights w, weighted degree D). Nested by variable, u0 outermost:
//! p = Σ_{e0} u0^{e0} Σ_{e1} u1^{e1} … Σ_{e5} u5^{e5} c_e, each sum by
//! Horner's scheme from its highest power down, so every coefficient costs one
//! multiplication and one addition per arm and no monomial is formed. The
//! coefficients are stored in the order this evaluation reads them
//! ([`for_each_exponent`] lists their exponents in that order), one table per
//! lane pair ([`Pairs`]). Hand-written
//! because the evaluation must be `no_std`, allocation-free and the same
//! operations in the same order on every target.

use crate::Real;
use crate::lanes::P2;

/// Six arms' numbers as three lane pairs (arms 1–2, 3–4, 5–6).
pub type Six<T> = [P2<T>; 3];

/// A polynomial's coefficients for six lanes, pair-major: `c[p][j]` holds lanes
/// 2p and 2p + 1 of coefficient j, so that one lane's (or one pair's)
/// coefficients lie 8 (f32) or 16 (f64) bytes apart. A Cortex-M then reaches
/// 127 or 63 of them from one base register, where six lanes per coefficient
/// let it reach 21 to 42 and the compiler spent an address computation on most
/// loads. Aligned to 16 bytes, so that x86-64 reads an f64 pair as the memory
/// operand of its multiply or add instead of a separate unaligned load.
#[derive(Clone, Copy, Debug, PartialEq)]
#[repr(C, align(16))]
pub struct Pairs<T, const N: usize>(pub [[P2<T>; N]; 3]);

#[inline(always)]
fn zero<T: Real>() -> Six<T> {
    [P2::splat(T::ZERO); 3]
}

/// acc · u + c, six arms: one Horner step.
#[inline(always)]
pub(crate) fn mul_add<T: Real>(acc: Six<T>, u: P2<T>, c: Six<T>) -> Six<T> {
    [acc[0] * u + c[0], acc[1] * u + c[1], acc[2] * u + c[2]]
}

/// The highest power of a variable of weight `w` within the budget `b`
/// (0 for a zero weight, which validation refuses).
#[inline(always)]
fn top(b: u8, w: u8) -> u8 {
    b.checked_div(w).unwrap_or(0)
}

/// Every exponent vector of the map's polynomial, in the order of its
/// coefficients (see the module docs).
pub fn for_each_exponent(weights: [u8; 6], degree: u8, mut f: impl FnMut([u8; 6])) {
    fn level(k: usize, b: u8, w: &[u8; 6], e: &mut [u8; 6], f: &mut dyn FnMut([u8; 6])) {
        if k == 6 {
            f(*e);
            return;
        }
        let n = top(b, w[k]);
        for p in (0..=n).rev() {
            e[k] = p;
            level(k + 1, b - p * w[k], w, e, f);
        }
        e[k] = 0;
    }
    level(0, degree, &weights, &mut [0; 6], &mut f);
}

/// The number of coefficients of weights `weights` and weighted degree
/// `degree`.
pub fn term_count(weights: [u8; 6], degree: u8) -> usize {
    let mut n = 0;
    for_each_exponent(weights, degree, |_| n += 1);
    n
}

/// The reader of the coefficients, in storage order; past the end (a map whose
/// `N` does not match its weights and degree, which validation refuses) zeros.
pub(crate) struct Coefficients<'a, T> {
    it: [core::slice::Iter<'a, P2<T>>; 3],
}

impl<'a, T: Real> Coefficients<'a, T> {
    pub(crate) fn new(c: [&'a [P2<T>]; 3]) -> Self {
        Coefficients {
            it: c.map(|p| p.iter()),
        }
    }
    #[inline(always)]
    fn next(&mut self) -> Six<T> {
        let zero = P2::splat(T::ZERO);
        let [a, b, c] = &mut self.it;
        [
            a.next().copied().unwrap_or(zero),
            b.next().copied().unwrap_or(zero),
            c.next().copied().unwrap_or(zero),
        ]
    }
}

/// The three pair tables of `c` as slices.
#[inline(always)]
pub(crate) fn slices<T, const N: usize>(c: &Pairs<T, N>) -> [&[P2<T>]; 3] {
    [&c.0[0][..], &c.0[1][..], &c.0[2][..]]
}

// One function per nesting level, written out so that the compiler inlines
// them all (a recursive function would be a call per sum).
macro_rules! value_levels {
    ($($name:ident $k:literal => $inner:ident;)*) => {$(
        #[inline(always)]
        fn $name<T: Real>(c: &mut Coefficients<'_, T>, u: &[P2<T>; 6], w: &[u8; 6], b: u8) -> Six<T> {
            let n = top(b, w[$k]);
            let mut acc = $inner(c, u, w, b - n * w[$k]);
            let mut p = n;
            while p > 0 {
                p -= 1;
                acc = mul_add(acc, u[$k], $inner(c, u, w, b - p * w[$k]));
            }
            acc
        }
    )*};
}

#[inline(always)]
fn value_leaf<T: Real>(c: &mut Coefficients<'_, T>, _: &[P2<T>; 6], _: &[u8; 6], _: u8) -> Six<T> {
    c.next()
}

value_levels! {
    value5 5 => value_leaf;
    value4 4 => value5;
    value3 3 => value4;
    value2 2 => value3;
    value1 1 => value2;
    value0 0 => value1;
}

/// The polynomial of every arm at `u`.
#[inline(always)]
pub(crate) fn value<T: Real>(
    c: [&[P2<T>]; 3],
    u: &[T; 6],
    weights: &[u8; 6],
    degree: u8,
) -> Six<T> {
    let u = u.map(P2::splat);
    value0(&mut Coefficients::new(c), &u, weights, degree)
}

/// A polynomial's value with its derivatives by the six variables (forward
/// mode; inside the scheme a level's entries below its variable stay zero).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Dual<T> {
    /// The value of each arm's polynomial, m.
    pub v: Six<T>,
    /// Its derivative by u0 … u5, m.
    pub d: [Six<T>; 6],
}

macro_rules! dual_levels {
    ($($name:ident $k:literal => $inner:ident;)*) => {$(
        #[inline(always)]
        // level 5's range of further variables is empty
        #[allow(clippy::reversed_empty_ranges)]
        fn $name<T: Real>(c: &mut Coefficients<'_, T>, u: &[P2<T>; 6], w: &[u8; 6], b: u8) -> Dual<T> {
            let n = top(b, w[$k]);
            let mut acc = $inner(c, u, w, b - n * w[$k]);
            let mut p = n;
            while p > 0 {
                p -= 1;
                let child = $inner(c, u, w, b - p * w[$k]);
                // d/du_k (acc u_k + child) = d acc u_k + acc: the child does
                // not depend on u_k; by u_j, j > k, both terms do. The first
                // step's d acc is zero: no multiplication (as the generated
                // code, which leaves out structural zeros)
                let dk = if p + 1 == n { acc.v } else { mul_add(acc.d[$k], u[$k], acc.v) };
                for j in ($k + 1)..6 {
                    acc.d[j] = mul_add(acc.d[j], u[$k], child.d[j]);
                }
                acc.d[$k] = dk;
                acc.v = mul_add(acc.v, u[$k], child.v);
            }
            acc
        }
    )*};
}

#[inline(always)]
fn dual_leaf<T: Real>(c: &mut Coefficients<'_, T>, _: &[P2<T>; 6], _: &[u8; 6], _: u8) -> Dual<T> {
    Dual {
        v: c.next(),
        d: [zero(); 6],
    }
}

dual_levels! {
    dual5 5 => dual_leaf;
    dual4 4 => dual5;
    dual3 3 => dual4;
    dual2 2 => dual3;
    dual1 1 => dual2;
    dual0 0 => dual1;
}

/// The polynomial of every arm at `u` with its gradient by `u`.
#[inline(always)]
pub(crate) fn value_and_gradient<T: Real>(
    c: [&[P2<T>]; 3],
    u: &[T; 6],
    weights: &[u8; 6],
    degree: u8,
) -> Dual<T> {
    let u = u.map(P2::splat);
    dual0(&mut Coefficients::new(c), &u, weights, degree)
}

/// Arm `i`'s lane of `s`.
#[inline(always)]
pub(crate) fn lane<T: Real>(s: &Six<T>, i: usize) -> T {
    s[(i / 2) % 3].0[i % 2]
}
