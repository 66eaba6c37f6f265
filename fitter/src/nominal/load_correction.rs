//! The load-dependent set-point correction of an arm: what the improved D-H chain misses
//! because its hinges carry the wrench that balances the joint stiffnesses.
//!
//! Inside an arm every hinge carries that wrench (dominated by the torsion link's torque
//! k₃θ₃), and at large angles the hinges answer it nonlinearly (they shorten
//! quadratically in the twisting moment; see [`crate::diagnostics::elastic`], which isolates this).
//! The wrench is a function of the arm's joints (J_armᵀ W = τ(θ)), so the resulting
//! set-point error is too. With the actuator first the lever arms do not depend on the
//! set-point (the slider carries the whole chain), and the error is Δr(θ1 … θ5); with
//! the actuator inside the strut they change with r, and it is Δr(θ1 … θ5, r). The
//! function is the same for every arm of one kind ([`arm_kinds`]: arms of one kind
//! differ only in where they are mounted, and there is no gravity), so one correction
//! is fitted per kind, from that kind's arms' samples, and each arm gets its kind's.
//!
//! This module fits Δr as a polynomial in the arm's joint variables (no constant term,
//! so the neutral pose stays exact) by least squares on samples of the full flexure model:
//! Δr = r_reference − r_improved at the joints of the improved D-H inverse kinematics,
//! for poses spread over a box 10 % larger than the workspace (so that the workspace's
//! corners are interpolated, not extrapolated). The comparison grid of `flexfit compare`
//! is not among the samples, so the comparison stays an honest check.

use faer::Mat;
use flexfit_kinematics::{
    LOAD_CORRECTION_MAX_DEGREE_SET_POINT, LOAD_CORRECTION_SET_POINT, LOAD_CORRECTION_TERMS,
    LoadCorrection, Manipulator, Model, Pose,
};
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

/// One sample: an arm's improved D-H joints (θ1 … θ5 in rad, the set-point r in m)
/// and the set-point correction Δr (m) the full flexure model needs there.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Sample {
    /// The arm, 0-based (arm 1 is 0).
    pub arm: usize,
    /// θ1 … θ5, rad.
    pub angles: [f64; 5],
    /// r_improved: the improved chain's set-point, before the correction, m.
    pub set_point: f64,
    /// r_reference − r_improved, m.
    pub correction: f64,
}

/// The variables a kind of arm's correction is a polynomial in.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Variables {
    /// θ1 … θ5: the actuator is the arm's first joint.
    Angles,
    /// θ1 … θ5 and the set-point r: the actuator is inside the strut, so the joints'
    /// lever arms depend on r.
    AnglesAndSetPoint,
}

impl Variables {
    /// The variables of an arm whose actuator is joint `actuator` (0-based) of its chain.
    pub fn of_actuator(actuator: usize) -> Self {
        if actuator == 0 {
            Variables::Angles
        } else {
            Variables::AnglesAndSetPoint
        }
    }
}

/// The kind of each arm: arms 1 … 6 (indices 0 … 5) numbered by kind in order of first
/// appearance, so arm 1 is of kind 0. Two arms are of one kind when their layouts
/// ([`flexfit_reference::geometry::ArmLayout`]) are equal: the same joints in the same
/// order (the actuator's place, each hinge's type and axis, the torsion link), the same
/// element positions along the arm (so the same chain lengths, hinge clamps and
/// torsion-link placement). Their placement (attachment point, frames, base point and
/// the mounting offsets `dz`, `mount_rx`, `mount_ry`) may differ: the correction is a
/// function of the arm's own joints, which the placement does not enter. Element
/// properties (hinge types, the torsion link, the material) are the geometry's, shared
/// by every arm that names them.
pub fn arm_kinds(geometry: &Geometry) -> [usize; 6] {
    let layouts = geometry.arm_layouts();
    let mut kinds = [0; 6];
    let mut first: Vec<usize> = Vec::new();
    for (i, layout) in layouts.iter().enumerate() {
        kinds[i] = match first.iter().position(|&f| layouts[f] == *layout) {
            Some(k) => k,
            None => {
                first.push(i);
                first.len() - 1
            }
        };
    }
    kinds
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
                arm,
                angles: [q[1], q[2], q[3], q[4], q[5]],
                set_point: model.actuators[arm],
                correction: reference.actuators[arm] - model.actuators[arm],
            });
        }
    }
    Ok(out)
}

/// Least-squares fit of the correction polynomial in the angles alone of `degree` (1 …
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

