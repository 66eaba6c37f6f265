//! Running a generated kinematics crate as firmware on an emulated Cortex-M and comparing
//! it with the host bit for bit: shared by `tests/tests/firmware.rs` (the committed
//! `generated/` crate) and `tests/tests/firmware_out.rs` (a crate written by `cargo
//! xtask regenerate --out` for another geometry).
//!
//! The firmware (`tests/firmware`, a `no_std`, `no_main` cortex-m-rt image) is built for
//! `thumbv7em-none-eabihf` and run under `qemu-system-arm` on the MPS2 boards AN386
//! (Cortex-M4F) and, where this QEMU has it, AN500 (Cortex-M7); every result of
//! `inverse` and `forward` (f64, and the kinematics' f32 build) is compared with the
//! host's bit for bit. The table of inputs is generated here (deterministically: the
//! workspace corners and axis extremes, SplitMix64 points, bad inputs; set-points are
//! the host's `inverse` of the poses) and handed to the firmware's build script through
//! `FLEXFIT_FIRMWARE_TABLE`.
//!
//! Without `qemu-system-arm` or the rustup target the tests print SKIPPED and pass,
//! unless `FLEXFIT_REQUIRE_FIRMWARE` is set (to any value; CI sets 1 when both are
//! installed), when that is a failure.
// each test binary uses its own subset
#![allow(dead_code)]

#[path = "../../firmware/src/shared.rs"]
pub mod shared;

use flexfit_generated::{Actuators, Error, Manipulator, Model, Pose};
use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::io::{Read, Write as _};
use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};
use std::time::{Duration, Instant};

pub const TARGET: &str = "thumbv7em-none-eabihf";
pub const QEMU: &str = "qemu-system-arm";
const QEMU_TIMEOUT: Duration = Duration::from_secs(60);

/// SplitMix64 (Steele, Lea, Flood 2014): a fixed, platform-independent sequence.
struct SplitMix64(u64);

impl SplitMix64 {
    fn next(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9e37_79b9_7f4a_7c15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        z ^ (z >> 31)
    }
    /// Uniform in [−1, 1) (exact: 53 random bits times a power of two).
    fn symmetric(&mut self) -> f64 {
        (self.next() >> 11) as f64 * (2.0 / (1u64 << 53) as f64) - 1.0
    }
}

/// A crate's `inverse` as the host evaluates it: set-points (m) of a pose (m, rad).
pub type InverseFn = Box<dyn Fn(&Pose) -> Result<Actuators, Error>>;

/// A crate's `forward` as the host evaluates it: the pose (m, rad) of set-points (m).
pub type ForwardFn = Box<dyn Fn(&Actuators) -> Result<Pose, Error>>;

/// What runs on both sides: a kinematics crate's functions as the host evaluates them.
pub struct Design {
    /// What it is, for messages.
    pub label: String,
    /// Half ranges of the workspace (x, y, z in m; a, b, c in rad).
    pub limits: [f64; 6],
    /// How many pseudo-random workspace poses the table gets.
    pub random_poses: usize,
    /// The `GEOMETRY_HASH` the firmware's crate must report.
    pub geometry_hash: u64,
    /// The crate's `MANIPULATOR` (rounded to f32 for the f32 results).
    pub manipulator: Manipulator,
    /// The crate's `inverse`, evaluated on the host.
    pub inverse: InverseFn,
    /// The crate's `forward`, evaluated on the host.
    pub forward: ForwardFn,
}

/// Poses in the workspace: neutral, the 12 single-axis extremes, the 64 corners and
/// `random` pseudo-random points.
pub fn workspace_poses(limits: &[f64; 6], random: usize) -> Vec<[f64; 6]> {
    let mut out = vec![[0.0; 6]];
    for k in 0..6 {
        for s in [-1.0, 1.0] {
            let mut p = [0.0; 6];
            p[k] = s * limits[k];
            out.push(p);
        }
    }
    for corner in 0..64u32 {
        out.push(std::array::from_fn(|k| {
            if corner >> k & 1 == 1 {
                limits[k]
            } else {
                -limits[k]
            }
        }));
    }
    let mut rng = SplitMix64(0x000f_1e8f_17f1_4e00);
    for _ in 0..random {
        out.push(std::array::from_fn(|k| limits[k] * rng.symmetric()));
    }
    out
}

