//! Why a simulation or calibration failed.

use super::setup::MeasureError;

/// Why a simulation or calibration failed.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum CalibrationError {
    /// The kinematics failed at a pose (row numbers are 1-based).
    #[error("pose {row}: {what}: {message}")]
    Kinematics {
        /// 1-based pose / measurement row.
        row: usize,
        /// What was being computed.
        what: String,
        /// The kinematics error.
        message: String,
    },
    /// The set-up model failed at a pose.
    #[error("pose {row}: {source}")]
    Measure {
        /// 1-based pose / measurement row.
        row: usize,
        /// The set-up error.
        source: MeasureError,
    },
    /// A parameter key is not known.
    #[error(
        "unknown parameter '{0}' (known: dz, dl1, dl2, dphiz1, dphiz2, mount_rx, mount_ry, psd1_scale, psd2_scale, setup_x, setup_y, setup_rx, setup_ry, setup_rz, backlash)"
    )]
    UnknownParameter(String),
    /// No parameters selected.
    #[error("no parameters selected")]
    EmptySelection,
    /// Fewer equations than unknowns.
    #[error(
        "{rows} equations (4 per pose, 6 with the six-DOF set-up) for {params} parameters: give more poses"
    )]
    TooFewRows {
        /// 4N (6N).
        rows: usize,
        /// d.
        params: usize,
    },
    /// The requested rank is impossible.
    #[error("rank {requested} requested but only {available} singular values exist")]
    BadRank {
        /// Requested.
        requested: usize,
        /// Available.
        available: usize,
    },
    /// The SVD failed or produced non-finite numbers.
    #[error("the SVD of the weighted regression matrix failed: {0}")]
    Svd(String),
    /// The six-DOF set-up needs PSD 3's readings, which a measurement lacks.
    #[error("pose {row}: no PSD 3 readings (y3, z3), which the six-DOF set-up needs")]
    MissingThird {
        /// 1-based pose / measurement row.
        row: usize,
    },
    /// The readings averaged per pose do not fit the measurements.
    #[error(
        "{counts} counts of averaged readings for {poses} poses, or a count of 0: give one count ≥ 1 per pose"
    )]
    Samples {
        /// Counts given.
        counts: usize,
        /// Poses.
        poses: usize,
    },
}
