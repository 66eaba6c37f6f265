//! The C interface in a C firmware image on an emulated Cortex-M, bit for bit against
//! the Rust side.
//!
//! Builds `libflexfit_capi.a` for `thumbv7em-none-eabihf` (once plain, once with
//! `-C target-cpu=cortex-m7`), links the C image of `tests/firmware-c/` (start-up,
//! vector table, linker script, semihosting output; the table evaluation shared with
//! the host program) with `arm-none-eabi-gcc` and the matching float flags, runs it
//! under `qemu-system-arm -icount shift=0` on `mps2-an386` (Cortex-M4F) and
//! `mps2-an500` (Cortex-M7), and compares every result with Rust's (a panic in the
//! library would be a hard fault, which the image reports and exits on). Prints the
//! images' sizes, the index-check call sites Rust kept, and the instructions per call.
//!
//! Without `arm-none-eabi-gcc`, `qemu-system-arm` or the rustup target it prints
//! SKIPPED and passes, unless `FLEXFIT_REQUIRE_FIRMWARE_C` is set (CI sets it when all
//! three are installed), when that is a failure.

mod common;

use common::*;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::process::Command;
use std::time::Duration;

const TARGET: &str = "thumbv7em-none-eabihf";
const QEMU: &str = "qemu-system-arm";
const GCC: &str = "arm-none-eabi-gcc";
const QEMU_TIMEOUT: Duration = Duration::from_secs(120);
/// The C sources of the image, beside the shared `run_table.c`.
const SOURCES: &[&str] = &["startup.c", "semihosting.c", "run_table.c", "main.c"];

/// One build of the image: the library's rustflags and gcc's CPU and float flags, which
/// must agree on the hard-float ABI.
struct Flavour {
    name: &'static str,
    rustflags: &'static str,
    gcc: &'static [&'static str],
}

const M4F: Flavour = Flavour {
    name: "m4f",
    rustflags: "",
    gcc: &["-mcpu=cortex-m4", "-mfpu=fpv4-sp-d16", "-mfloat-abi=hard"],
};
const M7DP: Flavour = Flavour {
    name: "m7dp",
    rustflags: "-Ctarget-cpu=cortex-m7",
    gcc: &["-mcpu=cortex-m7", "-mfpu=fpv5-d16", "-mfloat-abi=hard"],
};

fn missing_tools() -> Vec<String> {
    let mut missing = vec![];
    for tool in [QEMU, GCC] {
        match Command::new(tool).arg("--version").output() {
            Ok(o) if o.status.success() => {}
            Ok(o) => missing.push(format!("`{tool} --version` failed ({})", o.status)),
            Err(e) => missing.push(format!("`{tool}` cannot be run ({e})")),
        }
    }
    let rustc = std::env::var_os("RUSTC").unwrap_or_else(|| "rustc".into());
    let has_core = Command::new(&rustc)
        .args(["--print", "target-libdir", "--target", TARGET])
        .output()
        .ok()
        .filter(|o| o.status.success())
        .map(|o| PathBuf::from(String::from_utf8_lossy(&o.stdout).trim()))
        .and_then(|d| std::fs::read_dir(d).ok())
        .is_some_and(|mut entries| {
            entries
                .any(|e| e.is_ok_and(|e| e.file_name().to_string_lossy().starts_with("libcore-")))
        });
    if !has_core {
        missing.push(format!("the rustup target {TARGET} is not installed"));
    }
    missing
}

