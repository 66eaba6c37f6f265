//! Linear least squares of the sampled corrections (faer's SVD, the fitter's one dense
//! decomposition stack).

use faer::Mat;

/// The minimum-norm least-squares solution X of A X ≈ B by the thin SVD of A, or `None`
/// when A's smallest singular value is below 1e-10 of its largest (the samples do not
/// determine every coefficient) or the SVD fails.
pub fn solve(a: &Mat<f64>, b: &Mat<f64>) -> Option<Mat<f64>> {
    let svd = a.thin_svd().ok()?;
    let s: Vec<f64> = svd.S().column_vector().iter().copied().collect();
    let (max, min) = s.iter().fold((0.0f64, f64::INFINITY), |(hi, lo), &v| {
        (hi.max(v), lo.min(v))
    });
    if s.is_empty() || !max.is_finite() || min.is_nan() || min < 1e-10 * max {
        return None;
    }
    // X = V S⁻¹ Uᵀ B
    let mut utb = svd.U().transpose() * b;
    for (i, si) in s.iter().enumerate() {
        for j in 0..utb.ncols() {
            utb[(i, j)] /= si;
        }
    }
    Some(svd.V() * utb)
}