/// Inputs that must fail (or at least not panic) the same way on both sides.
pub fn bad_inputs() -> Vec<[f64; 6]> {
    let z = 0.0;
    vec![
        [f64::NAN, z, z, z, z, z],
        [z, z, z, z, z, f64::INFINITY],
        [z, z, f64::NEG_INFINITY, z, z, z],
        [1e300, z, z, z, z, z],
        [z, z, z, -1e300, z, z],
        [f64::MAX; 6],
        [1.0, z, z, z, z, z],
        [0.02, -0.02, 0.01, z, z, z],
        [z, z, z, 3.0, 3.0, 3.0],
        [z, z, z, 0.5, z, z],
        [5e-324; 6],
        [-0.0; 6],
    ]
}

/// The firmware's inputs.
pub struct Table {
    pub poses: Vec<[f64; 6]>,
    pub setpoints: Vec<[f64; 6]>,
    /// How many leading entries of each list are inside the workspace.
    pub workspace_poses: usize,
    pub workspace_setpoints: usize,
}

/// The table of `design`: its workspace poses and their set-points, then bad inputs.
pub fn table(design: &Design) -> Table {
    let mut poses = workspace_poses(&design.limits, design.random_poses);
    let workspace_poses = poses.len();
    let mut setpoints: Vec<[f64; 6]> = poses
        .iter()
        .map(|p| {
            (design.inverse)(&Pose::from_array(*p))
                .unwrap_or_else(|e| panic!("{}: workspace pose {p:?}: {e:?}", design.label))
        })
        .collect();
    let workspace_setpoints = setpoints.len();
    poses.extend(bad_inputs());
    setpoints.extend(bad_inputs());
    setpoints.push([1e-3, -1e-3, 1e-3, -1e-3, 1e-3, -1e-3]);
    Table {
        poses,
        setpoints,
        workspace_poses,
        workspace_setpoints,
    }
}

/// The table as Rust source for the firmware (`include!`d from its OUT_DIR).
pub fn table_source(t: &Table) -> String {
    let mut s = String::from(
        "// GENERATED by tests/tests/firmware_harness (flexfit-tests): the firmware's inputs\n\
         // as f64 bit patterns, (x, y, z, a, b, c) in m and rad, set-points in m.\n",
    );
    for (name, doc, rows) in [
        ("POSES", "Poses for `inverse`.", &t.poses),
        ("SETPOINTS", "Set-points for `forward`.", &t.setpoints),
    ] {
        writeln!(s, "/// {doc}\npub const {name}: &[[u64; 6]] = &[").unwrap();
        for row in rows {
            let hex: Vec<String> = row
                .iter()
                .map(|v| format!("0x{:016x}", v.to_bits()))
                .collect();
            let dec: Vec<String> = row.iter().map(|v| format!("{v:e}")).collect();
            writeln!(s, "    [{}], // {}", hex.join(", "), dec.join(" ")).unwrap();
        }
        s.push_str("];\n");
    }
    s
}

/// One result in the firmware's line format, without its `TAG INDEX ` prefix.
fn result_text<T: shared::Bits>(tag: &str, index: usize, result: &Result<[T; 6], Error>) -> String {
    let mut line = String::new();
    shared::write_result(&mut line, tag, index, result).expect("format");
    let prefix = format!("{tag} {index} ");
    line.trim_end()
        .strip_prefix(&prefix)
        .expect("prefix")
        .to_owned()
}

/// Results keyed by (tag, index), in the firmware's line format.
pub type Results = BTreeMap<(String, usize), String>;

/// What the host computes, in the firmware's line format.
pub fn host_results(design: &Design, t: &Table) -> Results {
    let mut out = BTreeMap::new();
    let m32 = shared::manipulator_f32(&design.manipulator);
    for (i, p) in t.poses.iter().enumerate() {
        let r64 = (design.inverse)(&Pose::from_array(*p));
        out.insert(("inv64".into(), i), result_text("inv64", i, &r64));
        let r32 = m32.inverse(Model::ImprovedDh, &Pose::from_array(p.map(|v| v as f32)));
        out.insert(("inv32".into(), i), result_text("inv32", i, &r32));
    }
    for (i, a) in t.setpoints.iter().enumerate() {
        let r64 = (design.forward)(a).map(|p| p.to_array());
        out.insert(("fwd64".into(), i), result_text("fwd64", i, &r64));
        let r32 = m32
            .forward(Model::ImprovedDh, &a.map(|v| v as f32))
            .map(|p| p.to_array());
        out.insert(("fwd32".into(), i), result_text("fwd32", i, &r32));
    }
    out
}

