//! Measurement files read by column name, repeated readings averaged into one pose,
//! the paper trajectory with returns to the origin, and `calibrate --plot`. The
//! improved D-H model with the errors is the truth (no model error), so what is left is
//! noise, whose statistics give the tolerances.

use std::path::{Path, PathBuf};

mod common;
use common::{
    GEOMETRY, TempDir, calibrate_args, fails_one_line as fails, json, numbers, ok, pattern_csv, s,
    simulate_args,
};

/// Errors of the paper's section 4.4 kind, a fifth of its sizes.
const ERRORS: &str = "\
dz = [2.0e-5, -1.0e-5, 1.5e-5, 5.0e-6, -2.0e-5, 1.0e-5]
dl1 = 2.0e-4
dphiz2 = 1.0e-3
";

/// Errors small enough that the paper trajectory's ±45 mrad poses (24 µm from PSD 2's
/// edge) keep the spot on the sensor: 1 µm of Δz tilts the mirror by about 40 µrad,
/// which moves the spot on PSD 2 by about 4 µm.
const SMALL_ERRORS: &str = "\
dz = [2.0e-6, -1.0e-6, 1.5e-6, 5.0e-7, -2.0e-6, 1.0e-6]
dl1 = 2.0e-4
dphiz2 = 1.0e-4
";

/// Every number of the JSON `estimate` or `std` object in key order (dz[1..6], dl1,
/// dphiz2).
fn values(v: &serde_json::Value) -> Vec<f64> {
    let mut out = numbers(&v["dz"]);
    out.push(v["dl1"].as_f64().unwrap());
    out.push(v["dphiz2"].as_f64().unwrap());
    out
}

/// The rows of a measurement file as (header, rows of fields).
fn table(path: &Path) -> (Vec<String>, Vec<Vec<String>>) {
    let text = std::fs::read_to_string(path).unwrap();
    let mut lines = text.lines();
    let header = lines.next().unwrap().split(',').map(String::from).collect();
    let rows = lines
        .map(|l| l.split(',').map(String::from).collect())
        .collect();
    (header, rows)
}

fn write_table(t: &TempDir, name: &str, header: &[String], rows: &[Vec<String>]) -> PathBuf {
    let mut s = header.join(",") + "\n";
    for r in rows {
        s += &(r.join(",") + "\n");
    }
    t.file(name, &s)
}

/// The reference geometry without encoder quantisation (`encoder_resolution = 0`): the
/// noise is then the PSDs' alone, which averaging divides by N exactly.
fn unquantised_geometry(t: &TempDir) -> PathBuf {
    let text = std::fs::read_to_string(GEOMETRY).unwrap();
    let changed = text.replace("encoder_resolution = 1.25e-6", "encoder_resolution = 0.0");
    assert_ne!(changed, text);
    t.file("unquantised.toml", &changed)
}

/// 40 poses: the ±2 mm, ±30 mrad pattern and the ±1 mm, ±15 mrad one.
fn forty_poses(t: &TempDir) -> PathBuf {
    let a = pattern_csv(2e-3, 30e-3);
    let b = pattern_csv(1e-3, 15e-3);
    let body: String = b.lines().skip(1).map(|l| format!("{l}\n")).collect();
    t.file("poses.csv", &format!("{a}{body}"))
}

