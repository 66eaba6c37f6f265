//! End-to-end tests of `flexfit simulate` and `flexfit calibrate` with the improved D-H
//! model as truth, and of their error handling. Expected values are the injected errors
//! or follow from the set-up's stated dimensions, never the program's output.

use flexfit_reference::geometry::Geometry;
use std::path::{Path, PathBuf};

mod common;
use common::{
    GEOMETRY, TempDir, calibrate_args, exact_args, fails_one_line as fails, json, numbers, ok,
    pattern_csv, s, simulate_args,
};

/// Example errors of the paper's section 4.4 magnitudes.
const ERRORS: &str = "\
dz = [1.0e-4, -2.0e-4, 0.0, 5.0e-5, 0.0, 3.0e-4]   # m
dl1 = 1.0e-3        # m
dl2 = 0.0
dphiz1 = 0.0        # rad
dphiz2 = 8.5e-3
";

const DZ: [f64; 6] = [1.0e-4, -2.0e-4, 0.0, 5.0e-5, 0.0, 3.0e-4];
const DL1: f64 = 1.0e-3;
const DPHIZ2: f64 = 8.5e-3;

#[test]
fn improved_dh_truth_without_noise_is_recovered_through_the_cli() {
    let t = TempDir::new("recover");
    let errors = t.file("errors.toml", ERRORS);
    // ±35 mrad: the ±45 mrad paper trajectory takes the spot off PSD 2 with these errors
    // (see `simulate_paper_trajectory_off_the_sensor_names_the_pose`).
    let poses = t.file("poses.csv", &pattern_csv(2.5e-3, 35e-3));
    let meas = t.path("meas.csv");
    ok(&exact_args(s(&errors), s(&poses), s(&meas), &[]));
    let text = std::fs::read_to_string(&meas).unwrap();
    let mut lines = text.lines();
    assert_eq!(
        lines.next(),
        Some("x,y,z,a,b,c,r1,r2,r3,r4,r5,r6,x1,y1,x2,y2")
    );
    assert_eq!(lines.count(), 20);
    let calibrated = t.path("calibrated.toml");
    let out = json(&ok(&calibrate_args(
        s(&meas),
        &["--json", "--out", s(&calibrated)],
    )));
    assert_eq!(out["rank"], 8);
    assert!(out["iterations"].as_array().unwrap().len() <= 4, "{out}");
    assert_eq!(out["converged"], true);
    let est = &out["estimate"];
    let dz = numbers(&est["dz"]);
    // Relative to the largest error in units of its expected error (300 µm / 100 µm).
    let scale = 3.0;
    for i in 0..6 {
        let rel = (dz[i] - DZ[i]).abs() / 1e-4 / scale;
        assert!(
            rel < 1e-9,
            "dz[{}]: {} vs {} ({rel:e})",
            i + 1,
            dz[i],
            DZ[i]
        );
    }
    let dl1 = est["dl1"].as_f64().unwrap();
    assert!((dl1 - DL1).abs() / 1e-3 / scale < 1e-9, "{dl1}");
    let dphi = est["dphiz2"].as_f64().unwrap();
    assert!((dphi - DPHIZ2).abs() / 8.5e-3 / scale < 1e-9, "{dphi}");
    // Only the selected keys, as in ERRORS.toml.
    let mut keys: Vec<&str> = est
        .as_object()
        .unwrap()
        .keys()
        .map(|k| k.as_str())
        .collect();
    keys.sort();
    assert_eq!(keys, ["dl1", "dphiz2", "dz"]);
    assert_eq!(numbers(&out["std"]["dz"]).len(), 6);
    let sv = numbers(&out["singular_values"]);
    assert_eq!(sv.len(), 8);
    let cond = out["condition_number"].as_f64().unwrap();
    assert!((cond - sv[0] / sv[7]).abs() < 1e-9 * cond, "{cond} {sv:?}");
    assert!(out["weights"]["translation"].as_f64().unwrap() > 0.0);
    assert!(out["residual"]["calibration"]["max_xy"].as_f64().unwrap() < 1e-12);
    assert!(out["residual"]["calibration"]["max_ab"].as_f64().unwrap() < 1e-10);
    // The calibrated geometry parses and carries the values; the rest is kept.
    let g = Geometry::from_path(&calibrated).expect("the calibrated geometry parses");
    for (i, arm) in g.arms().iter().enumerate() {
        assert!((arm.dz - DZ[i]).abs() < 1e-12, "arm {}: {}", i + 1, arm.dz);
        assert_eq!(arm.mount_rx, 0.0);
    }
    let m = g.measurement().unwrap();
    assert!((m.l1 - (0.015 + DL1)).abs() < 1e-12, "{}", m.l1);
    assert_eq!(m.l2, 0.055);
    assert!((m.phi_z2 - DPHIZ2).abs() < 1e-12, "{}", m.phi_z2);
    let nominal = Geometry::from_path(Path::new(GEOMETRY)).unwrap();
    assert_eq!(g.hinge_types(), nominal.hinge_types());
    assert_eq!(g.workspace(), nominal.workspace());
    let written = std::fs::read_to_string(&calibrated).unwrap();
    assert!(
        written.contains("# Spring steel; the default material"),
        "comments kept"
    );
    // The table form names the units and the rank choice.
    let table = ok(&["calibrate", s(&meas), "--geometry", GEOMETRY]);
    assert!(
        table.contains("dz[1] [µm]") && table.contains("dphiz2 [µrad]"),
        "{table}"
    );
    assert!(table.contains("leave-one-out"), "{table}");
    assert!(table.contains("condition number"), "{table}");
}

