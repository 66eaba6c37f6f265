//! `flexfit ik/fk --model reference`: the full flexure model through the command line.

mod common;
use common::run_in_root as flexfit;

/// The JSON output of a successful run of `args` (in the workspace's root).
fn json_of(args: &[&str]) -> serde_json::Value {
    let (code, stdout, stderr) = flexfit(args);
    assert_eq!(code, 0, "{stderr}");
    common::json(&stdout)
}

#[test]
fn reference_ik_lifts_the_vertical_arms_by_exactly_the_lift() {
    let v = json_of(&[
        "ik",
        "--model",
        "reference",
        "--pose",
        "0,0,1e-4,0,0,0",
        "--json",
    ]);
    assert_eq!(v["model"], "reference");
    let r = &v["results"][0]["actuators"];
    // arms 1, 3, 5 slide along +z and translate rigidly with the mirror
    for i in [0, 2, 4] {
        assert!((r[i].as_f64().unwrap() - 1e-4).abs() < 1e-15, "{r}");
    }
    assert_eq!(v["results"][0]["joints"].as_array().unwrap().len(), 6);
}

#[test]
fn reference_fk_of_equal_vertical_travels_is_a_lift() {
    // equal travels of the vertical arms with the horizontal ones at zero: by the three-fold
    // symmetry of the design the mirror rises without tilting (a, b = 0 to round-off)
    let args = [
        "fk",
        "--model",
        "reference",
        "--actuators",
        "1e-4,0,1e-4,0,1e-4,0",
        "--json",
    ];
    let v = json_of(&args);
    let p: Vec<f64> = v["results"][0]["pose"]
        .as_array()
        .unwrap()
        .iter()
        .map(|x| x.as_f64().unwrap())
        .collect();
    assert!(p[0].abs() < 1e-12 && p[1].abs() < 1e-12, "{p:?}");
    assert!((p[2] - 1e-4).abs() < 1e-8, "{p:?}");
    assert!(p[3].abs() < 1e-12 && p[4].abs() < 1e-12, "{p:?}");
}

#[test]
fn reference_ik_reports_an_unreachable_row_and_goes_on() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path();
    let file = dir.join("poses.csv");
    std::fs::write(
        &file,
        "x,y,z,a,b,c\n0,0,1e-4,0,0,0\n0,0,0,4.0,0,0\n0,0,2e-4,0,0,0\n",
    )
    .unwrap();
    let (code, stdout, stderr) = flexfit(&[
        "ik",
        "--model",
        "reference",
        "--poses",
        file.to_str().unwrap(),
        "--json",
    ]);
    assert_eq!(code, 0, "{stderr}");
    let v: serde_json::Value = serde_json::from_str(&stdout).unwrap();
    let rows = v["results"].as_array().unwrap();
    assert!(rows[0]["actuators"].is_array());
    assert!(rows[1]["error"].is_string());
    assert!((rows[2]["actuators"][0].as_f64().unwrap() - 2e-4).abs() < 1e-15);
}

/// `flexfit compare --json --plot DIR`: one SVG per model, and JSON whose per-pose errors
/// agree with its own statistics (the errors themselves are checked against independent
/// truths in tests/compare_snapshot.rs and fitter/tests/elastic.rs).
#[test]
fn compare_writes_one_plot_per_model() {
    let dir = std::env::temp_dir().join(format!("flexfit-compare-plot-{}", std::process::id()));
    let (code, out, err) = flexfit(&["compare", "--json", "--plot", dir.to_str().unwrap()]);
    assert_eq!(code, 0, "{err}");
    let v: serde_json::Value = serde_json::from_str(&out).expect("stdout is only the JSON");
    let models = v["models"].as_array().unwrap();
    assert_eq!(models.len(), 5);
    for m in models {
        let name = m["model"].as_str().unwrap();
        let path = dir.join(format!("compare_{name}.svg"));
        let svg = std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{path:?}: {e}"));
        assert!(
            svg.starts_with("<svg") && svg.contains("x [mm]"),
            "{path:?}"
        );
        assert!(err.contains(&path.display().to_string()), "{err}");
        let worst = m["per_pose"]
            .as_array()
            .unwrap()
            .iter()
            .flat_map(|e| e.as_array().unwrap().iter().map(|x| x.as_f64().unwrap()))
            .fold(0.0f64, f64::max);
        assert_eq!(worst, m["all"]["max"].as_f64().unwrap(), "{name}");
        assert!(svg.contains(&format!("{:.4} µm)", worst * 1e6)), "{name}");
    }
}
