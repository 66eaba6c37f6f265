//! The six-DOF set-up through the command line.

mod common;

// ---------------------------------------------------------------------------------
// Through the command line.
// ---------------------------------------------------------------------------------

use common::{GEOMETRY, fails_one_line as fails, ok};

struct TempDir(std::path::PathBuf);

impl TempDir {
    fn new(name: &str) -> Self {
        let dir = std::env::temp_dir().join(format!("flexfit-6dof-{name}-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).expect("temp dir");
        TempDir(dir)
    }

    fn file(&self, name: &str, contents: &str) -> String {
        let p = self.0.join(name);
        std::fs::write(&p, contents).expect("write test file");
        p.to_str().expect("UTF-8 path").to_string()
    }

    fn path(&self, name: &str) -> String {
        self.0.join(name).to_str().expect("UTF-8 path").to_string()
    }
}

impl Drop for TempDir {
    fn drop(&mut self) {
        let _ = std::fs::remove_dir_all(&self.0);
    }
}

#[test]
fn cli_six_dof_file_identifies_the_z_lift_two_psd_refuses() {
    let t = TempDir::new("cli");
    // Δz with a z lift and Δφz2; no Δl1 (level poses cannot see it with either set-up).
    let errors = t.file(
        "errors.toml",
        "dz = [2.5e-4, -2.0e-4, 1.5e-4, 5.0e-5, 1.5e-4, 3.0e-4]\ndphiz2 = 8.5e-3\n",
    );
    let mut poses = String::from("x,y,z,a,b,c\n");
    for p in level_poses() {
        let v = p.to_array();
        poses.push_str(&format!(
            "{:?},{:?},{:?},{:?},{:?},{:?}\n",
            v[0], v[1], v[2], v[3], v[4], v[5]
        ));
    }
    let poses = t.file("poses.csv", &poses);
    let meas = t.path("meas.csv");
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
    assert_eq!(lines.count(), level_poses().len());

    // Detected from the header: the six-DOF set-up, full rank, the injected errors.
    let out: serde_json::Value = serde_json::from_str(&ok(&[
        "calibrate",
        &meas,
        "--params",
        "dz,dphiz2",
        "--geometry",
        GEOMETRY,
        "--json",
    ]))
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
    let e = fails(&[
        "calibrate",
        &meas,
        "--params",
        "dz,dphiz2",
        "--geometry",
        GEOMETRY,
        "--setup",
        "two-psd",
    ]);
    assert!(e.contains("rank 6") && e.contains("two-psd"), "{e}");
    for name in ["dz[1]", "dz[3]", "dz[5]"] {
        assert!(e.contains(name), "{name}: {e}");
    }
    assert!(e.contains("--setup six-dof"), "{e}");

    // A two-PSD file cannot be calibrated as six-DOF.
    let meas2 = t.path("meas2.csv");
    let a = args("two-psd", &meas2, "0");
    ok(&a.iter().map(String::as_str).collect::<Vec<_>>());
    let e = fails(&[
        "calibrate",
        &meas2,
        "--geometry",
        GEOMETRY,
        "--setup",
        "six-dof",
    ]);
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
    let (n6, n2) = (t.path("noisy6.csv"), t.path("noisy2.csv"));
    for (setup, f) in [("six-dof", &n6), ("two-psd", &n2)] {
        let a = args(setup, f, "1");
        ok(&a.iter().map(String::as_str).collect::<Vec<_>>());
    }
    assert_eq!(cols(&n6), cols(&n2));
    assert_ne!(cols(&n6), cols(&meas));
}

#[test]
fn psd3_noise_propagates_as_derived() {
    use flexfit_fitter::calibration::setup::Gaussian;
    // First order at the neutral pose (see `measure`'s module docs): PSDs 1 and 2 give
    // a, b with √(0.83² + 1.11²) µm / 40 mm = 34.7 µrad and w = y + 10 mm · c with
    // √((55 · 0.83)² + (15 · 1.11)²) / 40 = 1.215 µm; PSD 3 then c over the 25 mm lever,
    // √(1.11² + 1.215²) µm / 25 mm = 65.8 µrad, and z = z3 + 35 mm · b,
    // √(1.11² + (35 mm · 34.65 µrad)²) = 1.644 µm; y = 1.4 w − 0.4 y3, 1.758 µm.
    let s = six_dof();
    let r0 = s.all_readings(&Pose::NEUTRAL).unwrap();
    let sig = [0.83e-6, 0.83e-6, 1.11e-6, 1.11e-6, PSD3_NOISE, PSD3_NOISE];
    let mut g = Gaussian::new(7);
    let n = 4000;
    let mut sum2 = [0.0; 6];
    for _ in 0..n {
        let r: [f64; 6] = std::array::from_fn(|k| r0[k] + sig[k] * g.normal());
        let p = s.reconstruct_pose(&r).unwrap();
        for k in 0..6 {
            sum2[k] += p[k] * p[k] / n as f64;
        }
    }
    let std = sum2.map(f64::sqrt);
    eprintln!("std x, y, z, a, b, c: {std:?}");
    // 4000 samples: the std's relative error is about 1.1 %; allow 5 %.
    for (k, want) in [
        (0, 1.215e-6),
        (1, 1.758e-6),
        (2, 1.644e-6),
        (3, 34.65e-6),
        (4, 34.65e-6),
        (5, 65.8e-6),
    ] {
        assert!(
            (std[k] / want - 1.0).abs() < 0.05,
            "{k}: {} vs {want}",
            std[k]
        );
    }
}
