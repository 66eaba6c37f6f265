//! The nominal model of a geometry: the kinematic parameters ([`manipulator`]) with the
//! hinges' pivot shifts, the load correction ([`load_correction`]) and the free mirror's
//! pose shift ([`free_mirror`]).

pub mod free_mirror;
pub mod load_correction;
pub mod manipulator;
