//! The measurement file MEAS.csv of `flexfit simulate` and `flexfit calibrate`, its
//! reading with errors naming file, line and column, and its text.
//!
//! One header line and one row per reading, SI units: the commanded pose `x,y,z` (m)
//! and `a,b,c` (rad), the six encoder readings `r1` … `r6` (m), and the PSD readings
//! `x1,y1,x2,y2` (m). A file of the six-DOF set-up (`flexfit simulate --setup six-dof`)
//! has two more columns, PSD 3's readings `y3,z3` (m; the spot's offset on PSD 3 along
//! the global y and z, see `flexfit_fitter::calibration::setup`). The columns are
//! matched by their header names, in any order; two more are optional: an integer
//! `pose_id` that groups the rows of one pose explicitly, and a time `t` (s), read and
//! ignored. Any other column is an error naming it. How rows become poses (repeated
//! readings averaged) is [`super::repeated_readings`].

use super::csv_table::{Columns, MAX_LINE_BYTES, Table};
use crate::error::CliError;
use flexfit_fitter::calibration::Measurement;
use flexfit_kinematics::Pose;
use std::fmt::Write as _;
use std::path::Path;

/// Column names of a measurement file, in the order `flexfit simulate` writes them.
pub const MEAS_COLUMNS: [&str; 16] = [
    "x", "y", "z", "a", "b", "c", "r1", "r2", "r3", "r4", "r5", "r6", "x1", "y1", "x2", "y2",
];

/// Column names of a six-DOF measurement file: [`MEAS_COLUMNS`], then PSD 3's `y3,z3`.
pub const MEAS_COLUMNS_SIX_DOF: [&str; 18] = [
    "x", "y", "z", "a", "b", "c", "r1", "r2", "r3", "r4", "r5", "r6", "x1", "y1", "x2", "y2", "y3",
    "z3",
];

/// The optional columns besides PSD 3's: `pose_id` (an integer grouping the rows of
/// one pose) and `t` (s, read and ignored).
pub const MEAS_OPTIONAL: [&str; 2] = ["pose_id", "t"];

/// Most measurements a file may hold: a calibration keeps them all in memory and
/// evaluates each a few hundred times (Jacobian columns, rank scan), so this is far
/// beyond any set-up's pose set.
pub const MAX_MEASUREMENTS: usize = 100_000;

/// Whether the header (first non-empty line) of the file at `path` names PSD 3's
/// columns `y3` and `z3` (in any place); `false` for any other header (including an
/// unreadable file: reading it then gives the error). Reads at most one line of
/// [`MAX_LINE_BYTES`].
pub fn has_third_sensor(path: &Path) -> bool {
    use std::io::{BufRead, Read};
    let Ok(f) = std::fs::File::open(path) else {
        return false;
    };
    let mut reader = std::io::BufReader::new(f).take(16 * MAX_LINE_BYTES as u64);
    let mut line = Vec::new();
    loop {
        line.clear();
        match (&mut reader)
            .take(MAX_LINE_BYTES as u64)
            .read_until(b'\n', &mut line)
        {
            Ok(0) | Err(_) => return false,
            Ok(_) => {}
        }
        let text = String::from_utf8_lossy(&line);
        let text = text.trim_start_matches('\u{feff}');
        if text.trim().is_empty() {
            continue;
        }
        let fields: Vec<&str> = text
            .trim_end()
            .split(',')
            .map(|f| f.trim().trim_matches('"').trim())
            .collect();
        return fields.contains(&"y3") && fields.contains(&"z3");
    }
}

/// One row of a measurement file.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MeasRow {
    /// Its 1-based line.
    pub line: u64,
    /// The commanded pose, encoder and PSD readings.
    pub measurement: Measurement,
    /// Its `pose_id`, if the file has the column.
    pub pose_id: Option<i64>,
}

/// Reads every row of a measurement file, with PSD 3's columns when its header has them;
/// `half_size` (m) is the PSDs' active half side (PSD 3 is of the same type): a reading
/// beyond it means the spot was off the sensor and the row is rejected.
pub fn read_rows(path: &Path, half_size: f64) -> Result<Vec<MeasRow>, CliError> {
    let mut optional = vec!["y3", "z3"];
    optional.extend(MEAS_OPTIONAL);
    let table = Table::open_named(
        path,
        Columns {
            required: &MEAS_COLUMNS,
            optional: &optional,
            integers: &["pose_id"],
        },
    )?;
    let columns: Vec<String> = table.columns().to_vec();
    let at = |name: &str| columns.iter().position(|c| c == name);
    let (y3, z3) = (at("y3"), at("z3"));
    if y3.is_some() != z3.is_some() {
        let (has, lacks) = if y3.is_some() {
            ("y3", "z3")
        } else {
            ("z3", "y3")
        };
        return Err(CliError::fail(format!(
            "{}: line 1: column `{has}` without `{lacks}`; PSD 3's readings are the two \
             columns y3, z3 (six-DOF set-up), or neither",
            path.display()
        )));
    }
    // the file's column of each reading, in MEAS_COLUMNS_SIX_DOF order
    let index: Vec<usize> = MEAS_COLUMNS
        .iter()
        .filter_map(|c| at(c))
        .chain(y3)
        .chain(z3)
        .collect();
    let pose_id = at("pose_id");
    let rows = table.collect(MAX_MEASUREMENTS)?;
    let mut out = Vec::with_capacity(rows.len());
    for (line, r) in rows {
        let v = |k: usize| r[index[k]];
        for (k, name) in MEAS_COLUMNS_SIX_DOF
            .iter()
            .enumerate()
            .take(index.len())
            .skip(12)
        {
            if v(k).abs() > half_size {
                return Err(CliError::fail(format!(
                    "{}: line {line}, column `{}`: the reading {:e} m is outside PSD {}'s \
                     active area (±{half_size:e} m): the spot was off the sensor; drop the \
                     row or measure the pose again",
                    path.display(),
                    name,
                    v(k),
                    (k - 12) / 2 + 1
                )));
            }
        }
        out.push(MeasRow {
            line,
            measurement: Measurement {
                commanded: Pose::from_array(std::array::from_fn(v)),
                setpoints: std::array::from_fn(|i| v(6 + i)),
                readings: std::array::from_fn(|i| v(12 + i)),
                readings3: (index.len() == 18).then(|| [v(16), v(17)]),
            },
            // an integer column holds exact integers of at most 2^53
            pose_id: pose_id.map(|k| r[k] as i64),
        });
    }
    Ok(out)
}

