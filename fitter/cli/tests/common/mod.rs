//! Running the `flexfit` binary from the end-to-end tests.
// each test binary uses its own subset
#![allow(dead_code)]

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

/// The reference geometry file.
pub const GEOMETRY: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../../geometry/reference.toml");

/// The example design `geometry/hexapod.toml` (a flexure Gough–Stewart hexapod, the
/// actuators inside its struts).
pub const HEXAPOD: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../../geometry/hexapod.toml");

/// The example design `geometry/cross-spring.toml` (the reference mount with two-leaf
/// cross-spring pivots).
pub const CROSS_SPRING: &str = concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/../../geometry/cross-spring.toml"
);

/// Runs the binary with `args`.
pub fn flexfit(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_flexfit"))
        .args(args)
        .output()
        .expect("the flexfit binary runs")
}

/// Runs the binary with `args` in the workspace's root (where the default geometry
/// file is): its exit code, stdout and stderr.
pub fn run_in_root(args: &[&str]) -> (i32, String, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_flexfit"))
        .current_dir(concat!(env!("CARGO_MANIFEST_DIR"), "/../.."))
        .args(args)
        .output()
        .expect("the flexfit binary runs");
    (
        out.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

/// Runs flexfit, asserts exit code 0, returns stdout.
pub fn ok(args: &[&str]) -> String {
    let out = flexfit(args);
    assert_eq!(
        out.status.code(),
        Some(0),
        "flexfit {args:?} failed: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    String::from_utf8(out.stdout).expect("UTF-8 output")
}

/// Runs flexfit, asserts exit code 2, returns stderr.
pub fn fails(args: &[&str]) -> String {
    let out = flexfit(args);
    let stderr = String::from_utf8(out.stderr).expect("UTF-8 output");
    assert_eq!(
        out.status.code(),
        Some(2),
        "flexfit {args:?} should fail with exit 2; stdout {}, stderr {stderr}",
        String::from_utf8_lossy(&out.stdout)
    );
    stderr
}

/// [`fails`], and the message is one line.
pub fn fails_one_line(args: &[&str]) -> String {
    let stderr = fails(args);
    assert_eq!(stderr.trim_end().lines().count(), 1, "{stderr}");
    stderr
}

/// A temporary folder for a test's files, removed when dropped.
pub struct TempDir(tempfile::TempDir);

impl TempDir {
    /// A new folder (`_name` says what it is for).
    pub fn new(_name: &str) -> Self {
        TempDir(tempfile::tempdir().expect("temp dir"))
    }

    /// Writes `contents` to the file `name` in the folder; its path.
    pub fn file(&self, name: &str, contents: &str) -> PathBuf {
        let p = self.0.path().join(name);
        std::fs::write(&p, contents).expect("write test file");
        p
    }

    /// The path of `name` in the folder.
    pub fn path(&self, name: &str) -> PathBuf {
        self.0.path().join(name)
    }
}

/// A path as the `&str` argument of the binary.
pub fn s(p: &Path) -> &str {
    p.to_str().expect("UTF-8 path")
}

/// The arguments of `flexfit simulate --errors ERRORS --out OUT` and `rest`, with the
/// reference geometry unless `rest` names another.
pub fn simulate_args<'a>(errors: &'a str, out: &'a str, rest: &[&'a str]) -> Vec<&'a str> {
    let mut args = vec!["simulate", "--errors", errors, "--out", out];
    args.extend(rest);
    if !rest.contains(&"--geometry") {
        args.extend(["--geometry", GEOMETRY]);
    }
    args
}

/// The arguments of `flexfit calibrate MEAS` and `rest`, with the reference geometry
/// unless `rest` names another.
pub fn calibrate_args<'a>(meas: &'a str, rest: &[&'a str]) -> Vec<&'a str> {
    let mut args = vec!["calibrate", meas];
    args.extend(rest);
    if !rest.contains(&"--geometry") {
        args.extend(["--geometry", GEOMETRY]);
    }
    args
}

/// [`simulate_args`] of the poses in `poses` with no noise and the improved D-H model
/// with the errors as the truth (no model error in play), and `rest`.
pub fn exact_args<'a>(
    errors: &'a str,
    poses: &'a str,
    out: &'a str,
    rest: &[&'a str],
) -> Vec<&'a str> {
    let mut all = vec![
        "--poses",
        poses,
        "--truth",
        "improved-dh",
        "--noise-scale",
        "0",
    ];
    all.extend(rest);
    simulate_args(errors, out, &all)
}

/// The paper's pose pattern (`flexfit_fitter::calibration::paper_trajectory`): the four
/// corners (±`half`, ±`half`) m, each level and tilted ±`angle` rad about x and about y,
/// as a pose file (20 rows, shortest round-trip numbers).
pub fn pattern_csv(half: f64, angle: f64) -> String {
    let mut s = String::from("x,y,z,a,b,c\n");
    for p in flexfit_fitter::calibration::paper_trajectory(half, angle) {
        let v = p.to_array().map(|x| format!("{x:?}"));
        s.push_str(&v.join(","));
        s.push('\n');
    }
    s
}

/// Held-out poses, none of them a pattern pose: a 3 × 3 grid of ±`half` m in x, y, each
/// at z = +`z` with rotations (a, b) = `angle` · (sin 0.7k, cos 1.3k) rad and at z = −`z`
/// with (b, −a), k = 0 … 8 along the grid (18 poses, c = 0).
pub fn held_out_csv(half: f64, angle: f64, z: f64) -> String {
    let mut s = String::from("x,y,z,a,b,c\n");
    for (i, x) in [-half, 0.0, half].iter().enumerate() {
        for (j, y) in [-half, 0.0, half].iter().enumerate() {
            let k = (3 * i + j) as f64;
            let a = angle * ((k * 0.7).sin());
            let b = angle * ((k * 1.3).cos());
            s.push_str(&format!("{x:?},{y:?},{z:?},{a:?},{b:?},0\n"));
            s.push_str(&format!("{x:?},{y:?},{:?},{b:?},{:?},0\n", -z, -a));
        }
    }
    s
}

/// The held-out poses of the reference geometry's calibration tests: the grid of
/// [`held_out_csv`] at ±1.5 mm, 25 mrad, z = ±0.1 mm.
pub fn held_out_poses() -> String {
    held_out_csv(1.5e-3, 0.025, 1e-4)
}

/// `text` parsed as JSON.
pub fn json(text: &str) -> serde_json::Value {
    serde_json::from_str(text).unwrap_or_else(|e| panic!("not JSON ({e}): {text}"))
}

/// The numbers of the JSON array `v`.
pub fn numbers(v: &serde_json::Value) -> Vec<f64> {
    v.as_array()
        .unwrap_or_else(|| panic!("an array: {v}"))
        .iter()
        .map(|x| x.as_f64().expect("a number"))
        .collect()
}
