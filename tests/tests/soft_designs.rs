//! Designs around the reference whose leaves are thinner or whose torsion link is stiffer
//! than the reference's, where the improved model's load correction misses the accuracy
//! goal against the full flexure model: the generator fits the crate's set-point map to
//! the full flexure model instead, and refuses a design whose leaves buckle in the
//! workspace. The reference's set-points are solved here by `compare` on the grid (the
//! generator checked its map there too) and by a fresh inverse analysis at random poses
//! of the test's own, which neither the map's fit nor its checks saw.

use flexfit_fitter::compare::{candidates, compare};
use flexfit_fitter::nominal::set_point_map::choice::{
    BUCKLING_WARNING, ChoiceError, MapSource, choose, crate_inverse,
};
use flexfit_fitter::nominal::set_point_map::flexure_model::FLEXURE_MODEL_GOAL;
use flexfit_fitter::nominal::{Constants, ModelKind, Nominal, build};
use flexfit_generated::Pose;
use flexfit_reference::geometry::Geometry;

#[path = "common/off_grid.rs"]
mod off_grid;
use off_grid::{OFF_GRID, off_grid_error};

const REFERENCE: &str = include_str!("../../geometry/reference.toml");

/// The reference design with leaves `thickness` (m) thick and the torsion link's J
/// `factor` times the reference's.
fn design(thickness: f64, factor: f64) -> (Geometry, String) {
    let text = REFERENCE
        .replace(
            "thickness = 1.0e-4 ",
            &format!("thickness = {thickness:e} "),
        )
        .replace("j = 7.2e-14 ", &format!("j = {:e} ", 7.2e-14 * factor));
    assert_ne!(
        text, REFERENCE,
        "the keys to vary are in the reference file"
    );
    let name = format!("{:.0} µm leaves, J × {factor}", thickness * 1e6);
    (
        Geometry::from_str(&text, &name).expect("a valid design"),
        name,
    )
}

fn loaded(g: &Geometry) -> Nominal {
    build(g, 0, ModelKind::ImprovedDhLoad, Constants::Fit, None, false)
        .expect("the improved model with its load correction")
}

/// The design meets the goal with the map the generator fits to its full flexure model,
/// at every pose of the comparison grid, where its improved model with its load
/// correction does not.
fn meets_the_goal(thickness: f64, factor: f64) {
    let (g, name) = design(thickness, factor);
    let nominal = loaded(&g);
    let models = vec![("improved-dh+load".to_string(), nominal.clone())];
    let c = compare(&g, &candidates(&models)).expect("the grid solves");
    let improved = c.models[0].all.max;
    let choice = choose(&g, &nominal, None).expect("the generator writes this design");
    assert_eq!(choice.source, MapSource::FlexureModel, "{name}");
    let map = choice.search.map.as_ref().expect("a map");
    let mut worst = 0.0f64;
    for (p, r) in c.poses.iter().zip(&c.reference) {
        let pose = Pose::from_array(*p);
        let got = crate_inverse(&nominal.manipulator, &nominal, Some(map), &pose)
            .expect("the map evaluates");
        for i in 0..6 {
            worst = worst.max((got[i] - r[i]).abs());
        }
    }
    eprintln!(
        "{name}: improved-dh+load {:.1} nm, the map of the full flexure model ({} terms per arm) {:.1} nm over the grid, {:.1} nm with its unseen checks",
        improved * 1e9,
        map.coefficients.len(),
        worst * 1e9,
        choice.flexure_error * 1e9
    );
    assert!(
        improved > FLEXURE_MODEL_GOAL,
        "{name}: {:.1} nm",
        improved * 1e9
    );
    assert!(worst <= FLEXURE_MODEL_GOAL, "{name}: {:.1} nm", worst * 1e9);
    // poses neither the fit nor its checks saw, each solved by a fresh inverse analysis
    // from the undeformed state (not warm-started along the generator's tour)
    let off = off_grid_error(&g, &nominal, map);
    eprintln!(
        "{name}: {:.1} nm at {OFF_GRID} poses off the grid",
        off * 1e9
    );
    assert!(off <= FLEXURE_MODEL_GOAL, "{name}: {:.1} nm", off * 1e9);
}

#[test]
fn thin_leaves_under_a_soft_link_meet_the_goal() {
    meets_the_goal(5.0e-5, 0.3);
}

#[test]
fn a_three_times_stiffer_link_meets_the_goal() {
    meets_the_goal(1.0e-4, 3.0);
}

/// 50 µm leaves under the reference's link: the most compressed leaf carries more than
/// its sidesway buckling load at the corners of the workspace, where no polynomial
/// follows the set-points; the generator refuses the design and says why and by how
/// much, with the flag that writes it anyway.
#[test]
fn thin_leaves_that_buckle_are_refused_with_the_reason() {
    let (g, name) = design(5.0e-5, 1.0);
    let nominal = loaded(&g);
    let err = choose(&g, &nominal, None).expect_err("the design is refused");
    let message = err.to_string();
    eprintln!("{name}: {message}");
    let ChoiceError::Misses(miss) = err else {
        panic!("{name}: not a miss: {message}");
    };
    assert!(miss.improved_error > FLEXURE_MODEL_GOAL);
    let (flexure, _) = miss.flexure_error.expect("a map was tried");
    assert!(flexure > FLEXURE_MODEL_GOAL);
    // the compression is the solver's own measure, but the threshold is physics: a leaf
    // past π²EI/L² buckles on its own
    let c = miss.compression.expect("the compression is measured");
    assert!(c.ratio > 1.0, "{}", c.ratio);
    assert!(c.ratio >= BUCKLING_WARNING);
    for part in [
        "no smooth function of the pose",
        "--accept-error",
        "µm off the full flexure model",
    ] {
        assert!(message.contains(part), "{part}: {message}");
    }
}
