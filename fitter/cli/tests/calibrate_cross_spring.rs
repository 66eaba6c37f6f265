//! The example cross-spring mount (`geometry/cross-spring.toml`: the reference mount with
//! two-leaf cross-spring pivots) through `flexfit simulate` and `flexfit calibrate`. The
//! truth is the full flexure model of the design with the paper-sized errors of the
//! reference mount's tests injected (its forward analysis: set-points held, mirror
//! free); the set-up is the reference mount's, with its noise. Expected values are the
//! injected errors, their 95 % intervals and the calibration goal on held-out poses,
//! never the program's output.

mod common;

use common::{
    CROSS_SPRING, TempDir, calibrate_args, held_out_poses, json, ok as flexfit, pattern_csv, s,
    simulate_args,
};
use serde_json::Value;
use std::path::{Path, PathBuf};
use std::sync::OnceLock;

/// The errors of `calibrate_reference.rs` (paper magnitudes, section 4.4/5).
const DZ: [f64; 6] = [2.0e-4, -3.0e-4, 1.5e-4, 1.0e-4, -2.5e-4, 3.0e-4];
const DL1: f64 = 2.0e-3;
const DPHIZ2: f64 = 1.0e-2;

/// The calibration goal on noise-free held-out poses (as for the reference mount).
const GOAL_XY: f64 = 5e-6;
const GOAL_AB: f64 = 50e-6;

fn injected(name: &str) -> f64 {
    match name {
        "dl1" => DL1,
        "dphiz2" => DPHIZ2,
        _ => {
            let i: usize = name
                .strip_prefix("dz[")
                .and_then(|r| r.strip_suffix(']'))
                .and_then(|r| r.parse().ok())
                .unwrap_or_else(|| panic!("unexpected parameter {name}"));
            DZ[i - 1]
        }
    }
}

fn num(v: &Value) -> f64 {
    v.as_f64().unwrap_or_else(|| panic!("a number: {v}"))
}

struct Data {
    _dir: TempDir,
    meas: PathBuf,
    held: PathBuf,
}

/// Simulates once: the reference tests' ±2 mm, ±30 mrad pattern (20 poses) with noise
/// (seed 1), and their 18 held-out poses without noise.
fn data() -> &'static Data {
    static D: OnceLock<Data> = OnceLock::new();
    D.get_or_init(|| {
        let dir = TempDir::new("cross-spring calibration");
        let errors = dir.file(
            "errors.toml",
            &format!(
                "dz = [{}]\ndl1 = {DL1:?}\ndphiz2 = {DPHIZ2:?}\n",
                DZ.map(|v| format!("{v:?}")).join(", ")
            ),
        );
        let poses = dir.file("poses.csv", &pattern_csv(2e-3, 0.03));
        let held_poses = dir.file("held_poses.csv", &held_out_poses());
        let simulate = |poses: &Path, name: &str, noise: &str| {
            let out = dir.path(name);
            flexfit(&simulate_args(
                s(&errors),
                s(&out),
                &[
                    "--poses",
                    s(poses),
                    "--truth",
                    "reference",
                    "--seed",
                    "1",
                    "--noise-scale",
                    noise,
                    "--geometry",
                    CROSS_SPRING,
                ],
            ));
            out
        };
        let meas = simulate(&poses, "meas.csv", "1");
        let held = simulate(&held_poses, "held.csv", "0");
        Data {
            _dir: dir,
            meas,
            held,
        }
    })
}

fn calibrate(model: &str) -> Value {
    let d = data();
    json(&flexfit(&calibrate_args(
        s(&d.meas),
        &[
            "--validate",
            s(&d.held),
            "--model",
            model,
            "--geometry",
            CROSS_SPRING,
            "--json",
        ],
    )))
}

#[test]
fn the_free_mirror_model_recovers_the_injected_errors_within_their_intervals() {
    // The model of a free mirror with the load correction, which absorbs most of the
    // two-leaf pivots' parasitic rotation (0.336 µm left in set-points at the rotation
    // corners, docs/validation.md): the residual is the set-up's noise.
    let v = calibrate("improved-dh+load+free");
    eprintln!(
        "cross-spring: rank {}, condition number {}, noise scale {}, dof {}",
        v["rank"], v["condition_number"], v["noise_scale"], v["dof"]
    );
    assert_eq!(v["rank"], 8, "{}", v["rank_selection"]);
    let mut names: Vec<(String, &Value, &Value, &Value)> = (0..6)
        .map(|i| {
            (
                format!("dz[{}]", i + 1),
                &v["estimate"]["dz"][i],
                &v["std"]["dz"][i],
                &v["interval95"]["dz"][i],
            )
        })
        .collect();
    for key in ["dl1", "dphiz2"] {
        names.push((
            key.into(),
            &v["estimate"][key],
            &v["std"][key],
            &v["interval95"][key],
        ));
    }
    for (name, e, sd, iv) in names {
        let (e, sd, lo, hi) = (num(e), num(sd), num(&iv[0]), num(&iv[1]));
        let truth = injected(&name);
        eprintln!(
            "{name}: estimate − injected {:+.3e} ± {sd:.3e} (95 % [{lo:e}, {hi:e}])",
            e - truth
        );
        assert!(
            lo <= truth && truth <= hi,
            "{name}: {truth} not in [{lo}, {hi}]"
        );
        assert!(hi - lo < truth.abs(), "{name}: [{lo}, {hi}]");
    }
    // a residual at the noise level: the noise scale of a correct model is 1 ± 0.16
    // (2 σ with 74 degrees of freedom)
    let scale = num(&v["noise_scale"]);
    assert!((scale - 1.0).abs() < 0.2, "noise scale {scale}");
    let val = &v["validation"];
    eprintln!("held-out: {val}");
    assert!(num(&val["max_xy"]) < GOAL_XY, "{val}");
    assert!(num(&val["max_ab"]) < GOAL_AB, "{val}");
    assert!(num(&val["before"]["max_xy"]) > 100e-6, "{val}");
}

#[test]
fn the_pivot_shifts_alone_miss_the_goal() {
    // Without the load correction the parasitic rotation of the two-leaf pivots (up to
    // 1 mrad, not a translation ε(θ)) leaves 29.6 µm of set-point error at the rotation
    // corners (docs/validation.md): the residual is well beyond the noise and the
    // held-out angles miss the goal.
    let v = calibrate("improved-dh");
    let val = &v["validation"];
    eprintln!(
        "improved-dh: noise scale {}, held-out {val}",
        v["noise_scale"]
    );
    assert!(num(&v["noise_scale"]) > 1.5, "{}", v["noise_scale"]);
    assert!(num(&val["max_ab"]) > GOAL_AB, "{val}");
}