#[test]
fn simulate_paper_trajectory_off_the_sensor_names_the_pose() {
    let t = TempDir::new("offsensor");
    let errors = t.file("errors.toml", ERRORS);
    let meas = t.path("meas.csv");
    // Pose 4 of the paper trajectory: (+2.5, +2.5) mm, +45 mrad about y. Nominally the
    // spot on PSD 2 is 2.5 + 55 tan(45 mrad) = 4.976 mm from the centre, 24 µm inside
    // the 5 mm edge; the injected errors move it out.
    let e = fails(&simulate_args(
        s(&errors),
        s(&meas),
        &["--trajectory", "paper", "--truth", "improved-dh"],
    ));
    assert!(e.contains("pose 4") && e.contains("misses PSD 2"), "{e}");
    assert!(!meas.exists(), "nothing written on failure");
}

#[test]
fn simulate_is_deterministic_and_quantises_encoders_only_with_noise() {
    let t = TempDir::new("determinism");
    let errors = t.file("errors.toml", "dl1 = 1.0e-3\n");
    let poses = t.file("poses.csv", &pattern_csv(2e-3, 20e-3));
    let run = |name: &str, scale: &str| {
        let p = t.path(name);
        ok(&simulate_args(
            s(&errors),
            s(&p),
            &[
                "--poses",
                s(&poses),
                "--truth",
                "improved-dh",
                "--seed",
                "7",
                "--noise-scale",
                scale,
            ],
        ));
        std::fs::read_to_string(p).unwrap()
    };
    let (a, b) = (run("a.csv", "1"), run("b.csv", "1"));
    assert_eq!(a, b);
    let exact = run("c.csv", "0");
    let encoders = |text: &str| -> Vec<f64> {
        text.lines()
            .skip(1)
            .flat_map(|l| {
                l.split(',')
                    .skip(6)
                    .take(6)
                    .map(|v| v.parse::<f64>().unwrap())
                    .collect::<Vec<_>>()
            })
            .collect()
    };
    // 1.25 µm encoder steps with noise; unquantised without.
    for r in encoders(&a) {
        let steps = r / 1.25e-6;
        assert!((steps - steps.round()).abs() < 1e-6, "{r}");
    }
    assert!(encoders(&exact).iter().any(|r| {
        let steps = r / 1.25e-6;
        (steps - steps.round()).abs() > 1e-3
    }));
}

