//! What a command writes: its report on standard output (a table for people, or JSON)
//! and the files it is asked to write, which never lose what the user had.

use crate::error::CliError;
use serde::Serialize;
use std::fs::{self, OpenOptions};
use std::io::Write;
use std::path::{Path, PathBuf};

/// A command's result: serialised as the JSON output, or printed as a table.
pub trait Report: Serialize {
    /// The table for people (human units, labelled).
    fn table(&self) -> String;
}

/// Writes `report` to `out` as JSON (pretty, with a final newline) or as its table.
pub fn emit(report: &impl Report, json: bool, out: &mut dyn Write) -> Result<(), CliError> {
    if json {
        serde_json::to_writer_pretty(&mut *out, report)
            .map_err(|e| CliError::fail(format!("cannot write the JSON output: {e}")))?;
        out.write_all(b"\n")
            .map_err(|e| CliError::output("the output", &e))
    } else {
        out.write_all(report.table().as_bytes())
            .map_err(|e| CliError::output("the output", &e))
    }
}

/// Most symbolic links followed from an output path to the file it names.
const MAX_LINKS: usize = 40;

/// The file `path` names, through any symbolic links (the link's target, relative to
/// the link's folder); the path itself when it is no link.
fn through_links(path: &Path) -> Result<PathBuf, CliError> {
    let mut p = path.to_path_buf();
    for _ in 0..MAX_LINKS {
        match fs::symlink_metadata(&p) {
            Ok(m) if m.file_type().is_symlink() => {
                let target = fs::read_link(&p).map_err(|e| {
                    CliError::fail(format!("{}: cannot read the link: {e}", p.display()))
                })?;
                p = match p.parent() {
                    Some(dir) if target.is_relative() => dir.join(target),
                    _ => target,
                };
            }
            _ => return Ok(p),
        }
    }
    Err(CliError::fail(format!(
        "{}: more than {MAX_LINKS} symbolic links",
        path.display()
    )))
}

/// Whether `a` and `b` are the same existing file (same device and inode on Unix, same
/// canonical path elsewhere).
fn same_file(a: &Path, b: &Path) -> bool {
    #[cfg(unix)]
    {
        use std::os::unix::fs::MetadataExt;
        if let (Ok(x), Ok(y)) = (fs::metadata(a), fs::metadata(b)) {
            return x.dev() == y.dev() && x.ino() == y.ino();
        }
    }
    matches!((fs::canonicalize(a), fs::canonicalize(b)), (Ok(x), Ok(y)) if x == y)
}

/// Refuses an output (`flag` names it) that is the same file as one of `inputs`.
pub fn check_not_an_input(out: &Path, flag: &str, inputs: &[&Path]) -> Result<(), CliError> {
    for input in inputs {
        if same_file(out, input) {
            return Err(CliError::fail(format!(
                "{flag} {}: that is the input {}; writing it would destroy the input, so \
                 choose another output file",
                out.display(),
                input.display()
            )));
        }
    }
    Ok(())
}

/// Writes `contents` to `path`, which must not be one of `inputs` (`flag` names the
/// option in messages): through a temporary file in the folder of the file `path`
/// names (through symbolic links: the link stays, its target is replaced), flushed to
/// disk and renamed over it, with the permissions of the file it replaces. A path that
/// exists and is no regular file (a folder, a FIFO, a device) is refused; a failure
/// leaves the old file as it was.
pub fn write_atomic(
    path: &Path,
    contents: &[u8],
    flag: &str,
    inputs: &[&Path],
) -> Result<(), CliError> {
    check_not_an_input(path, flag, inputs)?;
    let target = through_links(path)?;
    let file = target.display();
    let old = match fs::metadata(&target) {
        Ok(m) if !m.is_file() => {
            return Err(CliError::fail(format!(
                "{flag} {}: exists and is not a regular file (a folder, a FIFO or a \
                 device); give the path of a file to write",
                path.display()
            )));
        }
        Ok(m) => Some(m.permissions()),
        Err(_) => None,
    };
    let dir = match target.parent() {
        Some(d) if !d.as_os_str().is_empty() => d.to_path_buf(),
        _ => PathBuf::from("."),
    };
    let name = target
        .file_name()
        .ok_or_else(|| CliError::fail(format!("{flag} {file}: not a file name")))?
        .to_string_lossy()
        .into_owned();
    let (tmp, mut f) = create_temporary(&dir, &name)
        .map_err(|e| CliError::fail(format!("{file}: cannot write: {e}")))?;
    let result = (|| {
        f.write_all(contents)?;
        if let Some(p) = &old {
            fs::set_permissions(&tmp, p.clone())?;
        }
        f.sync_all()?;
        drop(f);
        fs::rename(&tmp, &target)
    })()
    .map_err(|e| CliError::fail(format!("{file}: cannot write: {e}")));
    if result.is_err() {
        let _ = fs::remove_file(&tmp);
    }
    result
}

/// A new file `.NAME.tmp-PID-K` in `dir`, created exclusively with the permissions a
/// new file gets (0666 less the umask, as the file itself would).
fn create_temporary(dir: &Path, name: &str) -> std::io::Result<(PathBuf, fs::File)> {
    let mut last = None;
    for k in 0..100 {
        let tmp = dir.join(format!(".{name}.tmp-{}-{k}", std::process::id()));
        let mut o = OpenOptions::new();
        o.write(true).create_new(true);
        #[cfg(unix)]
        {
            use std::os::unix::fs::OpenOptionsExt;
            o.mode(0o666);
        }
        match o.open(&tmp) {
            Ok(f) => return Ok((tmp, f)),
            Err(e) if e.kind() == std::io::ErrorKind::AlreadyExists => last = Some(e),
            Err(e) => return Err(e),
        }
    }
    Err(last.unwrap_or_else(|| std::io::Error::other("no temporary name is free")))
}

/// Writes `files` (name, contents) into the folder `dir` (created if needed; `flag`
/// names the option), each atomically; returns the paths written. A `dir` that exists
/// and is not a folder is an error saying so.
pub fn write_folder(
    dir: &Path,
    flag: &str,
    files: &[(String, String)],
) -> Result<Vec<PathBuf>, CliError> {
    if dir.exists() && !dir.is_dir() {
        return Err(CliError::fail(format!(
            "{flag} {}: is a file, not a folder; give a folder for the plots (it is created \
             if needed)",
            dir.display()
        )));
    }
    fs::create_dir_all(dir).map_err(|e| {
        CliError::fail(format!(
            "{flag} {}: cannot create the folder: {e}",
            dir.display()
        ))
    })?;
    files
        .iter()
        .map(|(name, contents)| {
            let path = dir.join(name);
            write_atomic(&path, contents.as_bytes(), flag, &[])?;
            Ok(path)
        })
        .collect()
}