/// Least-squares fit of the correction polynomial in `variables` of total `degree` to
/// `samples`: [`fit`] for [`Variables::Angles`]; for [`Variables::AnglesAndSetPoint`] a
/// polynomial of degree 1 … [`LOAD_CORRECTION_MAX_DEGREE_SET_POINT`] in (θ1 … θ5, r) ·
/// inverse_scale, the scale the largest |θ| of the samples as for [`fit`]. The set-point
/// columns are small in those units (r/s ≈ 0.05 for a millimetre of travel and 20 mrad
/// of angle), so every column is scaled to a largest entry of 1 for the solve.
pub fn fit_in(
    samples: &[Sample],
    degree: usize,
    variables: Variables,
) -> Result<LoadCorrection, LoadCorrectionError> {
    if variables == Variables::Angles {
        return fit(samples, degree);
    }
    let scale = samples
        .iter()
        .flat_map(|s| s.angles)
        .fold(0.0f64, |a, t| a.max(t.abs()))
        .max(f64::MIN_POSITIVE);
    let mut shape = LoadCorrection::<f64>::NONE;
    shape.degree =
        LOAD_CORRECTION_SET_POINT + degree.clamp(1, LOAD_CORRECTION_MAX_DEGREE_SET_POINT);
    shape.inverse_scale = 1.0 / scale;
    let n = shape.terms();
    if samples.len() < 2 * n {
        return Err(LoadCorrectionError::Underdetermined(n));
    }
    let mut a = Mat::<f64>::zeros(samples.len(), n);
    let mut b = Mat::<f64>::zeros(samples.len(), 1);
    let mut row = [0.0; LOAD_CORRECTION_TERMS];
    let mut column_max = vec![0.0f64; n];
    for (i, s) in samples.iter().enumerate() {
        shape.monomials_at(&s.angles, s.set_point, &mut row);
        for j in 0..n {
            a[(i, j)] = row[j];
            column_max[j] = column_max[j].max(row[j].abs());
        }
        b[(i, 0)] = s.correction * 1e6;
    }
    if !column_max.iter().all(|m| *m > 0.0 && m.is_finite()) {
        // a monomial that vanishes on every sample (r ≡ 0) is not determined
        return Err(LoadCorrectionError::Underdetermined(n));
    }
    for i in 0..samples.len() {
        for j in 0..n {
            a[(i, j)] /= column_max[j];
        }
    }
    let x = super::least_squares::solve(&a, &b).ok_or(LoadCorrectionError::Underdetermined(n))?;
    let mut out = shape;
    for j in 0..n {
        out.coefficients[j] = x[(j, 0)] / column_max[j] * 1e-6;
    }
    Ok(out)
}

/// Degree of the correction polynomial used by `cargo xtask regenerate` and `flexfit
/// compare` (degree 3 leaves 0.34 µm at the workspace corners, degree 4 0.01 µm).
pub const LOAD_CORRECTION_DEGREE: usize = 4;

/// The correction of one kind of arm with its accuracy on its own samples.
#[derive(Debug, Clone, PartialEq)]
pub struct KindFit {
    /// The arms of this kind, 0-based, ascending.
    pub arms: Vec<usize>,
    /// What the polynomial is in.
    pub variables: Variables,
    /// The correction.
    pub correction: LoadCorrection,
    /// For an arm with the actuator inside the strut, the candidate not taken and its
    /// largest residual on the samples (m): both forms are fitted and the one with the
    /// smaller largest residual is kept (see [`fit_kinds`]).
    pub alternative: Option<(Variables, f64)>,
    /// Number of samples (one per sample pose and arm of this kind).
    pub samples: usize,
    /// Largest |Δr_sample − Δr_fit| over the samples, m.
    pub max_residual: f64,
    /// RMS of Δr_sample − Δr_fit, m.
    pub rms_residual: f64,
    /// Largest |Δr_sample|, m: what the correction removes.
    pub max_correction: f64,
}

/// The fitted corrections of a geometry, one per kind of arm, with their accuracy on
/// their own samples.
#[derive(Debug, Clone, PartialEq)]
pub struct LoadCorrectionFit {
    /// Arm 1's kind's correction: every arm's when the arms are all of one kind.
    pub correction: LoadCorrection,
    /// Number of samples over all kinds (6 per sample pose).
    pub samples: usize,
    /// Largest |Δr_sample − Δr_fit| over the samples of every kind, m.
    pub max_residual: f64,
    /// RMS of Δr_sample − Δr_fit over the samples of every kind, m.
    pub rms_residual: f64,
    /// Largest |Δr_sample|, m: what the correction removes.
    pub max_correction: f64,
    /// Each kind's fit, in the order of [`arm_kinds`] (kind 0 is arm 1's).
    pub kinds: Vec<KindFit>,
}

impl LoadCorrectionFit {
    /// Each arm's correction: its kind's.
    pub fn arm_corrections(&self) -> [LoadCorrection; 6] {
        let mut out = [self.correction; 6];
        for k in &self.kinds {
            for &arm in &k.arms {
                if let Some(slot) = out.get_mut(arm) {
                    *slot = k.correction;
                }
            }
        }
        out
    }
}

