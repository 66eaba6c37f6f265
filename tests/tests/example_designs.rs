//! The example designs shipped beside the reference mount, against their own full flexure
//! model: the flexure Gough–Stewart hexapod (`geometry/hexapod.toml`, actuators inside
//! the struts, so every arm takes the kinematics' general path) and the cross-spring
//! mount (`geometry/cross-spring.toml`, two-leaf pivots with a parasitic rotation, which
//! sends its improved model to the general path) must meet the accuracy goal over the
//! comparison grid, as the reference design does: the hexapod with the improved model
//! and its load correction, the cross-spring mount with the set-point map the generator
//! fits to its full flexure model (its load correction's polynomial falls short at the
//! rotation corners, see its test). The errors are set-point differences against the
//! reference solver's inverse analysis, an independent computation.

use flexfit_fitter::compare::{PoseKind, candidates, compare};
use flexfit_fitter::diagnostics::elastic::{ElasticChain, Response};
use flexfit_fitter::nominal::set_point_map::choice::{MapSource, choose, crate_inverse};
use flexfit_fitter::nominal::{Constants, ModelKind, Nominal, build};
use flexfit_generated::{Model, Pose};
use flexfit_reference::geometry::Geometry;
use flexfit_reference::geometry::GeometryFile;

#[path = "common/off_grid.rs"]
mod off_grid;
use off_grid::{OFF_GRID, off_grid_error};

/// The accuracy goal of the improved model with its corrections, m.
const GOAL: f64 = 0.3e-6;

#[test]
fn the_hexapod_meets_the_accuracy_goal_over_its_workspace() {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../geometry/hexapod.toml");
    let file = GeometryFile::read(path).expect("the hexapod loads");
    let g = &file.geometry;
    let nominal = build(
        g,
        file.hash,
        ModelKind::ImprovedDhLoad,
        Constants::Fit,
        None,
        false,
    )
    .expect("the hexapod's model is fitted");
    for arm in &nominal.manipulator.arms {
        assert_eq!(arm.sequence.actuator(), 2, "the actuator in the strut");
    }
    let models = vec![("improved-dh+load".to_string(), nominal)];
    let c = compare(g, &candidates(&models)).expect("the comparison runs");
    let m = &c.models[0];
    eprintln!(
        "hexapod, {} poses: improved-dh+load max {:.3} nm (translations {:.3} nm, rotations {:.3} nm), mean {:.3} nm; stroke {:?} µm",
        c.poses.len(),
        m.all.max * 1e9,
        m.translations.max * 1e9,
        m.rotations.max * 1e9,
        m.all.mean * 1e9,
        c.stroke.map(|s| (s * 1e6 * 1e3).round() / 1e3)
    );
    assert_eq!(m.failures, 0, "every grid pose solves");
    assert!(m.all.max <= GOAL, "max error {:.1} nm", m.all.max * 1e9);
    // the struts do move: the goal is not met trivially
    assert!(c.stroke.iter().all(|s| *s > 0.5e-3), "{:?}", c.stroke);
}

fn model(g: &Geometry, hash: u64, kind: ModelKind) -> Nominal {
    build(g, hash, kind, Constants::Fit, None, false).expect("the model is fitted")
}

