//! `cargo xtask regenerate [--geometry FILE] [--out DIR [--name PACKAGE]] [--check]`:
//! geometry file → nominal model → `generated/src/lib.rs` (or a crate in DIR).
//!
//! The output is deterministic (no time stamps, fixed order, rustfmt). It is formatted
//! in memory (rustfmt on a pipe), so `--check` compares bytes and writes nothing, and
//! the only file written besides the crate is a temporary one next to it, renamed over
//! the old crate when everything succeeded (an interruption leaves the old crate, and
//! at worst an ignored `.lib.rs.*.tmp`).

use crate::out;
use crate::render;
use flexfit_reference::geometry::GeometryFile;
use std::io::Write as _;
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};

/// `text` formatted by rustfmt (edition 2024), through its standard input and output.
fn rustfmt(text: &str) -> Result<String, String> {
    let mut child = Command::new("rustfmt")
        .args(["--edition", "2024", "--emit", "stdout"])
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .map_err(|e| {
            format!("cannot run rustfmt (install it with `rustup component add rustfmt`): {e}")
        })?;
    let mut stdin = child.stdin.take().ok_or("rustfmt has no standard input")?;
    // rustfmt reads all of its input before it writes, so one thread suffices
    stdin
        .write_all(text.as_bytes())
        .map_err(|e| format!("cannot write to rustfmt: {e}"))?;
    drop(stdin);
    let out = child
        .wait_with_output()
        .map_err(|e| format!("rustfmt: {e}"))?;
    if !out.status.success() {
        return Err(format!(
            "rustfmt failed on the generated code: {}",
            String::from_utf8_lossy(&out.stderr).trim()
        ));
    }
    String::from_utf8(out.stdout).map_err(|_| "rustfmt wrote non-UTF-8 output".into())
}

/// Where a regeneration writes: the workspace's committed crate, or a crate of the user's
/// own (`--out DIR [--name PACKAGE]`).
#[derive(Debug, Clone, Default)]
pub struct Destination {
    /// `--out DIR`: the folder of a standalone crate; `None` for `generated/`.
    pub out: Option<PathBuf>,
    /// `--name PACKAGE`: its package name (default `flexfit-generated-<file stem>`).
    pub name: Option<String>,
    /// `--accept-error X`: the largest error against the full flexure model (m) a crate
    /// may be written with when it misses the accuracy goal.
    pub accept_error: Option<f64>,
}

/// Regenerates (or with `check` verifies) `generated/src/lib.rs` from `geometry`
/// (default: the workspace's `geometry/reference.toml`), or with `--out` the crate in
/// that folder.
pub fn run(geometry: Option<&Path>, check: bool, dest: &Destination) -> Result<String, String> {
    let root = crate::root();
    if dest.name.is_some() && dest.out.is_none() {
        return Err("--name names the crate written by --out DIR; give --out too".into());
    }
    let (path, shown) = match geometry {
        None => (
            root.join("geometry/reference.toml"),
            "geometry/reference.toml".to_string(),
        ),
        Some(p) => (p.to_path_buf(), p.display().to_string()),
    };
    let mut flag = match geometry {
        None => String::new(),
        Some(_) => format!(" --geometry {shown}"),
    };
    let out = match &dest.out {
        None => None,
        Some(dir_given) => {
            let name = match &dest.name {
                Some(n) => n.clone(),
                None => out::default_name(&path),
            };
            out::check_name(&name)?;
            let dir = absolute_folder(dir_given, check)?;
            let committed = root.join("generated");
            if same_folder(&dir, &committed) {
                return Err(format!(
                    "--out {}: that is the workspace's committed crate; regenerate it without --out",
                    dir.display()
                ));
            }
            flag.push_str(&format!(" --out {}", dir_given.display()));
            if dest.name.is_some() {
                flag.push_str(&format!(" --name {name}"));
            }
            if !check {
                // before the minute of fitting, not after
                out::may_replace(&dir.join("Cargo.toml"))?;
            }
            Some((dir, name))
        }
    };
    if let Some(a) = dest.accept_error {
        // so that the header's and `--check`'s command writes this crate again
        flag.push_str(&format!(" --accept-error {a:e}"));
    }
    let g = GeometryFile::read(&path).map_err(|e| e.to_string())?;
    let model = render::model(&g.geometry, g.hash, &shown, dest.accept_error)?;
    let code = rustfmt(&render::render_model(&g.geometry, &model, &shown, &flag)?)?;
    let Some((dir, name)) = out else {
        let target = root.join("generated/src/lib.rs");
        let c = crate::capi::render_model(&model, &shown, &flag)?;
        let files = [
            (target, code),
            (
                root.join("generated/capi/src/constants_f32.rs"),
                rustfmt(&c.constants_f32)?,
            ),
            (root.join("generated/include/flexfit.h"), c.header),
        ];
        return write_or_check(&files, check, &shown, &flag);
    };
    let kinematics = root.join("kinematics");
    let kinematics = kinematics.canonicalize().unwrap_or(kinematics);
    let manifest = out::manifest(&name, &dir, &kinematics, &shown);
    let manifest_path = dir.join("Cargo.toml");
    if !check {
        let src = dir.join("src");
        std::fs::create_dir_all(&src)
            .map_err(|e| format!("{}: cannot create the folder: {e}", src.display()))?;
    }
    write_or_check(
        &[(manifest_path, manifest), (dir.join("src/lib.rs"), code)],
        check,
        &shown,
        &flag,
    )
}

