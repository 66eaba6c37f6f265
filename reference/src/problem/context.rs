//! What every table reader shares: error messages that name the file, line:column and
//! key, node matching by position, and DOF names.

use crate::input::Location;
use nalgebra::Vector3;
use toml::Spanned;

use super::{POINT_TOLERANCE, ProblemError};

/// The text being read and its name, for messages.
pub(super) struct Ctx<'a> {
    pub(super) text: &'a str,
    pub(super) file: &'a str,
}

impl Ctx<'_> {
    /// An error at byte `span` of the text (if known) about `key` (empty for none).
    pub(super) fn err(&self, span: Span, key: String, message: impl Into<String>) -> ProblemError {
        let location = span
            .map(|s| format!(":{}", Location::of_offset(self.text, s.start)))
            .unwrap_or_default();
        ProblemError {
            file: self.file.to_string(),
            location,
            key: if key.is_empty() {
                key
            } else {
                format!("{key}: ")
            },
            message: message.into(),
        }
    }
}

/// Byte range of a table entry in the text, for messages (`None` where not known).
pub(super) type Span = Option<std::ops::Range<usize>>;

/// The entries of a table, each with its index and its span in the text.
pub(super) fn entries<T>(raw: &[Spanned<T>]) -> impl Iterator<Item = (usize, Span, &T)> {
    raw.iter()
        .enumerate()
        .map(|(i, e)| (i, Some(e.span()), e.get_ref()))
}

pub(super) fn finite3(v: &[f64; 3]) -> bool {
    v.iter().all(|x| x.is_finite())
}

/// Whether two points are one node (within [`POINT_TOLERANCE`]).
pub(super) fn same_point(a: &Vector3<f64>, b: &Vector3<f64>) -> bool {
    (a - b).norm() <= POINT_TOLERANCE
}

/// The index of the node at `p`, if any.
pub(super) fn find(p: &[f64; 3], points: &[Vector3<f64>]) -> Option<usize> {
    points
        .iter()
        .position(|q| same_point(q, &Vector3::from(*p)))
}

pub(super) const DOF_NAMES: [&str; 6] = ["ux", "uy", "uz", "rx", "ry", "rz"];

pub(super) fn parse_dofs(names: &[String]) -> Result<[bool; 6], String> {
    let mut dofs = [false; 6];
    for name in names {
        match DOF_NAMES.iter().position(|d| d == name) {
            Some(k) => dofs[k] = true,
            None if name == "all" => dofs = [true; 6],
            None => {
                return Err(format!(
                    "unknown DOF '{name}' (use ux, uy, uz, rx, ry, rz or \"all\")"
                ));
            }
        }
    }
    Ok(dofs)
}
