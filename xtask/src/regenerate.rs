//! `cargo xtask regenerate [--geometry FILE] [--check]`: geometry file → nominal model →
//! `generated/src/lib.rs`.
//!
//! The output is deterministic (no time stamps, fixed order, rustfmt). It is formatted
//! in memory (rustfmt on a pipe), so `--check` compares bytes and writes nothing, and
//! the only file written besides the crate is a temporary one next to it, renamed over
//! the old crate when everything succeeded (an interruption leaves the old crate, and
//! at worst an ignored `.lib.rs.*.tmp`).

use crate::render::render;
use flexfit_reference::geometry::GeometryFile;
use std::io::Write as _;
use std::path::Path;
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

/// Regenerates (or with `check` verifies) `generated/src/lib.rs` from `geometry`
/// (default: the workspace's `geometry/reference.toml`).
pub fn run(geometry: Option<&Path>, check: bool) -> Result<String, String> {
    let root = crate::root();
    let (path, shown, flag) = match geometry {
        None => (
            root.join("geometry/reference.toml"),
            "geometry/reference.toml".to_string(),
            String::new(),
        ),
        Some(p) => {
            let shown = p.display().to_string();
            (
                p.to_path_buf(),
                shown.clone(),
                format!(" --geometry {shown}"),
            )
        }
    };
    let g = GeometryFile::read(&path).map_err(|e| e.to_string())?;
    let code = rustfmt(&render(&g.geometry, g.hash, &shown, &flag)?)?;
    let target = root.join("generated/src/lib.rs");
    if check {
        let old = std::fs::read(&target).unwrap_or_default();
        return if code.as_bytes() == old {
            Ok(format!("{} is up to date with {shown}", target.display()))
        } else {
            Err(format!(
                "{} differs from what {shown} generates: run `cargo xtask regenerate{flag}` and commit the result",
                target.display()
            ))
        };
    }
    replace(&target, &code)?;
    Ok(format!("wrote {} from {shown}", target.display()))
}

/// Replaces `target` with `code`: written to a temporary file beside it (removed if
/// anything fails), flushed, and renamed over it.
fn replace(target: &Path, code: &str) -> Result<(), String> {
    let dir = target
        .parent()
        .ok_or_else(|| format!("{}: no folder", target.display()))?;
    let mut tmp = tempfile::Builder::new()
        .prefix(".lib.rs.")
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