/// `dir` made absolute and normalised (created unless `check`, which writes nothing).
fn absolute_folder(dir: &Path, check: bool) -> Result<PathBuf, String> {
    if dir.exists() && !dir.is_dir() {
        return Err(format!("--out {}: is a file, not a folder", dir.display()));
    }
    if !check {
        std::fs::create_dir_all(dir)
            .map_err(|e| format!("--out {}: cannot create the folder: {e}", dir.display()))?;
    }
    match dir.canonicalize() {
        Ok(d) => Ok(d),
        Err(_) if check => Err(format!(
            "--out {}: no such folder, so nothing to check",
            dir.display()
        )),
        Err(e) => Err(format!("--out {}: {e}", dir.display())),
    }
}

fn same_folder(a: &Path, b: &Path) -> bool {
    match (a.canonicalize(), b.canonicalize()) {
        (Ok(a), Ok(b)) => a == b,
        _ => false,
    }
}

/// Writes every `(file, text)` (each replaced atomically), or with `check` compares
/// them and writes nothing.
fn write_or_check(
    files: &[(PathBuf, String)],
    check: bool,
    shown: &str,
    flag: &str,
) -> Result<String, String> {
    if check {
        for (target, text) in files {
            let old = std::fs::read(target).unwrap_or_default();
            if text.as_bytes() != old {
                return Err(format!(
                    "{} differs from what {shown} generates: run `cargo xtask regenerate{flag}` and commit the result",
                    target.display()
                ));
            }
        }
        let names: Vec<String> = files.iter().map(|(t, _)| t.display().to_string()).collect();
        return Ok(format!("{} up to date with {shown}", names.join(" and ")));
    }
    for (target, text) in files {
        replace(target, text)?;
    }
    let names: Vec<String> = files.iter().map(|(t, _)| t.display().to_string()).collect();
    Ok(format!("wrote {} from {shown}", names.join(" and ")))
}

/// Replaces `target` with `code`: written to a temporary file beside it (removed if
/// anything fails), flushed, and renamed over it.
fn replace(target: &Path, code: &str) -> Result<(), String> {
    let dir = target
        .parent()
        .ok_or_else(|| format!("{}: no folder", target.display()))?;
    let mut tmp = tempfile::Builder::new()
        .prefix(&format!(
            ".{}.",
            target
                .file_name()
                .map(|n| n.to_string_lossy())
                .unwrap_or_default()
        ))
        .suffix(".tmp")
        .tempfile_in(dir)
        .map_err(|e| format!("{}: cannot create a temporary file: {e}", dir.display()))?;
    tmp.write_all(code.as_bytes())
        .and_then(|()| tmp.as_file().sync_all())
        .map_err(|e| format!("{}: {e}", tmp.path().display()))?;
    tmp.persist(target)
        .map_err(|e| format!("cannot replace {}: {}", target.display(), e.error))?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn names(dir: &Path) -> Vec<String> {
        let mut v: Vec<String> = std::fs::read_dir(dir)
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
            .collect();
        v.sort();
        v
    }

    #[test]
    fn rustfmt_formats_in_memory() {
        let formatted = rustfmt("pub   const  X : u8=1 ;").unwrap();
        assert_eq!(formatted, "pub const X: u8 = 1;\n");
        let e = rustfmt("pub const X: u8 = ;").unwrap_err();
        assert!(e.contains("rustfmt failed"), "{e}");
    }

    #[test]
    fn replacing_leaves_the_new_file_and_nothing_else() {
        let dir = tempfile::tempdir().unwrap();
        let target = dir.path().join("lib.rs");
        std::fs::write(&target, "old").unwrap();
        replace(&target, "new").unwrap();
        assert_eq!(std::fs::read_to_string(&target).unwrap(), "new");
        assert_eq!(names(dir.path()), ["lib.rs"]);
        // a target in a folder that does not exist: an error, no file anywhere
        let missing = dir.path().join("nowhere").join("lib.rs");
        assert!(replace(&missing, "x").is_err());
        assert_eq!(names(dir.path()), ["lib.rs"]);
    }
}
