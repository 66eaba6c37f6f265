//! The load-dependent set-point correction of an arm: what the improved D-H chain misses
//! because its hinges carry the wrench that balances the joint stiffnesses.
//!
//! Inside an arm every hinge carries that wrench (dominated by the torsion link's torque
//! k₃θ₃), and at large angles the hinges answer it nonlinearly (they shorten
//! quadratically in the twisting moment; see [`crate::diagnostics::elastic`], which isolates this).
//! The wrench is a function of the joint angles alone (J_armᵀ W = τ(θ)), so the
//! resulting set-point error is too: Δr(θ1 … θ5), the same function for every arm of a
//! geometry (the arms differ only in where they are mounted, and there is no gravity).
//!
//! This module fits Δr as a polynomial in the five joint angles (no constant term, so
//! the neutral pose stays exact) by least squares on samples of the full flexure model:
//! Δr = r_reference − r_improved at the joints of the improved D-H inverse kinematics,
//! for poses spread over a box 10 % larger than the workspace (so that the workspace's
//! corners are interpolated, not extrapolated). The comparison grid of `flexfit compare`
//! is not among the samples, so the comparison stays an honest check.

use faer::Mat;
use flexfit_kinematics::{LOAD_CORRECTION_TERMS, LoadCorrection, Manipulator, Model, Pose};
use flexfit_reference::geometry::Geometry;
use flexfit_reference::mechanism::{Inverse, MechanismError};
use flexfit_reference::solve::SolverOptions;
use rand::RngExt;

/// How far beyond the workspace the samples reach (relative).
pub const SAMPLE_MARGIN: f64 = 1.1;

/// Random sample poses besides the box's 64 vertices.
pub const SAMPLE_POSES: usize = 400;

/// Seed of the sample poses (fixed: regeneration is deterministic).
pub const SAMPLE_SEED: u64 = 0x5eed_10ad;

/// One sample: an arm's improved D-H joint angles θ1 … θ5 (rad) and the set-point
/// correction Δr (m) the full flexure model needs there.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Sample {
    /// θ1 … θ5, rad.
    pub angles: [f64; 5],
    /// r_reference − r_improved, m.
    pub correction: f64,
}

/// Why the correction cannot be fitted.
#[derive(Debug, thiserror::Error)]
pub enum LoadCorrectionError {
    /// The reference analysis of a sample pose failed.
    #[error("load correction: reference analysis of sample pose {pose:?}: {source}")]
    Reference {
        /// The pose, m and rad.
        pose: [f64; 6],
        /// The cause.
        source: Box<MechanismError>,
    },
    /// The improved model failed at a sample pose.
    #[error("load correction: improved D-H model at sample pose {pose:?}: {source}")]
    Kinematics {
        /// The pose, m and rad.
        pose: [f64; 6],
        /// The cause.
        source: flexfit_kinematics::Error,
    },
    /// The arms are built differently, so one correction cannot serve them all.
    #[error(
        "load correction: arm {arm}'s sequence differs from arm 1's; a correction per kind of arm is not fitted yet (give every arm the same `[arm] sequence`, or use a model without the load correction)"
    )]
    ArmsDiffer {
        /// The first arm (1..=6) whose layout is not arm 1's.
        arm: usize,
    },
    /// The least-squares problem has no unique solution (too few distinct samples).
    #[error("load correction: the sample poses do not determine the {0} coefficients")]
    Underdetermined(usize),
}

/// The sample poses: the 64 vertices of the workspace box enlarged by
/// [`SAMPLE_MARGIN`] and [`SAMPLE_POSES`] uniform random poses inside it, ordered
/// nearest-neighbour first so that the reference warm-starts from a close pose.
pub fn sample_poses(geometry: &Geometry) -> Vec<[f64; 6]> {
    let h = geometry.workspace().half_ranges();
    let mut unit: Vec<[f64; 6]> = (0..64u32)
        .map(|v| std::array::from_fn(|k| if v >> k & 1 == 1 { 1.0 } else { -1.0 }))
        .collect();
    let mut rng = crate::random::seeded(SAMPLE_SEED);
    for _ in 0..SAMPLE_POSES {
        unit.push(std::array::from_fn(|_| 2.0 * rng.random::<f64>() - 1.0));
    }
    // greedy nearest-neighbour tour from the neutral pose
    let mut out = Vec::with_capacity(unit.len());
    let mut at = [0.0; 6];
    while !unit.is_empty() {
        let d = |p: &[f64; 6]| (0..6).map(|k| (p[k] - at[k]).powi(2)).sum::<f64>();
        let (i, _) = unit
            .iter()
            .enumerate()
            .fold((0, f64::INFINITY), |best, (i, p)| {
                let di = d(p);
                if di < best.1 { (i, di) } else { best }
            });
        at = unit.swap_remove(i);
        out.push(std::array::from_fn(|k| at[k] * h[k] * SAMPLE_MARGIN));
    }
    out
}

