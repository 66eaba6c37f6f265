//! Calibration against the full flexure model: the reference model of the
//! geometry with injected errors of the paper's magnitudes is the truth (its forward
//! analysis: sliders held at the set-points, mirror free), the PSDs and encoders add
//! noise, and the model of a free mirror (`--model improved-dh+load+free`: improved D-H,
//! load correction, free mirror's pose shift) is calibrated with `flexfit
//! calibrate`. Expected values are the injected errors and the set-up's noise figures,
//! never the program's output. The simulated data sets are shared by all tests
//! (OnceLock).

mod common;

use common::{
    GEOMETRY, calibrate_args, held_out_poses, ok as flexfit, pattern_csv, s, simulate_args,
};
use serde_json::Value;
use std::path::{Path, PathBuf};
use std::sync::OnceLock;

/// Paper magnitudes (section 4.4/5): Δz of a few hundred µm, Δl1 of a few mm, Δφz2 of
/// about 10 mrad.
const ERRORS: &str = "\
dz = [2.0e-4, -3.0e-4, 1.5e-4, 1.0e-4, -2.5e-4, 3.0e-4]
dl1 = 2.0e-3
dphiz2 = 1.0e-2
";

/// The injected errors by parameter name.
fn injected(name: &str) -> f64 {
    const DZ: [f64; 6] = [2.0e-4, -3.0e-4, 1.5e-4, 1.0e-4, -2.5e-4, 3.0e-4];
    match name {
        "dl1" => 2.0e-3,
        "dphiz2" => 1.0e-2,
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

/// The calibration poses: the paper's pattern (corners, neutral and ± rotations about x
/// and y) at ±2 mm and ±30 mrad, so that the spot stays on both PSDs with these errors
/// (they tilt the mirror by up to ~10 mrad).
fn calibration_poses() -> String {
    pattern_csv(2e-3, 0.03)
}

/// The calibrated model: the one whose prediction is the free mirror's pose.
const MODEL: &str = "improved-dh+load+free";

struct Data {
    dir: PathBuf,
    meas: PathBuf,
    /// The calibration poses without noise.
    exact: PathBuf,
    held: PathBuf,
}

/// Simulates once: the calibration file (noise on, seed 1) and the noise-free held-out
/// file, both with the reference model as truth.
fn data() -> &'static Data {
    static D: OnceLock<Data> = OnceLock::new();
    D.get_or_init(|| {
        // kept for the whole test binary (the OnceLock holds the paths), removed by
        // the operating system's temporary-file cleaning
        let dir = tempfile::tempdir().expect("temp dir").keep();
        let errors = dir.join("errors.toml");
        std::fs::write(&errors, ERRORS).unwrap();
        let poses = dir.join("poses.csv");
        std::fs::write(&poses, calibration_poses()).unwrap();
        let held_poses = dir.join("held_poses.csv");
        std::fs::write(&held_poses, held_out_poses()).unwrap();
        let (meas, exact, held) = (
            dir.join("meas.csv"),
            dir.join("exact.csv"),
            dir.join("held.csv"),
        );
        let simulate = |poses: &Path, out: &Path, noise: &str| {
            flexfit(&simulate_args(
                s(&errors),
                s(out),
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
            ))
        };
        simulate(&poses, &meas, "1");
        simulate(&poses, &exact, "0");
        simulate(&held_poses, &held, "0");
        Data {
            dir,
            meas,
            exact,
            held,
        }
    })
}

/// `flexfit calibrate MEAS --validate HELD --model MODEL --json`.
fn calibrate_validated(meas: &Path, model: &str) -> Value {
    let out = flexfit(&calibrate_args(
        s(meas),
        &["--validate", s(&data().held), "--model", model, "--json"],
    ));
    serde_json::from_str(&out).expect("JSON")
}

/// The calibration of the shared (noisy) data, once.
fn validated() -> &'static Value {
    static V: OnceLock<Value> = OnceLock::new();
    V.get_or_init(|| calibrate_validated(&data().meas, MODEL))
}

/// The calibration of the noise-free calibration poses with `model`.
fn exact_with(model: &str) -> Value {
    calibrate_validated(&data().exact, model)
}