/// The cross-spring mount: its pivots' parasitic rotation is fitted and modelled, and the
/// improved model with its load correction meets the goal over the translations. At the
/// rotation corners it does not (0.34 µm): what is left there is the load correction's
/// polynomial, not the chain. The elastic chain (the improved chain whose hinges and
/// torsion link each answer the arm's wrench with their own full reference model, an
/// independent computation) reaches the 54-member model to a few nm at the worst corner,
/// while the polynomial's residual on its own samples is ~0.6 µm. So the generator fits
/// the crate's set-point map to the full flexure model itself, which meets the goal at
/// every pose of the grid.
#[test]
fn the_cross_spring_mount_meets_the_goal_with_a_map_of_its_flexure_model() {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../geometry/cross-spring.toml");
    let file = GeometryFile::read(path).expect("the cross-spring mount loads");
    let g = &file.geometry;
    let kinds = [
        ("first-order", ModelKind::FirstOrder),
        ("basic-dh", ModelKind::BasicDh),
        ("improved-dh", ModelKind::ImprovedDh),
        ("improved-dh+load", ModelKind::ImprovedDhLoad),
    ];
    let models: Vec<(String, Nominal)> = kinds
        .iter()
        .map(|(name, kind)| (name.to_string(), model(g, file.hash, *kind)))
        .collect();
    let improved = &models[3].1.manipulator;
    // every hinge carries the parasitic rotation its sweep shows, and so the improved
    // model takes the general path
    assert!(
        improved
            .arms
            .iter()
            .all(|a| a.hinges.iter().all(|h| !h.parasitic.is_none()))
    );
    assert!(!improved.takes_specialised_path(Model::ImprovedDh));
    let c = compare(g, &candidates(&models)).expect("the comparison runs");
    eprintln!(
        "cross-spring, {} poses; translations / rotation corners, µm:",
        c.poses.len()
    );
    for m in &c.models {
        eprintln!(
            "  {:<17} {:.4} / {:.4}",
            m.model,
            m.translations.max * 1e6,
            m.rotations.max * 1e6
        );
    }
    let m = &c.models[3];
    assert_eq!(m.failures, 0, "every grid pose solves");
    assert!(c.stroke.iter().all(|s| *s > 0.5e-3), "{:?}", c.stroke);
    let worst = |k: usize| {
        m.per_pose[k]
            .expect("solved")
            .iter()
            .fold(0.0f64, |a, v| a.max(*v))
    };
    for (k, kind) in c.kinds.iter().enumerate() {
        if *kind == PoseKind::Translation {
            assert!(
                worst(k) <= GOAL,
                "pose {k} {:?}: {:.1} nm",
                c.poses[k],
                worst(k) * 1e9
            );
        }
    }
    // the worst corner: the chain with exact element responses is within 20 nm of the
    // reference on every arm, so the improved model's remaining error there is the load
    // correction's fit
    let k = (0..c.poses.len())
        .max_by(|a, b| worst(*a).total_cmp(&worst(*b)))
        .expect("a grid");
    let plain = &models[2].1.manipulator;
    let pose = Pose::from_array(c.poses[k]);
    let s = plain
        .inverse_with_stats(Model::ImprovedDh, &pose)
        .expect("solves");
    let mut elastic = ElasticChain::new(g).expect("the elements build");
    let mut chain_error = 0.0f64;
    for i in 0..6 {
        let r = elastic
            .setpoint(&plain.arms[i], &s.joints[i], Response::Exact)
            .expect("the elastic chain settles");
        chain_error = chain_error.max((r - c.reference[k][i]).abs());
    }
    eprintln!(
        "worst pose {k} {:?}: improved-dh+load {:.1} nm, elastic chain {:.1} nm",
        c.poses[k],
        worst(k) * 1e9,
        chain_error * 1e9
    );
    assert!(chain_error <= 20e-9, "{:.1} nm", chain_error * 1e9);

    // the generator's choice: the improved model's map misses the goal, so the map is
    // fitted to the full flexure model; at every pose of the grid the crate's inverse
    // (that map inside the box) is within the goal of the reference's set-points, which
    // this comparison solved on its own
    let choice = choose(g, &models[3].1, None).expect("the generator writes this design");
    assert_eq!(choice.source, MapSource::FlexureModel);
    assert!(
        choice.improved_error > GOAL,
        "{:.1} nm",
        choice.improved_error * 1e9
    );
    let map = choice.search.map.as_ref().expect("a map");
    let mut map_error = 0.0f64;
    for (p, r) in c.poses.iter().zip(&c.reference) {
        let got = crate_inverse(improved, &models[3].1, Some(map), &Pose::from_array(*p))
            .expect("the map evaluates");
        for i in 0..6 {
            map_error = map_error.max((got[i] - r[i]).abs());
        }
    }
    eprintln!(
        "flexure map: {} terms per arm, {:.2} nm over the grid (the generator measured {:.2} nm over the grid and its checks), improved model's map {:.1} nm",
        map.coefficients.len(),
        map_error * 1e9,
        choice.flexure_error * 1e9,
        choice.improved_error * 1e9
    );
    assert!(map_error <= GOAL, "{:.1} nm", map_error * 1e9);
    // and at random poses of the test's own, each solved by a fresh inverse analysis
    let off = off_grid_error(g, &models[3].1, map);
    eprintln!(
        "flexure map: {:.2} nm at {OFF_GRID} poses off the grid",
        off * 1e9
    );
    assert!(off <= GOAL, "{:.1} nm", off * 1e9);
}
