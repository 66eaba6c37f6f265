//! The two-leaf cross-spring pivot against the classic closed forms (Wittrick 1948,
//! Haringx 1949), which hold for small angles and no load.
//!
//! Stiffness. Each leaf, of length L and bending stiffness EI, is clamped to the base at
//! s = 0 and to the moving clamp at s = L; the pivot lies on it at s = fL. A rotation θ
//! of the moving clamp about the pivot moves the leaf's end by v = (1 − f)Lθ normal to
//! the leaf (to first order it does not stretch it) and turns it by φ = θ. The
//! clamped-clamped beam's end loads are F = (EI/L³)(12v − 6Lφ) and M = (EI/L²)(−6v +
//! 4Lφ); their moment about the pivot, M + F(1 − f)L, is (EI/L)(12f² − 12f + 4)θ. With
//! the crossing at the middle (f = ½) each leaf contributes EI/L, the pivot 2EI/L, for
//! any crossing angle.
//!
//! Centre shift. For a 90° midpoint crossing the moving clamp's material point at the
//! pivot moves by Lθ²/(6√2) along the symmetry axis (the arm's z) to second order
//! (Haringx), the same planar kinematics as the TFCH's, whose test checks the same
//! formula: the two leaves' centre lines are the TFCH's diagonals.

mod common;

use common::{assert_midpoint_crossing, reference};
use flexfit_reference::geometry::{Geometry, HingeAxis};
use flexfit_reference::hinge::HingeModel;
use flexfit_reference::solve::SolverOptions;
use std::path::PathBuf;

fn cross_spring() -> Geometry {
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../geometry/cross-spring.toml");
    Geometry::from_path(&path).unwrap_or_else(|e| panic!("{e}"))
}

#[test]
fn midpoint_cross_spring_has_stiffness_2ei_over_l_and_the_haringx_shift() {
    let g = cross_spring();
    let spec = g.hinge("cs").unwrap();
    let e = g.material().youngs_modulus;
    let ei = e * spec.width.unwrap() * spec.thickness.powi(3) / 12.0;
    assert_midpoint_crossing(&g, "cs", ei);
}

#[test]
fn off_middle_crossing_follows_the_wittrick_stiffness() {
    // f = 0.3: each leaf (EI/L)(12f² − 12f + 4) = 1.48 EI/L
    let mut spec = cross_spring().into_spec();
    spec.hinge.get_mut("cs").unwrap().crossing_fraction = 0.3;
    let g = Geometry::new(spec).unwrap();
    let h = g.hinge("cs").unwrap();
    let ei = g.material().youngs_modulus * h.width.unwrap() * h.thickness.powi(3) / 12.0;
    let l = h.leaf_length();
    let f: f64 = 0.3;
    let expect = 2.0 * ei / l * (12.0 * f * f - 12.0 * f + 4.0);
    let mut hinge = HingeModel::build(&g, "cs", HingeAxis::X, SolverOptions::default()).unwrap();
    let theta = 0.005;
    let k = hinge.solve_at(theta).unwrap().moment / theta;
    assert!((k / expect - 1.0).abs() < 3e-3, "stiffness {k} vs {expect}");
}

#[test]
fn cross_spring_sweep_shows_a_parasitic_rotation_the_tfch_does_not() {
    let g = cross_spring();
    let range = g.fit().range;
    let mut cs = HingeModel::build(&g, "cs", HingeAxis::X, SolverOptions::default()).unwrap();
    let r = reference();
    let mut tfch = HingeModel::build(&r, "tfch", HingeAxis::X, SolverOptions::default()).unwrap();
    let mut worst = [0.0f64; 2];
    let mut worst_eps = [0.0f64; 3];
    let mut worst_stress = 0.0f64;
    for k in 1..=10 {
        let theta = range * k as f64 / 10.0;
        for th in [theta, -theta] {
            let s = cs.solve_at(th).unwrap();
            for (w, p) in worst.iter_mut().zip(s.parasitic) {
                *w = w.max(p.abs());
            }
            for (w, e) in worst_eps.iter_mut().zip(s.eps) {
                *w = w.max(e.abs());
            }
            worst_stress = worst_stress.max(s.stress);
        }
        let t = tfch.solve_at(theta).unwrap();
        assert!(
            t.parasitic.iter().all(|p| p.abs() < 1e-12),
            "{:?}",
            t.parasitic
        );
    }
    eprintln!(
        "cross-spring sweep over ±{range} rad: parasitic rotation about y {:.3e} rad, about z {:.3e} rad; centre shift |x| {:.3e} m, |y| {:.3e} m, |z| {:.3e} m; peak leaf stress {:.1} MPa",
        worst[0],
        worst[1],
        worst_eps[0],
        worst_eps[1],
        worst_eps[2],
        worst_stress * 1e-6
    );
    // the two-leaf pivot is not mirror-symmetric about its mid-plane: some parasitic
    // rotation, far above the TFCH's round-off
    assert!(worst[0].max(worst[1]) > 1e-9, "{worst:?}");
}
