//! Repeated readings of a measurement file: rows that read one pose several times at
//! rest are averaged into one pose, whose weight in the calibration is its number of
//! readings (`flexfit_fitter::calibration::Identification::with_samples`).
//!
//! The rows of one pose are the consecutive rows with the same commanded pose and the
//! same encoder readings (a sensor sampled N times at rest), or, in a file with a
//! `pose_id` column, the consecutive rows of one `pose_id` (which must then command the
//! same pose with the same encoder readings). A return to a pose after other moves is a
//! new pose: its rows are not consecutive, the actuators moved in between, and its
//! spread is the set-up's repeatability, not its sensor noise.
//!
//! The average of N readings has the PSD noise of one reading divided by N (the readings
//! are independent); the encoder readings are the same N times, so their quantisation
//! is not averaged. The spread of the readings about their mean is kept: summed over
//! the poses it estimates the sensors' noise at rest ([`Averaged::within_scale`]).

use super::meas_file::MeasRow;
use crate::error::CliError;
use flexfit_fitter::calibration::Measurement;
use serde::Serialize;

/// The names of a commanded pose's and the encoders' columns, as in MEAS.csv.
const COMMAND_COLUMNS: [&str; 12] = [
    "x", "y", "z", "a", "b", "c", "r1", "r2", "r3", "r4", "r5", "r6",
];

/// The poses of a measurement file, repeated readings averaged.
#[derive(Debug, Clone, PartialEq)]
pub struct Averaged {
    /// One per pose: its commanded pose and encoder readings, and the mean of its PSD
    /// readings, m.
    pub measurements: Vec<Measurement>,
    /// The first line of each pose's rows.
    pub lines: Vec<u64>,
    /// The number of rows (readings) of each pose.
    pub samples: Vec<usize>,
    /// Per pose, the sum over its rows of the squared deviation of each reading from
    /// the mean, per channel x1, y1, x2, y2, y3, z3 (m²; 0 for one row).
    pub deviations: Vec<[f64; 6]>,
    /// Whether the rows were grouped by a `pose_id` column.
    pub by_pose_id: bool,
}

/// The first column (name) where the commanded pose or encoder readings of `a` and `b`
/// differ, if any.
fn differs(a: &Measurement, b: &Measurement) -> Option<&'static str> {
    let (ca, cb) = (a.commanded.to_array(), b.commanded.to_array());
    (0..6)
        .find(|&k| ca[k] != cb[k])
        .or_else(|| {
            (0..6)
                .find(|&k| a.setpoints[k] != b.setpoints[k])
                .map(|k| k + 6)
        })
        .map(|k| COMMAND_COLUMNS[k])
}

/// Groups the rows of `file` into poses (module docs) and averages each pose's readings.
/// A `pose_id` whose rows command different poses or have different encoder readings,
/// or that comes back after other ids, is an error naming the file and line.
pub fn average(file: &str, rows: &[MeasRow]) -> Result<Averaged, CliError> {
    let by_pose_id = rows.first().is_some_and(|r| r.pose_id.is_some());
    // (first row, rows) of each pose
    let mut groups: Vec<(usize, usize)> = Vec::new();
    // per pose_id, the last line of its rows
    let mut seen = std::collections::HashMap::<i64, u64>::new();
    for (k, row) in rows.iter().enumerate() {
        let last = groups.last().map(|g| &rows[g.0]);
        let same = match (row.pose_id, last) {
            (_, None) => false,
            (Some(id), Some(first)) => first.pose_id == Some(id),
            (None, Some(first)) => differs(&first.measurement, &row.measurement).is_none(),
        };
        if same {
            let first = &rows[groups.last().map_or(0, |g| g.0)];
            if let Some(column) = differs(&first.measurement, &row.measurement) {
                return Err(CliError::fail(format!(
                    "{file}: line {}, column `{column}`: pose_id {} has another commanded \
                     pose or encoder reading than on line {}; the rows of one pose_id are \
                     readings of one pose at rest (the same x … c and r1 … r6): give this \
                     row its own pose_id",
                    row.line,
                    row.pose_id.unwrap_or_default(),
                    first.line
                )));
            }
            if let Some(g) = groups.last_mut() {
                g.1 += 1;
            }
        } else {
            if let Some(id) = row.pose_id
                && let Some(end) = seen.get(&id)
            {
                return Err(CliError::fail(format!(
                    "{file}: line {}, column `pose_id`: pose_id {id} again after other \
                     poses (its rows end on line {end}); the rows of one pose_id are \
                     consecutive: give a return to a pose a new pose_id",
                    row.line
                )));
            }
            groups.push((k, 1));
        }
        if let Some(id) = row.pose_id {
            seen.insert(id, row.line);
        }
    }
    let mut out = Averaged {
        measurements: Vec::with_capacity(groups.len()),
        lines: Vec::with_capacity(groups.len()),
        samples: Vec::with_capacity(groups.len()),
        deviations: Vec::with_capacity(groups.len()),
        by_pose_id,
    };
    for (start, count) in groups {
        let group = &rows[start..start + count];
        let readings = |m: &Measurement| m.all_readings();
        let n = count as f64;
        let mean: [f64; 6] = std::array::from_fn(|c| {
            group
                .iter()
                .map(|r| readings(&r.measurement)[c])
                .sum::<f64>()
                / n
        });
        let deviations: [f64; 6] = std::array::from_fn(|c| {
            group
                .iter()
                .map(|r| (readings(&r.measurement)[c] - mean[c]).powi(2))
                .sum()
        });
        let first = group[0].measurement;
        out.measurements.push(Measurement {
            readings: [mean[0], mean[1], mean[2], mean[3]],
            readings3: first.readings3.map(|_| [mean[4], mean[5]]),
            ..first
        });
        out.lines.push(group[0].line);
        out.samples.push(count);
        out.deviations.push(deviations);
    }
    Ok(out)
}

