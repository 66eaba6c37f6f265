//! Row and column weights of the identification Jacobian, chosen to minimise its
//! condition number.

use super::setup::SetupKind;
use super::{Decomposition, EXPECTED_DZ, ErrorId, ErrorKind, Selection};
use faer::Mat;
use serde::Serialize;

/// Row weights (x, y vs a, b) and per-column weights of Φ.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Weights {
    /// Weight of the x, y rows (the a, b rows have weight 1), rad/m.
    pub translation: f64,
    /// Column weight per parameter kind (Δz is 1).
    pub kinds: Vec<(ErrorKind, f64)>,
}

impl Weights {
    /// All ones.
    pub fn unit(selection: &Selection) -> Weights {
        Weights::with(selection, |_| 1.0)
    }

    /// Translation weight 1, column weights expected error / expected Δz (Φ D is then
    /// the sensitivity to an error of the expected size, per 100 µm).
    pub fn expected(selection: &Selection) -> Weights {
        Weights::with(selection, |id| id.expected() / EXPECTED_DZ)
    }

    fn with(selection: &Selection, f: impl Fn(ErrorId) -> f64) -> Weights {
        let mut kinds: Vec<(ErrorKind, f64)> = Vec::new();
        for id in &selection.0 {
            if !kinds.iter().any(|(k, _)| *k == id.kind()) {
                kinds.push((id.kind(), f(*id)));
            }
        }
        Weights {
            translation: 1.0,
            kinds,
        }
    }

    /// The column weight of `id`.
    pub fn column(&self, id: ErrorId) -> f64 {
        self.kinds
            .iter()
            .find(|(k, _)| *k == id.kind())
            .map_or(1.0, |(_, w)| *w)
    }
}

/// Condition number of W Φ D for the given weights (rows laid out as `kind`'s).
pub fn weighted_condition(
    phi: &Mat<f64>,
    kind: SetupKind,
    selection: &Selection,
    weights: &Weights,
) -> f64 {
    match Decomposition::of(&weighted(phi, kind, selection, weights)) {
        Ok(d) => d.condition_number(),
        Err(_) => f64::INFINITY,
    }
}

/// W Φ D, the rows of Φ laid out per pose as `kind`'s coordinates (x, y, a, b for two
/// PSDs; x, y, a, b, z, c for six-DOF; the translation rows get w_t).
pub fn weighted(
    phi: &Mat<f64>,
    kind: SetupKind,
    selection: &Selection,
    weights: &Weights,
) -> Mat<f64> {
    let m = kind.rows();
    Mat::from_fn(phi.nrows(), phi.ncols(), |i, j| {
        let w = if kind.is_translation(i % m) {
            weights.translation
        } else {
            1.0
        };
        w * phi[(i, j)] * weights.column(selection.0[j])
    })
}

/// Weights minimising cond(W Φ D): coordinate descent (4 sweeps) over the translation
/// row weight and each non-Δz column weight, each by a scan over powers of 2 then a
/// golden-section refinement of log₂ w within ±1. The translation weight is searched
/// over 2⁻²⁰ … 2²⁰; a column weight only within 2⁻⁸ … 2⁸ times its
/// [`Weights::expected`] value, so that a column with no effect (a rank deficiency) is
/// not blown up to hide it.
pub fn optimal_weights(phi: &Mat<f64>, kind: SetupKind, selection: &Selection) -> Weights {
    let start = Weights::expected(selection);
    let mut w = start.clone();
    let n = 1 + w.kinds.len();
    let get = |w: &Weights, c: usize| {
        if c == 0 {
            w.translation
        } else {
            w.kinds[c - 1].1
        }
    };
    let set = |w: &mut Weights, c: usize, v: f64| {
        if c == 0 {
            w.translation = v
        } else {
            w.kinds[c - 1].1 = v
        }
    };
    for _sweep in 0..4 {
        for c in 0..n {
            if c > 0 && w.kinds[c - 1].0 == ErrorKind::Dz {
                continue;
            }
            let cond_at = |w: &Weights, e: f64| {
                let mut t = w.clone();
                set(&mut t, c, e.exp2());
                weighted_condition(phi, kind, selection, &t)
            };
            let (e0, span) = if c == 0 {
                (0.0, 20)
            } else {
                (start.kinds[c - 1].1.log2(), 8)
            };
            let cur = get(&w, c).log2();
            let mut best = (cur, cond_at(&w, cur));
            for k in -span..=span {
                let e = e0 + k as f64;
                let v = cond_at(&w, e);
                if v < best.1 {
                    best = (e, v);
                }
            }
            let (lo0, hi0) = (e0 - span as f64, e0 + span as f64);
            let (mut lo, mut hi) = ((best.0 - 1.0).max(lo0), (best.0 + 1.0).min(hi0));
            let g = 0.5 * (5f64.sqrt() - 1.0);
            for _ in 0..30 {
                let m1 = hi - g * (hi - lo);
                let m2 = lo + g * (hi - lo);
                if cond_at(&w, m1) < cond_at(&w, m2) {
                    hi = m2;
                } else {
                    lo = m1;
                }
            }
            let e = 0.5 * (lo + hi);
            let e = if cond_at(&w, e) < best.1 { e } else { best.0 };
            set(&mut w, c, e.exp2());
        }
    }
    w
}
