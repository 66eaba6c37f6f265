//! Choice of calibration poses maximising the identification Jacobian's smallest
//! singular value or determinant.

use super::{CalibrationError, Decomposition, GeometricErrors, Identification, Weights, kin_err};
use crate::nominal::Nominal;
use faer::Mat;
use flexfit_kinematics::Pose;
use serde::Serialize;

/// What [`plan_poses`] maximises.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
pub enum PlanCriterion {
    /// The smallest singular value of W Φ D (E-optimal: the worst-determined
    /// combination, the observability index O3's numerator).
    MinSingularValue,
    /// log det(Φᵀ W² Φ) (D-optimal: the volume of the confidence ellipsoid).
    LogDet,
}

/// The outcome of [`plan_poses`].
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Plan {
    /// Indices of the chosen candidates, in candidate order.
    pub chosen: Vec<usize>,
    /// Singular values of W Φ D over the chosen poses, descending.
    pub singular_values: Vec<f64>,
    /// Their ratio max / min.
    pub condition_number: f64,
    /// The criterion's value (σ_min, or log det).
    pub value: f64,
    /// Exchanges made after the greedy start.
    pub exchanges: usize,
}

fn gram(blocks: &[Mat<f64>], set: &[usize], d: usize) -> Mat<f64> {
    let mut g = Mat::<f64>::zeros(d, d);
    for &i in set {
        add_block(&mut g, &blocks[i], 1.0);
    }
    g
}

fn add_block(g: &mut Mat<f64>, b: &Mat<f64>, sign: f64) {
    let d = g.nrows();
    for r in 0..b.nrows() {
        for i in 0..d {
            let bi = b[(r, i)];
            for j in 0..d {
                g[(i, j)] += sign * bi * b[(r, j)];
            }
        }
    }
}

fn criterion_of(g: &Mat<f64>, c: PlanCriterion, ridge: f64) -> f64 {
    let mut g = g.clone();
    for i in 0..g.nrows() {
        g[(i, i)] += ridge;
    }
    // the Gram matrix is symmetric: its eigenvalues are the squared singular values
    let Ok(ev) = g.self_adjoint_eigenvalues(faer::Side::Lower) else {
        return f64::NEG_INFINITY;
    };
    match c {
        PlanCriterion::MinSingularValue if ridge == 0.0 => ev
            .iter()
            .copied()
            .fold(f64::INFINITY, f64::min)
            .max(0.0)
            .sqrt(),
        // With a ridge (the greedy start, fewer rows than parameters) both use log det.
        _ => ev
            .iter()
            .map(|&l| if l > 0.0 { l.ln() } else { f64::NEG_INFINITY })
            .sum(),
    }
}