/// Degree of the candidate correction polynomial in (θ1 … θ5, r) of arms with the
/// actuator inside the strut: the most the kinematics' 125 coefficients hold (83 terms;
/// degree 4 would need 209).
pub const LOAD_CORRECTION_DEGREE_SET_POINT: usize = LOAD_CORRECTION_MAX_DEGREE_SET_POINT;

/// Samples `geometry`'s reference at [`sample_poses`] against `improved` (the
/// manipulator with the pivot shifts of the same geometry, no correction) and fits one
/// correction per kind of arm ([`arm_kinds`]) to that kind's arms' samples (see
/// [`fit_kinds`]). What
/// `cargo xtask regenerate` and `flexfit compare` run. About 3 s per 100 sample poses in
/// release (the reference analyses; the fits take milliseconds).
pub fn fit_geometry(
    geometry: &Geometry,
    improved: &Manipulator,
) -> Result<LoadCorrectionFit, LoadCorrectionError> {
    let s = samples(geometry, improved, &sample_poses(geometry))?;
    fit_kinds(geometry, &s)
}

/// One correction per kind of arm of `geometry` fitted to `samples` (of every arm, as
/// [`samples`] gives them), as [`fit_geometry`] fits them: with the actuator first, in
/// the angles of [`LOAD_CORRECTION_DEGREE`]. With the actuator inside the strut both that
/// and the polynomial in the angles and the set-point of
/// [`LOAD_CORRECTION_DEGREE_SET_POINT`] are fitted, and the one with the smaller largest
/// residual on the kind's samples is kept (ties keep the angles alone): within the 125
/// coefficients the set-point costs the angles' fourth degree, and for the hexapod
/// (`geometry/hexapod.toml`) that degree matters far more than r (largest residual
/// 0.11 nm in the angles to degree 4, 9.4 nm in (θ, r) to degree 3).
pub fn fit_kinds(
    geometry: &Geometry,
    samples: &[Sample],
) -> Result<LoadCorrectionFit, LoadCorrectionError> {
    let kinds = arm_kinds(geometry);
    let layouts = geometry.arm_layouts();
    let count = kinds.iter().max().map_or(0, |k| k + 1);
    let mut out = Vec::with_capacity(count);
    let mut squares = 0.0;
    for kind in 0..count {
        let arms: Vec<usize> = (0..6).filter(|&a| kinds[a] == kind).collect();
        let own: Vec<Sample> = samples
            .iter()
            .filter(|x| kinds.get(x.arm) == Some(&kind))
            .copied()
            .collect();
        let angles = fit_in(&own, LOAD_CORRECTION_DEGREE, Variables::Angles)?;
        let (mut variables, mut correction, mut alternative) = (Variables::Angles, angles, None);
        let (mut max_residual, mut sum, max_correction) = residuals(&own, &angles);
        if Variables::of_actuator(layouts[arms[0]].actuator) == Variables::AnglesAndSetPoint {
            let with_r = fit_in(
                &own,
                LOAD_CORRECTION_DEGREE_SET_POINT,
                Variables::AnglesAndSetPoint,
            )?;
            let (r_max, r_sum, _) = residuals(&own, &with_r);
            if r_max < max_residual {
                alternative = Some((Variables::Angles, max_residual));
                (variables, correction) = (Variables::AnglesAndSetPoint, with_r);
                (max_residual, sum) = (r_max, r_sum);
            } else {
                alternative = Some((Variables::AnglesAndSetPoint, r_max));
            }
        }
        squares += sum;
        out.push(KindFit {
            arms,
            variables,
            correction,
            alternative,
            samples: own.len(),
            max_residual,
            rms_residual: (sum / own.len().max(1) as f64).sqrt(),
            max_correction,
        });
    }
    let total: usize = out.iter().map(|k| k.samples).sum();
    Ok(LoadCorrectionFit {
        correction: out.first().map_or(LoadCorrection::NONE, |k| k.correction),
        samples: total,
        max_residual: out.iter().fold(0.0, |m, k| m.max(k.max_residual)),
        rms_residual: (squares / total.max(1) as f64).sqrt(),
        max_correction: out.iter().fold(0.0, |m, k| m.max(k.max_correction)),
        kinds: out,
    })
}

/// (largest |residual|, sum of squared residuals, largest |Δr|) of `c` on `samples`, m
/// and m².
fn residuals(samples: &[Sample], c: &LoadCorrection) -> (f64, f64, f64) {
    let mut max_residual: f64 = 0.0;
    let mut sum = 0.0;
    let mut max_correction: f64 = 0.0;
    for x in samples {
        let e = x.correction - c.correction_at(&x.angles, x.set_point);
        max_residual = max_residual.max(e.abs());
        max_correction = max_correction.max(x.correction.abs());
        sum += e * e;
    }
    (max_residual, sum, max_correction)
}
