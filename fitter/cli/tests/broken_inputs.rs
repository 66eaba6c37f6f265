//! Trying to break the command line as a new user would: large and endless inputs,
//! counts beyond their bounds, absurd poses, and outputs that are inputs or not files.
//! Every case ends with a message naming the file, line, key or flag and exit code 2
//! (or, for a pose the model cannot reach, that row's error and exit code 0).

mod common;
use common::{
    GEOMETRY, TempDir, calibrate_args, exact_args, fails_one_line as fails, flexfit, ok,
    pattern_csv, s, simulate_args,
};
use std::time::{Duration, Instant};

/// A pose file of `n` rows spread over the workspace (a fixed pattern, not random).
fn poses(n: usize) -> String {
    let mut out = String::from("x,y,z,a,b,c\n");
    for i in 0..n {
        let f = |k: usize| ((i * (2 * k + 7) + 3 * k) % 101) as f64 / 50.0 - 1.0;
        out.push_str(&format!(
            "{:e},{:e},{:e},{:e},{:e},{:e}\n",
            2e-3 * f(0),
            2e-3 * f(1),
            4e-4 * f(2),
            4e-2 * f(3),
            4e-2 * f(4),
            8e-3 * f(5)
        ));
    }
    out
}

#[test]
fn a_large_batch_streams_in_linear_time() {
    // 100 000 rows: the reader used to rescan the file for every row (0.11 s for 1 000,
    // 37.7 s for 32 000); linear, this is seconds even unoptimised
    let t = TempDir::new("batch");
    let small = t.file("small.csv", &poses(10_000));
    let large = t.file("large.csv", &poses(100_000));
    let time = |path: &std::path::Path| {
        let start = Instant::now();
        let out = ok(&["ik", "--model", "generated", "--poses", s(path)]);
        (start.elapsed(), out.lines().count())
    };
    let (t_small, n_small) = time(&small);
    let (t_large, n_large) = time(&large);
    assert_eq!(n_small, 10_000 + 2);
    assert_eq!(n_large, 100_000 + 2);
    assert!(t_large < Duration::from_secs(120), "{t_large:?}");
    // ten times the rows, not a hundred times the time (generous for a loaded machine)
    assert!(
        t_large < 30 * t_small.max(Duration::from_millis(50)),
        "{t_small:?} for 10 000 rows, {t_large:?} for 100 000"
    );
    let json = ok(&[
        "fk",
        "--model",
        "generated",
        "--actuators",
        "0,0,0,0,0,0",
        "--json",
    ]);
    let v: serde_json::Value = serde_json::from_str(&json).unwrap();
    assert_eq!(
        v["results"][0]["pose"],
        serde_json::json!([0.0, 0.0, 0.0, 0.0, 0.0, 0.0])
    );
}

#[test]
fn endless_and_overlong_lines_are_refused_at_the_line() {
    let msg = fails(&["ik", "--model", "generated", "--poses", "/dev/zero"]);
    assert!(
        msg.contains("/dev/zero: line 1: longer than 65536 bytes"),
        "{msg}"
    );
    let t = TempDir::new("commas");
    let commas = t.file("commas.csv", &",".repeat(10_000_000));
    let start = Instant::now();
    let msg = fails(&["ik", "--model", "generated", "--poses", s(&commas)]);
    assert!(msg.contains("line 1: longer than"), "{msg}");
    assert!(start.elapsed() < Duration::from_secs(10));
    let msg = fails(&["calibrate", "/dev/zero", "--geometry", GEOMETRY]);
    assert!(msg.contains("/dev/zero: line 1"), "{msg}");
    let msg = fails(&[
        "ik",
        "--model",
        "improved-dh",
        "--geometry",
        "/dev/zero",
        "--pose",
        "0,0,0,0,0,0",
    ]);
    assert!(msg.contains("/dev/zero") && msg.contains("16"), "{msg}");
}

#[test]
fn a_count_beyond_its_bound_in_the_geometry_is_refused_before_any_work() {
    let t = TempDir::new("points");
    let text = std::fs::read_to_string(GEOMETRY).unwrap();
    for points in ["9223372036854775807", "100000001"] {
        let g = t.file(
            "g.toml",
            &text.replace("points = 81 ", &format!("points = {points} ")),
        );
        for args in [
            vec!["fit", "--geometry", s(&g)],
            vec![
                "ik",
                "--model",
                "improved-dh",
                "--pose",
                "0,0,0,0,0,0",
                "--geometry",
                s(&g),
            ],
            vec!["compare", "--geometry", s(&g)],
        ] {
            let start = Instant::now();
            let msg = fails(&args);
            assert!(msg.contains("fit.points"), "{args:?}: {msg}");
            assert!(msg.contains("100001"), "{args:?}: {msg}");
            assert!(start.elapsed() < Duration::from_secs(10));
        }
    }
}

