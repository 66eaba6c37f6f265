//! The set-point map fitted to the full flexure model instead of the improved model: for
//! designs whose improved model with its load correction misses the accuracy goal
//! ([`FLEXURE_MODEL_GOAL`]), because the hinges answer the torsion link's torque more
//! nonlinearly than the correction's polynomial in the joint angles can follow (the
//! cross-spring mount at its rotation corners, thin leaves).
//!
//! The map has the same form and the same generated code as the improved model's
//! ([`super`]): the first-order strut plus a polynomial in the box coordinates. Its
//! samples are the reference solver's inverse analysis (warm-started along a
//! nearest-neighbour tour of the 64 box vertices and uniform random poses, four per
//! coefficient of the candidate, one pool growing with the candidates), its checks the
//! comparison grid (`crate::compare::grid`, solved by the caller) and 200 random
//! poses it was not fitted to. The cheapest candidate whose checks meet
//! [`FLEXURE_MAP_MAX_ERROR`] is the map, up to the general path's cap on the terms
//! ([`SET_POINT_MAP_MAX_TERMS_GENERAL`]) on either path. The search stops early once four
//! candidates in a row did not lower the best error by a fifth: near a leaf's buckling
//! load the set-points are not a smooth function of the pose, and more terms do not
//! help. Then the most accurate candidate is returned with two signals of why: the largest leaf
//! compression over the samples, relative to π²EI/L², and how far the worst-fitted
//! samples move when solved again from the undeformed state (a second equilibrium
//! branch).

use super::{
    Candidate, SET_POINT_MAP_MAX_TERMS_GENERAL, SetPointMapError, SetPointMapFit, candidates,
    check_against, first_order, fit_candidate, random, start_of, vertices,
};
use flexfit_kinematics::Manipulator;
use flexfit_reference::geometry::Geometry;
use flexfit_reference::mechanism::{Inverse, MechanismError};
use flexfit_reference::solve::SolverOptions;

/// The accuracy goal of the generated model against the full flexure model over the
/// comparison grid, m: worst set-point error.
pub const FLEXURE_MODEL_GOAL: f64 = 0.3e-6;

/// The worst error a map fitted to the full flexure model may have on its checks, m: a
/// tenth of [`FLEXURE_MODEL_GOAL`], since the checks are samples, not a bound.
pub const FLEXURE_MAP_MAX_ERROR: f64 = 0.03e-6;

/// Random check poses not fitted.
const UNSEEN: usize = 200;

/// Samples per coefficient.
const SAMPLES_PER_TERM: usize = 4;

/// Candidates in a row that may fail to improve on the best error by [`IMPROVEMENT`]
/// before the search stops.
const PATIENCE: usize = 4;

/// The factor by which a candidate must lower the best error to count as progress.
const IMPROVEMENT: f64 = 0.8;

/// How many of the worst-fitted samples are solved again from the undeformed state.
const RESOLVED: usize = 3;

/// One pose solved by the reference.
#[derive(Clone, Debug, PartialEq)]
pub struct Sample {
    /// Box coordinates.
    pub u: [f64; 6],
    /// The reference's set-points, m.
    pub set_points: [f64; 6],
    /// Per arm, the largest compression of a member over its sidesway buckling load.
    pub compression: [f64; 6],
}

/// Where a leaf came nearest to buckling.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Compression {
    /// Largest member compression over π² EI_min / L² (1: a leaf buckles on its own).
    pub ratio: f64,
    /// Its arm (1-based).
    pub arm: usize,
    /// Its pose (x, y, z, a, b, c), m and rad.
    pub pose: [f64; 6],
}

/// What [`fit`] found.
#[derive(Clone, Debug, PartialEq)]
pub struct FlexureMap {
    /// The cheapest candidate that met [`FLEXURE_MAP_MAX_ERROR`], with its start; `None`
    /// when none did.
    pub map: Option<SetPointMapFit>,
    /// The most accurate candidate tried (the map, when there is one), with its start.
    pub best: Option<SetPointMapFit>,
    /// Worst error of `best` over the comparison grid alone, m.
    pub grid_error: f64,
    /// The candidates tried, in order.
    pub tried: Vec<Candidate>,
    /// Reference solves made (samples and unseen checks).
    pub solves: usize,
    /// The largest leaf compression over the samples and checks.
    pub compression: Compression,
    /// When no candidate met the target: how far the set-points of the worst-fitted
    /// samples moved when solved again from the undeformed state, m (0: one branch).
    pub path_dependence: Option<f64>,
}

