//! The nominal model of a geometry, built one way ([`build`]): the kinematic parameters
//! ([`manipulator`]) with the hinges' pivot shifts, the load correction
//! ([`load_correction`]) and the free mirror's pose shift ([`free_mirror`]), fitted now
//! or taken from the generated crate, rounded as the generator rounds ([`rounding`]).

pub mod free_mirror;
mod least_squares;
pub mod load_correction;
pub mod manipulator;
mod model;
pub mod rounding;
pub mod set_point_map;

pub use model::{
    Constants, Fits, GeneratedConstants, ModelKind, Nominal, NominalError, Source, Sources, build,
    from_generated,
};
