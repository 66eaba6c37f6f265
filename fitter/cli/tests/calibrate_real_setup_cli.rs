//! The errors of a real set-up against the full flexure model (`--truth reference`,
//! full noise, seed 1): PSD scale errors, the set-up frame, and 10 µm of lost motion on
//! every arm with return-to-origin poses; and the bad inputs they bring. Expected values
//! are the injected errors and the goals of the calibration (held-out noise-free error
//! ≤ 5 µm in x, y and ≤ 50 µrad in a, b), never the program's output.

mod common;

use common::{
    TempDir, calibrate_args, fails, held_out_poses, ok as flexfit, pattern_csv, s, simulate_args,
};
use serde_json::Value;
use std::path::{Path, PathBuf};

/// The paper-sized errors of `calibrate_reference.rs`.
const PAPER: &str = "\
dz = [2.0e-4, -3.0e-4, 1.5e-4, 1.0e-4, -2.5e-4, 3.0e-4]
dl1 = 2.0e-3
dphiz2 = 1.0e-2
";

/// The calibrated model: the one whose prediction is the free mirror's pose.
const MODEL: &str = "improved-dh+load+free";

/// Goals on the noise-free held-out poses.
const GOAL_XY: f64 = 5e-6;
const GOAL_AB: f64 = 50e-6;

/// The paper's pattern (±2 mm, ±30 mrad) with a return to the origin after each pose.
fn returns_csv() -> String {
    let pattern = pattern_csv(2e-3, 0.03);
    let mut lines = pattern.lines();
    let mut out = format!("{}\n", lines.next().unwrap());
    for l in lines {
        out.push_str(l);
        out.push_str("\n0.0,0.0,0.0,0.0,0.0,0.0\n");
    }
    out
}

/// Simulates `poses` with the flexure model as truth and `errors`; `noise` the scale.
fn simulate(dir: &TempDir, name: &str, errors: &Path, poses: &Path, noise: &str) -> PathBuf {
    let out = dir.path(name);
    flexfit(&simulate_args(
        s(errors),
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
        ],
    ));
    out
}

fn calibrate(meas: &Path, held: &Path, params: &str) -> Value {
    let out = flexfit(&calibrate_args(
        s(meas),
        &[
            "--validate",
            s(held),
            "--model",
            MODEL,
            "--params",
            params,
            "--json",
        ],
    ));
    serde_json::from_str(&out).expect("JSON")
}

fn num(v: &Value) -> f64 {
    v.as_f64().unwrap_or_else(|| panic!("a number: {v}"))
}

/// The validation's (after calibration) max x, y and a, b errors.
fn held_out(v: &Value) -> (f64, f64) {
    (
        num(&v["validation"]["max_xy"]),
        num(&v["validation"]["max_ab"]),
    )
}

#[test]
fn psd_scale_errors_are_recovered_and_leave_a_bias_when_not_estimated() {
    let dir = TempDir::new("scale");
    let errors = dir.file(
        "errors.toml",
        &format!("{PAPER}psd1_scale = [0.02, -0.02]\npsd2_scale = [-0.02, 0.02]\n"),
    );
    let poses = dir.file("poses.csv", &pattern_csv(2e-3, 0.03));
    let held_poses = dir.file("held_poses.csv", &held_out_poses());
    let meas = simulate(&dir, "meas.csv", &errors, &poses, "1");
    let held = simulate(&dir, "held.csv", &errors, &held_poses, "0");
    let v = calibrate(&meas, &held, "dz,dl1,dphiz2,psd1_scale,psd2_scale");
    let est = &v["estimate"];
    let injected = [[0.02, -0.02], [-0.02, 0.02]];
    for (k, key) in ["psd1_scale", "psd2_scale"].iter().enumerate() {
        for j in 0..2 {
            let e = num(&est[key][j]);
            let sd = num(&v["std"][key][j]);
            eprintln!(
                "{key}[{j}]: {e:.6} ± {sd:.6} (injected {}), error {:.2e}",
                injected[k][j],
                e - injected[k][j]
            );
            assert!((e - injected[k][j]).abs() < 1e-3, "{key}[{j}] = {e}");
        }
    }
    let (xy, ab) = held_out(&v);
    eprintln!(
        "estimated: held-out max {:.3} µm, {:.2} µrad; rank {}",
        xy * 1e6,
        ab * 1e6,
        v["rank"]
    );
    assert!(xy <= GOAL_XY && ab <= GOAL_AB);
    // not estimated: the 2 % scale of millimetre readings is tens of µm
    let biased = calibrate(&meas, &held, "dz,dl1,dphiz2");
    let (bxy, bab) = held_out(&biased);
    eprintln!(
        "not estimated: held-out max {:.3} µm, {:.2} µrad; dz {:?}, dl1 {}, noise scale {}",
        bxy * 1e6,
        bab * 1e6,
        biased["estimate"]["dz"],
        biased["estimate"]["dl1"],
        biased["noise_scale"]
    );
    assert!(bxy > GOAL_XY, "{bxy}");
}

