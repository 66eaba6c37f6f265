//! The files the commands read: CSV tables (poses, set-points, measurements), the
//! averaging of a measurement file's repeated readings, and ERRORS.toml.

pub mod csv_table;
pub mod errors_file;
pub mod meas_file;
pub mod repeated_readings;
