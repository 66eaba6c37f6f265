//! Link script for cortex-m-rt (memory.x) and the test table.
//!
//! The table of inputs is written by the host tests (`tests/tests/firmware_harness`) and
//! named by `FLEXFIT_FIRMWARE_TABLE`; it is copied into OUT_DIR and `include!`d. Without
//! the variable (e.g. `cargo clippy` on this crate) the table is empty.
//!
//! memory.x is compiled into this script rather than read from the package folder, so
//! that a manifest elsewhere can build these sources with this script (the firmware of
//! a crate written by `cargo xtask regenerate --out`); a change of memory.x rebuilds the
//! script and so reruns it.

use std::path::PathBuf;
use std::{env, fs};

fn main() {
    let out = PathBuf::from(env::var_os("OUT_DIR").expect("OUT_DIR"));

    fs::write(out.join("memory.x"), include_str!("memory.x")).expect("write memory.x");
    println!("cargo:rustc-link-search={}", out.display());
    // link.x (from cortex-m-rt) INCLUDEs memory.x; set here rather than in a
    // .cargo/config.toml so that `cargo build --manifest-path` from anywhere works.
    println!("cargo:rustc-link-arg-bins=-Tlink.x");
    println!("cargo:rustc-link-arg-bins=--nmagic");

    println!("cargo:rerun-if-env-changed=FLEXFIT_FIRMWARE_TABLE");
    let table = match env::var_os("FLEXFIT_FIRMWARE_TABLE") {
        Some(path) => {
            let path = PathBuf::from(path);
            println!("cargo:rerun-if-changed={}", path.display());
            fs::read_to_string(&path)
                .unwrap_or_else(|e| panic!("FLEXFIT_FIRMWARE_TABLE={}: {e}", path.display()))
        }
        None => "/// No table given (FLEXFIT_FIRMWARE_TABLE unset).\n\
             pub const POSES: &[[u64; 6]] = &[];\n\
             /// No table given (FLEXFIT_FIRMWARE_TABLE unset).\n\
             pub const SETPOINTS: &[[u64; 6]] = &[];\n"
            .to_owned(),
    };
    fs::write(out.join("table.rs"), table).expect("write table.rs");
}