#[test]
fn set_up_frame_errors_are_named_as_aliases_and_the_measured_pose_is_predicted() {
    let dir = TempDir::new("frame");
    let errors = dir.file(
        "errors.toml",
        &format!(
            "{PAPER}setup_x = 5.0e-4\nsetup_y = -5.0e-4\nsetup_rx = 5.0e-3\nsetup_ry = -5.0e-3\nsetup_rz = 5.0e-3\n"
        ),
    );
    let poses = dir.file("poses.csv", &pattern_csv(2e-3, 0.03));
    let held_poses = dir.file("held_poses.csv", &held_out_poses());
    let meas = simulate(&dir, "meas.csv", &errors, &poses, "1");
    let held = simulate(&dir, "held.csv", &errors, &held_poses, "0");
    let v = calibrate(
        &meas,
        &held,
        "dz,dl1,dphiz1,dphiz2,setup_x,setup_y,setup_rx,setup_ry,setup_rz",
    );
    let aliases = v["aliases"].as_array().expect("aliases");
    for a in aliases {
        eprintln!("{}", a["text"].as_str().unwrap());
    }
    let named = |who: &str, with: &str| {
        aliases.iter().any(|a| {
            a["parameter"] == who
                && a["aliases"]
                    .as_array()
                    .unwrap()
                    .iter()
                    .any(|p| p[0].as_str().unwrap().starts_with(with))
        })
    };
    for p in ["setup_x", "setup_y", "setup_rx", "setup_ry"] {
        assert!(named(p, "dz["), "{p} should alias a combination of dz");
    }
    assert!(named("setup_rz", "dphiz1") && named("setup_rz", "dphiz2"));
    let (xy, ab) = held_out(&v);
    eprintln!(
        "held-out max {:.3} µm, {:.2} µrad; rank {} of {}; singular values {}",
        xy * 1e6,
        ab * 1e6,
        v["rank"],
        v["numerical_rank"],
        v["singular_values"]
    );
    assert!(xy <= GOAL_XY && ab <= GOAL_AB);
}

#[test]
fn lost_motion_shows_in_the_repeatability_and_is_recovered_when_modelled() {
    let dir = TempDir::new("backlash");
    let errors = dir.file(
        "errors.toml",
        &format!("{PAPER}backlash = [1e-5, 1e-5, 1e-5, 1e-5, 1e-5, 1e-5]\n"),
    );
    let poses = dir.file("returns.csv", &returns_csv());
    let held_poses = dir.file("held_poses.csv", &held_out_poses());
    let exact = simulate(&dir, "exact.csv", &errors, &poses, "0");
    let meas = simulate(&dir, "meas.csv", &errors, &poses, "1");
    let held = simulate(&dir, "held.csv", &errors, &held_poses, "0");
    // not modelled, noise-free: the origin's spread is the hysteresis
    let v = calibrate(&exact, &held, "dz,dl1,dphiz2");
    let r = &v["repeatability"];
    let (sxy, sab) = (num(&r["max_xy"]), num(&r["max_ab"]));
    eprintln!(
        "not modelled: spread {:.2} µm, {:.1} µrad (within one pattern {:.2} µm, {:.1} µrad), {} patterns at the origin; notes {:#?}",
        sxy * 1e6,
        sab * 1e6,
        num(&r["within_pattern_max_xy"]) * 1e6,
        num(&r["within_pattern_max_ab"]) * 1e6,
        r["poses"][0]["groups"].as_array().unwrap().len(),
        v["notes"]
    );
    assert_eq!(r["poses"].as_array().unwrap().len(), 1);
    assert_eq!(r["poses"][0]["rows"].as_array().unwrap().len(), 20);
    // tens of µm and about a milliradian
    assert!(sxy > 1e-5 && sxy < 1e-4, "{sxy}");
    assert!(sab > 3e-4 && sab < 3e-3, "{sab}");
    let notes: Vec<&str> = v["notes"]
        .as_array()
        .unwrap()
        .iter()
        .map(|n| n.as_str().unwrap())
        .collect();
    assert!(
        notes
            .iter()
            .any(|n| n.contains("repeatability bounds the accuracy"))
    );
    assert!(notes.iter().any(|n| n.contains("hysteresis")));
    let (xy0, ab0) = held_out(&v);
    eprintln!(
        "not modelled: held-out {:.3} µm, {:.2} µrad",
        xy0 * 1e6,
        ab0 * 1e6
    );
    // modelled, noise on
    let v = calibrate(&meas, &held, "dz,dl1,dphiz2,backlash");
    let b: Vec<f64> = (0..6).map(|i| num(&v["estimate"]["backlash"][i])).collect();
    let sd: Vec<f64> = (0..6).map(|i| num(&v["std"]["backlash"][i])).collect();
    eprintln!(
        "backlash {:?} ± {:?} µm",
        b.iter().map(|x| x * 1e6).collect::<Vec<_>>(),
        sd.iter().map(|x| x * 1e6).collect::<Vec<_>>()
    );
    for (i, x) in b.iter().enumerate() {
        assert!((x - 1e-5).abs() < 2e-6, "backlash[{}] = {x}", i + 1);
    }
    let (xy, ab) = held_out(&v);
    eprintln!(
        "modelled: held-out {:.3} µm, {:.2} µrad, rank {}",
        xy * 1e6,
        ab * 1e6,
        v["rank"]
    );
    assert!(xy <= GOAL_XY && ab <= GOAL_AB);
    assert!(v["approach_warnings"].as_array().unwrap().is_empty());
    assert!(
        !v["notes"]
            .as_array()
            .unwrap()
            .iter()
            .any(|n| n.as_str().unwrap().contains("repeatability bounds")),
        "{:#?}",
        v["notes"]
    );
}

