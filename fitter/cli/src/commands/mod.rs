//! One module per subcommand: its arguments, its result and the result's table.

pub mod beam;
pub mod calibrate;
pub mod compare;
pub mod design;
pub mod fit;
pub mod hinge;
pub mod kin;
pub mod plan;
pub mod simulate;