/// `cargo build -p flexfit-capi --release --target thumbv7em-none-eabihf` with the
/// flavour's rustflags into `target_dir`; the static library.
fn build_library(flavour: &Flavour, target_dir: &Path) -> PathBuf {
    let root = workspace_root();
    let cargo = std::env::var_os("CARGO").unwrap_or_else(|| "cargo".into());
    let mut cmd = Command::new(cargo);
    cmd.current_dir(&root)
        .args([
            "build",
            "--locked",
            "--release",
            "-p",
            "flexfit-capi",
            "--target",
            TARGET,
        ])
        .arg("--manifest-path")
        .arg(root.join("Cargo.toml"))
        .arg("--target-dir")
        .arg(target_dir)
        .env_remove("CARGO_TARGET_DIR")
        .env_remove("CARGO_BUILD_TARGET")
        .env_remove("RUSTFLAGS")
        .env_remove("CARGO_BUILD_RUSTFLAGS")
        .env("CARGO_ENCODED_RUSTFLAGS", flavour.rustflags);
    run_ok(&mut cmd);
    target_dir.join(TARGET).join("release/libflexfit_capi.a")
}

/// Compiles and links the C image against `library`.
fn link_image(flavour: &Flavour, library: &Path, table_dir: &Path, out: &Path) -> PathBuf {
    let src = c_dir();
    let elf = out.join(format!("flexfit-firmware-c-{}.elf", flavour.name));
    let mut cmd = Command::new(GCC);
    cmd.arg("-mthumb")
        .args(flavour.gcc)
        .args([
            "-std=c99",
            "-Wall",
            "-Wextra",
            "-pedantic",
            "-Werror",
            "-O2",
        ])
        .args(["-ffunction-sections", "-fdata-sections", "-nostartfiles"])
        .arg("-I")
        .arg(workspace_root().join("generated/include"))
        .arg("-I")
        .arg(table_dir)
        .arg("-T")
        .arg(src.join("link.ld"))
        .arg("-Wl,--gc-sections");
    for s in SOURCES {
        cmd.arg(src.join(s));
    }
    cmd.arg(library).arg("-o").arg(&elf);
    run_ok(&mut cmd);
    elf
}

/// Call sites of Rust's panic entry points in `elf` (index checks the compiler kept):
/// the `bl` instructions to `core::panicking::*` other than `panic_fmt`'s own.
fn panic_call_sites(elf: &Path) -> usize {
    let out = run_ok(
        Command::new("arm-none-eabi-objdump")
            .args(["-d", "--no-show-raw-insn"])
            .arg(elf),
    );
    String::from_utf8_lossy(&out.stdout)
        .lines()
        .filter(|l| l.contains("\tbl\t") && l.contains("4core9panicking"))
        .filter(|l| !l.contains("9panic_fmt>"))
        .count()
}

/// (text, data, bss) in bytes, by `arm-none-eabi-size`.
fn size(elf: &Path) -> (u64, u64, u64) {
    let out = run_ok(Command::new("arm-none-eabi-size").arg(elf));
    let text = String::from_utf8_lossy(&out.stdout);
    let row: Vec<u64> = text
        .lines()
        .nth(1)
        .unwrap_or_default()
        .split_whitespace()
        .take(3)
        .map(|v| v.parse().expect("size"))
        .collect();
    (row[0], row[1], row[2])
}

