//! The example hexapod (`geometry/hexapod.toml`: a flexure Gough–Stewart hexapod with
//! the actuators inside its struts) through `flexfit simulate` and `flexfit calibrate`.
//! The truth is the full flexure model of the design with the injected errors (its
//! forward analysis: set-points held, platform free), the geometry's two-PSD set-up adds
//! noise; the expected values are the injected errors, their 95 % intervals and the
//! calibration goal on held-out poses, never the program's output.
//!
//! First the meaning of `dz` for a strut arm: the base point moves along the strut's
//! z_i in the kinematic model and in the flexure model alike.

mod common;

use common::{
    HEXAPOD, TempDir, calibrate_args, held_out_csv, json, numbers, ok as flexfit, pattern_csv, s,
    simulate_args,
};
use serde_json::Value;
use std::path::{Path, PathBuf};
use std::sync::OnceLock;

/// The injected errors: strut length offsets (dz) of 100–250 µm, as an assembled
/// hexapod of 80 mm struts has before calibration, and the set-up's path length and
/// PSD rotation errors of the paper's size.
const DZ: [f64; 6] = [1.5e-4, -2.0e-4, 1.0e-4, 2.5e-4, -1.5e-4, 2.0e-4];
const DL1: f64 = 1.0e-3;
const DPHIZ2: f64 = 8.0e-3;

fn errors_toml() -> String {
    format!(
        "dz = [{}]\ndl1 = {DL1:?}\ndphiz2 = {DPHIZ2:?}\n",
        DZ.map(|v| format!("{v:?}")).join(", ")
    )
}

/// The injected error of a parameter name of the calibrate JSON.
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

/// The model calibrated from the noisy measurements. The hexapod's hinges bend by at
/// most 0.022 rad, so the pivot shifts alone are within 0.025 µm of the flexure model's
/// set-points (docs/validation.md) and nothing needs fitting against the flexure model;
/// the platform's pose shift when it is released, which this model lacks, biases the
/// weakest combination (the z lift): by about 2 µm on these poses, a fifth of its
/// noise std.
const MODEL: &str = "improved-dh";

/// The model of a free platform, whose noise-free calibration is bounded by the fits'
/// own residuals alone.
const FREE: &str = "improved-dh+load+free";

/// The calibration goal on noise-free held-out poses (as for the reference mount).
const GOAL_XY: f64 = 5e-6;
const GOAL_AB: f64 = 50e-6;

fn num(v: &Value) -> f64 {
    v.as_f64().unwrap_or_else(|| panic!("a number: {v}"))
}

/// The hexapod file with `dz` of arm 1 set to `dz` (m).
fn with_dz_on_arm_1(dir: &TempDir, dz: f64) -> PathBuf {
    let text = std::fs::read_to_string(HEXAPOD).unwrap();
    let arm1 = text.find("\n[[arms]]").expect("an [[arms]] table");
    let z = arm1 + text[arm1..].find("\nz = ").expect("arm 1's z");
    let end = z + 1 + text[z + 1..].find('\n').expect("end of the line");
    let edited = format!("{}\ndz = {dz:?}{}", &text[..end], &text[end..]);
    dir.file("hexapod-dz.toml", &edited)
}

/// `flexfit ik --model MODEL --geometry FILE --poses POSES --json`: the set-points.
fn setpoints(model: &str, geometry: &Path, poses: &Path) -> Vec<Vec<f64>> {
    let v = json(&flexfit(&[
        "ik",
        "--model",
        model,
        "--geometry",
        s(geometry),
        "--poses",
        s(poses),
        "--json",
    ]));
    v["results"]
        .as_array()
        .unwrap()
        .iter()
        .map(|r| numbers(&r["actuators"]))
        .collect()
}

