//! Hinge fits, the nominal model, the model comparison and the calibration, on top of
//! the reference solver (`flexfit-reference`) and the kinematics (`flexfit-kinematics`).
//!
//! Folders follow the flow: [`hinge`] (sweeps and pivot-shift fits) → [`nominal`] (the
//! model a user asked for) → [`compare`] (against the full flexure model) and
//! [`calibration`] (identification from measurements); [`design`] reports stiffness, forces, stresses and eigenfrequencies, [`plot`] draws SVGs,
//! [`diagnostics`] isolates what the models miss.
pub mod calibration;
pub mod compare;
pub mod design;
pub mod diagnostics;
pub mod hinge;
pub mod nominal;
pub mod plot;
pub mod random;
