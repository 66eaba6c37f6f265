//! Error statistics of residuals, observability indices and Student's t.

use super::setup::SetupKind;
use serde::Serialize;

/// Mean, maximum and RMS of |ε| of x, y (m) and a, b (rad) over the poses.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct ErrorStats {
    /// Mean |ε| of x, y, a, b.
    pub mean: [f64; 4],
    /// Maximum |ε| of x, y, a, b.
    pub max: [f64; 4],
    /// RMS of ε of x, y, a, b.
    pub rms: [f64; 4],
    /// The same of z (m) and c (rad) (six-DOF set-up).
    pub zc: Option<ZcStats>,
}

impl ErrorStats {
    /// The statistics of no residual at all (NaN everywhere), laid out for `kind`.
    pub fn none(kind: SetupKind) -> ErrorStats {
        let nan2 = [f64::NAN; 2];
        ErrorStats {
            mean: [f64::NAN; 4],
            max: [f64::NAN; 4],
            rms: [f64::NAN; 4],
            zc: (kind.rows() == 6).then_some(ZcStats {
                mean: nan2,
                max: nan2,
                rms: nan2,
            }),
        }
    }
}

/// Mean, maximum and RMS of |ε| of z (m) and c (rad), which only the six-DOF set-up
/// measures.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct ZcStats {
    /// Mean |ε| of z, c.
    pub mean: [f64; 2],
    /// Maximum |ε| of z, c.
    pub max: [f64; 2],
    /// RMS of ε of z, c.
    pub rms: [f64; 2],
}

/// The statistics of a residual laid out as [`Identification::residual`] (per pose x, y, a, b
/// and, for [`SetupKind::SixDof`], z, c).
pub fn error_stats(eps: &[f64], kind: SetupKind) -> ErrorStats {
    let m = kind.rows();
    let n = (eps.len() / m).max(1) as f64;
    let mut mean = [0.0; 6];
    let mut max = [0.0f64; 6];
    let mut rms = [0.0; 6];
    for row in eps.chunks(m) {
        for k in 0..row.len() {
            mean[k] += row[k].abs() / n;
            max[k] = max[k].max(row[k].abs());
            rms[k] += row[k] * row[k] / n;
        }
    }
    let rms = rms.map(f64::sqrt);
    ErrorStats {
        mean: [mean[0], mean[1], mean[2], mean[3]],
        max: [max[0], max[1], max[2], max[3]],
        rms: [rms[0], rms[1], rms[2], rms[3]],
        zc: (m == 6).then_some(ZcStats {
            mean: [mean[4], mean[5]],
            max: [max[4], max[5]],
            rms: [rms[4], rms[5]],
        }),
    }
}

/// Observability indices of a set of poses from the singular values σ_1 ≥ … ≥ σ_n of
/// the (weighted) identification Jacobian and the number of poses m.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Observability {
    /// O1 (Borm–Menq): (σ_1 ⋯ σ_n)^(1/n) / √m; larger is better.
    pub o1: f64,
    /// O3: σ_n / σ_1, the inverse condition number; larger is better.
    pub o3: f64,
    /// O4 (noise amplification, Nahvi–Hollerbach): σ_n² / σ_1; larger is better.
    pub o4: f64,
}

/// The indices of [`Observability`] of singular values `s` (descending) of `poses` poses.
pub fn observability(s: &[f64], poses: usize) -> Observability {
    let (max, min) = (
        s.first().copied().unwrap_or(0.0),
        s.last().copied().unwrap_or(0.0),
    );
    let o1 = if s.is_empty() || min <= 0.0 {
        0.0
    } else {
        (s.iter().map(|v| v.ln()).sum::<f64>() / s.len() as f64).exp()
            / (poses.max(1) as f64).sqrt()
    };
    Observability {
        o1,
        o3: if max > 0.0 { min / max } else { 0.0 },
        o4: if max > 0.0 { min * min / max } else { 0.0 },
    }
}

/// The two-sided 95 % quantile of Student's t with `dof` degrees of freedom (statrs'
/// inverse CDF at 0.975; fewer than 1 is taken as 1, NaN as ∞).
pub fn t_quantile_95(dof: f64) -> f64 {
    use statrs::distribution::{ContinuousCDF, StudentsT};
    // the location, scale and freedom are valid, so `new` cannot fail; the normal
    // quantile is the limit should it ever
    let dof = if dof.is_nan() {
        f64::INFINITY
    } else {
        dof.max(1.0)
    };
    StudentsT::new(0.0, 1.0, dof).map_or(1.959_963_984_540_054, |t| t.inverse_cdf(0.975))
}

/// The median of |v| (0 for no values).
pub fn median_abs(v: &[f64]) -> f64 {
    let mut a: Vec<f64> = v.iter().map(|x| x.abs()).collect();
    a.sort_by(f64::total_cmp);
    match a.len() {
        0 => 0.0,
        n if n % 2 == 1 => a[n / 2],
        n => 0.5 * (a[n / 2 - 1] + a[n / 2]),
    }
}
