//! What the test binaries share, and the benches and examples by `#[path]`: the
//! checked-in designs, the validation beam, and the checks of promptness and of files
//! too large to read.

// Every binary uses only some of these.
#![allow(dead_code)]

pub mod beam;

use flexfit_reference::geometry::Geometry;
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

/// The checked-in reference design, `geometry/reference.toml`.
pub const REFERENCE_GEOMETRY: &str =
    concat!(env!("CARGO_MANIFEST_DIR"), "/../geometry/reference.toml");

/// The checked-in example problem, `reference/problems/cantilever.toml`.
pub const EXAMPLE_PROBLEM: &str = include_str!("../../problems/cantilever.toml");

/// The reference design, read from [`REFERENCE_GEOMETRY`].
pub fn reference() -> Geometry {
    Geometry::from_path(Path::new(REFERENCE_GEOMETRY)).unwrap()
}

/// Runs `f`, which must return within `limit`: a refusal that takes minutes is a hang.
pub fn within<T>(limit: Duration, f: impl FnOnce() -> T) -> T {
    let start = Instant::now();
    let out = f();
    assert!(start.elapsed() < limit, "{:?}", start.elapsed());
    out
}

/// A sparse file `name` of `len` bytes in `dir`: a file far beyond any read limit that
/// takes no room on the disk.
pub fn sparse_file(dir: &Path, name: &str, len: u64) -> PathBuf {
    let path = dir.join(name);
    std::fs::File::create(&path).unwrap().set_len(len).unwrap();
    path
}