/// Why no map could be fitted.
#[derive(Debug, thiserror::Error)]
pub enum FlexureMapError {
    /// The reference failed at a sample pose inside the workspace box (its error names
    /// the pose and the arm).
    #[error("the full flexure model cannot be solved inside the workspace box: {0}")]
    Reference(Box<MechanismError>),
    /// The first-order strut or the start's fit failed.
    #[error(transparent)]
    Kinematics(#[from] SetPointMapError),
}

fn reference(e: MechanismError) -> FlexureMapError {
    FlexureMapError::Reference(Box::new(e))
}

/// The reference's samples, solved in order from where the last solve ended.
struct Pool {
    inverse: Inverse,
    half_range: [f64; 6],
    samples: Vec<Sample>,
    at: [f64; 6],
    solves: usize,
}

impl Pool {
    fn solve(&mut self, u: &[f64; 6]) -> Result<Sample, FlexureMapError> {
        let pose: [f64; 6] = core::array::from_fn(|k| u[k] * self.half_range[k]);
        self.solves += 1;
        let r = self.inverse.solve(&pose).map_err(reference)?;
        self.at = *u;
        Ok(Sample {
            u: *u,
            set_points: r.actuators,
            compression: self.inverse.compression_ratios(),
        })
    }

    /// `points` solved along a nearest-neighbour tour from the last solved pose.
    fn solve_all(&mut self, points: Vec<[f64; 6]>) -> Result<Vec<Sample>, FlexureMapError> {
        tour(points, self.at)
            .iter()
            .map(|u| self.solve(u))
            .collect()
    }
}

/// `points` (box coordinates) in the order of a greedy nearest-neighbour tour from
/// `from`, so that each solve warm-starts near the last.
pub fn tour(mut points: Vec<[f64; 6]>, from: [f64; 6]) -> Vec<[f64; 6]> {
    let mut out = Vec::with_capacity(points.len());
    let mut at = from;
    while !points.is_empty() {
        let d = |p: &[f64; 6]| (0..6).map(|k| (p[k] - at[k]).powi(2)).sum::<f64>();
        let i = (0..points.len())
            .min_by(|&a, &b| d(&points[a]).total_cmp(&d(&points[b])))
            .unwrap_or(0);
        at = points.swap_remove(i);
        out.push(at);
    }
    out
}

/// The map of `geometry`'s full flexure model over its workspace box, for the manipulator
/// `m` (its first-order strut, and its path's term cap). `grid` is the comparison grid
/// with the reference's set-points there: (pose in m and rad, set-points in m).
pub fn fit(
    geometry: &Geometry,
    m: &Manipulator,
    grid: &[([f64; 6], [f64; 6])],
) -> Result<FlexureMap, FlexureMapError> {
    let half_range = geometry.workspace().half_ranges();
    let inv_half_range = half_range.map(|h| 1.0 / h);
    let inverse = Inverse::new(geometry, SolverOptions::default()).map_err(reference)?;
    let mut pool = Pool {
        inverse,
        half_range,
        samples: Vec::new(),
        at: [0.0; 6],
        solves: 0,
    };
    // the correction the map must carry: the reference's set-points less the strut's
    let correction = |u: &[f64; 6], r: &[f64; 6]| -> Result<[f64; 6], SetPointMapError> {
        let f = first_order(m, half_range, u)?;
        Ok(core::array::from_fn(|i| r[i] - f[i]))
    };
    let grid_u: Vec<([f64; 6], [f64; 6])> = grid
        .iter()
        .map(|(p, r)| {
            let u = core::array::from_fn(|k| p[k] * inv_half_range[k]);
            Ok((u, correction(&u, r)?))
        })
        .collect::<Result<_, SetPointMapError>>()?;
    let unseen = pool.solve_all(random(UNSEEN, 0x0_5ee7_f1e8))?;
    let mut compression = worst_compression(&unseen, half_range);
    let mut check = grid_u.clone();
    for s in &unseen {
        check.push((s.u, correction(&s.u, &s.set_points)?));
    }
    let samples = pool.solve_all(vertices())?;
    pool.samples = samples;
    let mut fitted: Vec<([f64; 6], [f64; 6])> = Vec::new();
    let mut tried = Vec::new();
    let mut best: Option<SetPointMapFit> = None;
    let mut since_best = 0;
    let mut seed = 0xf1e8_0000u64;
    // the alternative to more terms is a less accurate crate, not a cheaper solution, so
    // both paths may take the general path's cap
    for (weights, degree, n) in candidates(m, half_range, SET_POINT_MAP_MAX_TERMS_GENERAL) {
        let wanted = SAMPLES_PER_TERM * n + 64;
        if pool.samples.len() < wanted {
            seed += 1;
            let more = pool.solve_all(random(wanted - pool.samples.len(), seed))?;
            pool.samples.extend(more);
        }
        for s in &pool.samples[fitted.len()..] {
            fitted.push((s.u, correction(&s.u, &s.set_points)?));
        }
        let Some(mut fit) = fit_candidate(&fitted, weights, degree, inv_half_range) else {
            continue;
        };
        check_against(&mut fit, &check);
        tried.push(fit.candidate());
        let met = fit.max_error <= FLEXURE_MAP_MAX_ERROR;
        match &best {
            Some(b) if fit.max_error > IMPROVEMENT * b.max_error => since_best += 1,
            _ => since_best = 0,
        }
        if best.as_ref().is_none_or(|b| fit.max_error < b.max_error) {
            best = Some(fit);
        }
        if met || since_best >= PATIENCE {
            break;
        }
    }
    compression = max_compression(compression, worst_compression(&pool.samples, half_range));
    let Some(mut best) = best else {
        return Ok(FlexureMap {
            map: None,
            best: None,
            grid_error: f64::INFINITY,
            tried,
            solves: pool.solves,
            compression,
            path_dependence: None,
        });
    };
    let mut grid_fit = best.clone();
    check_against(&mut grid_fit, &grid_u);
    let checks: Vec<[f64; 6]> = check.iter().map(|c| c.0).collect();
    best.start = start_of(m, half_range, &best, &checks)?;
    let met = best.max_error <= FLEXURE_MAP_MAX_ERROR;
    // a diagnosis only: a sample that cannot be solved from rest says nothing more
    let path_dependence = if met {
        None
    } else {
        path_dependence(geometry, m, &best, &pool.samples, half_range).ok()
    };
    Ok(FlexureMap {
        map: met.then(|| best.clone()),
        best: Some(best),
        grid_error: grid_fit.max_error,
        tried,
        solves: pool.solves,
        compression,
        path_dependence,
    })
}

fn max_compression(a: Compression, b: Compression) -> Compression {
    if b.ratio > a.ratio { b } else { a }
}

fn worst_compression(samples: &[Sample], half_range: [f64; 6]) -> Compression {
    let mut worst = Compression {
        ratio: 0.0,
        arm: 1,
        pose: [0.0; 6],
    };
    for s in samples {
        for (arm, &ratio) in s.compression.iter().enumerate() {
            if ratio > worst.ratio {
                worst = Compression {
                    ratio,
                    arm: arm + 1,
                    pose: core::array::from_fn(|k| s.u[k] * half_range[k]),
                };
            }
        }
    }
    worst
}

/// The largest move of the set-points of `fit`'s [`RESOLVED`] worst-fitted samples when
/// each is solved again by a fresh inverse analysis from the undeformed state, m.
fn path_dependence(
    geometry: &Geometry,
    m: &Manipulator,
    fit: &SetPointMapFit,
    samples: &[Sample],
    half_range: [f64; 6],
) -> Result<f64, FlexureMapError> {
    let mut residuals = Vec::with_capacity(samples.len());
    for (i, s) in samples.iter().enumerate() {
        let f = first_order(m, half_range, &s.u)?;
        let c = fit.correction(&s.u);
        let e = (0..6).fold(0.0f64, |w, arm| {
            w.max((f[arm] + c[arm] - s.set_points[arm]).abs())
        });
        residuals.push((e, i));
    }
    residuals.sort_by(|a, b| b.0.total_cmp(&a.0));
    let mut moved = 0.0f64;
    for &(_, i) in residuals.iter().take(RESOLVED) {
        let s = &samples[i];
        let pose: [f64; 6] = core::array::from_fn(|k| s.u[k] * half_range[k]);
        let mut fresh = Inverse::new(geometry, SolverOptions::default()).map_err(reference)?;
        let r = fresh.solve(&pose).map_err(reference)?;
        for arm in 0..6 {
            moved = moved.max((r.actuators[arm] - s.set_points[arm]).abs());
        }
    }
    Ok(moved)
}
