//! The generator's rounding of fitted constants to [`DIGITS`] significant digits.
//!
//! Every fitted part of a nominal model is rounded so, whether it ends up in the
//! generated crate or is used at once: a model fitted now is then bit for bit the
//! generated crate's for the same geometry. 12 digits keep every constant far below the
//! fits' own accuracy (a relative 5e-13 of a 100 µm shift is 5e-17 m) and make the
//! generated literals short and stable.

use crate::hinge::fit::HingeFit;
use flexfit_kinematics::{FreeMirror, LoadCorrection};

/// Significant digits of every fitted constant.
pub const DIGITS: usize = 12;

/// `v` rounded to [`DIGITS`] significant digits (through its decimal form, so that the
/// literal the generator prints parses back to exactly this value); non-finite values
/// are returned as they are.
pub fn round(v: f64) -> f64 {
    format!("{v:.*e}", DIGITS - 1).parse().unwrap_or(v)
}

/// `fit` with its polynomial coefficients rounded.
pub fn round_hinge_fit(fit: &HingeFit) -> HingeFit {
    let mut f = fit.clone();
    let parasitic = f.parasitic.iter_mut().flat_map(|p| p.components.iter_mut());
    for c in f.components.iter_mut().chain(parasitic) {
        for v in c.coefficients.iter_mut() {
            *v = round(*v);
        }
    }
    f
}

/// Rounds the coefficients and the angle scale of a load correction.
pub fn round_load_correction(c: &mut LoadCorrection) {
    for v in c.coefficients.iter_mut() {
        *v = round(*v);
    }
    c.inverse_scale = round(c.inverse_scale);
}

/// Rounds the coefficients and the pose scales of a free mirror's pose shift.
pub fn round_free_mirror(m: &mut FreeMirror) {
    for v in m.coefficients.iter_mut().flatten() {
        *v = round(*v);
    }
    for v in m.inverse_scale.iter_mut() {
        *v = round(*v);
    }
}