#[test]
fn columns_are_matched_by_name_and_bad_columns_are_named() {
    let t = TempDir::new("columns");
    let errors = t.file("errors.toml", ERRORS);
    let poses = t.file("poses.csv", &pattern_csv(2e-3, 30e-3));
    let meas = t.path("meas.csv");
    ok(&simulate_args(
        s(&errors),
        s(&meas),
        &[
            "--poses",
            s(&poses),
            "--truth",
            "improved-dh",
            "--seed",
            "4",
        ],
    ));
    let reference = json(&ok(&calibrate_args(s(&meas), &["--json"])));
    // the columns reversed, with a time column in the middle: the same calibration
    let (header, rows) = table(&meas);
    let mut h2: Vec<String> = header.iter().rev().cloned().collect();
    h2.insert(5, "t".into());
    let rows2: Vec<Vec<String>> = rows
        .iter()
        .enumerate()
        .map(|(i, r)| {
            let mut v: Vec<String> = r.iter().rev().cloned().collect();
            v.insert(5, format!("{}", 0.25 * i as f64));
            v
        })
        .collect();
    let shuffled = write_table(&t, "shuffled.csv", &h2, &rows2);
    let other = json(&ok(&calibrate_args(s(&shuffled), &["--json"])));
    for key in ["estimate", "std", "interval95", "noise_scale", "dof"] {
        assert_eq!(reference[key], other[key], "{key}");
    }
    assert_eq!(other["readings"]["rows"], 20);
    assert_eq!(other["readings"]["poses"], 20);
    assert_eq!(other["readings"]["averaged_rows"], 0);
    assert!(other["readings"]["within_noise_scale"].is_null());

    let calibrate = |name: &str, header: &[String], rows: &[Vec<String>]| {
        let p = write_table(&t, name, header, rows);
        fails(&calibrate_args(s(&p), &[]))
    };
    // an unknown column
    let mut h3 = header.clone();
    h3.push("temperature".into());
    let rows3: Vec<Vec<String>> = rows
        .iter()
        .map(|r| [r.clone(), vec!["20".into()]].concat())
        .collect();
    let e = calibrate("unknown.csv", &h3, &rows3);
    assert!(
        e.contains("unknown.csv: line 1, column 17: unknown column `temperature`")
            && e.contains("optionally y3, z3, pose_id, t"),
        "{e}"
    );
    // a missing column, a column twice
    let e = calibrate(
        "missing.csv",
        &header[1..],
        &rows.iter().map(|r| r[1..].to_vec()).collect::<Vec<_>>(),
    );
    assert!(e.contains("line 1: column `x` is missing"), "{e}");
    let mut h4 = header.clone();
    h4[15] = "x1".into();
    let e = calibrate("twice.csv", &h4, &rows);
    assert!(e.contains("line 1, column 16: `x1` a second time"), "{e}");
    // y3 without z3
    let e = calibrate(
        "half.csv",
        &h3.iter()
            .map(|c| {
                if c == "temperature" {
                    "y3".to_string()
                } else {
                    c.clone()
                }
            })
            .collect::<Vec<_>>(),
        &rows3,
    );
    assert!(e.contains("column `y3` without `z3`"), "{e}");

    // pose_id: an integer, one pose per id, consecutive
    let with_ids = |ids: &[&str]| -> (Vec<String>, Vec<Vec<String>>) {
        let mut h = header.clone();
        h.push("pose_id".into());
        let r = rows
            .iter()
            .zip(ids.iter().chain(std::iter::repeat(&"99")))
            .enumerate()
            .map(|(i, (r, id))| {
                let id = if *id == "99" {
                    format!("{}", 100 + i)
                } else {
                    id.to_string()
                };
                [r.clone(), vec![id]].concat()
            })
            .collect();
        (h, r)
    };
    let (h, r) = with_ids(&["1", "1.5"]);
    let e = calibrate("fraction.csv", &h, &r);
    assert!(
        e.contains("fraction.csv: line 3, column `pose_id`: `1.5` is not an integer"),
        "{e}"
    );
    // rows 1 and 2 are different poses (the pattern's corner level and tilted)
    let (h, r) = with_ids(&["7", "7"]);
    let e = calibrate("mixed.csv", &h, &r);
    assert!(
        e.contains("mixed.csv: line 3, column `a`: pose_id 7 has another commanded pose")
            && e.contains("than on line 2"),
        "{e}"
    );
    let (h, r) = with_ids(&["1", "2", "1"]);
    let e = calibrate("reused.csv", &h, &r);
    assert!(
        e.contains("reused.csv: line 4, column `pose_id`: pose_id 1 again after other poses")
            && e.contains("end on line 2"),
        "{e}"
    );
    // distinct ids: the same calibration as without the column
    let (h, r) = with_ids(&[]);
    let p = write_table(&t, "ids.csv", &h, &r);
    let by_id = json(&ok(&calibrate_args(s(&p), &["--json"])));
    assert_eq!(by_id["estimate"], reference["estimate"]);
    assert_eq!(by_id["readings"]["grouped_by"], "pose_id");
}

