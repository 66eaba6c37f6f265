//! The comparison of the kinematic models with the full flexure model (paper sections
//! 2.3–2.7) on a fixed grid of the workspace.

use crate::nominal::{ModelKind, Nominal};
use flexfit_kinematics::{Actuators, Pose};
use flexfit_reference::geometry::Geometry;
use flexfit_reference::mechanism::{Inverse, MechanismError};
use flexfit_reference::solve::SolverOptions;
use serde::Serialize;
use std::time::Instant;

/// Which part of the grid a pose belongs to.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum PoseKind {
    /// Pure translation.
    Translation,
    /// With rotations.
    Rotation,
}

/// The fixed grid, ordered so that neighbours are close (warm starts): pure translations
/// over the corners, edges, faces and centre of the (x, y, z) box, then rotations: every
/// xy corner with a, b = ±max and c = ±max, and interior points at half the ranges.
pub fn grid(geometry: &Geometry) -> Vec<([f64; 6], PoseKind)> {
    let h = geometry.workspace().half_ranges();
    let mut out = vec![];
    for (iz, z) in [-1.0, 0.0, 1.0].into_iter().enumerate() {
        for (iy, y) in [-1.0, 0.0, 1.0].into_iter().enumerate() {
            let xs = [-1.0, 0.0, 1.0];
            // serpentine order keeps consecutive poses adjacent
            let forward = (iz * 3 + iy) % 2 == 0;
            for k in 0..3 {
                let x = if forward { xs[k] } else { xs[2 - k] };
                out.push((
                    [x * h[0], y * h[1], z * h[2], 0.0, 0.0, 0.0],
                    PoseKind::Translation,
                ));
            }
        }
    }
    for (x, y) in [(-1.0, -1.0), (1.0, -1.0), (1.0, 1.0), (-1.0, 1.0)] {
        for (a, b) in [(-1.0, -1.0), (1.0, -1.0), (1.0, 1.0), (-1.0, 1.0)] {
            for c in [-1.0, 1.0] {
                out.push((
                    [x * h[0], y * h[1], 0.0, a * h[3], b * h[4], c * h[5]],
                    PoseKind::Rotation,
                ));
            }
        }
    }
    for (x, y, z) in [
        (0.5, 0.5, 0.5),
        (-0.5, 0.5, -0.5),
        (-0.5, -0.5, 0.5),
        (0.5, -0.5, -0.5),
    ] {
        for (a, b, c) in [(0.5, -0.5, 0.5), (-0.5, 0.5, -0.5)] {
            out.push((
                [x * h[0], y * h[1], z * h[2], a * h[3], b * h[4], c * h[5]],
                PoseKind::Rotation,
            ));
        }
    }
    out
}

/// Error statistics of one model over part of the grid; set-point errors in m.
#[derive(Debug, Clone, Serialize)]
pub struct Stats {
    /// Poses counted.
    pub poses: usize,
    /// Largest |r_model − r_reference| over the poses and arms, m.
    pub max: f64,
    /// Mean |r_model − r_reference| over the poses and arms, m.
    pub mean: f64,
    /// Largest error as a percentage of that arm's stroke (its largest |r_reference| over
    /// the whole grid), %.
    pub max_percent: f64,
    /// Mean error as a percentage of the stroke, %.
    pub mean_percent: f64,
    /// The pose (m, rad) of the largest error.
    pub worst_pose: [f64; 6],
    /// The arm (1 … 6) of the largest error.
    pub worst_arm: usize,
}

/// One model against the reference.
#[derive(Debug, Clone, Serialize)]
pub struct ModelErrors {
    /// Model name as on the command line.
    pub model: String,
    /// Over the pure translations.
    pub translations: Stats,
    /// Over the poses with rotations.
    pub rotations: Stats,
    /// Over the whole grid.
    pub all: Stats,
    /// Poses the model could not solve.
    pub failures: usize,
    /// Per pose of the grid: |r_model − r_reference| per arm, m (`None`: not solved).
    pub per_pose: Vec<Option<[f64; 6]>>,
    /// Wall time per pose in this run (inverse of all six arms), s.
    pub time_per_pose: f64,
}

/// The whole comparison (what `flexfit compare --json` prints), SI units.
#[derive(Debug, Clone, Serialize)]
pub struct Comparison {
    /// The grid.
    pub poses: Vec<[f64; 6]>,
    /// Which part of the grid each pose belongs to.
    pub kinds: Vec<PoseKind>,
    /// Reference set-points per pose, m.
    pub reference: Vec<[f64; 6]>,
    /// Stroke per arm: largest |r_reference| over the grid, m.
    pub stroke: [f64; 6],
    /// Wall time per pose of the reference inverse analysis (warm-started along the grid), s.
    pub reference_time_per_pose: f64,
    /// Largest estimated discretisation error of the reference over the grid.
    pub reference_discretisation_error: f64,
    /// Flexible members of the full flexure model: every hinge's leaves and the torsion
    /// link, over the six arms (78 for the reference design).
    pub reference_members: usize,
    /// Per model.
    pub models: Vec<ModelErrors>,
}

fn stats(errors: &[(usize, [f64; 6])], poses: &[[f64; 6]], stroke: &[f64; 6]) -> Stats {
    let mut s = Stats {
        poses: errors.len(),
        max: 0.0,
        mean: 0.0,
        max_percent: 0.0,
        mean_percent: 0.0,
        worst_pose: [0.0; 6],
        worst_arm: 0,
    };
    let mut n = 0usize;
    for (p, e) in errors {
        for arm in 0..6 {
            let pct = if stroke[arm] > 0.0 {
                100.0 * e[arm] / stroke[arm]
            } else {
                0.0
            };
            s.mean += e[arm];
            s.mean_percent += pct;
            n += 1;
            s.max_percent = s.max_percent.max(pct);
            if e[arm] > s.max || s.worst_arm == 0 {
                s.max = e[arm];
                s.worst_pose = poses[*p];
                s.worst_arm = arm + 1;
            }
        }
    }
    if n > 0 {
        s.mean /= n as f64;
        s.mean_percent /= n as f64;
    }
    s
}