#[test]
fn dz_moves_a_strut_base_along_its_axis_in_both_models() {
    // At the neutral pose every strut is straight from its base point to the platform:
    // moving arm 1's base point by dz along its own axis z_1 shortens that strut by
    // exactly dz and bends nothing, so its set-point is −dz and the others stay 0
    // (along any other direction it would be −dz times a cosine, and the joints bend).
    // Away from neutral both models must see the same change of set-point.
    let dir = TempDir::new("hexapod dz");
    let dz = 1.0e-4;
    let shifted = with_dz_on_arm_1(&dir, dz);
    let poses = dir.file(
        "poses.csv",
        "x,y,z,a,b,c\n0,0,0,0,0,0\n1e-3,-1e-3,5e-4,1e-2,-1e-2,1e-2\n",
    );
    let nominal = Path::new(HEXAPOD);
    for model in ["reference", MODEL] {
        let r = setpoints(model, &shifted, &poses);
        eprintln!("{model}, dz on arm 1: neutral set-points {:?} m", r[0]);
        assert!((r[0][0] + dz).abs() < 1e-12, "{model}: r1 = {}", r[0][0]);
        for (k, v) in r[0].iter().enumerate().skip(1) {
            assert!(v.abs() < 1e-12, "{model}: r{} = {v}", k + 1);
        }
    }
    let change = |model: &str| -> Vec<f64> {
        let (a, b) = (
            setpoints(model, &shifted, &poses),
            setpoints(model, nominal, &poses),
        );
        a[1].iter().zip(&b[1]).map(|(a, b)| a - b).collect()
    };
    let (flexure, kinematic) = (change("reference"), change(MODEL));
    eprintln!(
        "change of the set-points at the corner: flexure {flexure:?}, kinematic {kinematic:?} m"
    );
    // At the corner strut 1 leans against z_1 by less than the largest hinge angle of
    // the workspace, 0.022 rad, so its length changes by −dz cos(angle), within
    // 1 − cos(0.022) = 2.4e-4 of −dz; the two models' set-points differ by at most
    // 25 nm over the workspace, and by a ten-thousandth of that in their change.
    assert!((kinematic[0] + dz).abs() < 2.5e-4 * dz, "{kinematic:?}");
    assert!((flexure[0] + dz).abs() < 2.5e-4 * dz, "{flexure:?}");
    assert!(
        (flexure[0] - kinematic[0]).abs() < 1e-10,
        "{flexure:?} {kinematic:?}"
    );
    for k in 1..6 {
        assert!(
            flexure[k].abs() < 1e-12 && kinematic[k].abs() < 1e-12,
            "arm {}",
            k + 1
        );
    }
}

struct Data {
    _dir: TempDir,
    meas: PathBuf,
    exact: PathBuf,
    held: PathBuf,
}

/// Simulates once: the paper's pattern scaled to the hexapod's workspace (the corners
/// of ±1 mm, each level and tilted ±10 mrad about x and about y; 20 poses) with noise
/// (seed 1) and without, and 18 noise-free held-out poses inside the workspace.
fn data() -> &'static Data {
    static D: OnceLock<Data> = OnceLock::new();
    D.get_or_init(|| {
        let dir = TempDir::new("hexapod calibration");
        let errors = dir.file("errors.toml", &errors_toml());
        let poses = dir.file("poses.csv", &pattern_csv(1e-3, 0.01));
        let held_poses = dir.file("held_poses.csv", &held_out_csv(0.8e-3, 0.008, 2e-4));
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
                    HEXAPOD,
                ],
            ));
            out
        };
        let meas = simulate(&poses, "meas.csv", "1");
        let exact = simulate(&poses, "exact.csv", "0");
        let held = simulate(&held_poses, "held.csv", "0");
        Data {
            _dir: dir,
            meas,
            exact,
            held,
        }
    })
}

/// `flexfit calibrate MEAS --validate HELD --model MODEL --json` on the hexapod.
fn calibrate(meas: &Path, model: &str) -> Value {
    json(&flexfit(&calibrate_args(
        s(meas),
        &[
            "--validate",
            s(&data().held),
            "--model",
            model,
            "--geometry",
            HEXAPOD,
            "--json",
        ],
    )))
}

