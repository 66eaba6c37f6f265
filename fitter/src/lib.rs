//! Sweeps, fits, comparison and calibration on top of the reference solver.
pub mod cli;
pub mod fit;
pub mod hinge_fit;
pub mod params;
pub mod plot;
pub mod sweep;
