//! The free mirror's pose shift δp(p): where the mirror of the full flexure model goes
//! when it is released at the set-points of the held-mirror inverse analysis.
//!
//! Every kinematic model (and the load correction) is fitted to the reference
//! inverse analysis, which prescribes the mirror pose and leaves the sliders free. The
//! hardware does the opposite: the actuators hold the sliders and the mirror is free. At
//! the same set-points the two states differ by the arms' elastic wrenches, which the
//! fixture holding the mirror took; released, the mirror settles where they balance.
//! That is a function of the held pose p alone, so it is fitted here as
//! [`flexfit_kinematics::FreeMirror`], a polynomial without constant term in the six
//! scaled pose coordinates, on the same sample poses as the load correction
//! (the 64 vertices of a box 10 % larger than the workspace and 400 random poses):
//! δp = forward_reference(inverse_reference(p)) − p.
//!
//! Calibration against the free mirror (`flexfit calibrate --model improved-dh+load+free`)
//! predicts the measured pose as FK(r) + δp(FK(r)).

use crate::nominal::load_correction::sample_poses;
use faer::Mat;
use flexfit_kinematics::{FREE_MIRROR_TERMS, FreeMirror};
use flexfit_reference::geometry::Geometry;
use flexfit_reference::mechanism::{Forward, Inverse, MechanismError};
use flexfit_reference::solve::SolverOptions;

/// Degree of the pose-shift polynomial used by `cargo xtask regenerate` (209 terms).
pub const FREE_MIRROR_DEGREE: usize = 4;

/// One sample: the held pose and the free mirror's displacement from it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Sample {
    /// The held pose (x, y, z in m; a, b, c in rad).
    pub pose: [f64; 6],
    /// Free pose − held pose at the held pose's set-points, same units.
    pub shift: [f64; 6],
}

/// Why the pose shift cannot be fitted.
#[derive(Debug, thiserror::Error)]
pub enum FreeMirrorError {
    /// A reference analysis failed.
    #[error("free-mirror pose shift: reference {analysis} analysis at pose {pose:?}: {source}")]
    Reference {
        /// "inverse" or "forward".
        analysis: &'static str,
        /// The held pose, m and rad.
        pose: [f64; 6],
        /// The cause.
        source: Box<MechanismError>,
    },
    /// The least-squares problem has no unique solution.
    #[error("free-mirror pose shift: the sample poses do not determine the {0} coefficients")]
    Underdetermined(usize),
    /// The thread running the fit panicked (a bug).
    #[error("free-mirror pose shift: the fitting thread panicked")]
    Panicked,
    /// The fitted polynomial is not finite at a sample pose.
    #[error("free-mirror pose shift: the fit is not finite at sample pose {0:?}")]
    NotFinite([f64; 6]),
}

/// Samples of the reference model of `geometry` at `poses` (held poses, ordered so that
/// each is close to the previous one: both analyses warm-start).
pub fn samples(geometry: &Geometry, poses: &[[f64; 6]]) -> Result<Vec<Sample>, FreeMirrorError> {
    let err = |analysis, pose| {
        move |source| FreeMirrorError::Reference {
            analysis,
            pose,
            source: Box::new(source),
        }
    };
    let mut inverse =
        Inverse::new(geometry, SolverOptions::default()).map_err(err("inverse", [0.0; 6]))?;
    let mut forward =
        Forward::new(geometry, SolverOptions::default()).map_err(err("forward", [0.0; 6]))?;
    poses
        .iter()
        .map(|p| {
            let held = inverse.solve(p).map_err(err("inverse", *p))?;
            let free = forward.solve(&held.actuators).map_err(err("forward", *p))?;
            Ok(Sample {
                pose: *p,
                shift: std::array::from_fn(|k| free.pose[k] - p[k]),
            })
        })
        .collect()
}

/// Least-squares fit of the pose shift of `degree` (1 …
/// [`flexfit_kinematics::FREE_MIRROR_MAX_DEGREE`]) to `samples`, each coordinate scaled
/// by its largest |p_k| among the samples.
pub fn fit(samples: &[Sample], degree: usize) -> Result<FreeMirror, FreeMirrorError> {
    let mut shape = FreeMirror::<f64>::NONE;
    shape.degree = degree.clamp(1, flexfit_kinematics::FREE_MIRROR_MAX_DEGREE);
    shape.inverse_scale = std::array::from_fn(|k| {
        1.0 / samples
            .iter()
            .fold(0.0f64, |a, s| a.max(s.pose[k].abs()))
            .max(f64::MIN_POSITIVE)
    });
    let n = shape.terms();
    if samples.len() < 2 * n {
        return Err(FreeMirrorError::Underdetermined(n));
    }
    let mut a = Mat::<f64>::zeros(samples.len(), n);
    let mut b = Mat::<f64>::zeros(samples.len(), 6);
    let mut row = [0.0; FREE_MIRROR_TERMS];
    for (i, s) in samples.iter().enumerate() {
        shape.monomials(&s.pose, &mut row);
        for j in 0..n {
            a[(i, j)] = row[j];
        }
        for k in 0..6 {
            // in µm and µrad, so that the cut-off compares O(1) numbers
            b[(i, k)] = s.shift[k] * 1e6;
        }
    }
    let x = super::least_squares::solve(&a, &b).ok_or(FreeMirrorError::Underdetermined(n))?;
    let mut out = shape;
    for k in 0..6 {
        for j in 0..n {
            out.coefficients[k][j] = x[(j, k)] * 1e-6;
        }
    }
    Ok(out)
}

/// A fitted pose shift with its accuracy on its own samples.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FreeMirrorFit {
    /// The pose shift.
    pub mirror: FreeMirror,
    /// Number of sample poses.
    pub samples: usize,
    /// Largest |δp_sample − δp_fit| over the samples: translation (m), rotation (rad).
    pub max_residual: [f64; 2],
    /// Largest |δp_sample|: translation (m), rotation (rad); what the shift accounts for.
    pub max_shift: [f64; 2],
}

/// Samples `geometry`'s reference at [`sample_poses`] and fits the pose shift of
/// [`FREE_MIRROR_DEGREE`]: what `cargo xtask regenerate` runs. About 10 s in release.
pub fn fit_geometry(geometry: &Geometry) -> Result<FreeMirrorFit, FreeMirrorError> {
    let s = samples(geometry, &sample_poses(geometry))?;
    let mirror = fit(&s, FREE_MIRROR_DEGREE)?;
    let mut max_residual = [0.0f64; 2];
    let mut max_shift = [0.0f64; 2];
    for x in &s {
        let Ok(d) = mirror.shift(&flexfit_kinematics::Pose::from_array(x.pose)) else {
            return Err(FreeMirrorError::NotFinite(x.pose));
        };
        // translations (x, y, z), then rotations (a, b, c)
        for (k, (want, got)) in x.shift.iter().zip(d).enumerate() {
            let g = k / 3;
            max_residual[g] = max_residual[g].max((want - got).abs());
            max_shift[g] = max_shift[g].max(want.abs());
        }
    }
    Ok(FreeMirrorFit {
        mirror,
        samples: s.len(),
        max_residual,
        max_shift,
    })
}
