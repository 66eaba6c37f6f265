//! A crate written by `cargo xtask regenerate --out` for an example design, as firmware on
//! an emulated Cortex-M, bit for bit against the host (the machinery, its SKIPPED rules
//! and `FLEXFIT_REQUIRE_FIRMWARE`: `firmware_harness`).
//!
//! Writes the hexapod's crate (`geometry/hexapod.toml`: actuators inside the struts, so
//! every arm takes the kinematics' general path) with the workspace's `xtask` binary
//! into `<target dir>/firmware/hexapod-crate`, builds `tests/firmware`'s sources against
//! it for `thumbv7em-none-eabihf` (a manifest generated from `tests/firmware/Cargo.toml`
//! with the dependency renamed), runs the image on QEMU's AN386 (Cortex-M4F) and, where
//! available, AN500 (Cortex-M7), and compares every result with the host's evaluation of
//! the same model: `flexfit_fitter::nominal::build` fitting the geometry now, which the
//! generator's constants equal bit for bit (both round every fitted constant to 12
//! digits), with its set-point map fitted now as the generator fits it, evaluated by the
//! kinematics crate on the host (the map's generic Horner schemes, which the crate's
//! straight-line code reproduces). The firmware reports its
//! crate's `GEOMETRY_HASH`, which must be the file's.
//!
//! The `xtask` binary is the one `cargo build --workspace --all-targets` (CI) puts beside
//! this test's profile folder; a missing one, or one older than its sources, counts as a
//! missing tool (SKIPPED, or a failure with `FLEXFIT_REQUIRE_FIRMWARE`), since running
//! `cargo build -p xtask` from here would rebuild its dependencies with other features.

mod firmware_harness;

use firmware_harness::{
    Design, Firmware, Images, check, may_run, missing_tools, note, work_dir, workspace_root,
};
use firmware_harness::{ForwardFn, InverseFn};
use flexfit_fitter::nominal::set_point_map::{self, SetPointMapFit};
use flexfit_fitter::nominal::{Constants, ModelKind, build};
use flexfit_generated::{Manipulator, Model};
use flexfit_reference::geometry::GeometryFile;
use std::path::{Path, PathBuf};
use std::process::Command;
use std::time::{Instant, SystemTime};

/// The example design, relative to the workspace root.
const GEOMETRY: &str = "geometry/hexapod.toml";
/// The package name given to `--name`.
const PACKAGE: &str = "flexfit-generated-hexapod";

/// The newest modification time of the files under `path`.
fn newest(path: &Path) -> Option<SystemTime> {
    let meta = std::fs::metadata(path).ok()?;
    if !meta.is_dir() {
        return meta.modified().ok();
    }
    std::fs::read_dir(path)
        .ok()?
        .filter_map(|e| e.ok())
        .filter_map(|e| newest(&e.path()))
        .max()
}

/// The workspace's `xtask` binary beside this test's profile folder, or why it cannot be
/// used.
fn xtask() -> Result<PathBuf, String> {
    let exe = std::env::current_exe().map_err(|e| format!("this test's path: {e}"))?;
    // <target>/<profile>/deps/<this test>
    let profile = exe
        .parent()
        .and_then(Path::parent)
        .ok_or("this test is not in a cargo profile folder")?;
    let bin = profile.join(format!("xtask{}", std::env::consts::EXE_SUFFIX));
    let built = std::fs::metadata(&bin)
        .and_then(|m| m.modified())
        .map_err(|e| {
            format!(
                "{} is not built ({e}; `cargo build -p xtask`)",
                bin.display()
            )
        })?;
    let root = workspace_root();
    let sources = [
        "xtask",
        "fitter/src",
        "reference/src",
        "kinematics/src",
        "Cargo.lock",
    ];
    let newest_source = sources.iter().filter_map(|s| newest(&root.join(s))).max();
    match newest_source {
        Some(t) if t > built => Err(format!(
            "{} is older than its sources (`cargo build -p xtask`)",
            bin.display()
        )),
        _ => Ok(bin),
    }
}