/// (name, estimate, std, 95 % interval) of every parameter.
fn estimates(v: &Value) -> Vec<(String, f64, f64, [f64; 2])> {
    let mut out = vec![];
    for i in 0..6 {
        out.push((
            format!("dz[{}]", i + 1),
            num(&v["estimate"]["dz"][i]),
            num(&v["std"]["dz"][i]),
            [
                num(&v["interval95"]["dz"][i][0]),
                num(&v["interval95"]["dz"][i][1]),
            ],
        ));
    }
    for key in ["dl1", "dphiz2"] {
        out.push((
            key.into(),
            num(&v["estimate"][key]),
            num(&v["std"][key]),
            [num(&v["interval95"][key][0]), num(&v["interval95"][key][1])],
        ));
    }
    out
}

#[test]
fn noisy_measurements_recover_the_injected_errors_within_their_intervals() {
    let v = calibrate(&data().meas, MODEL);
    eprintln!(
        "hexapod: rank {}, condition number {}, noise scale {}, dof {}",
        v["rank"], v["condition_number"], v["noise_scale"], v["dof"]
    );
    assert_eq!(v["rank"], 8, "{}", v["rank_selection"]);
    for (name, e, sd, [lo, hi]) in estimates(&v) {
        let truth = injected(&name);
        eprintln!(
            "{name}: estimate − injected {:+.3e} ± {sd:.3e} (95 % [{lo:e}, {hi:e}])",
            e - truth
        );
        assert!(
            lo <= truth && truth <= hi,
            "{name}: {truth} not in [{lo}, {hi}]"
        );
        // informative: the interval is narrower than the error itself
        assert!(hi - lo < truth.abs(), "{name}: [{lo}, {hi}]");
    }
    // every identified combination jointly: Σ z² below the 95 % quantile of χ² with 8
    // degrees of freedom (15.51)
    let mut chi2 = 0.0;
    for c in v["identifiable"].as_array().unwrap() {
        let truth: f64 = c["coefficients"]
            .as_array()
            .unwrap()
            .iter()
            .map(|p| num(&p[1]) * injected(p[0].as_str().unwrap()))
            .sum();
        chi2 += ((num(&c["estimate"]) - truth) / num(&c["std"])).powi(2);
    }
    eprintln!("χ² of the 8 identified combinations: {chi2:.2}");
    assert!(chi2 < 15.51, "χ² = {chi2}");
    let val = &v["validation"];
    eprintln!("held-out: {val}");
    assert!(num(&val["max_xy"]) < GOAL_XY, "{val}");
    assert!(num(&val["max_ab"]) < GOAL_AB, "{val}");
    // before calibration the injected errors are hundreds of µm at the platform
    assert!(num(&val["before"]["max_xy"]) > 100e-6, "{val}");
}

#[test]
fn noise_free_measurements_recover_the_errors_to_the_model_accuracy() {
    // Without noise what is left is the free-platform model's own error against the
    // flexure model: its fits' residuals (load correction 0.11 nm, pose shift 0.04 nm
    // and 0.001 µrad on their samples) amplified by the identification's condition
    // number (about 220): a few tens of nanometres at most.
    let v = calibrate(&data().exact, FREE);
    for (name, e, _, _) in estimates(&v) {
        let err = e - injected(&name);
        eprintln!("noise-free {name}: estimate − injected {err:+.3e}");
        let bound = if name == "dphiz2" { 1e-6 } else { 0.1e-6 };
        assert!(err.abs() < bound, "{name}: off by {err}");
    }
    let val = &v["validation"];
    eprintln!("noise-free held-out: {val}");
    assert!(num(&val["max_xy"]) < 5e-9, "{val}");
    assert!(num(&val["max_ab"]) < 0.1e-6, "{val}");
}