#[test]
fn paper_returns_visits_the_origin_after_every_pose_and_keeps_returns_apart() {
    let t = TempDir::new("returns");
    let errors = t.file("errors.toml", SMALL_ERRORS);
    let meas = t.path("meas.csv");
    let summary = ok(&simulate_args(
        s(&errors),
        s(&meas),
        &["--trajectory", "paper-returns", "--truth", "improved-dh"],
    ));
    assert!(summary.contains("wrote 40 measurements"), "{summary}");
    let (header, rows) = table(&meas);
    assert_eq!(header.len(), 16);
    assert_eq!(rows.len(), 40);
    // the paper's poses: corners (±2.5 mm), each level and ±45 mrad about x and y
    let mut k = 0;
    for (sx, sy) in [(1.0, 1.0), (-1.0, 1.0), (-1.0, -1.0), (1.0, -1.0)] {
        for (a, b) in [
            (0.0, 0.0),
            (45e-3, 0.0),
            (-45e-3, 0.0),
            (0.0, 45e-3),
            (0.0, -45e-3),
        ] {
            let pose: Vec<f64> = rows[2 * k][..6]
                .iter()
                .map(|v| v.parse().unwrap())
                .collect();
            assert_eq!(
                pose,
                vec![sx * 2.5e-3, sy * 2.5e-3, 0.0, a, b, 0.0],
                "row {}",
                2 * k
            );
            let origin: Vec<f64> = rows[2 * k + 1][..6]
                .iter()
                .map(|v| v.parse().unwrap())
                .collect();
            assert_eq!(origin, vec![0.0; 6]);
            // the same set-points at every return (the nominal inverse of the origin)
            assert_eq!(rows[2 * k + 1][6..12], rows[1][6..12]);
            k += 1;
        }
    }
    // the returns are separate poses, not readings to average
    let out = json(&ok(&calibrate_args(s(&meas), &["--json"])));
    assert_eq!(out["poses"], 40);
    assert_eq!(out["readings"]["averaged_rows"], 0);
    // with three readings of each: a pose_id column, 120 rows averaged into 40 poses
    let rep = t.path("rep.csv");
    let summary = ok(&simulate_args(
        s(&errors),
        s(&rep),
        &[
            "--trajectory",
            "paper-returns",
            "--truth",
            "improved-dh",
            "--repeat",
            "3",
        ],
    ));
    assert!(
        summary.contains("3 readings of each of 40 poses"),
        "{summary}"
    );
    let (header, rows) = table(&rep);
    assert_eq!(header.last().unwrap(), "pose_id");
    assert_eq!(rows.len(), 120);
    for (i, r) in rows.iter().enumerate() {
        assert_eq!(r[16], format!("{}", i / 3 + 1));
        assert_eq!(r[..12], rows[3 * (i / 3)][..12]);
    }
    let out = json(&ok(&calibrate_args(s(&rep), &["--json"])));
    let r = &out["readings"];
    assert_eq!(
        (r["rows"].as_u64(), r["poses"].as_u64()),
        (Some(120), Some(40))
    );
    assert_eq!(r["averaged_rows"], 120);
    assert_eq!(r["averaged_poses"], 40);
    assert_eq!(r["max_per_pose"], 3);
    assert!(fails(&simulate_args(s(&errors), s(&rep), &["--repeat", "0"])).contains("--repeat 0"));
}