fn run_qemu(elf: &Path, machine: &str, cpu: &str) -> Run {
    let mut cmd = Command::new(QEMU);
    cmd.args([
        "-machine",
        machine,
        "-cpu",
        cpu,
        "-nographic",
        "-monitor",
        "none",
    ])
    .args(["-semihosting-config", "enable=on,target=native"])
    .args(["-icount", "shift=0"])
    .arg("-kernel")
    .arg(elf);
    let out = run_with_timeout(cmd, QEMU_TIMEOUT).unwrap_or_else(|e| panic!("{e}"));
    // semihosting's console is QEMU's standard error or output, depending on its version
    let text = format!(
        "{}\n{}",
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(
        out.status.success(),
        "the C firmware on {machine} failed ({}):\n{text}",
        out.status
    );
    parse(&text)
}

/// Instructions per SysTick tick, from the calibration loops.
fn per_tick(run: &Run) -> f64 {
    let (i0, t0) = run.calibration[1];
    let (i1, t1) = run.calibration[2];
    (i1 - i0) / (t1 - t0)
}

/// min / median / max instructions per call over the first `n` entries of `tag`.
fn instructions(run: &Run, tag: &str, n: usize) -> String {
    let scale = per_tick(run);
    let mut v: Vec<f64> = (0..n)
        .filter_map(|i| run.ticks.get(&(tag.to_owned(), i)))
        .map(|&t| t as f64 * scale)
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

#[test]
fn c_firmware_on_emulated_cortex_m_is_bit_identical_to_rust() {
    let missing = missing_tools();
    if !missing.is_empty() {
        let why = missing.join("; ");
        if std::env::var_os("FLEXFIT_REQUIRE_FIRMWARE_C").is_some() {
            panic!("FLEXFIT_REQUIRE_FIRMWARE_C is set but the C firmware test cannot run: {why}");
        }
        note(&format!(
            "SKIPPED c_firmware_on_emulated_cortex_m_is_bit_identical_to_rust: {why} \
             (set FLEXFIT_REQUIRE_FIRMWARE_C=1 to make this a failure)\n"
        ));
        return;
    }
    // <target dir>/capi-firmware, beside the outer build (its own lock)
    let base = Path::new(env!("CARGO_TARGET_TMPDIR"))
        .parent()
        .expect("target dir")
        .join("capi-firmware");
    std::fs::create_dir_all(&base).expect("capi-firmware folder");
    let t = firmware_table::table();
    write_if_changed(&base.join("table.h"), &table_header(&t));
    let want = expected(&t);

    let mut images = vec![];
    for flavour in [&M4F, &M7DP] {
        let lib = build_library(flavour, &base.join(flavour.name));
        let elf = link_image(flavour, &lib, &base, &base);
        images.push((flavour.name, elf));
    }
    let machines = Command::new(QEMU)
        .args(["-machine", "help"])
        .output()
        .map(|o| String::from_utf8_lossy(&o.stdout).into_owned())
        .unwrap_or_default();
    let (m4f, m7dp) = (&images[0].1, &images[1].1);
    let mut runs = vec![("M4F image", m4f, "mps2-an386", "cortex-m4")];
    if machines.lines().any(|l| l.starts_with("mps2-an500 ")) {
        runs.push(("M4F image", m4f, "mps2-an500", "cortex-m7"));
        runs.push(("M7 double-FPU image", m7dp, "mps2-an500", "cortex-m7"));
    } else {
        note("note: this QEMU has no mps2-an500 (Cortex-M7): ran on mps2-an386 only\n");
    }

    let mut summary = String::from("C firmware (tests/firmware-c):\n");
    for (name, elf) in &images {
        let (text, data, bss) = size(elf);
        writeln!(
            summary,
            "  image {name}: text {text} B, data {data} B, bss {bss} B; {} call sites of \
             Rust index-check panics (never reached: a panic would be a hard fault)",
            panic_call_sites(elf)
        )
        .unwrap();
    }
    let (np, ns) = (t.workspace_poses, t.workspace_setpoints);
    for (image, elf, machine, cpu) in runs {
        let label = format!("C {image} on {machine} ({cpu})");
        let run = run_qemu(elf, machine, cpu);
        let (numbers, errors) = compare(&label, &want, &run);
        writeln!(
            summary,
            "  {label}: {} results bit-identical with Rust ({numbers} numbers, {errors} error \
             codes); instructions per call (-icount shift=0, ±{:.0}; workspace min / median / \
             max): inverse {}, forward {}, inverse_free_mirror {}, forward_free_mirror {}, \
             inverse_f32 {}, forward_f32 {}, inverse_free_mirror_f32 {}, forward_free_mirror_f32 {}",
            want.len(),
            per_tick(&run),
            instructions(&run, "inv64", np),
            instructions(&run, "fwd64", ns),
            instructions(&run, "ifm64", np),
            instructions(&run, "ffm64", ns),
            instructions(&run, "inv32", np),
            instructions(&run, "fwd32", ns),
            instructions(&run, "ifm32", np),
            instructions(&run, "ffm32", ns),
        )
        .unwrap();
    }
    note(&summary);
}
