//! The C interface from C on the host: the header compiles cleanly as C99 and C++, and
//! a C program linked with the host's `libflexfit_capi.a` evaluates the firmware table
//! (the Rust firmware test's own inputs) bit for bit as the Rust side does.
//!
//! The library is the one cargo built for this test run (`libflexfit_capi.a` beside
//! the test binary's `deps/`), so nothing is compiled twice. Needs the system C compiler
//! (`cc`, and `c++` for the C++ check); a machine without one prints SKIPPED, unless
//! `FLEXFIT_REQUIRE_C` is set.

mod common;

use common::*;
use std::path::{Path, PathBuf};
use std::process::Command;

/// Warnings are errors: the header and the shared sources must compile cleanly.
const C_FLAGS: &[&str] = &[
    "-std=c99",
    "-Wall",
    "-Wextra",
    "-pedantic",
    "-Werror",
    "-O2",
];
const CXX_FLAGS: &[&str] = &["-std=c++11", "-Wall", "-Wextra", "-pedantic", "-Werror"];
/// What a Rust static library for Linux needs from the C library (`cargo rustc
/// --print native-static-libs`).
const NATIVE_LIBS: &[&str] = &[
    "-lgcc_s",
    "-lutil",
    "-lrt",
    "-lpthread",
    "-lm",
    "-ldl",
    "-lc",
];

/// `libflexfit_capi.a` of this build: cargo writes it into the test binary's `deps/`
/// folder when it builds the library for the tests (both crate types at once), with the
/// unit's hash in its name; the newest one is the one just built (an older one with
/// another hash is a stale build of other features).
fn host_library() -> PathBuf {
    let exe = std::env::current_exe().expect("test binary");
    let deps = exe.parent().expect("deps folder");
    let newest = std::fs::read_dir(deps)
        .expect("deps folder")
        .filter_map(Result::ok)
        .filter(|e| {
            let name = e.file_name().to_string_lossy().into_owned();
            name.starts_with("libflexfit_capi-") && name.ends_with(".a")
        })
        .filter_map(|e| Some((e.metadata().ok()?.modified().ok()?, e.path())))
        .max();
    match newest {
        Some((_, path)) => path,
        None => panic!(
            "no libflexfit_capi-*.a in {}: cargo builds it with the tests of flexfit-capi",
            deps.display()
        ),
    }
}

fn has(tool: &str) -> bool {
    Command::new(tool)
        .arg("--version")
        .output()
        .is_ok_and(|o| o.status.success())
}

/// True when the test may run; else prints SKIPPED (or fails where required).
fn compilers_present(name: &str) -> bool {
    let missing: Vec<&str> = ["cc", "c++"].into_iter().filter(|t| !has(t)).collect();
    if missing.is_empty() {
        return true;
    }
    if std::env::var_os("FLEXFIT_REQUIRE_C").is_some() {
        panic!("FLEXFIT_REQUIRE_C is set but {missing:?} cannot be run");
    }
    note(&format!("SKIPPED {name}: no {missing:?} on this machine\n"));
    false
}

/// A fresh scratch folder for one test.
fn scratch(name: &str) -> PathBuf {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join(name);
    std::fs::create_dir_all(&dir).expect("scratch folder");
    dir
}

#[test]
fn c_program_on_the_host_is_bit_identical_to_rust() {
    if !compilers_present("c_program_on_the_host_is_bit_identical_to_rust") {
        return;
    }
    let lib = host_library();
    let dir = scratch("capi-host");
    let t = firmware_table::table();
    write_if_changed(&dir.join("table.h"), &table_header(&t));
    let exe = dir.join("flexfit-host");
    let src = c_dir();
    run_ok(
        Command::new("cc")
            .args(C_FLAGS)
            .arg("-I")
            .arg(workspace_root().join("generated/include"))
            .arg("-I")
            .arg(&dir)
            .arg(src.join("run_table.c"))
            .arg(src.join("host.c"))
            .arg(&lib)
            .args(NATIVE_LIBS)
            .arg("-o")
            .arg(&exe),
    );
    let out = run_ok(&mut Command::new(&exe));
    let run = parse(&String::from_utf8_lossy(&out.stdout));
    let want = expected(&t);
    let (numbers, errors) = compare("host C program", &want, &run);
    note(&format!(
        "C host program: {} results bit-identical with Rust ({numbers} numbers, {errors} error \
         codes) over {} poses and {} set-points\n",
        want.len(),
        t.poses.len(),
        t.setpoints.len()
    ));
    assert!(errors > 0 && numbers > 0, "the table exercises both");
}

#[test]
fn header_compiles_as_strict_c99_and_as_cpp_with_c_linkage() {
    if !compilers_present("header_compiles_as_strict_c99_and_as_cpp_with_c_linkage") {
        return;
    }
    let dir = scratch("capi-header");
    let include = workspace_root().join("generated/include");
    // the header alone, as the first and only include of a translation unit
    let unit = dir.join("only_the_header.c");
    write_if_changed(
        &unit,
        "#include \"flexfit.h\"\nint32_t (*const f)(const double *, double *) = flexfit_inverse;\n",
    );
    for std in ["-std=c99", "-std=c11"] {
        let mut cmd = Command::new("cc");
        cmd.args(C_FLAGS.iter().filter(|f| !f.starts_with("-std")))
            .arg(std)
            .arg("-I")
            .arg(&include)
            .arg("-c")
            .arg(&unit)
            .arg("-o")
            .arg(dir.join("only_the_header.o"));
        run_ok(&mut cmd);
    }
    // C++: compiled, linked against the library by the unmangled names, and run
    let exe = dir.join("flexfit-cpp");
    run_ok(
        Command::new("c++")
            .args(CXX_FLAGS)
            .arg("-I")
            .arg(&include)
            .arg(c_dir().join("host_cpp.cpp"))
            .arg(host_library())
            .args(NATIVE_LIBS)
            .arg("-o")
            .arg(&exe),
    );
    let out = run_ok(&mut Command::new(&exe));
    assert_eq!(String::from_utf8_lossy(&out.stdout), "FLEXFIT_OK 0\n");
}
