//! Lateral play of an actuator (its output displaced perpendicular to the arm) changes
//! the arm's effective length only to second order at the neutral pose: a rigid link
//! of pivot-to-pivot length L_p between the two y-hinges, tilted by δ / L_p, shortens
//! by L_p − √(L_p² − δ²) ≈ δ² / 2L_p; an arm already inclined by β changes by
//! ≈ δ · tan β. The full flexure model with the base of arm 1 offset along its x_1
//! shows it, so lateral play in the slider bearings cannot explain the paper's 20 µm of
//! hysteresis: lost motion along the arm can.

mod common;

use common::reference;
use flexfit_reference::geometry::Geometry;
use flexfit_reference::mechanism::Inverse;
use flexfit_reference::solve::SolverOptions;

/// Arm 1's set-point (m) at the neutral pose with its base at p_1 − L z_1 + `offset` x_1.
fn set_point_with_lateral_offset(offset: f64) -> f64 {
    let g = reference();
    let mut spec = g.spec().clone();
    let (l, arm) = (g.arm_length(), &g.arms()[0]);
    let (p, z, x) = (arm.attachment, arm.z(), arm.x());
    spec.arms[0].base = Some(std::array::from_fn(|k| p[k] - l * z[k] + offset * x[k]));
    let g = Geometry::new(spec).expect("the geometry with arm 1's base offset");
    let mut inverse = Inverse::new(&g, SolverOptions::default()).expect("the inverse analysis");
    inverse
        .solve(&[0.0; 6])
        .expect("the neutral pose")
        .actuators[0]
}

/// The pivot-to-pivot length of the rigid link that a displacement along x_1 tilts
/// (the arm's two y-hinges, rotating about y_1), m.
fn pivot_length() -> f64 {
    let h = reference().arm_hinges().clone();
    let ys: Vec<f64> = h
        .iter()
        .filter(|h| h.axis == flexfit_reference::geometry::HingeAxis::Y)
        .map(|h| h.pivot_z)
        .collect();
    assert_eq!(ys.len(), 2);
    ys[1] - ys[0]
}

/// A rigid link of length `lp` whose lower end is displaced laterally from `from` to
/// `to` (m) with the upper end held: how much longer the actuator must reach, m.
fn rigid_link_change(lp: f64, from: f64, to: f64) -> f64 {
    (lp * lp - from * from).sqrt() - (lp * lp - to * to).sqrt()
}

#[test]
fn lateral_play_changes_the_length_by_delta_squared_over_2l_at_the_neutral_pose() {
    let (lp, l) = (pivot_length(), reference().arm_length());
    let r0 = set_point_with_lateral_offset(0.0);
    assert!(r0.abs() < 1e-12, "no offset, no travel: {r0}");
    // a large offset, to see the second-order change well above the solver's 0.1 nm
    let delta = 0.5e-3;
    let r = set_point_with_lateral_offset(delta) - r0;
    let rigid = rigid_link_change(lp, 0.0, delta);
    let half = delta * delta / (2.0 * l);
    eprintln!(
        "δ = {:.1} µm: Δr = {:.4} µm; rigid link L_p = {:.3} mm: {:.4} µm; δ²/2L (L = {:.1} mm): {:.4} µm",
        delta * 1e6,
        r * 1e6,
        lp * 1e3,
        rigid * 1e6,
        l * 1e3,
        half * 1e6
    );
    // the sign: the tilted link is shorter along z_1, so the actuator reaches further
    assert!(r > 0.0);
    assert!((r / rigid - 1.0).abs() < 0.05, "{r} vs {rigid}");
    // second order: the opposite offset gives the same, twice the offset four times
    let r_neg = set_point_with_lateral_offset(-delta) - r0;
    assert!((r_neg / r - 1.0).abs() < 0.02, "{r_neg} vs {r}");
    // the paper's scale: 20 µm of lateral play moves the output by nanometres
    let small = set_point_with_lateral_offset(20e-6) - r0;
    eprintln!(
        "δ = 20 µm: Δr = {:.3e} m (δ²/2L = {:.3e} m)",
        small,
        20e-6f64.powi(2) / (2.0 * l)
    );
    assert!(small.abs() < 1e-8, "{small}");
}

#[test]
fn lateral_play_of_an_inclined_arm_changes_the_length_by_delta_tan_beta() {
    let lp = pivot_length();
    // an arm inclined by β between its pivots: its base 2 mm off the straight line
    let s0 = 2e-3;
    let beta = (s0 / lp).asin();
    let r_inclined = set_point_with_lateral_offset(s0);
    let delta = 20e-6;
    let up = set_point_with_lateral_offset(s0 + delta) - r_inclined;
    let down = set_point_with_lateral_offset(s0 - delta) - r_inclined;
    let first_order = delta * beta.tan();
    eprintln!(
        "β = {:.2} mrad, δ = ±20 µm: Δr = {:.4} / {:.4} µm; δ·tan β = {:.4} µm; rigid link {:.4} µm",
        beta * 1e3,
        up * 1e6,
        down * 1e6,
        first_order * 1e6,
        rigid_link_change(lp, s0, s0 + delta) * 1e6
    );
    // first order in δ: opposite offsets, opposite changes of the size δ · tan β
    assert!(
        (up / first_order - 1.0).abs() < 0.05,
        "{up} vs {first_order}"
    );
    assert!(
        (-down / first_order - 1.0).abs() < 0.05,
        "{down} vs {first_order}"
    );
    // still far below the paper's 20 µm: under a micrometre for β ≈ 40 mrad
    assert!(up.abs() < 1e-6);
}
