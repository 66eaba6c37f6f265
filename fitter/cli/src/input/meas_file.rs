//! The measurement file MEAS.csv of `flexfit simulate` and `flexfit calibrate`, its
//! reading with errors naming file, line and column, and its text.
//!
//! One header line and one row per pose, SI units: the commanded pose `x,y,z` (m) and
//! `a,b,c` (rad), the six encoder readings `r1` … `r6` (m), and the PSD readings
//! `x1,y1,x2,y2` (m). A file of the six-DOF set-up (`flexfit simulate --setup six-dof`)
//! has two more columns, PSD 3's readings `y3,z3` (m; the spot's offset on PSD 3 along
//! the global y and z, see `flexfit_fitter::calibration::setup`):
//! `x,y,z,a,b,c,r1,…,r6,x1,y1,x2,y2,y3,z3`.

use super::csv_table::{MAX_LINE_BYTES, Table};
use crate::error::CliError;
use flexfit_fitter::calibration::Measurement;
use flexfit_kinematics::Pose;
use std::fmt::Write as _;
use std::path::Path;

/// Column names of a measurement file, in order.
pub const MEAS_COLUMNS: [&str; 16] = [
    "x", "y", "z", "a", "b", "c", "r1", "r2", "r3", "r4", "r5", "r6", "x1", "y1", "x2", "y2",
];

/// Column names of a six-DOF measurement file: [`MEAS_COLUMNS`], then PSD 3's `y3,z3`.
pub const MEAS_COLUMNS_SIX_DOF: [&str; 18] = [
    "x", "y", "z", "a", "b", "c", "r1", "r2", "r3", "r4", "r5", "r6", "x1", "y1", "x2", "y2", "y3",
    "z3",
];

/// Most measurements a file may hold: a calibration keeps them all in memory and
/// evaluates each a few hundred times (Jacobian columns, rank scan), so this is far
/// beyond any set-up's pose set.
pub const MAX_MEASUREMENTS: usize = 100_000;

/// Whether the header (first non-empty line) of the file at `path` names the six-DOF
/// columns ([`MEAS_COLUMNS_SIX_DOF`]); `false` for any other header (including an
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
        let fields: Vec<&str> = text.trim_end().split(',').map(str::trim).collect();
        return fields == MEAS_COLUMNS_SIX_DOF;
    }
}

/// Reads a measurement file, with PSD 3's columns when its header has them
/// ([`has_third_sensor`]); `half_size` (m) is the PSDs' active half side (PSD 3 is of the
/// same type): a reading beyond it means the spot was off the sensor and the row is
/// rejected. Returns the measurements and the 1-based line of each.
pub fn read_measurements(
    path: &Path,
    half_size: f64,
) -> Result<(Vec<Measurement>, Vec<u64>), CliError> {
    let columns: &[&str] = if has_third_sensor(path) {
        &MEAS_COLUMNS_SIX_DOF
    } else {
        &MEAS_COLUMNS
    };
    let rows = Table::open(path, columns)?.collect(MAX_MEASUREMENTS)?;
    let mut out = Vec::with_capacity(rows.len());
    let mut lines = Vec::with_capacity(rows.len());
    for (line, r) in rows {
        for (k, v) in r[12..].iter().enumerate() {
            if v.abs() > half_size {
                return Err(CliError::fail(format!(
                    "{}: line {line}, column `{}`: the reading {v:e} m is outside PSD {}'s \
                     active area (±{half_size:e} m): the spot was off the sensor; drop the \
                     row or measure the pose again",
                    path.display(),
                    columns[12 + k],
                    k / 2 + 1
                )));
            }
        }
        out.push(Measurement {
            commanded: Pose::from_array(std::array::from_fn(|i| r[i])),
            setpoints: std::array::from_fn(|i| r[6 + i]),
            readings: std::array::from_fn(|i| r[12 + i]),
            readings3: (r.len() == 18).then(|| [r[16], r[17]]),
        });
        lines.push(line);
    }
    Ok((out, lines))
}

/// The measurement file's text (numbers in shortest round-trip form); with PSD 3's
/// columns when the (first) measurement has its readings.
pub fn format_measurements(measurements: &[Measurement]) -> String {
    let six = measurements.first().is_some_and(|m| m.readings3.is_some());
    let mut s = if six {
        MEAS_COLUMNS_SIX_DOF.join(",")
    } else {
        MEAS_COLUMNS.join(",")
    };
    s.push('\n');
    for m in measurements {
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
        s.push('\n');
    }
    s
}
