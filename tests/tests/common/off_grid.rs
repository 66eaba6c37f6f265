//! The crate's inverse against the full flexure model at random poses of the workspace
//! box that neither a map's fit nor its checks saw, each solved by a fresh reference
//! inverse analysis from the undeformed state (not warm-started along any tour).

use flexfit_fitter::nominal::Nominal;
use flexfit_fitter::nominal::set_point_map::SetPointMapFit;
use flexfit_fitter::nominal::set_point_map::choice::crate_inverse;
use flexfit_generated::Pose;
use flexfit_reference::geometry::Geometry;
use flexfit_reference::mechanism::Inverse;
use flexfit_reference::solve::SolverOptions;

/// Random poses per check.
pub const OFF_GRID: usize = 12;

/// The worst |crate − reference| over the six arms at [`OFF_GRID`] random poses of
/// `g`'s box (a seed of the tests' own, xorshift), m: the crate's inverse is `map`
/// inside the box over `nominal`'s first-order strut.
pub fn off_grid_error(g: &Geometry, nominal: &Nominal, map: &SetPointMapFit) -> f64 {
    let half = g.workspace().half_ranges();
    let mut state = 0x2545_f491_4f6c_dd1du64;
    let mut worst = 0.0f64;
    for _ in 0..OFF_GRID {
        let p: [f64; 6] = core::array::from_fn(|k| {
            state ^= state << 13;
            state ^= state >> 7;
            state ^= state << 17;
            half[k] * (2.0 * (state >> 11) as f64 / (1u64 << 53) as f64 - 1.0)
        });
        let mut fresh = Inverse::new(g, SolverOptions::default()).expect("the arms build");
        let r = fresh.solve(&p).expect("the reference solves").actuators;
        let got = crate_inverse(
            &nominal.manipulator,
            nominal,
            Some(map),
            &Pose::from_array(p),
        )
        .expect("the map evaluates");
        for i in 0..6 {
            worst = worst.max((got[i] - r[i]).abs());
        }
    }
    worst
}
