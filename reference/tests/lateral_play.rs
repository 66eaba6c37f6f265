//! Lateral play of an actuator's slider, with the full flexure model: a few µm of play
//! perpendicular to the slide changes the arm's set-point by nanometres (second order)
//! when the arm is parallel to its slide, and by δ·tan β (first order) when the arm is
//! inclined by β to it, so it cannot explain the paper's ~20 µm of hysteresis.
//!
//! What is modelled. Arm 1 of `geometry/reference.toml` (actuator first, then TFCH1 (x),
//! TFCH2 (y), the torsion link, TFCH3 (x), TFCH4 (y)). Its slider is held by the
//! inverse analysis in its slide frame R_1' (the two cross-slide translations and the
//! three rotations), free along the slide. Lateral play is a displacement δ of that
//! slider across the slide, along the slide frame's x, with the mirror held at the
//! neutral pose; the set-point change is then the slider's travel along the slide.
//!
//! Why not through `base`: an explicit `[[arms]] base` moves the whole arm, because the
//! mechanism builds every member at `base_nominal + R_i·p`, the last hinge's clamp on the
//! mirror included. The arm is then rebuilt unstressed in a shifted place (its mirror
//! clamp shifted with it), and the neutral-pose set-point is exactly 0: a different
//! mechanism, not play. (The first test shows this.) The inverse analysis has no input
//! for the slider's cross-slide position, but its arms decouple (each is solved alone
//! against the prescribed mirror) and the statics are translation invariant (no
//! gravity), so the slider displaced by +δ·e⊥ against a fixed mirror is exactly arm 1
//! against the mirror translated by −δ·e⊥. That is what the tests solve; only arm 1's
//! set-point is read. The inclined arm is the geometry with `mount_ry = β` (edited in the
//! spec and validated): the slide axis turns by β about the arm's y, the arm's
//! structure stays along z_1.
//!
//! The closed form. The slider, TFCH1 and TFCH2 below their pivots translate with the
//! slider (it cannot rotate); the mirror and TFCH4 above its pivot are fixed. A play
//! along x_1 bends only the y-hinges (TFCH2, TFCH4, about y_1); the x-hinges and the
//! torsion link stay straight by symmetry. So the rigid body between the two y-hinge
//! pivots (TFCH2's at z = 22.25 mm, TFCH4's at 64.25 mm) tilts, and its length
//! L_p = 42 mm between those pivots is kept: with u = z_1 the arm's axis, s the slide
//! axis, e⊥ the play direction (s·u = cos β, e⊥·u = −sin β, s ⊥ e⊥), the travel t solves
//! |L_p u − t s − δ e⊥| = L_p, i.e. t² − 2 L_p cos β · t + 2 L_p δ sin β + δ² = 0:
//! t = L_p cos β − √(L_p² cos² β − 2 L_p δ sin β − δ²) ≈ δ tan β + δ²/(2 L_p cos³ β);
//! for β = 0, t = L_p − √(L_p² − δ²) ≈ δ²/(2 L_p). The flexures' own pivot shift under
//! bending (second order in the angle δ/L_p) is what the full model adds: it makes the
//! parallel arm's change about 15 % smaller than δ²/(2 L_p) (the test bounds it by the
//! rigid link's value and checks the δ² scaling; the 15 % is not derived here).

mod common;

use common::reference;
use flexfit_reference::geometry::{Geometry, HingeAxis};
use flexfit_reference::mechanism::Inverse;
use flexfit_reference::solve::SolverOptions;
use nalgebra::Vector3;

/// Plays δ (m) tested, 5, 10 and 20 µm.
const PLAYS: [f64; 3] = [5e-6, 10e-6, 20e-6];

/// Inclination of the arm to its slide for the first-order case, rad (the doc's 48 mrad).
const BETA: f64 = 48e-3;

/// The pivot-to-pivot lever L_p of arm 1 (m): between the pivots of its two y-hinges,
/// the hinges a play along x_1 bends, from the validated layout.
fn y_hinge_lever(g: &Geometry) -> f64 {
    let pivots: Vec<f64> = g
        .arm_layout(0)
        .hinges
        .iter()
        .filter(|h| h.axis == HingeAxis::Y)
        .map(|h| h.pivot_z)
        .collect();
    assert_eq!(pivots.len(), 2, "arm 1 has two y-hinges");
    pivots[1] - pivots[0]
}

/// Arm 1's set-point (m) with its slider displaced by `delta` (m) along the slide
/// frame's x (R_1' e_x) against the neutral mirror: the mirror translated by −δ·e⊥.
fn played_set_point(inv: &mut Inverse, g: &Geometry, delta: f64) -> f64 {
    let e_perp: Vector3<f64> = g.arms()[0].base_rotation.column(0).into_owned();
    let t = -delta * e_perp;
    let r = inv.solve(&[t.x, t.y, t.z, 0.0, 0.0, 0.0]).unwrap();
    r.actuators[0]
}