/// Estimate − injected error of every parameter of a `--json` output.
fn errors_of(v: &Value) -> Vec<(String, f64)> {
    let est = &v["estimate"];
    let mut out: Vec<(String, f64)> = (0..6)
        .map(|i| {
            let name = format!("dz[{}]", i + 1);
            let e = num(&est["dz"][i]) - injected(&name);
            (name, e)
        })
        .collect();
    for key in ["dl1", "dphiz2"] {
        out.push((key.to_string(), num(&est[key]) - injected(key)));
    }
    out
}

fn num(v: &Value) -> f64 {
    v.as_f64().unwrap_or_else(|| panic!("a number: {v}"))
}

/// The PSD noise of the geometry's set-up (0.83 and 1.11 µm per axis) seen in the angles:
/// a = atan((y1 − y2)/(l2 − l1)), so σ_a = √(σ1² + σ2²) / 40 mm = 34.7 µrad.
const ANGLE_NOISE: f64 = 3.465e-5;
/// ... and in x, y: x = ΔX1 − l1 (ΔX2 − ΔX1)/(l2 − l1) = 1.375 ΔX1 − 0.375 ΔX2, so
/// σ_x = √((1.375 σ1)² + (0.375 σ2)²) = 1.215 µm.
const POSITION_NOISE: f64 = 1.215e-6;

#[test]
fn z_lift_is_the_weakest_combination() {
    let v = validated();
    let sv: Vec<f64> = v["singular_values"]
        .as_array()
        .unwrap()
        .iter()
        .map(num)
        .collect();
    assert_eq!(sv.len(), 8);
    let last = v["combinations"]
        .as_array()
        .unwrap()
        .iter()
        .find(|c| c["index"] == 8)
        .expect("the 8th combination is reported");
    // Mostly a z translation of the mirror: the three vertical arms (1, 3, 5) together.
    let m: Vec<f64> = last["motion"].as_array().unwrap().iter().map(num).collect();
    assert!(m[2].abs() > 10.0 * m[0].abs().max(m[1].abs()), "{m:?}");
    let mut names: Vec<&str> = last["parameters"].as_array().unwrap()[..3]
        .iter()
        .map(|p| p[0].as_str().unwrap())
        .collect();
    names.sort();
    assert_eq!(names, ["dz[1]", "dz[3]", "dz[5]"]);
    // The PSDs see a z lift only through the beam tilt, z · tan(angle) with angles of at
    // most 30 mrad here, against direct sensitivities of order 1: a few percent of σ1.
    assert!(sv[7] < 0.05 * sv[0], "{sv:?}");
    assert!(sv[..7].iter().all(|&v| v > sv[7]), "{sv:?}");
}

#[test]
fn identifiable_parameters_are_within_their_95_percent_intervals() {
    let v = validated();
    assert_eq!(v["model"]["name"], MODEL);
    assert_eq!(v["model"]["free_mirror"], "generated");
    eprintln!("estimate {}\nstd {}", v["estimate"], v["std"]);
    eprintln!("interval95 {}", v["interval95"]);
    assert_eq!(v["rank"], 8, "{}", v["rank_selection"]);
    let est = &v["estimate"];
    let int = &v["interval95"];
    let pick = |key: &str, i: Option<usize>| -> (f64, [f64; 2]) {
        let (e, iv) = match i {
            Some(i) => (&est[key][i], &int[key][i]),
            None => (&est[key], &int[key]),
        };
        (num(e), [num(&iv[0]), num(&iv[1])])
    };
    // All eight, the z lift (dz[1] + dz[3] + dz[5], which the PSDs see only through the
    // beam tilt) included.
    for (name, key, i) in [
        ("dz[1]", "dz", Some(0)),
        ("dz[2]", "dz", Some(1)),
        ("dz[3]", "dz", Some(2)),
        ("dz[4]", "dz", Some(3)),
        ("dz[5]", "dz", Some(4)),
        ("dz[6]", "dz", Some(5)),
        ("dl1", "dl1", None),
        ("dphiz2", "dphiz2", None),
    ] {
        let (e, [lo, hi]) = pick(key, i);
        let truth = injected(name);
        eprintln!("{name}: {e:e} in [{lo:e}, {hi:e}], injected {truth:e}");
        assert!(
            lo <= truth && truth <= hi,
            "{name}: {truth} not in [{lo}, {hi}] (estimate {e})"
        );
        // And the interval is informative: narrower than the error itself.
        assert!(hi - lo < truth.abs(), "{name}: [{lo}, {hi}]");
    }
    // Every identified combination jointly: Σ z_j² below the 95 % quantile of χ² with 8
    // degrees of freedom (15.51).
    let mut chi2 = 0.0;
    let mut count = 0;
    for c in v["identifiable"].as_array().unwrap() {
        let truth: f64 = c["coefficients"]
            .as_array()
            .unwrap()
            .iter()
            .map(|p| num(&p[1]) * injected(p[0].as_str().unwrap()))
            .sum();
        let z = (num(&c["estimate"]) - truth) / num(&c["std"]);
        eprintln!("combination {}: z = {z:.3}", c["index"]);
        chi2 += z * z;
        count += 1;
    }
    assert_eq!(count, 8, "rank {}", v["rank"]);
    assert!(chi2 < 15.51, "χ² = {chi2}");
}

