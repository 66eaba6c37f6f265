//! Fixed-size vector and matrix helpers and a small dense LU.
//!
//! Hand-written rather than nalgebra's generic code so that the order of
//! every floating-point operation is fixed by this file: the firmware build
//! must reproduce the host bit for bit, and the hot path must neither
//! allocate nor contain a reachable panic.

use crate::Real;
use crate::lanes::Num;

/// A 3-vector.
pub(crate) type V3<T> = [T; 3];
/// A 3×3 matrix, row-major: `m[row][col]`.
pub(crate) type M3<T> = [[T; 3]; 3];

#[inline(always)]
pub(crate) fn add<T: Num>(a: V3<T>, b: V3<T>) -> V3<T> {
    [a[0] + b[0], a[1] + b[1], a[2] + b[2]]
}

#[inline(always)]
pub(crate) fn sub<T: Num>(a: V3<T>, b: V3<T>) -> V3<T> {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}

#[inline(always)]
pub(crate) fn scale<T: Num>(a: V3<T>, s: T) -> V3<T> {
    [a[0] * s, a[1] * s, a[2] * s]
}

/// `a + b·s`.
#[inline(always)]
pub(crate) fn axpy<T: Num>(a: V3<T>, b: V3<T>, s: T) -> V3<T> {
    [a[0] + b[0] * s, a[1] + b[1] * s, a[2] + b[2] * s]
}