/// The measurement file's text (numbers in shortest round-trip form); with PSD 3's
/// columns when the (first) measurement has its readings.
pub fn format_measurements(measurements: &[Measurement]) -> String {
    format_measurements_with_ids(measurements, None)
}

/// [`format_measurements`], with a last column `pose_id` holding `ids` (one per
/// measurement) when given.
pub fn format_measurements_with_ids(measurements: &[Measurement], ids: Option<&[i64]>) -> String {
    let six = measurements.first().is_some_and(|m| m.readings3.is_some());
    let mut s = if six {
        MEAS_COLUMNS_SIX_DOF.join(",")
    } else {
        MEAS_COLUMNS.join(",")
    };
    if ids.is_some() {
        s.push_str(",pose_id");
    }
    s.push('\n');
    for (i, m) in measurements.iter().enumerate() {
        let values = m
            .commanded
            .to_array()
            .into_iter()
            .chain(m.setpoints)
            .chain(m.readings)
            // A row without PSD 3's readings in a six-DOF file gets NaN, which reading
            // the file rejects, never a made-up number.
            .chain(match (six, m.readings3) {
                (false, _) => Vec::new(),
                (true, Some(r)) => r.to_vec(),
                (true, None) => vec![f64::NAN; 2],
            });
        let mut first = true;
        for v in values {
            if !first {
                s.push(',');
            }
            first = false;
            let _ = write!(s, "{v:e}");
        }
        if let Some(id) = ids.and_then(|ids| ids.get(i)) {
            let _ = write!(s, ",{id}");
        }
        s.push('\n');
    }
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The rows of `text` written to a temporary file.
    fn rows(text: &str) -> Result<Vec<MeasRow>, CliError> {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("m.csv");
        std::fs::write(&p, text).unwrap();
        read_rows(&p, 5e-3)
    }

    #[test]
    fn columns_in_any_order_land_in_their_fields() {
        // six-DOF columns shuffled, with t and pose_id: field k holds k + 1 (in mm for
        // the readings, which must be on the 5 mm sensors)
        let names = MEAS_COLUMNS_SIX_DOF;
        let order = [17, 3, 0, 12, 5, 16, 1, 2, 4, 6, 7, 8, 9, 10, 11, 13, 14, 15];
        let mut header: Vec<&str> = order.iter().map(|&k| names[k]).collect();
        header.extend(["pose_id", "t"]);
        let value = |k: usize| (k + 1) as f64 * if k >= 12 { 1e-4 } else { 1.0 };
        let mut row: Vec<String> = order.iter().map(|&k| format!("{:e}", value(k))).collect();
        row.extend(["-3".to_string(), "0.125".to_string()]);
        let r = rows(&format!("{}\n{}\n", header.join(","), row.join(","))).unwrap();
        let m = r[0].measurement;
        let all: Vec<f64> = m
            .commanded
            .to_array()
            .into_iter()
            .chain(m.setpoints)
            .chain(m.readings)
            .chain(m.readings3.unwrap())
            .collect();
        let expected: Vec<f64> = (0..18).map(value).collect();
        assert_eq!(all, expected);
        assert_eq!((r[0].line, r[0].pose_id), (2, Some(-3)));
        // today's file: the same measurements as the text written
        let m0 = Measurement {
            commanded: Pose::new(1e-3, 0.0, 0.0, 2e-2, 0.0, 0.0),
            setpoints: [1e-4; 6],
            readings: [1e-3, -2e-3, 3e-3, -4e-3],
            readings3: None,
        };
        let r = rows(&format_measurements(&[m0, m0])).unwrap();
        assert_eq!(r.len(), 2);
        assert_eq!((r[0].measurement, r[0].pose_id), (m0, None));
        // an off-sensor reading names its column wherever it is
        let e =
            rows("y2,x,y,z,a,b,c,r1,r2,r3,r4,r5,r6,x1,y1,x2\n6e-3,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0\n")
                .unwrap_err()
                .to_string();
        assert!(
            e.contains("line 2, column `y2`") && e.contains("PSD 2"),
            "{e}"
        );
    }
}
