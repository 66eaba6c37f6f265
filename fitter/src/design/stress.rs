//! The largest von Mises stress of a member at a solution: axial force, bending about
//! both section axes and torsional shear, from the member's exact shape.
//!
//! Normal stress at the section's corner, |N|/A + |M_y| h_z/I_y + |M_z| h_y/I_z (the
//! largest for a rectangle), combined with the largest torsional shear τ as
//! √(σ² + 3τ²): conservative, since the two peaks sit at different points of the
//! section. For a leaf (a thin rectangle b × t) τ = T t / J, the thin-strip value (the
//! exact Saint-Venant peak differs by less than 1 % for b ≥ 10 t); for the torsion link
//! τ = T / W_t from its `torsion_modulus`.

use flexfit_reference::rod::stations_lanes;
use flexfit_reference::solve::Solver;

/// Stations per member at which the stress is evaluated (the moment is affine in the
/// position, so the extremes along a gently curved member are at or near its ends).
pub const STATIONS: usize = 32;

/// How the shear stress of a member follows from its torque.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Shear {
    /// A thin rectangle of this thickness, m: τ = T t / J.
    ThinStrip(f64),
    /// A section of this torsion modulus, m³: τ = T / W_t.
    Modulus(f64),
}

/// The largest von Mises stress over the stations of member `m` of `solver`'s last
/// solution, Pa.
pub fn von_mises(solver: &Solver, m: usize, shear: Shear) -> f64 {
    let member = &solver.structure().members[m];
    let w = solver.state().member_forces[m];
    let [stations] = stations_lanes([&member.rod], STATIONS, &[w]);
    let (hy, hz) = member.half_extent;
    let s = &member.section;
    stations
        .iter()
        .map(|st| {
            let sigma = st.force_local.x.abs() / s.area
                + st.moment_local.y.abs() * hz / s.iy
                + st.moment_local.z.abs() * hy / s.iz;
            let torque = st.moment_local.x.abs();
            let tau = match shear {
                Shear::ThinStrip(t) => torque * t / s.j,
                Shear::Modulus(wt) => torque / wt,
            };
            (sigma * sigma + 3.0 * tau * tau).sqrt()
        })
        .fold(0.0, f64::max)
}