#[test]
fn a_scale_error_that_takes_a_reading_off_the_sensor_is_exit_2_naming_the_pose() {
    let dir = TempDir::new("scale-off");
    let errors = dir.file("errors.toml", "psd2_scale = [0.5, 0.0]\n");
    let out = dir.path("meas.csv");
    let e = fails(&simulate_args(
        s(&errors),
        s(&out),
        &["--truth", "improved-dh", "--noise-scale", "0"],
    ));
    assert!(e.contains("pose 4") && e.contains("scale error"), "{e}");
    let bad = dir.file("bad.toml", "psd1_scale = [-1.0, 0.0]\n");
    let e = fails(&simulate_args(s(&bad), s(&out), &[]));
    assert!(e.contains("psd1_scale[1]"), "{e}");
}

#[test]
fn lost_motion_approached_from_one_side_is_exit_2_naming_the_arm() {
    let dir = TempDir::new("one-sided");
    let errors = dir.file(
        "errors.toml",
        "backlash = [1e-5, 1e-5, 1e-5, 1e-5, 1e-5, 1e-5]\n",
    );
    let mut poses = String::from("x,y,z,a,b,c\n");
    for k in 1..=10 {
        poses.push_str(&format!("0,0,{:?},0,0,0\n", 2e-5 * k as f64));
    }
    let poses = dir.file("rising.csv", &poses);
    let meas = dir.path("meas.csv");
    flexfit(&common::exact_args(s(&errors), s(&poses), s(&meas), &[]));
    let e = fails(&calibrate_args(
        s(&meas),
        &["--params", "dz,backlash", "--setup", "two-psd"],
    ));
    assert!(e.contains("arm 1 is approached from one side only"), "{e}");
    assert!(e.contains("backlash[1]"), "{e}");
}

#[test]
fn plan_poses_both_directions_lets_the_lost_motion_be_estimated() {
    let dir = TempDir::new("both");
    let plan = dir.path("plan.csv");
    flexfit(&[
        "plan-poses",
        "--count",
        "8",
        "--both-directions",
        "--out",
        s(&plan),
        "--geometry",
        common::GEOMETRY,
    ]);
    let text = std::fs::read_to_string(&plan).unwrap();
    let rows: Vec<&str> = text.lines().skip(1).collect();
    assert_eq!(rows.len(), 32);
    for block in rows.chunks(4) {
        // approach from below, the pose, approach from above, the pose
        assert_eq!(block[1], block[3]);
        assert_ne!(block[0], block[1]);
        assert_ne!(block[2], block[1]);
    }
    let errors = dir.file(
        "errors.toml",
        &format!("{PAPER}backlash = [1e-5, 2e-5, 5e-6, 1e-5, 1.5e-5, 8e-6]\n"),
    );
    let meas = dir.path("meas.csv");
    flexfit(&common::exact_args(s(&errors), s(&plan), s(&meas), &[]));
    let out = flexfit(&calibrate_args(
        s(&meas),
        &[
            "--params",
            "dz,dl1,dphiz2,backlash",
            "--json",
            "--rank",
            "14",
        ],
    ));
    let v: Value = serde_json::from_str(&out).unwrap();
    assert!(v["approach_warnings"].as_array().unwrap().is_empty());
    let want = [1e-5, 2e-5, 5e-6, 1e-5, 1.5e-5, 8e-6];
    for (i, w) in want.iter().enumerate() {
        let got = num(&v["estimate"]["backlash"][i]);
        assert!((got - w).abs() < 1e-10, "backlash[{}] = {got}", i + 1);
    }
}