#[test]
fn a_reference_pose_that_bends_a_hinge_beyond_its_range_is_the_rows_error() {
    // 50 mm along x: the full flexure model solves it with hinge angles near 90°, which
    // no flexure bends elastically; the kinematic models refuse it themselves
    let out = ok(&[
        "ik",
        "--model",
        "reference",
        "--pose",
        "0.05,0,0,0,0,0",
        "--geometry",
        GEOMETRY,
    ]);
    assert!(
        out.contains("error:") && out.contains("beyond the geometry's fitted range"),
        "{out}"
    );
    // an absurd pose or set-point is refused at once, naming the value
    for args in [
        vec!["ik", "--model", "reference", "--pose", "1e308,0,0,0,0,0"],
        vec![
            "fk",
            "--model",
            "reference",
            "--actuators",
            "1e308,0,0,0,0,0",
        ],
    ] {
        let mut args = args;
        args.extend(["--geometry", GEOMETRY]);
        let start = Instant::now();
        let out = ok(&args);
        assert!(
            out.contains("error:") && !out.contains("not restrained"),
            "{out}"
        );
        assert!(start.elapsed() < Duration::from_secs(10), "{args:?}");
    }
}

/// A simulated two-PSD measurement file of the ±2 mm, ±30 mrad pattern's first `rows`
/// poses (improved D-H truth, noise on).
fn measurements(t: &TempDir, name: &str, rows: usize) -> std::path::PathBuf {
    let errors = t.file(
        "errors.toml",
        "dz = [1e-4, -2e-4, 0.0, 5e-5, 0.0, 3e-4]\ndl1 = 1e-3\n",
    );
    let p = pattern_csv(2e-3, 0.03);
    let p: String = p.lines().take(rows + 1).map(|l| format!("{l}\n")).collect();
    let poses = t.file(&format!("{name}-poses.csv"), &p);
    let out = t.path(name);
    ok(&simulate_args(
        s(&errors),
        s(&out),
        &["--poses", s(&poses), "--truth", "improved-dh"],
    ));
    out
}

#[test]
fn a_given_rank_is_the_only_one_solved() {
    let t = TempDir::new("rank");
    let three = measurements(&t, "three.csv", 3);
    let v: serde_json::Value =
        serde_json::from_str(&ok(&calibrate_args(s(&three), &["--rank", "1", "--json"]))).unwrap();
    assert_eq!(v["rank"], 1);
    let points = v["rank_selection"]["points"].as_array().unwrap();
    assert_eq!(points.len(), 1, "{points:?}");
    assert_eq!(points[0]["kept"], 1);
}

#[test]
fn too_few_poses_name_the_equations_they_have() {
    let t = TempDir::new("one");
    let one = measurements(&t, "one.csv", 1);
    let msg = fails(&["calibrate", s(&one), "--geometry", GEOMETRY]);
    assert!(msg.contains("1 pose gives 4 equations"), "{msg}");
    assert!(!msg.contains("0 equations"), "{msg}");
    // one parameter: 4 equations are enough to estimate, too few to leave a pose out
    let out = ok(&calibrate_args(s(&one), &["--params", "dl1"]));
    assert!(out.contains("too few to leave one out"), "{out}");
}

#[test]
fn simulated_readings_off_the_sensor_are_refused_with_their_noise() {
    let t = TempDir::new("noise");
    // no errors: the noise alone carries the spots off the 10 mm sensors
    let errors = t.file("errors.toml", "dl1 = 0.0\n");
    let out = t.path("meas.csv");
    for scale in ["2000", "1e308"] {
        let msg = fails(&simulate_args(
            s(&errors),
            s(&out),
            &["--truth", "improved-dh", "--noise-scale", scale],
        ));
        assert!(
            msg.contains("pose") && msg.contains("lower --noise-scale"),
            "{msg}"
        );
        assert!(!out.exists(), "nothing is written");
    }
}