/// Samples of every arm at `poses`: the improved model `improved` (pivot shifts only)
/// against the 78-member reference.
pub fn samples(
    geometry: &Geometry,
    improved: &Manipulator,
    poses: &[[f64; 6]],
) -> Result<Vec<Sample>, LoadCorrectionError> {
    let mut inverse = Inverse::new(geometry, SolverOptions::default()).map_err(|source| {
        LoadCorrectionError::Reference {
            pose: [0.0; 6],
            source: Box::new(source),
        }
    })?;
    let mut out = Vec::with_capacity(6 * poses.len());
    for p in poses {
        let reference = inverse
            .solve(p)
            .map_err(|source| LoadCorrectionError::Reference {
                pose: *p,
                source: Box::new(source),
            })?;
        let model = improved
            .inverse_with_stats(Model::ImprovedDh, &Pose::from_array(*p))
            .map_err(|source| LoadCorrectionError::Kinematics { pose: *p, source })?;
        for arm in 0..6 {
            let q = model.joints[arm];
            out.push(Sample {
                angles: [q[1], q[2], q[3], q[4], q[5]],
                correction: reference.actuators[arm] - model.actuators[arm],
            });
        }
    }
    Ok(out)
}

/// Least-squares fit of the correction polynomial of `degree` (1 …
/// [`flexfit_kinematics::LOAD_CORRECTION_MAX_DEGREE`]) to `samples`, in angles scaled by
/// `scale` (rad; the largest |θ| of the samples, so that the monomials are O(1)).
pub fn fit(samples: &[Sample], degree: usize) -> Result<LoadCorrection, LoadCorrectionError> {
    let scale = samples
        .iter()
        .flat_map(|s| s.angles)
        .fold(0.0f64, |a, t| a.max(t.abs()))
        .max(f64::MIN_POSITIVE);
    let mut shape = LoadCorrection::<f64>::NONE;
    shape.degree = degree.min(flexfit_kinematics::LOAD_CORRECTION_MAX_DEGREE);
    shape.inverse_scale = 1.0 / scale;
    let n = shape.terms();
    if samples.len() < 2 * n {
        return Err(LoadCorrectionError::Underdetermined(n));
    }
    let mut a = Mat::<f64>::zeros(samples.len(), n);
    let mut b = Mat::<f64>::zeros(samples.len(), 1);
    let mut row = [0.0; LOAD_CORRECTION_TERMS];
    for (i, s) in samples.iter().enumerate() {
        shape.monomials(&s.angles, &mut row);
        for j in 0..n {
            a[(i, j)] = row[j];
        }
        // in µm, so that the singular-value cut-off is relative to O(1) numbers
        b[(i, 0)] = s.correction * 1e6;
    }
    let x = super::least_squares::solve(&a, &b).ok_or(LoadCorrectionError::Underdetermined(n))?;
    let mut out = shape;
    for j in 0..n {
        out.coefficients[j] = x[(j, 0)] * 1e-6;
    }
    Ok(out)
}

/// Degree of the correction polynomial used by `cargo xtask regenerate` and `flexfit
/// compare` (degree 3 leaves 0.34 µm at the workspace corners, degree 4 0.01 µm).
pub const LOAD_CORRECTION_DEGREE: usize = 4;

/// A fitted correction with its accuracy on its own samples.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LoadCorrectionFit {
    /// The correction.
    pub correction: LoadCorrection,
    /// Number of samples (6 per sample pose).
    pub samples: usize,
    /// Largest |Δr_sample − Δr_fit| over the samples, m.
    pub max_residual: f64,
    /// RMS of Δr_sample − Δr_fit, m.
    pub rms_residual: f64,
    /// Largest |Δr_sample|, m: what the correction removes.
    pub max_correction: f64,
}

/// Samples `geometry`'s reference at [`sample_poses`] against `improved` (the
/// manipulator with the pivot shifts of the same geometry, no correction) and fits the
/// correction of [`LOAD_CORRECTION_DEGREE`]: what `cargo xtask regenerate` and `flexfit
/// compare` run. About 3 s per 100 sample poses in release.
pub fn fit_geometry(
    geometry: &Geometry,
    improved: &Manipulator,
) -> Result<LoadCorrectionFit, LoadCorrectionError> {
    let layouts = geometry.arm_layouts();
    if let Some(i) = layouts.iter().position(|l| *l != layouts[0]) {
        return Err(LoadCorrectionError::ArmsDiffer { arm: i + 1 });
    }
    let s = samples(geometry, improved, &sample_poses(geometry))?;
    let shift = fit(&s, LOAD_CORRECTION_DEGREE)?;
    let mut max_residual: f64 = 0.0;
    let mut sum = 0.0;
    let mut max_correction: f64 = 0.0;
    for x in &s {
        let e = x.correction - shift.correction(&x.angles);
        max_residual = max_residual.max(e.abs());
        max_correction = max_correction.max(x.correction.abs());
        sum += e * e;
    }
    Ok(LoadCorrectionFit {
        correction: shift,
        samples: s.len(),
        max_residual,
        rms_residual: (sum / s.len() as f64).sqrt(),
        max_correction,
    })
}
