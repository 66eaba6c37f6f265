//! End-to-end tests of `flexfit fit`, `flexfit ik` and `flexfit fk`: the binary is run as a
//! user would run it and its output parsed.
//!
//! Reference numbers are computed here from the design's stated dimensions or
//! from closed forms, never copied from the program's output.

use std::path::Path;

mod common;
use common::{GEOMETRY, TempDir, fails, flexfit, json, numbers, ok, s};

/// A row of six numbers as CSV, each in shortest round-trip form.
fn csv_row(v: &[f64]) -> String {
    v.iter()
        .map(|x| format!("{x:?}"))
        .collect::<Vec<_>>()
        .join(",")
}

#[test]
fn ik_first_order_vertical_translation_matches_the_rigid_link_lengths() {
    let z = 1e-4;
    let out = json(&ok(&[
        "ik",
        "--model",
        "first-order",
        "--geometry",
        GEOMETRY,
        "--pose",
        "0,0,1e-4,0,0,0",
        "--json",
    ]));
    assert_eq!(out["model"], "first-order");
    let results = out["results"].as_array().unwrap();
    assert_eq!(results.len(), 1);
    assert_eq!(numbers(&results[0]["pose"]), [0.0, 0.0, z, 0.0, 0.0, 0.0]);
    let r = numbers(&results[0]["actuators"]);
    assert_eq!(r.len(), 6);
    // Arms 1, 3, 5 push along +Z: the link just moves with the mirror, r = z. The kinematics
    // evaluates |p' − b| − |p − b| in a cancellation-free form whose rounding may leave the
    // last bit, hence 2 ulp rather than bit equality.
    for i in [0, 2, 4] {
        assert!(
            (r[i] - z).abs() <= 2.0 * f64::EPSILON * z,
            "arm {}: r = {:e}, expected {z:e}",
            i + 1,
            r[i]
        );
    }
    // Arms 2, 4, 6 lie in the mirror plane: p at radius 25 mm, azimuth φ, arm direction
    // (−sin φ, cos φ, 0), base 74 mm behind p; r = |p' − b| − |p − b| with p' = p + z e_z.
    let norm = |v: [f64; 3]| (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt();
    for (i, phi_deg) in [(1, 30.0f64), (3, 150.0), (5, 270.0)] {
        let phi = phi_deg.to_radians();
        let p = [0.025 * phi.cos(), 0.025 * phi.sin(), 0.0];
        let dir = [-phi.sin(), phi.cos(), 0.0];
        let b = [p[0] - 0.074 * dir[0], p[1] - 0.074 * dir[1], 0.0];
        let expected = norm([p[0] - b[0], p[1] - b[1], z]) - norm([p[0] - b[0], p[1] - b[1], 0.0]);
        // ≈ z²/(2 · 74 mm) = 6.76e-8 m; the subtraction above loses ~1e-17 m
        assert!((expected - z * z / (2.0 * 0.074)).abs() < 1e-11);
        assert!(
            (r[i] - expected).abs() < 1e-16,
            "arm {}: r = {:e}, expected {expected:e}",
            i + 1,
            r[i]
        );
    }
    // The first-order model has no joint angles; the joint vector carries r.
    let joints = results[0]["joints"].as_array().unwrap();
    assert_eq!(joints.len(), 6);
    for (j, &ri) in joints.iter().zip(&r) {
        assert_eq!(numbers(j), [ri, 0.0, 0.0, 0.0, 0.0, 0.0]);
    }
}

/// Workspace poses (m, rad), some with negative components.
const POSES: [[f64; 6]; 4] = [
    [1e-3, -2e-3, 3e-4, 0.02, -0.03, 0.005],
    [-2.4e-3, 2.4e-3, -4.5e-4, -0.044, 0.044, -0.0095],
    [0.0, 0.0, 0.0, 0.0, 0.0, 0.0],
    [5e-4, 1.5e-3, 1e-4, -0.01, 0.0, 0.008],
];

fn round_trip(model: &str) {
    let dir = TempDir::new(&format!("roundtrip-{model}"));
    let mut text = String::from("x,y,z,a,b,c\n");
    for p in POSES {
        text += &csv_row(&p);
        text.push('\n');
    }
    let poses = dir.file("poses.csv", &text);
    let run = |cmd: &str, flag: &str, file: &Path| {
        json(&ok(&[
            cmd,
            "--model",
            model,
            "--geometry",
            GEOMETRY,
            flag,
            s(file),
            "--json",
        ]))
    };
    let ik = run("ik", "--poses", &poses);
    assert_eq!(ik["model"], model);
    let ik = ik["results"].as_array().unwrap();
    assert_eq!(ik.len(), POSES.len());
    let mut text = String::from("r1,r2,r3,r4,r5,r6\n");
    for (row, p) in ik.iter().zip(POSES) {
        assert_eq!(numbers(&row["pose"]), p);
        assert!(row.get("error").is_none(), "{row}");
        let joints = row["joints"].as_array().unwrap();
        let r = numbers(&row["actuators"]);
        for (j, ri) in joints.iter().zip(&r) {
            // the joint vector starts with the set-point
            assert_eq!(numbers(j)[0], *ri);
        }
        text += &csv_row(&r);
        text.push('\n');
    }
    let file = dir.file("actuators.csv", &text);
    let fk = run("fk", "--actuators-file", &file);
    let fk = fk["results"].as_array().unwrap();
    assert_eq!(fk.len(), POSES.len());
    for (row, p) in fk.iter().zip(POSES) {
        let back = numbers(&row["pose"]);
        for k in 0..6 {
            assert!(
                (back[k] - p[k]).abs() <= 1e-12,
                "{model}: pose {p:?} came back as {back:?}"
            );
        }
    }
    // The single-value form, with negative numbers and without `=`.
    let r = numbers(&ik[1]["actuators"]);
    assert!(r.iter().any(|&v| v < 0.0));
    let one = json(&ok(&[
        "fk",
        "--model",
        model,
        "--geometry",
        GEOMETRY,
        "--actuators",
        &csv_row(&r),
        "--json",
    ]));
    let back = numbers(&one["results"][0]["pose"]);
    for k in 0..6 {
        assert!((back[k] - POSES[1][k]).abs() <= 1e-12);
    }
}

#[test]
fn ik_then_fk_returns_the_pose_improved_dh() {
    round_trip("improved-dh");
}

#[test]
fn ik_then_fk_returns_the_pose_basic_dh() {
    round_trip("basic-dh");
}

#[test]
fn generated_model_is_the_improved_model_fitted_now_bit_for_bit() {
    let pose = csv_row(&POSES[0]);
    let run = |args: &[&str]| {
        let mut all = vec!["ik", "--pose", &pose, "--json"];
        all.extend(args);
        let out = json(&ok(&all));
        numbers(&out["results"][0]["actuators"])
    };
    // the crate's constants (no geometry file needed), against the same model fitted
    // now from the file it was generated from: the builder rounds as the generator does
    let generated = run(&["--model", "generated"]);
    let now = run(&[
        "--model",
        "improved-dh+load",
        "--constants",
        "fit",
        "--geometry",
        GEOMETRY,
    ]);
    assert_eq!(generated, now);
    // `generated` is `improved-dh+load --constants generated`, for its own geometry only
    let dir = tempfile::tempdir().unwrap();
    let other = dir.path().join("other.toml");
    let text = std::fs::read_to_string(GEOMETRY).unwrap();
    std::fs::write(&other, format!("{text}\n# other bytes\n")).unwrap();
    let other = other.to_str().unwrap();
    let zero = ["--pose", "0,0,0,0,0,0"];
    let msg = fails(
        &[
            &["ik", "--model", "generated", "--geometry", other][..],
            &zero,
        ]
        .concat(),
    );
    assert!(msg.contains("not the generated crate's"), "{msg}");
    let msg = fails(
        &[
            &[
                "ik",
                "--model",
                "improved-dh+load",
                "--constants",
                "generated",
            ][..],
            &["--geometry", other],
            &zero,
        ]
        .concat(),
    );
    assert!(msg.contains("not the generated crate's"), "{msg}");
    let msg = fails(
        &[
            &["ik", "--model", "generated", "--constants", "fit"][..],
            &zero,
        ]
        .concat(),
    );
    assert!(msg.contains("contradicts"), "{msg}");
}

#[test]
fn free_mirror_set_points_put_the_flexure_models_free_mirror_at_the_pose() {
    // The physical check of `generated+free`: the full flexure model's forward analysis
    // (sliders held at the set-points, mirror free) of its set-points lands at the
    // commanded pose, while the held-mirror set-points of `generated` miss it by the free
    // mirror's pose shift. A workspace corner at full tilt.
    let pose = [2.5e-3, -2.5e-3, 0.0, 0.045, -0.045, 0.01];
    let ik = |model: &str| {
        numbers(
            &json(&ok(&[
                "ik",
                "--model",
                model,
                "--pose",
                &csv_row(&pose),
                "--json",
            ]))["results"][0]["actuators"],
        )
    };
    let fk = |model: &str, r: &[f64]| {
        let mut args = vec!["fk", "--model", model, "--json"];
        let r = csv_row(r);
        args.extend(["--actuators", &r]);
        if model == "reference" {
            args.extend(["--geometry", GEOMETRY]);
        }
        numbers(&json(&ok(&args))["results"][0]["pose"])
    };
    let miss = |p: &[f64]| -> [f64; 2] {
        let t = (0..3).fold(0.0f64, |a, k| a.max((p[k] - pose[k]).abs()));
        let r = (3..6).fold(0.0f64, |a, k| a.max((p[k] - pose[k]).abs()));
        [t, r]
    };
    let free = ik("generated+free");
    let held = ik("generated");
    // its own forward undoes it
    let own = miss(&fk("generated+free", &free));
    assert!(own[0] < 1e-12 && own[1] < 1e-12, "{own:?}");
    // the flexure model's free mirror: at the pose to the fits' accuracy (the load
    // correction's ~10 nm of set-point, the pose shift's < 1 µrad)
    let physical = miss(&fk("reference", &free));
    eprintln!("free-mirror set-points: reference forward misses by {physical:?}");
    assert!(physical[0] < 50e-9 && physical[1] < 2e-6, "{physical:?}");
    // the held-mirror set-points: tens of µrad off
    let held_miss = miss(&fk("reference", &held));
    eprintln!("held-mirror set-points: reference forward misses by {held_miss:?}");
    assert!(held_miss[1] > 20e-6, "{held_miss:?}");
}

#[test]
fn unreachable_pose_is_a_row_error_not_a_failure() {
    let dir = TempDir::new("unreachable");
    let poses = dir.file(
        "poses.csv",
        " x , y , z , a , b , c \n1e-3, 0, 0, 0, 0, 0\n1, 0, 0, 0, 0, 0\n0, 1e-3, -1e-4, 0.01, 0, 0\n",
    );
    let args = [
        "ik",
        "--model",
        "basic-dh",
        "--geometry",
        GEOMETRY,
        "--poses",
        s(&poses),
    ];
    let out = json(&ok(&[&args[..], &["--json"]].concat()));
    let results = out["results"].as_array().unwrap();
    assert_eq!(results.len(), 3);
    let failed: Vec<usize> = (0..3)
        .filter(|&i| results[i].get("error").is_some())
        .collect();
    assert_eq!(failed, [1]);
    assert_eq!(numbers(&results[1]["pose"]), [1.0, 0.0, 0.0, 0.0, 0.0, 0.0]);
    assert!(results[1].get("actuators").is_none());
    assert!(results[1]["error"].as_str().unwrap().contains("converge"));
    for i in [0, 2] {
        assert_eq!(numbers(&results[i]["actuators"]).len(), 6);
        assert_eq!(results[i]["joints"].as_array().unwrap().len(), 6);
    }
    let table = ok(&args);
    assert_eq!(table.matches("error:").count(), 1, "{table}");
    // the table labels rows by their line in the file: the header is line 1
    let failed = table.lines().find(|l| l.contains("error:")).unwrap();
    assert_eq!(failed.split_whitespace().next(), Some("3"), "{table}");
}

#[test]
fn malformed_batch_files_name_file_line_and_column() {
    let dir = TempDir::new("malformed");
    let cases: [(&str, &str, &str, &[&str]); 8] = [
        (
            "header.csv",
            "x,y,q,a,b,c\n0,0,0,0,0,0\n",
            "ik",
            &["line 1", "`z`"],
        ),
        (
            "short.csv",
            "x,y,z,a,b,c\n0,0,0,0,0,0\n0,0,0,0,0\n",
            "ik",
            &["line 3", "`c`"],
        ),
        (
            "text.csv",
            "x,y,z,a,b,c\n0,0,0,0,0,0\n0,0,0,abc,0,0\n",
            "ik",
            &["line 3", "`a`", "abc"],
        ),
        // the blank line still counts
        (
            "nan.csv",
            "x,y,z,a,b,c\n\n0,0,nan,0,0,0\n",
            "ik",
            &["line 3", "`z`", "finite"],
        ),
        // CRLF line ends, blank and whitespace-only lines
        (
            "crlf.csv",
            "x,y,z,a,b,c\r\n0,0,0,0,0,0\r\n\r\n  \r\n0,0,0,0,zz,0\r\n",
            "ik",
            &["line 5", "`b`", "zz"],
        ),
        (
            "control-char.csv",
            "x,y,z,a,b,c\n0,0,0,0,0,0\n0,0,0,0,0,0\n0,0,0,0,0,\u{1}\n",
            "ik",
            &["line 4", "`c`"],
        ),
        (
            "fk-header.csv",
            "r1,r2,r3,r4,r5\n",
            "fk",
            &["line 1", "`r6`"],
        ),
        (
            "fk-inf.csv",
            "r1,r2,r3,r4,r5,r6\n0,0,0,0,0,0\n0,0,0,0,0,0\n0,0,0,0,-inf,0\n",
            "fk",
            &["line 4", "`r5`"],
        ),
    ];
    for (name, contents, command, expect) in cases {
        let path = dir.file(name, contents);
        let flag = if command == "ik" {
            "--poses"
        } else {
            "--actuators-file"
        };
        let msg = fails(&[
            command,
            "--model",
            "first-order",
            "--geometry",
            GEOMETRY,
            flag,
            s(&path),
        ]);
        assert_eq!(msg.lines().count(), 1, "{msg}");
        assert!(msg.contains(name), "{msg}");
        for e in expect {
            assert!(msg.contains(e), "{name}: `{e}` not in: {msg}");
        }
    }
    fn ik_poses(file: &Path) -> [&str; 7] {
        [
            "ik",
            "--model",
            "first-order",
            "--geometry",
            GEOMETRY,
            "--poses",
            s(file),
        ]
    }
    let bad_utf8 = dir.path("latin1.csv");
    std::fs::write(&bad_utf8, b"x,y,z,a,b,c\n0,0,0,0,0,0\n\n0,0,\xb5,0,0,0\n").unwrap();
    let msg = fails(&ik_poses(&bad_utf8));
    for e in ["latin1.csv", "line 4", "`z`", "UTF-8"] {
        assert!(msg.contains(e), "`{e}` not in: {msg}");
    }
    let missing = dir.path("missing.csv");
    let msg = fails(&ik_poses(&missing));
    assert!(msg.contains("missing.csv"), "{msg}");
}

#[test]
fn command_line_lists_need_exactly_six_finite_numbers() {
    let ik = |pose: &str| {
        flexfit(&[
            "ik",
            "--model",
            "first-order",
            "--geometry",
            GEOMETRY,
            "--pose",
            pose,
        ])
    };
    for (bad, expect) in [
        ("0,0,0,0,0", "6"),
        ("0,0,0,0,0,0,0", "6"),
        ("0,0,0,x,0,0", "`x`"),
        ("0,0,nan,0,0,0", "finite"),
        ("0,,0,0,0,0", "empty"),
    ] {
        let out = ik(bad);
        assert_eq!(out.status.code(), Some(2), "{bad}");
        let msg = String::from_utf8_lossy(&out.stderr);
        assert!(msg.contains(expect), "{bad}: {msg}");
    }
    // negative numbers, with or without `=`, and spaces around fields
    assert_eq!(ik("-1e-4, 0, 0, -0.01, 0, 0").status.code(), Some(0));
    let out = ok(&[
        "ik",
        "--model",
        "first-order",
        "--geometry",
        GEOMETRY,
        "--pose=-1e-4,0,0,0,0,0",
        "--json",
    ]);
    assert_eq!(
        numbers(&json(&out)["results"][0]["pose"])[0],
        -1e-4,
        "{out}"
    );
    let out = flexfit(&["ik", "--model", "first-order", "--geometry", GEOMETRY]);
    assert_eq!(out.status.code(), Some(2));
}

#[test]
fn fit_json_reproduces_the_cross_spring_pivot_and_plots() {
    let dir = TempDir::new("fit");
    let plots = dir.path("plots").join("nested");
    let out = json(&ok(&[
        "fit",
        "--geometry",
        GEOMETRY,
        "--json",
        "--plot",
        s(&plots),
    ]));
    let fits = out["fits"].as_array().unwrap();
    let axes: Vec<&str> = fits.iter().map(|f| f["axis"].as_str().unwrap()).collect();
    assert_eq!(axes.len(), 2);
    assert!(axes.contains(&"x") && axes.contains(&"y"));
    for f in fits {
        let max = f["max_error"].as_f64().unwrap();
        assert!(max <= 1e-9, "{}: max error {max:e}", f["name"]);
        let range = numbers(&f["range"]);
        assert!((range[1] - 20f64.to_radians()).abs() < 1e-15);
        assert!((range[0] + 20f64.to_radians()).abs() < 1e-15);
    }
    let x = fits.iter().find(|f| f["axis"] == "x").unwrap();
    let theta_max = 20f64.to_radians();
    // ε_x of the x-hinge: the hinge is symmetric about its plane, so no shift along x;
    // bound the polynomial over the whole range.
    let ex = numbers(&x["components"][0]["coefficients"]);
    let bound: f64 = ex
        .iter()
        .enumerate()
        .map(|(i, c)| c.abs() * theta_max.powi(i as i32))
        .sum();
    assert!(bound <= 1e-15, "ε_x of the x-hinge up to {bound:e} m");
    // Classic cross-spring pivot: the pivot moves along the symmetry axis by L θ² / (6√2)
    // for leaves of length L crossing at their midpoints at 90°; L = height · √2.
    let leaf = 9.5e-3 * 2f64.sqrt();
    let c2 = leaf / (6.0 * 2f64.sqrt());
    let ez = numbers(&x["components"][2]["coefficients"]);
    assert!(
        ((ez[2] - c2) / c2).abs() < 5e-3,
        "ε_z θ² coefficient {:e}, classic {c2:e}",
        ez[2]
    );
    for name in ["tfch_x.svg", "tfch_y.svg"] {
        let svg = std::fs::read_to_string(plots.join(name)).expect("plot written");
        assert!(svg.starts_with("<svg"), "{name}");
        assert!(svg.trim_end().ends_with("</svg>"), "{name}");
    }
    // only the plots: the temporary files were renamed
    assert_eq!(std::fs::read_dir(&plots).unwrap().count(), 2);
}

#[test]
fn fit_table_labels_units() {
    let table = ok(&["fit", "--geometry", GEOMETRY]);
    for label in [
        "hinge 'tfch' about x",
        "hinge 'tfch' about y",
        "ε_z",
        "RMS error [nm]",
        "max error [nm]",
        "c2 [µm/rad^2]",
        "20.000°",
    ] {
        assert!(table.contains(label), "`{label}` missing from:\n{table}");
    }
}

#[test]
fn fit_with_a_bad_geometry_names_the_file() {
    let dir = TempDir::new("badgeometry");
    let missing = dir.path("no-such-geometry.toml");
    let msg = fails(&["fit", "--geometry", s(&missing)]);
    assert!(msg.contains("no-such-geometry.toml"), "{msg}");
    let broken = dir.file("broken.toml", "[material]\nyoungs_modulus = \n");
    let msg = fails(&["fit", "--geometry", s(&broken)]);
    assert!(msg.contains("broken.toml"), "{msg}");
    let msg = fails(&["fit", "--geometry", GEOMETRY, "--max-error", "-1e-9"]);
    assert!(msg.contains("--max-error"), "{msg}");
}