/// Chooses `count` of the candidate poses, each given as its 4 × d block of the
/// weighted identification Jacobian W Φ D, maximising `criterion`: a greedy start
/// (adding the best candidate one at a time; log det with a small ridge while the set
/// cannot yet determine every parameter), then exchanges (Fedorov: replace a chosen pose
/// by a candidate while that improves the criterion by more than 1e-9 relative).
pub fn plan_poses(
    blocks: &[Mat<f64>],
    count: usize,
    criterion: PlanCriterion,
) -> Result<Plan, CalibrationError> {
    let d = blocks.first().map_or(0, |b| b.ncols());
    if d == 0 {
        return Err(CalibrationError::EmptySelection);
    }
    let per = blocks[0].nrows();
    if count > blocks.len() || per * count < d {
        return Err(CalibrationError::TooFewRows {
            rows: per * count.min(blocks.len()),
            params: d,
        });
    }
    let full = gram(blocks, &(0..blocks.len()).collect::<Vec<_>>(), d);
    let scale = (0..d).map(|i| full[(i, i)]).fold(0.0, f64::max) / blocks.len() as f64;
    let ridge = 1e-9 * scale.max(f64::MIN_POSITIVE);
    let mut chosen: Vec<usize> = Vec::with_capacity(count);
    let mut g = Mat::<f64>::zeros(d, d);
    while chosen.len() < count {
        let mut best: Option<(usize, f64)> = None;
        for c in 0..blocks.len() {
            if chosen.contains(&c) {
                continue;
            }
            let mut t = g.clone();
            add_block(&mut t, &blocks[c], 1.0);
            let v = criterion_of(&t, PlanCriterion::LogDet, ridge);
            if best.is_none_or(|(_, b)| v > b) {
                best = Some((c, v));
            }
        }
        let (c, _) = best.expect("count ≤ candidates");
        add_block(&mut g, &blocks[c], 1.0);
        chosen.push(c);
    }
    let mut current = criterion_of(&g, criterion, 0.0);
    let mut exchanges = 0;
    for _pass in 0..50 {
        let mut improved = false;
        for k in 0..chosen.len() {
            let mut base = g.clone();
            add_block(&mut base, &blocks[chosen[k]], -1.0);
            let mut best: Option<(usize, f64)> = None;
            for c in 0..blocks.len() {
                if chosen.contains(&c) {
                    continue;
                }
                let mut t = base.clone();
                add_block(&mut t, &blocks[c], 1.0);
                let v = criterion_of(&t, criterion, 0.0);
                if best.is_none_or(|(_, b)| v > b) {
                    best = Some((c, v));
                }
            }
            if let Some((c, v)) = best
                && v > current + 1e-9 * current.abs().max(1e-300)
            {
                chosen[k] = c;
                g = base;
                add_block(&mut g, &blocks[c], 1.0);
                current = v;
                exchanges += 1;
                improved = true;
            }
        }
        if !improved {
            break;
        }
    }
    chosen.sort_unstable();
    let n: usize = chosen.iter().map(|&i| blocks[i].nrows()).sum();
    let mut a = Mat::<f64>::zeros(n, d);
    let mut r0 = 0;
    for &i in &chosen {
        for r in 0..blocks[i].nrows() {
            for c in 0..d {
                a[(r0 + r, c)] = blocks[i][(r, c)];
            }
        }
        r0 += blocks[i].nrows();
    }
    let dec = Decomposition::of(&a)?;
    Ok(Plan {
        chosen,
        condition_number: dec.condition_number(),
        singular_values: dec.s,
        value: current,
        exchanges,
    })
}

impl Identification<'_> {
    /// The rows of W Φ D at `p` per pose (4 × d each, 6 × d with the six-DOF set-up).
    pub fn weighted_blocks(
        &self,
        p: &GeometricErrors,
        weights: &Weights,
        step_factor: f64,
    ) -> Result<Vec<Mat<f64>>, CalibrationError> {
        let phi = self.weighted(&self.jacobian(p, step_factor)?, weights);
        let d = phi.ncols();
        let m = self.rows_per_pose();
        Ok((0..self.measurements.len())
            .map(|i| Mat::from_fn(m, d, |r, c| phi[(m * i + r, c)]))
            .collect())
    }
}

/// Set-point distance of the approach poses of [`both_directions`], m: five times the
/// expected lost motion, so that every actuator's last move before the pose is a real
/// move in the intended direction, and small enough to keep the spot where it was.
pub const APPROACH_STEP: f64 = 50e-6;

/// Each pose visited from both directions, for the lost motion (backlash) of every
/// arm: for each pose p of `poses`, with `nominal`'s set-points q, the poses of q − δ
/// (every actuator below), p, of q + δ (every actuator above), and p again, δ = `step`
/// (m). With these in this order every arm reaches each p once from below and once from
/// above. A pose whose kinematics fail is an error naming it (1-based).
pub fn both_directions(
    nominal: &Nominal,
    poses: &[Pose],
    step: f64,
) -> Result<Vec<Pose>, CalibrationError> {
    let mut out = Vec::with_capacity(4 * poses.len());
    for (i, p) in poses.iter().enumerate() {
        let row = i + 1;
        let q = nominal
            .inverse(p)
            .map_err(|e| kin_err(row, "nominal inverse kinematics", e))?;
        for sign in [-1.0, 1.0] {
            let approach = q.map(|v| v + sign * step);
            out.push(
                nominal
                    .forward(&approach)
                    .map_err(|e| kin_err(row, "the approach pose's forward kinematics", e))?,
            );
            out.push(*p);
        }
    }
    Ok(out)
}
