//! The six-DOF set-up through the command line.

mod common;

// ---------------------------------------------------------------------------------
// Through the command line.
// ---------------------------------------------------------------------------------

use common::{GEOMETRY, TempDir, calibrate_args, fails_one_line as fails, ok, s};

#[test]
fn cli_six_dof_file_identifies_the_z_lift_two_psd_refuses() {
    let t = TempDir::new("cli");
    // Δz with a z lift and Δφz2; no Δl1 (level poses cannot see it with either set-up).
    let errors = s(&t.file(
        "errors.toml",
        "dz = [2.5e-4, -2.0e-4, 1.5e-4, 5.0e-5, 1.5e-4, 3.0e-4]\ndphiz2 = 8.5e-3\n",
    ))
    .to_string();
    // the level poses of the library test: the task-space corners and the centre with
    // no tilt, two of them turned about z
    let level = [
        "0,0,0,0,0,0",
        "2.5e-3,2.5e-3,0,0,0,0",
        "-2.5e-3,2.5e-3,0,0,0,0",
        "-2.5e-3,-2.5e-3,0,0,0,0",
        "2.5e-3,-2.5e-3,0,0,0,0",
        "2.5e-3,2.5e-3,0,0,0,1e-2",
        "-2.5e-3,-2.5e-3,0,0,0,-1e-2",
    ];
    let poses =
        s(&t.file("poses.csv", &format!("x,y,z,a,b,c\n{}\n", level.join("\n")))).to_string();
    let meas = s(&t.path("meas.csv")).to_string();
    let args = |setup: &'static str, out: &str, noise: &'static str| {
        vec![
            "simulate".to_string(),
            "--errors".into(),
            errors.clone(),
            "--poses".into(),
            poses.clone(),
            "--truth".into(),
            "improved-dh".into(),
            "--noise-scale".into(),
            noise.into(),
            "--seed".into(),
            "3".into(),
            "--geometry".into(),
            GEOMETRY.into(),
            "--setup".into(),
            setup.into(),
            "--out".into(),
            out.to_string(),
        ]
    };
    let a = args("six-dof", &meas, "0");
    let summary = ok(&a.iter().map(String::as_str).collect::<Vec<_>>());
    assert!(summary.contains("PSD 3"), "{summary}");
    let text = std::fs::read_to_string(&meas).unwrap();
    let mut lines = text.lines();
    assert_eq!(
        lines.next(),
        Some("x,y,z,a,b,c,r1,r2,r3,r4,r5,r6,x1,y1,x2,y2,y3,z3")
    );
    assert_eq!(lines.count(), level.len());

    // Detected from the header: the six-DOF set-up, full rank, the injected errors.
    let out: serde_json::Value = serde_json::from_str(&ok(&calibrate_args(
        &meas,
        &["--params", "dz,dphiz2", "--json"],
    )))
    .unwrap();
    assert_eq!(out["setup"], "six-dof");
    assert_eq!(out["rank"], 7);
    assert_eq!(out["numerical_rank"], 7);
    assert_eq!(out["converged"], true);
    let want = [2.5e-4, -2.0e-4, 1.5e-4, 5.0e-5, 1.5e-4, 3.0e-4];
    let got: Vec<f64> = out["estimate"]["dz"]
        .as_array()
        .unwrap()
        .iter()
        .map(|v| v.as_f64().unwrap())
        .collect();
    for i in 0..6 {
        assert!(
            (got[i] - want[i]).abs() < 1e-9 * 3e-4,
            "dz[{}]: {got:?}",
            i + 1
        );
    }
    let dphi = out["estimate"]["dphiz2"].as_f64().unwrap();
    assert!((dphi - 8.5e-3).abs() < 1e-9 * 8.5e-3, "{dphi}");
    assert!(
        out["iterations"][0]["max"]["z"].as_f64().unwrap() > 1e-4,
        "{out}"
    );
    assert!(out["residual"]["calibration"]["max_z"].as_f64().unwrap() < 1e-12);

    // The same file read as two-PSD (PSD 3 ignored): refused, naming the z lift.
    let e = fails(&calibrate_args(
        &meas,
        &["--params", "dz,dphiz2", "--setup", "two-psd"],
    ));
    assert!(e.contains("rank 6") && e.contains("two-psd"), "{e}");
    for name in ["dz[1]", "dz[3]", "dz[5]"] {
        assert!(e.contains(name), "{name}: {e}");
    }
    assert!(e.contains("--setup six-dof"), "{e}");

    // A two-PSD file cannot be calibrated as six-DOF.
    let meas2 = s(&t.path("meas2.csv")).to_string();
    let a = args("two-psd", &meas2, "0");
    ok(&a.iter().map(String::as_str).collect::<Vec<_>>());
    let e = fails(&calibrate_args(&meas2, &["--setup", "six-dof"]));
    assert!(e.contains("y3, z3"), "{e}");
    // With the same seed, the two set-ups' files agree on x1 … y2 (PSD 3's noise has
    // its own generator), with noise and without.
    let cols = |f: &str| -> Vec<Vec<String>> {
        std::fs::read_to_string(f)
            .unwrap()
            .lines()
            .skip(1)
            .map(|l| l.split(',').take(16).map(str::to_string).collect())
            .collect()
    };
    assert_eq!(cols(&meas), cols(&meas2));
    let (n6, n2) = (
        s(&t.path("noisy6.csv")).to_string(),
        s(&t.path("noisy2.csv")).to_string(),
    );
    for (setup, f) in [("six-dof", &n6), ("two-psd", &n2)] {
        let a = args(setup, f, "1");
        ok(&a.iter().map(String::as_str).collect::<Vec<_>>());
    }
    assert_eq!(cols(&n6), cols(&n2));
    assert_ne!(cols(&n6), cols(&meas));
}
