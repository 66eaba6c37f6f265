//! Hinge sweeps: every distinct hinge of a geometry rotated over ±range by continuation.

use flexfit_reference::geometry::{Geometry, HingeAxis};
use flexfit_reference::hinge::{HingeError, HingeModel, HingeSample};
use flexfit_reference::solve::SolverOptions;
use indicatif::{ProgressBar, ProgressStyle};
use rayon::prelude::*;
use serde::Serialize;

/// One hinge swept over its angle range, SI units.
#[derive(Debug, Clone, Serialize)]
pub struct Sweep {
    /// Hinge type name in the geometry.
    pub name: String,
    /// Rotation axis in the arm frame: "x" or "y".
    pub axis: String,
    /// Free leaf length, m.
    pub leaf_length: f64,
    /// Samples in increasing θ.
    pub samples: Vec<HingeSample>,
    /// Largest estimated discretisation error over the sweep (end position error / leaf
    /// length + rotation error, rad).
    pub discretisation_error: f64,
    /// Integration segments per leaf at the end of the sweep.
    pub segments: Vec<usize>,
}

/// The sweeps of a geometry, as `flexfit hinge --json` prints them.
#[derive(Debug, Clone, Serialize)]
pub struct Sweeps {
    /// One per distinct hinge.
    pub hinges: Vec<Sweep>,
}

/// Axis name as used in files and output.
pub fn axis_name(axis: HingeAxis) -> &'static str {
    match axis {
        HingeAxis::X => "x",
        HingeAxis::Y => "y",
    }
}

/// The angles of a sweep: `points` equally spaced values over [−range, range] (rad).
pub fn angles(range: f64, points: usize) -> Vec<f64> {
    let n = points.max(2);
    // integer numerator, so the grid is exactly antisymmetric about 0
    (0..n)
        .map(|k| range * (2 * k as i64 - (n as i64 - 1)) as f64 / (n - 1) as f64)
        .map(|t| if t == 0.0 { 0.0 } else { t })
        .collect()
}

/// Sweeps one hinge over `points` angles in ±`range` (rad), continuing outwards from 0 in
/// both directions; `progress` is ticked once per angle.
pub fn sweep(
    geometry: &Geometry,
    name: &str,
    axis: HingeAxis,
    range: f64,
    points: usize,
    progress: Option<&ProgressBar>,
) -> Result<Sweep, HingeError> {
    let thetas = angles(range, points);
    let mut hinge = HingeModel::build(geometry, name, axis, SolverOptions::default())?;
    let mut samples: Vec<Option<HingeSample>> = vec![None; thetas.len()];
    let zero = thetas.iter().position(|t| t.abs() < 1e-15 * range.max(1.0));
    let mut disc: f64 = 0.0;
    let mut segments = vec![];
    // outwards from the angle nearest zero, first upwards, then (from rest) downwards
    let start = zero.unwrap_or(thetas.len() / 2);
    for direction in [1i64, -1] {
        hinge.reset();
        let mut k = if direction > 0 {
            start as i64
        } else {
            start as i64 - 1
        };
        while k >= 0 && (k as usize) < thetas.len() {
            let s = hinge.solve_at(thetas[k as usize])?;
            let state = hinge.solver().state();
            disc = disc.max(
                hinge
                    .solver()
                    .shots(state)
                    .iter()
                    .fold(0.0f64, |a, s| a.max(s.error)),
            );
            segments = state.segments.clone();
            samples[k as usize] = Some(s);
            if let Some(p) = progress {
                p.inc(1);
            }
            k += direction;
        }
    }
    Ok(Sweep {
        name: name.to_string(),
        axis: axis_name(axis).to_string(),
        leaf_length: hinge.leaf_length,
        samples: samples
            .into_iter()
            .map(|s| s.expect("every angle was solved"))
            .collect(),
        discretisation_error: disc,
        segments,
    })
}

/// Sweeps every distinct hinge of `geometry` (optionally only `only`), in parallel; shows a
/// progress bar when `show_progress`.
pub fn sweep_all(
    geometry: &Geometry,
    only: Option<&str>,
    range: f64,
    points: usize,
    show_progress: bool,
) -> Result<Sweeps, HingeError> {
    let mut hinges: Vec<(String, HingeAxis)> = geometry
        .distinct_hinges()
        .into_iter()
        .map(|(n, a)| (n.to_string(), a))
        .collect();
    if let Some(only) = only {
        hinges.retain(|(n, _)| n == only);
        if hinges.is_empty() {
            return Err(HingeError::UnknownHinge(only.to_string()));
        }
    }
    let bar = show_progress.then(|| {
        let bar = ProgressBar::new((hinges.len() * points) as u64);
        bar.set_style(
            ProgressStyle::with_template("sweeping hinges {bar:40} {pos}/{len} angles")
                .expect("valid template"),
        );
        bar
    });
    let out: Result<Vec<Sweep>, HingeError> = hinges
        .par_iter()
        .map(|(n, a)| sweep(geometry, n, *a, range, points, bar.as_ref()))
        .collect();
    if let Some(b) = bar {
        b.finish_and_clear();
    }
    Ok(Sweeps { hinges: out? })
}