#[test]
fn an_averaged_pose_is_its_mean_reading_with_the_psd_noise_divided_by_n() {
    let t = TempDir::new("mean");
    let geometry = unquantised_geometry(&t);
    let g = s(&geometry);
    let errors = t.file("errors.toml", ERRORS);
    let poses = t.file("poses.csv", &pattern_csv(2e-3, 30e-3));
    let rep = t.path("rep.csv");
    ok(&simulate_args(
        s(&errors),
        s(&rep),
        &[
            "--poses",
            s(&poses),
            "--truth",
            "improved-dh",
            "--repeat",
            "5",
            "--geometry",
            g,
        ],
    ));
    // the test's own mean of each pose's five rows (the same order of additions)
    let (header, rows) = table(&rep);
    let means: Vec<Vec<String>> = rows
        .chunks(5)
        .map(|c| {
            let mut r = c[0][..12].to_vec();
            for k in 12..16 {
                let sum: f64 = c.iter().map(|r| r[k].parse::<f64>().unwrap()).sum();
                r.push(format!("{:e}", sum / 5.0));
            }
            r
        })
        .collect();
    let mean = write_table(&t, "mean.csv", &header[..16], &means);
    let args = ["--json", "--rank", "8", "--geometry", g];
    let a = json(&ok(&calibrate_args(s(&rep), &args)));
    let m = json(&ok(&calibrate_args(s(&mean), &args)));
    // the same equations and weights: the same estimate
    for (x, y) in values(&a["estimate"]).iter().zip(values(&m["estimate"])) {
        assert!((x - y).abs() <= 1e-12 * y.abs().max(1e-6), "{x} vs {y}");
    }
    // the averaged file's noise model is the mean file's divided by 5 and the residual
    // is the same, so its noise scale is √5 times larger and the std are the same: the
    // residual, not the count, says how good the readings are
    let ratio = a["noise_scale"].as_f64().unwrap() / m["noise_scale"].as_f64().unwrap();
    assert!((ratio - 5f64.sqrt()).abs() < 1e-9, "{ratio}");
    for (x, y) in values(&a["std"]).iter().zip(values(&m["std"])) {
        assert!((x - y).abs() <= 1e-9 * y, "{x} vs {y}");
    }
    // the degrees of freedom are traces of C⁻¹-weighted products: the same up to rounding
    let (nu_a, nu_m) = (a["dof"].as_f64().unwrap(), m["dof"].as_f64().unwrap());
    assert!((nu_a - nu_m).abs() < 1e-9 * nu_m, "{nu_a} vs {nu_m}");
}

#[test]
fn five_readings_a_pose_divide_the_std_by_sqrt_5() {
    let t = TempDir::new("sqrt5");
    let geometry = unquantised_geometry(&t);
    let g = s(&geometry);
    let errors = t.file("errors.toml", ERRORS);
    let poses = forty_poses(&t);
    let (single, rep) = (t.path("single.csv"), t.path("rep.csv"));
    let sim = |out: &Path, seed: &str, repeat: &str| {
        ok(&simulate_args(
            s(&errors),
            s(out),
            &[
                "--poses",
                s(&poses),
                "--truth",
                "improved-dh",
                "--seed",
                seed,
                "--repeat",
                repeat,
                "--geometry",
                g,
            ],
        ));
    };
    // independent noise: other seeds
    sim(&single, "11", "1");
    sim(&rep, "12", "5");
    let args = ["--json", "--rank", "8", "--geometry", g];
    let one = json(&ok(&calibrate_args(s(&single), &args)));
    let avg = json(&ok(&calibrate_args(s(&rep), &args)));
    let r = &avg["readings"];
    assert_eq!(
        (r["rows"].as_u64(), r["poses"].as_u64()),
        (Some(200), Some(40))
    );
    assert_eq!(r["averaged_rows"], 200);
    let (s1, s5) = (
        one["noise_scale"].as_f64().unwrap(),
        avg["noise_scale"].as_f64().unwrap(),
    );
    let (nu1, nu5) = (one["dof"].as_f64().unwrap(), avg["dof"].as_f64().unwrap());
    // about 40 poses × 4 equations − 8 parameters (exactly that for generalised least
    // squares; the condition-number weights move it a little)
    assert!(
        (140.0..170.0).contains(&nu1) && (140.0..170.0).contains(&nu5),
        "{nu1} {nu5}"
    );
    // ŝ² ~ χ²(ν)/ν: ln ŝ has the standard deviation √(1/2ν); 4 of them
    for (scale, nu) in [(s1, nu1), (s5, nu5)] {
        assert!(scale.ln().abs() < 4.0 * (0.5 / nu).sqrt(), "{scale} ({nu})");
    }
    // the readings' spread at rest: 40 poses × 4 readings × (5 − 1) degrees of freedom
    let (sw, nuw) = (
        r["within_noise_scale"].as_f64().unwrap(),
        r["within_dof"].as_f64().unwrap(),
    );
    assert_eq!(nuw, 640.0);
    assert!(sw.ln().abs() < 4.0 * (0.5 / nuw).sqrt(), "{sw}");
    let (std1, std5) = (values(&one["std"]), values(&avg["std"]));
    let (est1, est5) = (values(&one["estimate"]), values(&avg["estimate"]));
    let bound = 4.0 * (0.5 / nu1 + 0.5 / nu5).sqrt();
    for j in 0..8 {
        // in units of the noise scale the std are 1/√5 of the single reading's: the PSD
        // noise of a mean of 5 independent readings (no quantisation here); the
        // remaining difference is the Jacobian at two estimates a few σ apart
        let unscaled = (std5[j] / s5) / (std1[j] / s1);
        assert!(
            (unscaled * 5f64.sqrt() - 1.0).abs() < 1e-3,
            "parameter {j}: {unscaled}"
        );
        // the reported std carry the two noise scales, independent estimates
        let reported = std5[j] / std1[j] * 5f64.sqrt();
        assert!(
            reported.ln().abs() < bound,
            "parameter {j}: {reported} ({bound})"
        );
        // the estimates of independent noise differ by N(0, σ1² + σ5²)
        let z = (est5[j] - est1[j]) / (std1[j].powi(2) + std5[j].powi(2)).sqrt();
        assert!(z.abs() < 3.5, "parameter {j}: z = {z}");
        eprintln!(
            "parameter {j}: std {:.4e} → {:.4e} (ratio {:.4}, unscaled {:.6}), z = {z:+.2}",
            std1[j],
            std5[j],
            std5[j] / std1[j],
            unscaled
        );
    }
    eprintln!("noise scales {s1:.4} {s5:.4}, within {sw:.4}");
}