#[test]
fn errors_file_with_an_unknown_key_names_file_line_and_column() {
    let t = TempDir::new("errorsfile");
    let errors = t.file("errors.toml", "dl1 = 1.0e-3\ndzz = [0.0]\n");
    let meas = t.path("meas.csv");
    let e = fails(&simulate_args(s(&errors), s(&meas), &[]));
    assert!(e.contains("errors.toml:2:1"), "{e}");
    assert!(e.contains("dzz"), "{e}");
    let errors = t.file("short.toml", "dz = [1.0e-4, 0.0]\n");
    let e = fails(&simulate_args(s(&errors), s(&meas), &[]));
    assert!(e.contains("short.toml:1:"), "{e}");
}

/// A valid measurement file of the paper pattern (noise-free, improved D-H truth).
fn measurement_file(t: &TempDir) -> PathBuf {
    let errors = t.file("errors.toml", ERRORS);
    let poses = t.file("poses.csv", &pattern_csv(2.5e-3, 35e-3));
    let meas = t.path("meas.csv");
    ok(&exact_args(s(&errors), s(&poses), s(&meas), &[]));
    meas
}

/// `text` with field `col` (0-based) of data row `row` (1-based; line row + 1) replaced.
fn with_field(text: &str, row: usize, col: usize, value: &str) -> String {
    let mut lines: Vec<String> = text.lines().map(String::from).collect();
    let mut fields: Vec<String> = lines[row].split(',').map(String::from).collect();
    fields[col] = value.to_string();
    lines[row] = fields.join(",");
    lines.join("\n") + "\n"
}

#[test]
fn malformed_measurement_files_name_the_line_and_column() {
    let t = TempDir::new("malformed");
    let meas = measurement_file(&t);
    let text = std::fs::read_to_string(&meas).unwrap();
    let calibrate = |name: &str, contents: &str| {
        let p = t.file(name, contents);
        fails(&["calibrate", s(&p), "--geometry", GEOMETRY])
    };
    // Truncated: the last row cut in the middle of its readings (line 21).
    let cut = text.trim_end().rsplit_once(',').unwrap().0.to_string() + "\n";
    let e = calibrate("truncated.csv", &cut);
    assert!(
        e.contains("truncated.csv: line 21") && e.contains("`y2` is missing"),
        "{e}"
    );
    // NaN reading: y1 of the third pose (line 4).
    let e = calibrate("nan.csv", &with_field(&text, 3, 13, "NaN"));
    assert!(
        e.contains("nan.csv: line 4, column `y1`") && e.contains("not finite"),
        "{e}"
    );
    // Not a number.
    let e = calibrate("text.csv", &with_field(&text, 2, 7, "1.0e-4x"));
    assert!(e.contains("line 3, column `r2`"), "{e}");
    // A spot off the 10 × 10 mm sensor: x2 = 5.2 mm on line 6.
    let e = calibrate("off.csv", &with_field(&text, 5, 14, "5.2e-3"));
    assert!(
        e.contains("off.csv: line 6, column `x2`") && e.contains("off the sensor"),
        "{e}"
    );
    // Wrong header.
    let e = calibrate("header.csv", &text.replacen("x1,y1", "x1,y_1", 1));
    assert!(e.contains("line 1") && e.contains("`y_1`"), "{e}");
    // Empty.
    let e = calibrate("empty.csv", "");
    assert!(e.contains("empty"), "{e}");
    // Unknown parameter.
    let e = fails(&calibrate_args(s(&meas), &["--params", "dz,bogus"]));
    assert!(e.contains("bogus"), "{e}");
}