#[test]
fn a_crate_written_with_out_runs_on_emulated_cortex_m_bit_identical_to_the_host() {
    let name = "a_crate_written_with_out_runs_on_emulated_cortex_m_bit_identical_to_the_host";
    let mut missing = missing_tools();
    let xtask = xtask().map_err(|why| missing.push(why)).ok();
    let (true, Some(xtask)) = (may_run(name, &missing), xtask) else {
        return;
    };
    let root = workspace_root();
    let work = work_dir();
    let crate_dir = work.join("hexapod-crate");

    // the generator and the host's model, both fitting the geometry, side by side
    let started = Instant::now();
    let generator = {
        let crate_dir = crate_dir.clone();
        let root = root.clone();
        std::thread::spawn(move || {
            let mut cmd = Command::new(&xtask);
            cmd.current_dir(&root)
                .args(["regenerate", "--geometry", GEOMETRY, "--out"])
                .arg(&crate_dir)
                .args(["--name", PACKAGE]);
            let out = cmd
                .output()
                .unwrap_or_else(|e| panic!("cannot run {cmd:?}: {e}"));
            assert!(
                out.status.success(),
                "{cmd:?} failed:\n{}",
                String::from_utf8_lossy(&out.stderr)
            );
            started.elapsed()
        })
    };
    let file = GeometryFile::read(root.join(GEOMETRY)).expect("the hexapod loads");
    let nominal = build(
        &file.geometry,
        file.hash,
        ModelKind::ImprovedDhLoad,
        Constants::Fit,
        None,
        false,
    )
    .expect("the hexapod's model is fitted");
    let fitted = started.elapsed();
    let generated = generator.join().expect("the generator ran");

    let w = file.geometry.workspace();
    let manipulator = nominal.manipulator;
    let model = nominal.model();
    let fit = set_point_map::fit(&manipulator, w.half_ranges())
        .map
        .expect("the hexapod has a set-point map");
    let (inverse, forward) = with_map(&fit, manipulator, model);
    let design = Design {
        label: format!("{PACKAGE} ({GEOMETRY})"),
        limits: [w.x, w.y, w.z, w.a, w.b, w.c],
        // the general path costs ~5 times the reference's per call; the corners and
        // extremes are the table's point, a few random poses suffice
        random_poses: 16,
        geometry_hash: file.hash,
        manipulator,
        inverse,
        forward,
    };
    let firmware = Firmware::against(&work.join("hexapod-image"), &crate_dir, PACKAGE);
    let started = Instant::now();
    let summary = check(&design, &firmware, &work, "table-hexapod.rs", Images::M4f);
    note(&format!(
        "{summary}  xtask regenerate --out {:.1} s, the host's fit {:.1} s (in parallel); \
         build and QEMU runs {:.1} s\n",
        generated.as_secs_f64(),
        fitted.as_secs_f64(),
        started.elapsed().as_secs_f64()
    ));
}

/// The crate's `inverse` and `forward` on the host: the set-point map `fit` inside its
/// box, the model outside. The kinematics' map has its and its start's term counts as
/// type parameters: the hexapod's are listed here (new counts fail with their numbers).
fn with_map(fit: &SetPointMapFit, m: Manipulator, model: Model) -> (InverseFn, ForwardFn) {
    macro_rules! terms {
        ($(($n:literal, $s:literal))*) => {
            match (fit.coefficients.len(), fit.start.coefficients.len()) {
                $(($n, $s) => {
                    let map = fit.to_map::<$n, $s>().expect("the term counts");
                    let inverse: InverseFn = Box::new(move |p| match map.inverse(&m, p)? {
                        Some(r) => Ok(r),
                        None => m.inverse(model, p),
                    });
                    let forward: ForwardFn = Box::new(move |a| match map.forward(&m, a)? {
                        Some(p) => Ok(p),
                        None => m.forward(model, a),
                    });
                    (inverse, forward)
                })*
                (n, s) => panic!(
                    "a set-point map of {n} terms with a start of {s}: add ({n}, {s}) to \
                     `with_map`'s list"
                ),
            }
        };
    }
    terms!((84, 7))
}
