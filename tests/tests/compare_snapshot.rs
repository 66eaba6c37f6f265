//! Snapshots of the model comparison against the full flexure model: the table (errors
//! to 1 nm, no timings) and reference vs generated set-points at 20 fixed poses. After a
//! geometry change `cargo insta review` shows how the accuracy moved.

use flexfit_fitter::compare::{PoseKind, candidates, compare, grid, standard_models};
use flexfit_fitter::nominal::{Constants, ModelKind};
use flexfit_reference::mechanism::Inverse;
use flexfit_reference::solve::SolverOptions;
use flexfit_tests::{reference_geometry, reference_model};
use std::fmt::Write;

fn nm(v: f64) -> String {
    format!("{:.0}", v * 1e9)
}

#[test]
fn comparison_table_of_the_reference_geometry() {
    let g = reference_geometry();
    // the corrections fitted now, so that the snapshot follows the fit, and the
    // generated crate's row beside them
    let loaded = reference_model(ModelKind::ImprovedDhLoad, Constants::Fit);
    let generated = reference_model(ModelKind::ImprovedDhLoad, Constants::Generated);
    let models = standard_models(&loaded, Some(&generated));
    let c = compare(&g, &candidates(&models)).unwrap();
    let mut out = String::new();
    let _ = writeln!(
        out,
        "{} poses, stroke per arm [nm]: {}",
        c.poses.len(),
        c.stroke
            .iter()
            .map(|s| nm(*s))
            .collect::<Vec<_>>()
            .join(", ")
    );
    for m in &c.models {
        let _ = writeln!(out, "{} (failures {})", m.model, m.failures);
        for (part, s, kind) in [
            ("translations", &m.translations, Some(PoseKind::Translation)),
            ("rotations", &m.rotations, Some(PoseKind::Rotation)),
            ("all", &m.all, None),
        ] {
            // the worst pose at the snapshot's resolution (errors rounded to 1 nm, ties
            // to the first in grid order), so that sub-nm changes do not flip near-ties
            let mut worst = (0i64, 0usize, [0.0; 6]);
            for (i, e) in m.per_pose.iter().enumerate() {
                if kind.is_some_and(|k| c.kinds[i] != k) {
                    continue;
                }
                for (arm, v) in e.iter().flatten().enumerate() {
                    let r = (v * 1e9).round() as i64;
                    if r > worst.0 || worst.1 == 0 {
                        worst = (r, arm + 1, c.poses[i]);
                    }
                }
            }
            let _ = writeln!(
                out,
                "  {part:<12} max {:>8} nm  mean {:>8} nm  max {:>7.3} %  worst arm {} at {:?}",
                nm(s.max),
                nm(s.mean),
                s.max_percent,
                worst.1,
                worst.2.map(|v| (v * 1e7).round() / 1e7)
            );
        }
    }
    insta::assert_snapshot!(out);
    // the goal, asserted and not only snapshotted: the generated model within
    // 0.3 µm of the full flexure model over the whole grid, and the paper's ordering
    let by = |name: &str| c.models.iter().find(|m| m.model == name).unwrap();
    assert!(
        by("generated").all.max < 3e-7,
        "{:e}",
        by("generated").all.max
    );
    assert_eq!(by("generated").failures, 0);
    assert!(by("improved-dh").all.max < by("basic-dh").all.max);
    assert!(by("basic-dh").all.max < by("first-order").all.max);
}

#[test]
fn reference_and_generated_set_points_at_20_poses() {
    let g = reference_geometry();
    let poses: Vec<[f64; 6]> = grid(&g)
        .into_iter()
        .map(|(p, _)| p)
        .step_by(3)
        .take(20)
        .collect();
    assert_eq!(poses.len(), 20);
    let mut inverse = Inverse::new(&g, SolverOptions::default()).unwrap();
    let mut out = String::new();
    let _ = writeln!(
        out,
        "pose (mm, mrad) | arm: reference, generated, difference [nm]"
    );
    for p in &poses {
        let r = inverse.solve(p).unwrap().actuators;
        let q = flexfit_generated::inverse(&flexfit_generated::Pose::from_array(*p)).unwrap();
        let _ = writeln!(out, "{:?}", p.map(|v| (v * 1e4).round() / 10.0));
        for arm in 0..6 {
            let _ = writeln!(
                out,
                "  {}: {:>10} {:>10} {:>6}",
                arm + 1,
                nm(r[arm]),
                nm(q[arm]),
                nm(q[arm] - r[arm])
            );
        }
    }
    insta::assert_snapshot!(out);
}