#[test]
fn rank_deficient_pose_set_names_the_undetermined_parameters() {
    let t = TempDir::new("rankdef");
    let errors = t.file("errors.toml", ERRORS);
    // Neutral orientation only: the beam stays parallel to z, so Δl1 has no effect, and
    // the z lift Δz1 = Δz3 = Δz5 (the vertical arms) is invisible to the PSDs.
    let mut poses = String::from("x,y,z,a,b,c\n");
    for (x, y) in [
        (0.0, 0.0),
        (2.5e-3, 2.5e-3),
        (-2.5e-3, 2.5e-3),
        (-2.5e-3, -2.5e-3),
        (2.5e-3, -2.5e-3),
    ] {
        poses.push_str(&format!("{x:?},{y:?},0,0,0,0\n"));
    }
    let poses = t.file("poses.csv", &poses);
    let meas = t.path("meas.csv");
    ok(&exact_args(s(&errors), s(&poses), s(&meas), &[]));
    let e = fails(&["calibrate", s(&meas), "--geometry", GEOMETRY]);
    assert!(e.contains("rank 6"), "{e}");
    for name in ["dl1", "dz[1]", "dz[3]", "dz[5]"] {
        assert!(e.contains(name), "{name}: {e}");
    }
    // Too few poses for the parameters.
    let two: String = std::fs::read_to_string(&meas)
        .unwrap()
        .lines()
        .take(2)
        .map(|l| format!("{l}\n"))
        .collect();
    let few = t.file("few.csv", &two);
    let e = fails(&["calibrate", s(&few), "--geometry", GEOMETRY]);
    assert!(
        e.contains("4 equations") && e.contains("8 parameters"),
        "{e}"
    );
}

#[test]
fn planned_poses_keep_the_spot_on_the_sensors_and_beat_the_paper_trajectory() {
    let t = TempDir::new("plan");
    let poses = t.path("plan.csv");
    let out = json(&ok(&[
        "plan-poses",
        "--count",
        "20",
        "--geometry",
        GEOMETRY,
        "--json",
        "--out",
        s(&poses),
    ]));
    let chosen = out["poses"].as_array().unwrap();
    assert_eq!(chosen.len(), 20);
    // Inside the workspace of the geometry (±2.5 mm, ±45 mrad, ±10 mrad about z).
    for p in chosen {
        let p = numbers(p);
        assert!(
            p[0].abs() <= 2.5e-3 + 1e-15 && p[1].abs() <= 2.5e-3 + 1e-15,
            "{p:?}"
        );
        assert!(
            p[3].abs() <= 45e-3 + 1e-15 && p[4].abs() <= 45e-3 + 1e-15,
            "{p:?}"
        );
        assert!(p[5].abs() <= 10e-3 + 1e-15, "{p:?}");
    }
    let sv = numbers(&out["singular_values"]);
    let paper = numbers(&out["paper"]["singular_values"]);
    assert_eq!(sv.len(), 8);
    // With the same weights, the worst-determined combination is better determined.
    assert!(sv[7] > paper[7], "{} vs {}", sv[7], paper[7]);
    // The 1 mm margin leaves room for these errors, which take the paper
    // trajectory off PSD 2: simulating and calibrating on the plan works.
    let errors = t.file("errors.toml", ERRORS);
    let meas = t.path("meas.csv");
    ok(&exact_args(s(&errors), s(&poses), s(&meas), &[]));
    let cal = json(&ok(&calibrate_args(s(&meas), &["--json"])));
    let dz = numbers(&cal["estimate"]["dz"]);
    for i in 0..6 {
        assert!((dz[i] - DZ[i]).abs() < 3e-13, "dz[{}]: {}", i + 1, dz[i]);
    }
    let e = fails(&["plan-poses", "--count", "1", "--geometry", GEOMETRY]);
    assert!(e.contains("--count 1"), "{e}");
}

/// The set-points (r1 … r6) of a measurement file, row by row.
fn setpoints(text: &str) -> Vec<[f64; 6]> {
    text.lines()
        .skip(1)
        .map(|l| {
            let v: Vec<f64> = l.split(',').map(|x| x.parse().unwrap()).collect();
            std::array::from_fn(|k| v[6 + k])
        })
        .collect()
}

