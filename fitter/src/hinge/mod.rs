//! Hinge sweeps and pivot-shift fits: every distinct flexure hinge of a geometry is
//! swept by the reference solver over its angle range ([`sweep`]), and the three
//! components of its pivot shift ε(θ) are fitted as constrained polynomials
//! ([`polynomial`], clarabel) into a [`fit::HingeFit`], with its parasitic rotation
//! about the other two axes ([`parasitic`]) when the sweep shows one.

pub mod fit;
pub mod parasitic;
pub mod polynomial;
pub mod sweep;