#[test]
fn noise_free_errors_are_recovered_to_the_model_accuracy() {
    // Without noise what is left is the model's own error against the flexure model:
    // about 10 nm in set-points (the load correction) and 1 µrad in the pose
    // (the free mirror's pose shift), amplified by the identification's condition
    // number (~70): tenths of a µm, a few µrad.
    let v = exact_with(MODEL);
    for (name, e) in errors_of(&v) {
        eprintln!("{name}: estimate − injected = {e:e}");
        let bound = if name == "dphiz2" { 5e-6 } else { 0.5e-6 };
        assert!(e.abs() < bound, "{name}: off by {e}");
    }
    let val = &v["validation"];
    assert!(num(&val["max_xy"]) < 20e-9, "{val}");
    assert!(num(&val["max_ab"]) < 2e-6, "{val}");
}

#[test]
fn the_held_mirror_model_misreads_the_z_lift() {
    // The same noise-free data with the model of the held mirror (the flexure model's
    // inverse analysis, which the generated `inverse` reproduces): the free mirror's
    // pose shift, up to ~80 µrad at these poses, is absorbed by the weakest combination,
    // the z lift, which comes out biased by more than ten micrometres.
    let v = exact_with("improved-dh+load");
    let errors = errors_of(&v);
    for (name, e) in &errors {
        eprintln!("held-mirror model, {name}: estimate − injected = {e:e}");
    }
    let lift: Vec<f64> = errors
        .iter()
        .filter(|(n, _)| ["dz[1]", "dz[3]", "dz[5]"].contains(&n.as_str()))
        .map(|(_, e)| *e)
        .collect();
    assert!(lift.iter().all(|e| *e > 5e-6), "{lift:?}");
}

#[test]
fn residual_is_at_the_sensor_noise_level() {
    let v = validated();
    let r = &v["residual"]["calibration"];
    let (xy, ab) = (num(&r["rms_xy"]), num(&r["rms_ab"]));
    eprintln!("RMS residual {:.4} µm, {:.3} µrad", xy * 1e6, ab * 1e6);
    // 80 equations, 8 parameters: E[RMS²] = (72/80) σ² for the PSD noise alone; the
    // encoder quantisation (±0.625 µm per actuator) and model error add a little.
    let f = (72.0f64 / 80.0).sqrt();
    assert!(ab > 0.8 * f * ANGLE_NOISE && ab < 1.4 * ANGLE_NOISE, "{ab}");
    assert!(
        xy > 0.6 * f * POSITION_NOISE && xy < 1.4 * POSITION_NOISE,
        "{xy}"
    );
}

#[test]
fn held_out_noise_free_poses_are_within_5_um_and_50_urad() {
    let v = validated();
    let val = &v["validation"];
    eprintln!("validation {val}");
    assert!(num(&val["max_xy"]) < 5e-6, "{val}");
    assert!(num(&val["max_ab"]) < 50e-6, "{val}");
    assert_eq!(val["after"]["max_xy"], val["max_xy"]);
    // Before calibration the errors are those of the injected errors: hundreds of µm.
    assert!(num(&val["before"]["max_xy"]) > 100e-6, "{val}");
    assert!(num(&val["before"]["max_ab"]) > 1e-3, "{val}");
    assert_eq!(v["residual"]["held_out"]["max_xy"], val["max_xy"]);
    assert!(
        v["rank_selection"]["method"]
            .as_str()
            .unwrap()
            .contains("held-out poses"),
        "{}",
        v["rank_selection"]
    );
}

