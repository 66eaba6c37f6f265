//! The files the commands read: CSV tables (poses, set-points, measurements) and
//! ERRORS.toml.

pub mod csv_table;
pub mod errors_file;
pub mod meas_file;
