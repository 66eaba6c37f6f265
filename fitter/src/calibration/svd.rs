//! The singular value decomposition of the weighted identification Jacobian.

use super::CalibrationError;
use faer::Mat;

/// Singular value decomposition of a weighted Φ.
#[derive(Debug, Clone)]
pub struct Decomposition {
    /// U (4N × d).
    pub u: Mat<f64>,
    /// Singular values, descending.
    pub s: Vec<f64>,
    /// V (d × d), columns = right singular vectors in weighted units.
    pub v: Mat<f64>,
}

impl Decomposition {
    /// The SVD of `a`.
    pub fn of(a: &Mat<f64>) -> Result<Decomposition, CalibrationError> {
        let svd = a
            .thin_svd()
            .map_err(|e| CalibrationError::Svd(format!("{e:?}")))?;
        let s: Vec<f64> = svd.S().column_vector().iter().copied().collect();
        if !s.iter().all(|v| v.is_finite()) {
            return Err(CalibrationError::Svd("non-finite singular values".into()));
        }
        Ok(Decomposition {
            u: svd.U().to_owned(),
            s,
            v: svd.V().to_owned(),
        })
    }

    /// σ_max / σ_min (∞ if σ_min = 0).
    pub fn condition_number(&self) -> f64 {
        let (max, min) = (self.s[0], *self.s.last().unwrap_or(&0.0));
        if min > 0.0 { max / min } else { f64::INFINITY }
    }

    /// Number of singular values above `rtol` × σ_max.
    pub fn rank(&self, rtol: f64) -> usize {
        self.s.iter().filter(|&&v| v > rtol * self.s[0]).count()
    }

    /// V_k S_k⁻¹ U_kᵀ b with the `k` largest singular values.
    pub fn solve(&self, b: &[f64], k: usize) -> Vec<f64> {
        let d = self.v.nrows();
        let mut out = vec![0.0; d];
        for j in 0..k {
            let c: f64 = (0..b.len()).map(|i| self.u[(i, j)] * b[i]).sum::<f64>() / self.s[j];
            for (r, o) in out.iter_mut().enumerate() {
                *o += self.v[(r, j)] * c;
            }
        }
        out
    }
}