#[inline(always)]
pub(crate) fn dot<T: Num>(a: V3<T>, b: V3<T>) -> T {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

#[inline(always)]
pub(crate) fn cross<T: Num>(a: V3<T>, b: V3<T>) -> V3<T> {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}

/// `m · v`.
#[inline(always)]
pub(crate) fn mul_mv<T: Num>(m: &M3<T>, v: V3<T>) -> V3<T> {
    [dot(m[0], v), dot(m[1], v), dot(m[2], v)]
}

/// `Σ_k v[k] · cols[k]`: a matrix given by its columns times a vector.
#[inline(always)]
pub(crate) fn mul_cols<T: Num>(cols: &[V3<T>; 3], v: V3<T>) -> V3<T> {
    axpy(axpy(scale(cols[0], v[0]), cols[1], v[1]), cols[2], v[2])
}

/// `[cols[0]·v, cols[1]·v, cols[2]·v]`: the transpose of a column-given matrix times a vector.
#[inline(always)]
pub(crate) fn mul_cols_t<T: Num>(cols: &[V3<T>; 3], v: V3<T>) -> V3<T> {
    [dot(cols[0], v), dot(cols[1], v), dot(cols[2], v)]
}

#[inline(always)]
pub(crate) fn max_abs3<T: Real>(v: V3<T>) -> T {
    let mut m = v[0].abs();
    if v[1].abs() > m {
        m = v[1].abs();
    }
    if v[2].abs() > m {
        m = v[2].abs();
    }
    m
}

/// Larger of two numbers; NaN wins, so that a NaN residual can never look converged.
#[inline(always)]
pub(crate) fn max_nan<T: Real>(a: T, b: T) -> T {
    if b >= a {
        b
    } else if a >= b {
        a
    } else {
        a + b // one of them is NaN: so is the sum
    }
}

/// LU factors of an N×N matrix, `P A = L U`: `L` unit lower triangular
/// (stored below the diagonal), `U` upper with its pivots' reciprocals kept
/// so that solving needs no division.
pub(crate) struct Lu<T, const N: usize> {
    lu: [[T; N]; N],
    inv_pivot: [T; N],
    perm: [usize; N],
    /// det(A) (product of the pivots with the permutation's sign).
    pub det: T,
}

impl<T: Real, const N: usize> Lu<T, N> {
    /// Factors `a` with partial (row) pivoting. Never fails: a zero pivot
    /// just gives `det == 0`, and the caller must check `det` before solving.
    #[inline(always)]
    pub fn new(a: [[T; N]; N]) -> Self {
        let mut perm = [0usize; N];
        for (i, p) in perm.iter_mut().enumerate() {
            *p = i;
        }
        Self::factor(a, perm)
    }

    #[inline(always)]
    fn factor(mut a: [[T; N]; N], mut perm: [usize; N]) -> Self {
        let mut det = T::ONE;
        let mut inv_pivot = [T::ZERO; N];
        // The elimination steps with the step index a constant (N is 5 or 6
        // here), so that every loop has a constant trip count and unrolls
        // into straight-line code; a generic loop takes any further steps.
        macro_rules! steps {
            ($($k:literal)*) => {
                $(
                    if $k < N {
                        Self::step::<$k>(&mut a, &mut perm, &mut inv_pivot, &mut det);
                    }
                )*
            };
        }
        steps!(0 1 2 3 4 5);
        for k in 6..N {
            Self::step_at(k, &mut a, &mut perm, &mut inv_pivot, &mut det);
        }
        Lu {
            lu: a,
            inv_pivot,
            perm,
            det,
        }
    }

    /// Elimination step `K` (see [`step_at`](Self::step_at)).
    #[inline(always)]
    fn step<const K: usize>(
        a: &mut [[T; N]; N],
        perm: &mut [usize; N],
        inv_pivot: &mut [T; N],
        det: &mut T,
    ) {
        Self::step_at(K, a, perm, inv_pivot, det);
    }

    /// Elimination step k: partial pivoting on column k, then the rows below.
    #[inline(always)]
    fn step_at(
        k: usize,
        a: &mut [[T; N]; N],
        perm: &mut [usize; N],
        inv_pivot: &mut [T; N],
        det: &mut T,
    ) {
        let mut p = k;
        let mut best = a[k][k].abs();
        for i in (k + 1)..N {
            let v = a[i][k].abs();
            if v > best {
                best = v;
                p = i;
            }
        }
        if p != k {
            a.swap(p, k);
            perm.swap(p, k);
            *det = -*det;
        }
        let pivot = a[k][k];
        *det *= pivot;
        if pivot == T::ZERO {
            inv_pivot[k] = T::INFINITY;
            return;
        }
        let inv = T::ONE / pivot;
        inv_pivot[k] = inv;
        for i in (k + 1)..N {
            let f = a[i][k] * inv;
            a[i][k] = f;
            for j in (k + 1)..N {
                a[i][j] -= f * a[k][j];
            }
        }
    }

    /// Solves `A x = b`.
    #[inline(always)]
    pub fn solve(&self, b: &[T; N]) -> [T; N] {
        let mut x = [T::ZERO; N];
        for (xi, &p) in x.iter_mut().zip(self.perm.iter()) {
            *xi = b.get(p).copied().unwrap_or(T::ZERO);
        }
        for i in 1..N {
            let mut s = x[i];
            for j in 0..i {
                s -= self.lu[i][j] * x[j];
            }
            x[i] = s;
        }
        for i in (0..N).rev() {
            let mut s = x[i];
            for j in (i + 1)..N {
                s -= self.lu[i][j] * x[j];
            }
            x[i] = s * self.inv_pivot[i];
        }
        x
    }

    /// Solves `Aᵀ x = b`.
    #[inline(always)]
    pub fn solve_transposed(&self, b: &[T; N]) -> [T; N] {
        // Aᵀ = Uᵀ Lᵀ P: forward with Uᵀ, backward with Lᵀ, then undo P.
        let mut y = *b;
        for i in 0..N {
            let mut s = y[i];
            for j in 0..i {
                s -= self.lu[j][i] * y[j];
            }
            y[i] = s * self.inv_pivot[i];
        }
        for i in (0..N).rev() {
            let mut s = y[i];
            for j in (i + 1)..N {
                s -= self.lu[j][i] * y[j];
            }
            y[i] = s;
        }
        let mut x = [T::ZERO; N];
        for (&yi, &p) in y.iter().zip(self.perm.iter()) {
            if let Some(xp) = x.get_mut(p) {
                *xp = yi;
            }
        }
        x
    }
}
