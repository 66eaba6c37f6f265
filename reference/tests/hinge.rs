//! The TFCH model against the classic cross-spring pivot results (Wittrick; Haringx):
//! rotational stiffness 2EI/L for a 90° midpoint crossing, pivot shift Lθ²/(6√2) along
//! the symmetry axis, and no second-order shift with the crossing at about 12.7 % of the
//! leaf length. These formulas are small-angle limits; the tests use small angles only.

mod common;

use common::{assert_midpoint_crossing, reference};
use flexfit_reference::geometry::{Geometry, HingeAxis};
use flexfit_reference::hinge::HingeModel;
use flexfit_reference::solve::SolverOptions;

fn with_fraction(f: f64) -> Geometry {
    let mut spec = reference().spec().clone();
    spec.hinge.get_mut("tfch").unwrap().crossing_fraction = f;
    Geometry::new(spec).unwrap()
}

#[test]
fn midpoint_crossing_has_stiffness_2ei_over_l_and_shifts_by_l_theta2_over_6_root2() {
    let g = reference();
    let spec = g.hinge("tfch").unwrap();
    let e = g.material().youngs_modulus;
    // one diagonal: the 10 mm centre leaf, or the two 5 mm outer leaves
    let ei = e * spec.centre_width.unwrap() * spec.thickness.powi(3) / 12.0;
    let s = assert_midpoint_crossing(&g, "tfch", ei);
    // mirror symmetry about the hinge mid-plane: no out-of-plane motion, no parasitic rotation
    assert!(s.eps[0].abs() < 1e-15);
    assert!(
        s.parasitic.iter().all(|p| p.abs() < 1e-12),
        "{:?}",
        s.parasitic
    );
}

#[test]
fn crossing_at_12_7_percent_removes_the_second_order_shift() {
    let at_fraction = |f: f64| {
        HingeModel::build(
            &with_fraction(f),
            "tfch",
            HingeAxis::X,
            SolverOptions::default(),
        )
        .unwrap()
        .solve_at(0.02)
        .unwrap()
    };
    let mid = at_fraction(0.5);
    let low = at_fraction(0.127);
    assert!(
        low.eps[2].abs() < 0.01 * mid.eps[2].abs(),
        "{} vs {}",
        low.eps[2],
        mid.eps[2]
    );
}

#[test]
fn y_hinge_is_the_x_hinge_turned_by_90_degrees_about_the_arm() {
    let g = reference();
    let mut hx = HingeModel::build(&g, "tfch", HingeAxis::X, SolverOptions::default()).unwrap();
    let mut hy = HingeModel::build(&g, "tfch", HingeAxis::Y, SolverOptions::default()).unwrap();
    for theta in [0.1, 0.2, 0.349] {
        let sx = hx.solve_at(theta).unwrap();
        let sy = hy.solve_at(theta).unwrap();
        // Rz(+90°): hinge y → arm −x
        assert!((sy.eps[0] + sx.eps[1]).abs() < 1e-15, "{theta}");
        assert!((sy.eps[2] - sx.eps[2]).abs() < 1e-15);
        assert!((sy.moment - sx.moment).abs() < 1e-12 * sx.moment.abs());
    }
}

#[test]
fn large_angle_sweep_is_converged_in_the_discretisation() {
    let g = reference();
    let coarse = SolverOptions::default();
    let fine = SolverOptions {
        initial_segments: 16,
        ..SolverOptions::default()
    };
    let mut a = HingeModel::build(&g, "tfch", HingeAxis::X, coarse).unwrap();
    let mut b = HingeModel::build(&g, "tfch", HingeAxis::X, fine).unwrap();
    let theta = 0.3490658503988659;
    let sa = a.solve_at(theta).unwrap();
    let sb = b.solve_at(theta).unwrap();
    let l = a.leaf_length;
    for k in 0..3 {
        assert!(
            (sa.eps[k] - sb.eps[k]).abs() < 1e-10 * l,
            "component {k}: {} vs {}",
            sa.eps[k],
            sb.eps[k]
        );
    }
    assert!((sa.moment - sb.moment).abs() < 1e-9 * sb.moment.abs());
}