/// Output that the test harness does not capture (SKIPPED notes and the summary belong
/// in CI's log).
pub fn note(text: &str) {
    let _ = std::io::stderr().write_all(text.as_bytes());
}

pub fn workspace_root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .parent()
        .expect("workspace root")
        .to_path_buf()
}

/// `<target dir>/firmware`, beside the outer build (its own cargo lock, no contention).
pub fn work_dir() -> PathBuf {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR"))
        .parent()
        .expect("target dir")
        .join("firmware");
    std::fs::create_dir_all(&dir).expect("firmware work dir");
    dir
}

/// Why the firmware cannot be built and run here, if it cannot.
pub fn missing_tools() -> Vec<String> {
    let mut missing = vec![];
    match Command::new(QEMU).arg("--version").output() {
        Ok(o) if o.status.success() => {}
        Ok(o) => missing.push(format!("`{QEMU} --version` failed ({})", o.status)),
        Err(e) => missing.push(format!("`{QEMU}` cannot be run ({e})")),
    }
    let rustc = std::env::var_os("RUSTC").unwrap_or_else(|| "rustc".into());
    let libdir = Command::new(&rustc)
        .args(["--print", "target-libdir", "--target", TARGET])
        .output()
        .ok()
        .filter(|o| o.status.success())
        .map(|o| PathBuf::from(String::from_utf8_lossy(&o.stdout).trim()));
    let has_core = libdir
        .as_ref()
        .and_then(|d| std::fs::read_dir(d).ok())
        .is_some_and(|mut entries| {
            entries
                .any(|e| e.is_ok_and(|e| e.file_name().to_string_lossy().starts_with("libcore-")))
        });
    if !has_core {
        missing.push(format!(
            "the rustup target {TARGET} is not installed (`rustup target add {TARGET}`)"
        ));
    }
    missing
}

/// Whether the test `name` may run: nothing is `missing`, or else it prints SKIPPED
/// (and returns false), or panics when `FLEXFIT_REQUIRE_FIRMWARE` is set.
pub fn may_run(name: &str, missing: &[String]) -> bool {
    if missing.is_empty() {
        return true;
    }
    let why = missing.join("; ");
    if std::env::var_os("FLEXFIT_REQUIRE_FIRMWARE").is_some() {
        panic!("FLEXFIT_REQUIRE_FIRMWARE is set but {name} cannot run: {why}");
    }
    note(&format!(
        "SKIPPED {name}: {why} (set FLEXFIT_REQUIRE_FIRMWARE=1 to make this a failure)\n"
    ));
    false
}

/// Runs `cmd` with a deadline, killing it when it has not finished by then.
pub fn run_with_timeout(mut cmd: Command, timeout: Duration) -> Result<Output, String> {
    let mut child = cmd
        .stdin(Stdio::null())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .map_err(|e| format!("cannot start {cmd:?}: {e}"))?;
    let pipe = |r: Option<Box<dyn Read + Send>>| {
        let mut r = r.expect("piped");
        std::thread::spawn(move || {
            let mut buf = Vec::new();
            let _ = r.read_to_end(&mut buf);
            buf
        })
    };
    let stdout = pipe(child.stdout.take().map(|s| Box::new(s) as _));
    let stderr = pipe(child.stderr.take().map(|s| Box::new(s) as _));
    let start = Instant::now();
    let status = loop {
        if let Some(status) = child.try_wait().map_err(|e| e.to_string())? {
            break Some(status);
        }
        if start.elapsed() > timeout {
            let _ = child.kill();
            let _ = child.wait();
            break None;
        }
        std::thread::sleep(Duration::from_millis(20));
    };
    let stdout = stdout.join().unwrap_or_default();
    let stderr = stderr.join().unwrap_or_default();
    match status {
        Some(status) => Ok(Output {
            status,
            stdout,
            stderr,
        }),
        None => Err(format!(
            "{cmd:?} did not finish within {timeout:?} and was killed; its output:\n{}\n{}",
            String::from_utf8_lossy(&stdout),
            String::from_utf8_lossy(&stderr)
        )),
    }
}

