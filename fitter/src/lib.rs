//! Sweeps, fits, comparison and calibration on top of the reference solver.
pub mod calibrate;
#[cfg(feature = "generated")]
pub mod cli;
pub mod compare;
pub mod elastic;
pub mod fit;
pub mod free_mirror;
pub mod hinge_fit;
pub mod load_shift;
pub mod measure;
pub mod params;
pub mod plot;
pub mod sweep;