impl Averaged {
    /// The sensors' noise at rest, from the spread of the repeated readings about their
    /// means: (ŝ_w, ν_w) with ŝ_w² = Σ_poses Σ_channels deviation / σ_channel² / ν_w and
    /// ν_w = Σ_poses (N − 1) × channels, the noise scale in units of the PSDs' noise
    /// `sigma` (m, per channel x1, y1, x2, y2, y3, z3) of the first `channels` (4 or 6).
    /// Under the noise model each pose's deviations are s² χ² with (N − 1) × channels
    /// degrees of freedom, independent of the means, so ŝ_w² is unbiased for s² and
    /// independent of the residual's estimate. `None` without repeated readings or with
    /// a zero noise in `sigma`.
    pub fn within_scale(&self, sigma: [f64; 6], channels: usize) -> Option<(f64, f64)> {
        if sigma[..channels].iter().any(|s| s.is_nan() || *s <= 0.0) {
            return None;
        }
        let dof: usize = self.samples.iter().map(|n| (n - 1) * channels).sum();
        if dof == 0 {
            return None;
        }
        let q: f64 = self
            .deviations
            .iter()
            .map(|d| {
                (0..channels)
                    .map(|c| d[c] / (sigma[c] * sigma[c]))
                    .sum::<f64>()
            })
            .sum();
        Some(((q / dof as f64).sqrt(), dof as f64))
    }

    /// The counts of the JSON report, with the sensors' noise at rest of
    /// [`Averaged::within_scale`].
    pub fn summary(&self, rows: usize, within: Option<(f64, f64)>) -> ReadingsSummary {
        let averaged: Vec<usize> = self.samples.iter().copied().filter(|&n| n > 1).collect();
        ReadingsSummary {
            rows,
            poses: self.samples.len(),
            averaged_rows: averaged.iter().sum(),
            averaged_poses: averaged.len(),
            max_per_pose: self.samples.iter().copied().max().unwrap_or(0),
            grouped_by: if self.by_pose_id {
                "pose_id"
            } else {
                "consecutive rows with equal commanded pose and encoder readings"
            },
            within_noise_scale: within.map(|w| w.0),
            within_dof: within.map_or(0.0, |w| w.1),
        }
    }
}

/// How the rows of a measurement file became poses (JSON `"readings"`).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ReadingsSummary {
    /// Rows of the file.
    pub rows: usize,
    /// Poses calibrated.
    pub poses: usize,
    /// Rows averaged into poses of more than one reading.
    pub averaged_rows: usize,
    /// Poses averaged from more than one reading.
    pub averaged_poses: usize,
    /// Most readings of one pose.
    pub max_per_pose: usize,
    /// How rows were grouped.
    pub grouped_by: &'static str,
    /// The sensors' noise at rest from the readings' spread about their means, in
    /// units of `[measurement]`'s noise (1: as it says); `null` without repeats.
    pub within_noise_scale: Option<f64>,
    /// Its degrees of freedom (0 without repeats).
    pub within_dof: f64,
}