/// The exact rigid-link travel t (m) for play δ and inclination β (module doc).
fn rigid_link_travel(lever: f64, beta: f64, delta: f64) -> f64 {
    let c = lever * beta.cos();
    c - (c * c - 2.0 * lever * delta * beta.sin() - delta * delta).sqrt()
}

#[test]
fn an_explicit_base_offset_moves_the_whole_arm_so_the_neutral_set_point_stays_zero() {
    let g = reference();
    let mut spec = g.spec().clone();
    let a = &g.arms()[0];
    let moved = a.base_nominal + 10e-6 * a.x();
    spec.arms[0].base = Some([moved.x, moved.y, moved.z]);
    let shifted = Geometry::new(spec).unwrap();
    assert_eq!(shifted.arms()[0].base_nominal, moved);
    let r = Inverse::new(&shifted, SolverOptions::default())
        .unwrap()
        .solve(&[0.0; 6])
        .unwrap();
    // rebuilt unstressed where it is: no travel, whatever the offset
    assert_eq!(r.actuators[0], 0.0);
}

#[test]
fn lateral_play_of_an_arm_parallel_to_its_slide_is_second_order() {
    let g = reference();
    let lever = y_hinge_lever(&g);
    assert!((lever - 42e-3).abs() < 1e-12, "L_p = {lever}");
    let mut inv = Inverse::new(&g, SolverOptions::default()).unwrap();
    let mut changes = [0.0; 3];
    for (k, &delta) in PLAYS.iter().enumerate() {
        let model = played_set_point(&mut inv, &g, delta);
        let exact = rigid_link_travel(lever, 0.0, delta);
        let approx = delta * delta / (2.0 * lever);
        eprintln!(
            "lateral play δ = {:.0} µm, arm parallel to its slide: model {:.4} nm, \
             L_p − √(L_p² − δ²) = {:.4} nm, δ²/2L_p = {:.4} nm (L_p = {:.2} mm)",
            delta * 1e6,
            model * 1e9,
            exact * 1e9,
            approx * 1e9,
            lever * 1e3
        );
        // The full model's change is about 15 % below the rigid link's (the flexures'
        // own pivot shift under bending, not derived here): it is bounded by the rigid
        // link's, not within 10 % of it.
        assert!(
            model > 0.0 && model < exact,
            "δ = {delta}: model {model} vs rigid link {exact}"
        );
        // the other sign of the play gives the same change (even in δ)
        let mirrored = played_set_point(&mut inv, &g, -delta);
        assert!(
            ((mirrored - model) / model).abs() < 1e-2,
            "δ = ±{delta}: {model} vs {mirrored}"
        );
        changes[k] = model;
    }
    let ratio = changes[2] / changes[1];
    eprintln!("lateral play: change at 20 µm / change at 10 µm = {ratio:.4} (δ² scaling: 4)");
    assert!((ratio / 4.0 - 1.0).abs() < 0.05, "ratio {ratio}");
    let ratio = changes[1] / changes[0];
    assert!((ratio / 4.0 - 1.0).abs() < 0.05, "ratio 10/5 µm {ratio}");
    eprintln!("lateral play: change at 10 µm / change at 5 µm = {ratio:.4}");
}

#[test]
fn lateral_play_of_an_arm_inclined_to_its_slide_is_first_order_delta_tan_beta() {
    let g = reference();
    let lever = y_hinge_lever(&g);
    let mut spec = g.spec().clone();
    spec.arms[0].mount_ry = BETA;
    let inclined = Geometry::new(spec).unwrap();
    // the slide axis makes β with the arm's axis z_1
    let cos = inclined.arms()[0]
        .base_rotation
        .column(2)
        .dot(&inclined.arms()[0].z());
    assert!((cos - BETA.cos()).abs() < 1e-15);
    let mut inv = Inverse::new(&inclined, SolverOptions::default()).unwrap();
    for &delta in &PLAYS {
        let plus = played_set_point(&mut inv, &inclined, delta);
        let minus = played_set_point(&mut inv, &inclined, -delta);
        let first_order = delta * BETA.tan();
        let exact = rigid_link_travel(lever, BETA, delta);
        // the odd part is the first-order term (the δ² part cancels)
        let odd = 0.5 * (plus - minus);
        eprintln!(
            "lateral play δ = {:.0} µm, arm inclined by {:.0} mrad: model {:.2} nm (−δ: {:.2} nm), \
             rigid link {:.2} nm, δ·tan β = {:.2} nm",
            delta * 1e6,
            BETA * 1e3,
            plus * 1e9,
            minus * 1e9,
            exact * 1e9,
            first_order * 1e9
        );
        assert!(
            ((odd - first_order) / first_order).abs() < 0.01,
            "δ = {delta}: odd part {odd} vs δ tan β {first_order}"
        );
        assert!(
            ((plus - exact) / exact).abs() < 0.01,
            "δ = {delta}: model {plus} vs rigid link {exact}"
        );
    }
}