/// The names of `svg`'s root element and of all its elements, parsed as XML.
fn elements(svg: &str) -> (String, Vec<String>) {
    let doc = roxmltree::Document::parse(svg).unwrap_or_else(|e| panic!("not XML: {e}"));
    let root = doc.root_element();
    let names = root
        .descendants()
        .filter(|n| n.is_element())
        .map(|n| n.tag_name().name().to_string())
        .collect();
    (root.tag_name().name().to_string(), names)
}

#[test]
fn plots_show_every_pose_and_parameter_and_refuse_an_input() {
    let t = TempDir::new("plots");
    let errors = t.file("errors.toml", ERRORS);
    let poses = t.file("poses.csv", &pattern_csv(2e-3, 30e-3));
    let meas = t.path("meas.csv");
    ok(&simulate_args(
        s(&errors),
        s(&meas),
        &["--poses", s(&poses), "--truth", "improved-dh"],
    ));
    let dir = t.path("plots");
    let out = json(&ok(&calibrate_args(
        s(&meas),
        &["--json", "--plot", s(&dir)],
    )));
    let circles = |name: &str| {
        let text = std::fs::read_to_string(dir.join(name)).unwrap();
        let (root, names) = elements(&text);
        assert_eq!(root, "svg", "{name}");
        names.iter().filter(|n| *n == "circle").count()
    };
    // one circle per pose and coordinate, before and after
    assert_eq!(circles("residuals.svg"), 2 * 4 * 20);
    // one per singular value and one per rank of the scan
    let scan = out["rank_selection"]["points"].as_array().unwrap().len();
    assert_eq!(scan, 8);
    assert_eq!(circles("singular_values.svg"), 8 + scan);
    // one per parameter
    assert_eq!(circles("estimates.svg"), 8);
    let text = std::fs::read_to_string(dir.join("residuals.svg")).unwrap();
    assert!(text.contains("[µm]") && text.contains("[µrad]"));
    // the measurement file as the folder, or as one of the plots in it
    let e = fails(&calibrate_args(s(&meas), &["--plot", s(&meas)]));
    assert!(e.contains("--plot") && e.contains("input"), "{e}");
    let inside = t.path("inside");
    std::fs::create_dir(&inside).unwrap();
    let as_plot = inside.join("residuals.svg");
    std::fs::copy(&meas, &as_plot).unwrap();
    let e = fails(&calibrate_args(s(&as_plot), &["--plot", s(&inside)]));
    assert!(e.contains("residuals.svg") && e.contains("input"), "{e}");
    assert_eq!(
        std::fs::read(&as_plot).unwrap(),
        std::fs::read(&meas).unwrap()
    );
}