#[test]
fn leave_one_out_without_a_validation_file_and_calibrated_geometry() {
    let d = data();
    let out_path = d.dir.join("calibrated.toml");
    let text = flexfit(&calibrate_args(
        s(&d.meas),
        &["--model", MODEL, "--json", "--out", s(&out_path)],
    ));
    let v: Value = serde_json::from_str(&text).unwrap();
    assert!(
        v["rank_selection"]["method"]
            .as_str()
            .unwrap()
            .contains("leave-one-out"),
        "{}",
        v["rank_selection"]
    );
    let points = v["rank_selection"]["points"].as_array().unwrap();
    assert_eq!(points.len(), 8);
    // Leave-one-out prediction errors are at least the fit's and at the noise level.
    let held = num(&v["residual"]["held_out"]["rms_ab"]);
    let fit = num(&v["residual"]["calibration"]["rms_ab"]);
    assert!(held >= fit && held < 2.0 * ANGLE_NOISE, "{held} {fit}");
    // The written geometry is the calibrated one and the full flexure model of it, with
    // no injected errors, is closer to the truth than the nominal: it parses and its
    // dz are the estimate.
    let g = flexfit_reference::geometry::Geometry::from_path(&out_path).expect("parses");
    let dz: Vec<f64> = v["estimate"]["dz"]
        .as_array()
        .unwrap()
        .iter()
        .map(num)
        .collect();
    for (i, arm) in g.arms().iter().enumerate() {
        assert!((arm.dz - dz[i]).abs() < 1e-15, "arm {}", i + 1);
        assert!((arm.dz - injected(&format!("dz[{}]", i + 1))).abs() < 50e-6);
    }
    let m = g.measurement().unwrap();
    assert!((m.l1 - 0.015 - num(&v["estimate"]["dl1"])).abs() < 1e-15);
    assert!((m.phi_z2 - num(&v["estimate"]["dphiz2"])).abs() < 1e-15);
}

#[test]
fn robust_calibration_flags_a_corrupted_row() {
    let d = data();
    // Row 7 (line 8): PSD 2 reads x2 60 µm too far (e.g. a spot near the edge), 1.5 mrad
    // in b, ~40 times the angular noise.
    let text = std::fs::read_to_string(&d.meas).unwrap();
    let mut lines: Vec<String> = text.lines().map(String::from).collect();
    let mut f: Vec<String> = lines[7].split(',').map(String::from).collect();
    let x2: f64 = f[14].parse().unwrap();
    f[14] = format!("{:e}", x2 + 60e-6);
    lines[7] = f.join(",");
    let bad = d.dir.join("corrupted.csv");
    std::fs::write(&bad, lines.join("\n") + "\n").unwrap();
    let run = |robust: bool| -> Value {
        let mut args = vec![
            "calibrate",
            s(&bad),
            "--validate",
            s(&d.held),
            "--geometry",
            GEOMETRY,
            "--model",
            MODEL,
            "--json",
        ];
        if robust {
            args.push("--robust");
        }
        serde_json::from_str(&flexfit(&args)).unwrap()
    };
    let (plain, robust) = (run(false), run(true));
    let flagged = robust["robust"]["flagged"].as_array().unwrap();
    assert_eq!(flagged.len(), 1, "{flagged:?}");
    assert_eq!(flagged[0]["line"], 8);
    // Reweighted, the held-out poses are as good as with clean data; unweighted, the
    // corrupted row spoils them.
    let (p, r) = (&plain["validation"], &robust["validation"]);
    eprintln!("plain {p}\nrobust {r}");
    assert!(num(&r["max_xy"]) < 5e-6 && num(&r["max_ab"]) < 50e-6, "{r}");
    assert!(num(&p["max_ab"]) > num(&r["max_ab"]), "{p} {r}");
}
