//! Tests of the geometry file: the checked-in reference design, the derived
//! quantities, every class of invalid input, and the lossless round trip.

mod bounds;
#[path = "../common/mod.rs"]
mod common;
mod invalid;
mod sequence;
mod valid;

use std::path::PathBuf;

use flexfit_reference::geometry::{
    ArmElementKind, Geometry, GeometryError, GeometryFile, HingeAxis, LeafRole, MaterialSpec,
    fnv1a64,
};
use nalgebra::{Matrix3, Vector3};

pub(crate) fn reference_path() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../geometry/reference.toml")
}

pub(crate) fn reference_text() -> String {
    std::fs::read_to_string(reference_path()).expect("geometry/reference.toml is checked in")
}

pub(crate) fn reference() -> Geometry {
    Geometry::from_path(&reference_path()).unwrap_or_else(|e| panic!("{e}"))
}

/// The text the invalid-input tests edit: a frozen copy of the reference
/// design, so retuning `geometry/reference.toml` does not break them.
pub(crate) fn fixture_text() -> String {
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("tests/data/geometry/base.toml");
    std::fs::read_to_string(path).expect("fixture tests/data/geometry/base.toml")
}

pub(crate) fn fixture() -> Geometry {
    Geometry::from_str(&fixture_text(), "base.toml").unwrap_or_else(|e| panic!("{e}"))
}

/// `text` with the first occurrence of `from` replaced by `to` (which must exist).
pub(crate) fn edit(text: &str, from: &str, to: &str) -> String {
    assert!(
        text.contains(from),
        "fixture edit: `{from}` not in the file"
    );
    text.replacen(from, to, 1)
}

/// 1-based line of the first occurrence of `needle` in `text`.
pub(crate) fn line_of(text: &str, needle: &str) -> usize {
    let at = text.find(needle).expect("needle present");
    text[..at].matches('\n').count() + 1
}

/// Loads `text` and returns the error, which must exist.
pub(crate) fn error_of(text: &str) -> GeometryError {
    match Geometry::from_str(text, "test.toml") {
        Ok(_) => panic!("expected an error"),
        Err(e) => e,
    }
}

/// The error for `text` names the file, `path`, and (when `line` is given)
/// the line as `test.toml:LINE:COL`.
pub(crate) fn assert_error(text: &str, path: &str, line: Option<usize>) -> String {
    let e = error_of(text);
    let msg = e.to_string();
    assert!(msg.starts_with("test.toml"), "no file name in: {msg}");
    assert!(msg.contains(path), "key path `{path}` missing from: {msg}");
    assert_eq!(e.path(), Some(path), "path() of: {msg}");
    if let Some(line) = line {
        let loc = e
            .location()
            .unwrap_or_else(|| panic!("no location in: {msg}"));
        assert_eq!(loc.line, line, "line in: {msg}");
        assert!(
            msg.contains(&format!("test.toml:{}:{}", loc.line, loc.column)),
            "line:col missing from: {msg}"
        );
    }
    msg
}

/// One edit of the fixture that must be refused: the text to replace (its first
/// occurrence), the replacement, the key path the error names, text on the fixture's line
/// the error points at (`None`: no line is asserted), and fragments the message holds.
pub(crate) type Refusal<'a> = (&'a str, &'a str, &'a str, Option<&'a str>, &'a [&'a str]);

/// Each of `cases` is refused as it says; returns the messages, in order.
pub(crate) fn assert_refusals(cases: &[Refusal<'_>]) -> Vec<String> {
    let text = fixture_text();
    let mut messages = vec![];
    for &(from, to, key, at, says) in cases {
        let t = edit(&text, from, to);
        let msg = assert_error(&t, key, at.map(|a| line_of(&text, a)));
        for fragment in says {
            assert!(msg.contains(fragment), "{msg}");
        }
        messages.push(msg);
    }
    messages
}

/// `added` on a line of its own after `after` in the fixture is refused naming `key`, at
/// the added line; returns the message.
pub(crate) fn assert_added_line_refused(after: &str, added: &str, key: &str) -> String {
    let text = fixture_text();
    let t = edit(&text, after, &format!("{after}\n{added}"));
    let line = line_of(&text, after) + after.matches('\n').count() + 1;
    assert_error(&t, key, Some(line))
}

pub(crate) const MM: f64 = 1e-3;