/// The lines of `Cargo.lock` at `path` naming libm's version(s).
pub fn libm_versions(path: &Path) -> Vec<String> {
    let text = std::fs::read_to_string(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    let lines: Vec<&str> = text.lines().collect();
    lines
        .windows(2)
        .filter(|w| w[0] == "name = \"libm\"")
        .map(|w| w[1].to_owned())
        .collect()
}

/// Same libm in the host's `Cargo.lock` and the firmware's `lock`, or bit-identity
/// would be luck.
pub fn assert_same_libm(lock: &Path) {
    let host = libm_versions(&workspace_root().join("Cargo.lock"));
    let firmware = libm_versions(lock);
    assert!(
        !host.is_empty() && host == firmware,
        "libm differs between Cargo.lock ({host:?}) and {} ({firmware:?}): pin the \
         firmware's with `cargo update --manifest-path tests/firmware/Cargo.toml -p libm \
         --precise VERSION`",
        lock.display()
    );
}

/// A firmware crate to build: its manifest and binary.
pub struct Firmware {
    /// Its `Cargo.toml`.
    pub manifest: PathBuf,
    /// The binary's name.
    pub bin: String,
    /// Whether its `Cargo.lock` is committed (built `--locked`).
    pub locked: bool,
}

impl Firmware {
    /// `tests/firmware`, against the committed `generated/` crate.
    pub fn committed() -> Firmware {
        Firmware {
            manifest: workspace_root().join("tests/firmware/Cargo.toml"),
            bin: "flexfit-firmware".into(),
            locked: true,
        }
    }

    /// A firmware crate in `dir` built from `tests/firmware`'s sources, build script and
    /// profiles against the crate `package` at `crate_dir` (under the name
    /// `flexfit_generated` the sources use), with `tests/firmware/Cargo.lock`'s versions
    /// (copied, then completed by cargo with the two path packages).
    pub fn against(dir: &Path, crate_dir: &Path, package: &str) -> Firmware {
        let firmware = workspace_root().join("tests/firmware");
        let manifest = firmware.join("Cargo.toml");
        let text = std::fs::read_to_string(&manifest)
            .unwrap_or_else(|e| panic!("{}: {e}", manifest.display()));
        let bin = "flexfit-firmware-out";
        let toml_path = |p: &Path| format!("{:?}", p.display().to_string());
        let replace = |text: &str, old: &str, new: &str| -> String {
            assert_eq!(
                text.matches(old).count(),
                1,
                "{}: expected one line `{old}` to rewrite",
                manifest.display()
            );
            text.replacen(old, new, 1)
        };
        let text = replace(
            &text,
            "name = \"flexfit-firmware\"\ndescription",
            &format!("name = \"{bin}\"\ndescription"),
        );
        let text = replace(
            &text,
            "publish = false\n",
            &format!(
                "publish = false\nbuild = {}\n",
                toml_path(&firmware.join("build.rs"))
            ),
        );
        let text = replace(
            &text,
            "name = \"flexfit-firmware\"\ntest = false",
            &format!(
                "name = \"{bin}\"\npath = {}\ntest = false",
                toml_path(&firmware.join("src/main.rs"))
            ),
        );
        let text = replace(
            &text,
            "flexfit-generated = { path = \"../../generated\" }",
            &format!(
                "flexfit-generated = {{ package = \"{package}\", path = {} }}",
                toml_path(crate_dir)
            ),
        );
        let text = format!(
            "# GENERATED by tests/tests/firmware_harness from tests/firmware/Cargo.toml: the \
             test firmware against {package}.\n{text}"
        );
        std::fs::create_dir_all(dir).expect("firmware folder");
        let out = dir.join("Cargo.toml");
        if std::fs::read_to_string(&out).ok().as_deref() != Some(text.as_str()) {
            std::fs::write(&out, text).expect("write the firmware manifest");
        }
        std::fs::copy(firmware.join("Cargo.lock"), dir.join("Cargo.lock"))
            .expect("copy tests/firmware/Cargo.lock");
        Firmware {
            manifest: out,
            bin: bin.into(),
            locked: false,
        }
    }

    /// Its `Cargo.lock`.
    pub fn lock(&self) -> PathBuf {
        self.manifest.with_file_name("Cargo.lock")
    }

    /// Builds the image (with `rustflags`, into `target_dir`) and returns the ELF.
    pub fn build(&self, table_file: &Path, target_dir: &Path, rustflags: &str) -> PathBuf {
        let cargo = std::env::var_os("CARGO").unwrap_or_else(|| "cargo".into());
        let mut cmd = Command::new(cargo);
        cmd.current_dir(self.manifest.parent().expect("manifest folder"))
            .args(["build", "--release", "--target", TARGET])
            .args(self.locked.then_some("--locked"))
            .arg("--manifest-path")
            .arg(&self.manifest)
            .arg("--target-dir")
            .arg(target_dir)
            .env("FLEXFIT_FIRMWARE_TABLE", table_file)
            .env_remove("CARGO_TARGET_DIR")
            .env_remove("CARGO_BUILD_TARGET")
            .env_remove("RUSTFLAGS")
            .env_remove("CARGO_BUILD_RUSTFLAGS")
            .env("CARGO_ENCODED_RUSTFLAGS", rustflags);
        let out = cmd
            .output()
            .unwrap_or_else(|e| panic!("cannot run {cmd:?}: {e}"));
        assert!(
            out.status.success(),
            "building the firmware failed ({cmd:?}):\n{}",
            String::from_utf8_lossy(&out.stderr)
        );
        target_dir.join(TARGET).join("release").join(&self.bin)
    }
}

/// Bytes of an ELF32 (little-endian) image that are loaded (the sum of its PT_LOAD
/// segments' file sizes: code, read-only data and initialised data) and that are only
/// reserved in RAM (their memory sizes beyond that).
pub fn image_size(elf: &Path) -> (u64, u64) {
    let b = std::fs::read(elf).unwrap_or_else(|e| panic!("{}: {e}", elf.display()));
    let u16_at = |o: usize| u64::from(u16::from_le_bytes([b[o], b[o + 1]]));
    let u32_at = |o: usize| u64::from(u32::from_le_bytes([b[o], b[o + 1], b[o + 2], b[o + 3]]));
    assert!(
        b.len() > 0x34 && b[..4] == *b"\x7fELF" && b[4] == 1 && b[5] == 1,
        "{}: not a little-endian ELF32 file",
        elf.display()
    );
    let (phoff, phentsize, phnum) = (u32_at(0x1c), u16_at(0x2a), u16_at(0x2c));
    let (mut load, mut reserved) = (0, 0);
    for k in 0..phnum {
        let h = (phoff + k * phentsize) as usize;
        if u32_at(h) == 1 {
            let (file, memory) = (u32_at(h + 16), u32_at(h + 20));
            load += file;
            reserved += memory.saturating_sub(file);
        }
    }
    (load, reserved)
}

/// One QEMU run's output.
pub struct Run {
    pub results: Results,
    pub ticks: BTreeMap<(String, usize), u64>,
    /// Instructions per SysTick tick, from the calibration loops.
    pub per_tick: f64,
    /// The `GEOMETRY_HASH` of the crate the firmware was built with.
    pub geometry_hash: Option<u64>,
}

pub fn run_qemu(elf: &Path, machine: &str, cpu: &str) -> Run {
    let mut cmd = Command::new(QEMU);
    cmd.args(["-machine", machine, "-cpu", cpu, "-nographic"])
        .args(["-semihosting-config", "enable=on,target=native"])
        .args(["-icount", "shift=0"])
        .arg("-kernel")
        .arg(elf);
    let out = run_with_timeout(cmd, QEMU_TIMEOUT).unwrap_or_else(|e| panic!("{e}"));
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(
        out.status.success() && stdout.lines().any(|l| l == "end"),
        "the firmware on {machine} failed ({}):\n{stdout}\n{}",
        out.status,
        String::from_utf8_lossy(&out.stderr)
    );
    let mut run = Run {
        results: BTreeMap::new(),
        ticks: BTreeMap::new(),
        per_tick: f64::NAN,
        geometry_hash: None,
    };
    let mut calibration = vec![];
    for line in stdout.lines() {
        let mut words = line.splitn(3, ' ');
        let (Some(first), Some(second), rest) = (words.next(), words.next(), words.next()) else {
            continue;
        };
        match first {
            "inv64" | "fwd64" | "inv32" | "fwd32" => {
                let index = second.parse().expect("index");
                let rest = rest.expect("result").to_owned();
                run.results.insert((first.to_owned(), index), rest);
            }
            "ticks" => {
                let mut w = rest.expect("index ticks").split(' ');
                let index = w.next().and_then(|v| v.parse().ok()).expect("index");
                let ticks = w.next().and_then(|v| v.parse().ok()).expect("ticks");
                run.ticks.insert((second.to_owned(), index), ticks);
            }
            "calibrate" => {
                let insns: f64 = second.parse().expect("instructions");
                let ticks: f64 = rest.and_then(|v| v.parse().ok()).expect("ticks");
                calibration.push((insns, ticks));
            }
            "geometry_hash" => {
                run.geometry_hash = u64::from_str_radix(second, 16).ok();
            }
            _ => {}
        }
    }
    let (&(i0, t0), &(i1, t1)) = (
        calibration.get(1).expect("calibration"),
        calibration.last().expect("calibration"),
    );
    run.per_tick = (i1 - i0) / (t1 - t0);
    run
}

fn decode(rest: &str) -> Option<Vec<f64>> {
    let values = rest.strip_prefix("ok ")?;
    Some(
        values
            .split(' ')
            .map(|h| match h.len() {
                16 => f64::from_bits(u64::from_str_radix(h, 16).expect("hex")),
                8 => f64::from(f32::from_bits(u32::from_str_radix(h, 16).expect("hex"))),
                _ => panic!("bad bit pattern {h}"),
            })
            .collect(),
    )
}

/// Every expected result is on the firmware's output, bit for bit; returns (numbers,
/// errors) compared.
pub fn compare(label: &str, host: &Results, run: &Run) -> (usize, usize) {
    let mut mismatches = vec![];
    let (mut numbers, mut errors) = (0, 0);
    for (key, expected) in host {
        match run.results.get(key) {
            None => mismatches.push(format!("{} {}: missing on the firmware", key.0, key.1)),
            Some(got) if got == expected => {
                if expected.starts_with("ok ") {
                    numbers += 6;
                } else {
                    errors += 1;
                }
            }
            Some(got) => {
                let detail = match (decode(expected), decode(got)) {
                    (Some(e), Some(g)) => e
                        .iter()
                        .zip(&g)
                        .map(|(e, g)| format!("{e:e} vs {g:e} (diff {:e})", g - e))
                        .collect::<Vec<_>>()
                        .join(", "),
                    _ => String::new(),
                };
                mismatches.push(format!(
                    "{} {}: host `{expected}`, firmware `{got}` {detail}",
                    key.0, key.1
                ));
            }
        }
    }
    if run.results.len() != host.len() {
        mismatches.push(format!(
            "the firmware printed {} results, the host has {}",
            run.results.len(),
            host.len()
        ));
    }
    assert!(
        mismatches.is_empty(),
        "{label}: {} of {} results differ from the host:\n{}",
        mismatches.len(),
        host.len(),
        mismatches.join("\n")
    );
    (numbers, errors)
}

/// min / median / max instructions per call over the workspace entries of `tag`.
fn instructions(run: &Run, tag: &str, n: usize) -> String {
    let mut v: Vec<f64> = (0..n)
        .filter_map(|i| run.ticks.get(&(tag.to_owned(), i)))
        .map(|&t| t as f64 * run.per_tick)
        .collect();
    v.sort_by(f64::total_cmp);
    if v.is_empty() {
        return "-".into();
    }
    format!(
        "{:.0} / {:.0} / {:.0}",
        v[0],
        v[v.len() / 2],
        v[v.len() - 1]
    )
}

/// Largest |f32 − f64| of each of the six components over the workspace entries of
/// `TAG32` / `TAG64`.
fn f32_error(host: &Results, tag: &str, n: usize) -> [f64; 6] {
    let mut worst = [0.0f64; 6];
    for i in 0..n {
        let get = |t: &str| host.get(&(format!("{tag}{t}"), i)).and_then(|r| decode(r));
        if let (Some(a), Some(b)) = (get("64"), get("32")) {
            for k in 0..6 {
                worst[k] = worst[k].max((a[k] - b[k]).abs());
            }
        }
    }
    worst
}

/// Which images to build and run.
pub enum Images {
    /// The M4F image (soft-float f64, single-precision FPU for f32) on AN386 and, where
    /// available, AN500.
    M4f,
    /// That, and an image for a Cortex-M7 with double-precision FPU
    /// (target-cpu=cortex-m7) on AN500.
    M4fAndM7DoubleFpu,
}

/// Builds `firmware` with the table of `design` (written to `table_name` in `work`),
/// runs it under QEMU and asserts that every result is the host's bit for bit and that
/// the firmware's crate is the design's (its `GEOMETRY_HASH`); returns the summary.
pub fn check(
    design: &Design,
    firmware: &Firmware,
    work: &Path,
    table_name: &str,
    images: Images,
) -> String {
    let t = table(design);
    let host = host_results(design, &t);
    let table_file = work.join(table_name);
    let source = table_source(&t);
    if std::fs::read_to_string(&table_file).ok().as_deref() != Some(source.as_str()) {
        std::fs::write(&table_file, &source).expect("write the table");
    }

    let started = Instant::now();
    let soft = firmware.build(&table_file, &work.join("m4f"), "");
    let mut built = vec![("M4F image", soft.clone())];
    let dp = match images {
        Images::M4f => None,
        Images::M4fAndM7DoubleFpu => {
            let dp = firmware.build(&table_file, &work.join("m7dp"), "-Ctarget-cpu=cortex-m7");
            built.push(("M7 double-FPU image", dp.clone()));
            Some(dp)
        }
    };
    let build_time = started.elapsed();
    // the lock as cargo used it (completed by cargo where it is not committed)
    assert_same_libm(&firmware.lock());

    let machines = Command::new(QEMU)
        .args(["-machine", "help"])
        .output()
        .map(|o| String::from_utf8_lossy(&o.stdout).into_owned())
        .unwrap_or_default();
    let mut runs = vec![("M4F image", &soft, "mps2-an386", "cortex-m4")];
    if machines.lines().any(|l| l.starts_with("mps2-an500 ")) {
        runs.push(("M4F image", &soft, "mps2-an500", "cortex-m7"));
        if let Some(dp) = &dp {
            runs.push(("M7 double-FPU image", dp, "mps2-an500", "cortex-m7"));
        }
    } else {
        note("note: this QEMU has no mps2-an500 (Cortex-M7): ran on mps2-an386 only\n");
    }

    let mut summary = format!(
        "firmware of {}: {} poses ({} in the workspace), {} set-points ({} in the \
         workspace); built in {:.1} s\n",
        design.label,
        t.poses.len(),
        t.workspace_poses,
        t.setpoints.len(),
        t.workspace_setpoints,
        build_time.as_secs_f64()
    );
    for (image, elf) in &built {
        let (load, reserved) = image_size(elf);
        writeln!(
            summary,
            "  {image}: {load} bytes loaded (code, constants, table), {reserved} bytes of RAM reserved"
        )
        .unwrap();
    }
    for (image, elf, machine, cpu) in runs {
        let label = format!("{} {image} on {machine} ({cpu})", design.label);
        let started = Instant::now();
        let run = run_qemu(elf, machine, cpu);
        let wall = started.elapsed();
        assert_eq!(
            run.geometry_hash,
            Some(design.geometry_hash),
            "{label}: the firmware's GEOMETRY_HASH is not the design's 0x{:016x}",
            design.geometry_hash
        );
        let (numbers, errors) = compare(&label, &host, &run);
        writeln!(
            summary,
            "  {label}: {} results bit-identical with the host ({numbers} numbers, {errors} \
             errors) in {:.2} s of QEMU; instructions per call (-icount shift=0, ±{:.0}; \
             workspace min / median / max): inverse f64 {}, forward f64 {}, inverse f32 {}, \
             forward f32 {}",
            host.len(),
            wall.as_secs_f64(),
            run.per_tick,
            instructions(&run, "inv64", t.workspace_poses),
            instructions(&run, "fwd64", t.workspace_setpoints),
            instructions(&run, "inv32", t.workspace_poses),
            instructions(&run, "fwd32", t.workspace_setpoints),
        )
        .unwrap();
    }
    let max = |v: &[f64]| v.iter().copied().fold(0.0, f64::max);
    let inv = f32_error(&host, "inv", t.workspace_poses);
    let fwd = f32_error(&host, "fwd", t.workspace_setpoints);
    writeln!(
        summary,
        "  f32 against f64 over the workspace: set-points {:.2e} m; pose {:.2e} m, {:.2e} rad",
        max(&inv),
        max(&fwd[..3]),
        max(&fwd[3..])
    )
    .unwrap();
    summary
}