#[test]
fn load_corrected_model_recovers_its_own_errors_with_the_generated_correction() {
    let t = TempDir::new("load");
    let errors = t.file("errors.toml", ERRORS);
    let poses = t.file("poses.csv", &pattern_csv(2.5e-3, 35e-3));
    let simulate = |model: &str, out: &Path| {
        ok(&simulate_args(
            s(&errors),
            s(out),
            &[
                "--poses",
                s(&poses), // the truth is the nominal model itself with the errors: no model error
                "--truth",
                model,
                "--noise-scale",
                "0",
                "--model",
                model,
            ],
        ))
    };
    let (plain, load) = (t.path("plain.csv"), t.path("load.csv"));
    simulate("improved-dh", &plain);
    let summary = simulate("improved-dh+load", &load);
    // The reference geometry file is the one the generated crate was made from.
    assert!(summary.contains("of the generated crate"), "{summary}");
    // The correction moves the nominal set-points by less than the improved D-H model's
    // set-point error against the flexure model (0.87 µm at the workspace corners), but
    // visibly.
    let (a, b) = (
        setpoints(&std::fs::read_to_string(&plain).unwrap()),
        setpoints(&std::fs::read_to_string(&load).unwrap()),
    );
    let moved = a
        .iter()
        .zip(&b)
        .flat_map(|(p, q)| (0..6).map(move |k| (p[k] - q[k]).abs()))
        .fold(0.0f64, f64::max);
    assert!(moved > 10e-9 && moved < 0.87e-6, "{moved}");
    let out = json(&ok(&calibrate_args(
        s(&load),
        &["--model", "improved-dh+load", "--json"],
    )));
    assert_eq!(out["model"]["name"], "improved-dh+load");
    assert_eq!(out["model"]["load_shift"], "generated");
    assert_eq!(out["rank"], 8);
    assert!(out["iterations"].as_array().unwrap().len() <= 4, "{out}");
    let est = &out["estimate"];
    let dz = numbers(&est["dz"]);
    let scale = 3.0;
    for i in 0..6 {
        let rel = (dz[i] - DZ[i]).abs() / 1e-4 / scale;
        assert!(rel < 1e-9, "dz[{}]: {} vs {}", i + 1, dz[i], DZ[i]);
    }
    let dl1 = est["dl1"].as_f64().unwrap();
    assert!((dl1 - DL1).abs() / 1e-3 / scale < 1e-9, "{dl1}");
    let dphi = est["dphiz2"].as_f64().unwrap();
    assert!((dphi - DPHIZ2).abs() / 8.5e-3 / scale < 1e-9, "{dphi}");
    // The default model is the improved D-H model without the correction.
    let plain_out = json(&ok(&calibrate_args(s(&plain), &["--json"])));
    assert_eq!(plain_out["model"]["load_shift"], "none");
}

#[test]
fn load_corrected_model_of_another_geometry_file_is_fitted_now() {
    // The same geometry in a file with other bytes: its hash is not the generated
    // crate's, so the correction is fitted against the reference (~10 s); it is the
    // same correction, so the set-points equal those of the generated constants.
    let t = TempDir::new("loadfit");
    let text = std::fs::read_to_string(GEOMETRY).unwrap();
    let copy = t.file("copy.toml", &format!("{text}\n# a copy\n"));
    let errors = t.file("errors.toml", "dl1 = 1.0e-3\n");
    let poses = t.file("poses.csv", &pattern_csv(2e-3, 20e-3));
    let run = |geometry: &str, out: &Path| {
        ok(&exact_args(
            s(&errors),
            s(&poses),
            s(out),
            &["--geometry", geometry, "--model", "improved-dh+load"],
        ))
    };
    let (generated, fitted) = (t.path("generated.csv"), t.path("fitted.csv"));
    assert!(run(GEOMETRY, &generated).contains("of the generated crate"));
    let summary = run(s(&copy), &fitted);
    assert!(summary.contains("fitted now"), "{summary}");
    let (a, b) = (
        setpoints(&std::fs::read_to_string(&generated).unwrap()),
        setpoints(&std::fs::read_to_string(&fitted).unwrap()),
    );
    for (p, q) in a.iter().zip(&b) {
        for k in 0..6 {
            assert!((p[k] - q[k]).abs() < 1e-12, "{p:?} vs {q:?}");
        }
    }
}