#[cfg(test)]
mod tests {
    use super::*;
    use flexfit_kinematics::Pose;

    fn row(line: u64, x: f64, r1: f64, x1: f64, id: Option<i64>) -> MeasRow {
        MeasRow {
            line,
            measurement: Measurement {
                commanded: Pose::new(x, 0.0, 0.0, 0.0, 0.0, 0.0),
                setpoints: [r1, 0.0, 0.0, 0.0, 0.0, 0.0],
                readings: [x1, 2.0 * x1, 0.0, 0.0],
                readings3: None,
            },
            pose_id: id,
        }
    }

    fn message(r: Result<Averaged, CliError>) -> String {
        match r {
            Err(CliError::Fail(m)) => m,
            other => panic!("expected an error, got {other:?}"),
        }
    }

    #[test]
    fn consecutive_equal_rows_are_averaged_and_returns_are_not() {
        // pose A three times, B once, A again (a return: a new pose)
        let rows = [
            row(2, 1.0, 5.0, 1.0, None),
            row(3, 1.0, 5.0, 2.0, None),
            row(4, 1.0, 5.0, 6.0, None),
            row(5, 0.0, 0.0, 7.0, None),
            row(6, 1.0, 5.0, 4.0, None),
        ];
        let a = average("m.csv", &rows).unwrap();
        assert_eq!(a.samples, vec![3, 1, 1]);
        assert_eq!(a.lines, vec![2, 5, 6]);
        assert_eq!(a.measurements[0].readings, [3.0, 6.0, 0.0, 0.0]);
        // (1 − 3)² + (2 − 3)² + (6 − 3)² = 14, and 4 × that for y1 = 2 x1
        assert_eq!(a.deviations[0][..2], [14.0, 56.0]);
        assert_eq!(a.measurements[2].readings[0], 4.0);
        // the same command with another encoder reading is another pose
        let b = average(
            "m.csv",
            &[row(2, 1.0, 5.0, 1.0, None), row(3, 1.0, 6.0, 1.0, None)],
        )
        .unwrap();
        assert_eq!(b.samples, vec![1, 1]);
        // within-pose scale: Σ dev/σ² over x1, y1 (σ = 1, 2) = 14 + 14 over 2 × 2 dof
        let (s, dof) = a.within_scale([1.0, 2.0, 1.0, 1.0, 0.0, 0.0], 4).unwrap();
        assert_eq!(dof, 8.0);
        assert!((s - (28.0f64 / 8.0).sqrt()).abs() < 1e-15);
        let sum = a.summary(5, Some((s, dof)));
        assert_eq!(
            (
                sum.poses,
                sum.averaged_rows,
                sum.averaged_poses,
                sum.max_per_pose
            ),
            (3, 3, 1, 3)
        );
    }

    #[test]
    fn pose_ids_group_explicitly_and_bad_ones_name_the_line() {
        let ok = [
            row(2, 1.0, 5.0, 1.0, Some(7)),
            row(3, 1.0, 5.0, 3.0, Some(7)),
            // the same pose under another id stays apart
            row(4, 1.0, 5.0, 3.0, Some(8)),
        ];
        let a = average("m.csv", &ok).unwrap();
        assert_eq!(a.samples, vec![2, 1]);
        assert!(a.by_pose_id);
        let e = message(average(
            "m.csv",
            &[
                row(2, 1.0, 5.0, 1.0, Some(1)),
                row(3, 2.0, 5.0, 1.0, Some(1)),
            ],
        ));
        assert!(
            e.starts_with("m.csv: line 3, column `x`: pose_id 1 has another commanded"),
            "{e}"
        );
        let e = message(average(
            "m.csv",
            &[
                row(2, 1.0, 5.0, 1.0, Some(1)),
                row(3, 1.0, 6.0, 1.0, Some(1)),
            ],
        ));
        assert!(
            e.contains("line 3, column `r1`") && e.contains("line 2"),
            "{e}"
        );
        let e = message(average(
            "m.csv",
            &[
                row(2, 1.0, 5.0, 1.0, Some(1)),
                row(3, 0.0, 0.0, 1.0, Some(2)),
                row(4, 1.0, 5.0, 1.0, Some(1)),
            ],
        ));
        assert!(
            e.contains("line 4, column `pose_id`: pose_id 1 again after other poses")
                && e.contains("end on line 2"),
            "{e}"
        );
    }
}