/// A kinematic model to compare, with its name in the tables.
pub struct Candidate<'a> {
    /// Name for the tables and the JSON (`first-order`, …, `generated`).
    pub name: &'a str,
    /// The model.
    pub nominal: &'a Nominal,
}

/// Runs the reference inverse analysis over the grid and every candidate against it.
pub fn compare(
    geometry: &Geometry,
    candidates: &[Candidate],
) -> Result<Comparison, MechanismError> {
    let grid = grid(geometry);
    let poses: Vec<[f64; 6]> = grid.iter().map(|(p, _)| *p).collect();
    let mut inverse = Inverse::new(geometry, SolverOptions::default())?;
    let start = Instant::now();
    let mut reference = Vec::with_capacity(poses.len());
    let mut disc: f64 = 0.0;
    for p in &poses {
        let r = inverse.solve(p)?;
        disc = disc.max(r.discretisation_error);
        reference.push(r.actuators);
    }
    let reference_time_per_pose = start.elapsed().as_secs_f64() / poses.len() as f64;
    let mut stroke = [0.0f64; 6];
    for r in &reference {
        for arm in 0..6 {
            stroke[arm] = stroke[arm].max(r[arm].abs());
        }
    }
    let mut c = Comparison {
        kinds: grid.iter().map(|(_, k)| *k).collect(),
        poses,
        reference,
        stroke,
        reference_time_per_pose,
        reference_discretisation_error: disc,
        reference_members: members(geometry),
        models: Vec::with_capacity(candidates.len()),
    };
    for m in candidates {
        c.add_model(m.name, |p| m.nominal.inverse(p));
    }
    Ok(c)
}

impl Comparison {
    /// The grid's poses with the reference's set-points there: (pose in m and rad,
    /// set-points in m).
    pub fn solved(&self) -> Vec<([f64; 6], [f64; 6])> {
        self.poses
            .iter()
            .copied()
            .zip(self.reference.iter().copied())
            .collect()
    }

    /// Adds the row of the model `name` whose set-points at a pose are `inverse(pose)`.
    pub fn add_model(
        &mut self,
        name: &str,
        inverse: impl Fn(&Pose) -> Result<Actuators, flexfit_kinematics::Error>,
    ) {
        let start = Instant::now();
        let results: Vec<_> = self
            .poses
            .iter()
            .map(|p| inverse(&Pose::from_array(*p)))
            .collect();
        let time_per_pose = start.elapsed().as_secs_f64() / self.poses.len() as f64;
        let mut by_kind = [vec![], vec![]];
        let mut all = vec![];
        let mut failures = 0;
        let mut per_pose = Vec::with_capacity(self.poses.len());
        for (i, r) in results.iter().enumerate() {
            per_pose.push(None);
            match r {
                Ok(a) => {
                    let e: [f64; 6] =
                        std::array::from_fn(|arm| (a[arm] - self.reference[i][arm]).abs());
                    per_pose[i] = Some(e);
                    let k = match self.kinds[i] {
                        PoseKind::Translation => 0,
                        PoseKind::Rotation => 1,
                    };
                    by_kind[k].push((i, e));
                    all.push((i, e));
                }
                Err(_) => failures += 1,
            }
        }
        self.models.push(ModelErrors {
            model: name.to_string(),
            translations: stats(&by_kind[0], &self.poses, &self.stroke),
            rotations: stats(&by_kind[1], &self.poses, &self.stroke),
            all: stats(&all, &self.poses, &self.stroke),
            failures,
            per_pose,
            time_per_pose,
        });
    }
}
/// The flexible members of `geometry`'s full flexure model: per arm its hinges' leaves
/// and its torsion link.
fn members(geometry: &Geometry) -> usize {
    geometry
        .arm_layouts()
        .iter()
        .map(|l| {
            1 + l
                .hinges
                .iter()
                .map(|h| {
                    geometry
                        .hinge(&h.name)
                        .map_or(0, |spec| flexfit_reference::hinge::leaves(spec).len())
                })
                .sum::<usize>()
        })
        .sum()
}

/// The standard rows of the comparison: first-order, basic D-H, improved D-H (pivot
/// shifts only, as in the paper) and improved D-H with the load correction, all taken
/// from `loaded` (a model with the load correction), then `generated` (the generated
/// crate's constants) when given: the geometry is the one it was generated from.
pub fn standard_models(loaded: &Nominal, generated: Option<&Nominal>) -> Vec<(String, Nominal)> {
    let mut out: Vec<(String, Nominal)> = [
        ModelKind::FirstOrder,
        ModelKind::BasicDh,
        ModelKind::ImprovedDh,
        ModelKind::ImprovedDhLoad,
    ]
    .into_iter()
    .filter_map(|k| loaded.reduced(k).map(|n| (k.name().to_string(), n)))
    .collect();
    if let Some(g) = generated.and_then(|g| g.reduced(ModelKind::ImprovedDhLoad)) {
        out.push(("generated".to_string(), g));
    }
    out
}

/// [`Candidate`]s of named models, e.g. of [`standard_models`].
pub fn candidates(models: &[(String, Nominal)]) -> Vec<Candidate<'_>> {
    models
        .iter()
        .map(|(name, nominal)| Candidate { name, nominal })
        .collect()
}