#[test]
fn an_output_that_is_an_input_is_refused() {
    let t = TempDir::new("same");
    let meas = measurements(&t, "meas.csv", 20);
    let before = std::fs::read(&meas).unwrap();
    let msg = fails(&calibrate_args(s(&meas), &["--out", s(&meas)]));
    assert!(msg.contains("that is the input"), "{msg}");
    let errors = t.file("e.toml", "dl1 = 1e-3\n");
    let poses = t.file("p.csv", "x,y,z,a,b,c\n0,0,0,0,0,0\n");
    for (out, name) in [(&errors, "errors"), (&poses, "poses")] {
        let msg = fails(&simulate_args(
            s(&errors),
            s(out),
            &["--poses", s(&poses), "--truth", "improved-dh"],
        ));
        assert!(msg.contains("that is the input"), "{name}: {msg}");
    }
    // the same file under another name: a symbolic link to it
    #[cfg(unix)]
    {
        let link = t.path("link.csv");
        std::os::unix::fs::symlink(&meas, &link).unwrap();
        let msg = fails(&calibrate_args(s(&meas), &["--out", s(&link)]));
        assert!(msg.contains("that is the input"), "{msg}");
    }
    assert_eq!(std::fs::read(&meas).unwrap(), before);
    assert_eq!(std::fs::read_to_string(&errors).unwrap(), "dl1 = 1e-3\n");
}

#[cfg(unix)]
#[test]
fn outputs_go_through_links_keep_permissions_and_refuse_what_is_no_file() {
    use std::os::unix::fs::PermissionsExt;
    let t = TempDir::new("out");
    let errors = t.file("e.toml", "dl1 = 1e-3\n");
    let poses = t.file("p.csv", "x,y,z,a,b,c\n0,0,0,0,0,0\n1e-3,0,0,0.01,0,0\n");
    let simulate = |out: &std::path::Path| flexfit(&exact_args(s(&errors), s(&poses), s(out), &[]));
    // through a link: the link stays a link, its target is written
    let target = t.file("target.csv", "old\n");
    let link = t.path("link.csv");
    std::os::unix::fs::symlink(&target, &link).unwrap();
    assert_eq!(simulate(&link).status.code(), Some(0));
    assert!(
        std::fs::symlink_metadata(&link)
            .unwrap()
            .file_type()
            .is_symlink()
    );
    assert!(
        std::fs::read_to_string(&target)
            .unwrap()
            .starts_with("x,y,z,a,b,c")
    );
    // an existing file keeps its permissions
    let private = t.file("private.csv", "old\n");
    std::fs::set_permissions(&private, std::fs::Permissions::from_mode(0o600)).unwrap();
    assert_eq!(simulate(&private).status.code(), Some(0));
    let mode = std::fs::metadata(&private).unwrap().permissions().mode() & 0o777;
    assert_eq!(mode, 0o600);
    // a folder, a FIFO and a device are not replaced
    let fifo = t.path("fifo");
    assert!(
        std::process::Command::new("mkfifo")
            .arg(&fifo)
            .status()
            .unwrap()
            .success()
    );
    for path in [
        t.path(""),
        fifo.clone(),
        "/dev/full".into(),
        "/dev/null".into(),
    ] {
        let out = simulate(&path);
        assert_eq!(out.status.code(), Some(2), "{path:?}");
        let msg = String::from_utf8_lossy(&out.stderr);
        assert!(msg.contains("not a regular file"), "{path:?}: {msg}");
    }
    use std::os::unix::fs::FileTypeExt;
    assert!(
        std::fs::symlink_metadata(&fifo)
            .unwrap()
            .file_type()
            .is_fifo()
    );
}

#[test]
fn a_plot_folder_that_is_a_file_says_so() {
    let t = TempDir::new("plot");
    let file = t.file("plots", "not a folder\n");
    let msg = fails(&["fit", "--geometry", GEOMETRY, "--plot", s(&file)]);
    assert!(msg.contains("is a file, not a folder"), "{msg}");
    assert_eq!(std::fs::read_to_string(&file).unwrap(), "not a folder\n");
}

#[test]
fn a_malformed_row_in_a_stream_stops_it_naming_the_line() {
    let t = TempDir::new("bad-row");
    let mut text = poses(5000);
    text.push_str("0,0,0,0,zz,0\n");
    let bad = t.file("bad.csv", &text);
    let out = flexfit(&["ik", "--model", "generated", "--poses", s(&bad)]);
    assert_eq!(out.status.code(), Some(2));
    let msg = String::from_utf8_lossy(&out.stderr);
    assert!(msg.contains("line 5002, column `b`"), "{msg}");
    // The 5000 rows before it were solved and written, across the chunk boundary.
    let table = String::from_utf8_lossy(&out.stdout);
    let rows = table.lines().filter(|l| {
        let first = l.split_whitespace().next().unwrap_or("");
        first.parse::<u64>().is_ok()
    });
    assert_eq!(rows.count(), 5000);
    // As JSON, the rows before it form a complete document.
    let out = flexfit(&["ik", "--model", "generated", "--poses", s(&bad), "--json"]);
    assert_eq!(out.status.code(), Some(2));
    let doc: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(doc["results"].as_array().unwrap().len(), 5000);
}
