//! The three-flexure cross hinge (TFCH): a centre leaf on the rising diagonal and two
//! outer leaves on the falling one, one on each side of the centre leaf along the
//! rotation axis (outer | gap | centre | gap | outer). Symmetric about the hinge
//! mid-plane x = 0, so its rotation has no parasitic tilt.

use super::{KeyIssue, diagonal_leaf, forbidden, required, thinner_than};
use crate::geometry::{HingeSpec, HingeType, Leaf, LeafRole};

/// The three leaves: `[centre, outer −x, outer +x]`.
pub(super) fn leaves(spec: &HingeSpec) -> [Leaf; 3] {
    let centre = spec.centre_width.unwrap_or(f64::NAN);
    let outer = spec.outer_width.unwrap_or(f64::NAN);
    let off = outer_offset(spec);
    [
        diagonal_leaf(spec, LeafRole::Centre, 1.0, 0.0, centre),
        diagonal_leaf(spec, LeafRole::OuterMinusX, -1.0, -off, outer),
        diagonal_leaf(spec, LeafRole::OuterPlusX, -1.0, off, outer),
    ]
}

/// centre_width + 2 (gap + outer_width), m.
pub(super) fn total_width(spec: &HingeSpec) -> f64 {
    let centre = spec.centre_width.unwrap_or(f64::NAN);
    let outer = spec.outer_width.unwrap_or(f64::NAN);
    centre + 2.0 * (spec.gap + outer)
}

/// centre_width/2 + gap + outer_width/2, m.
pub(super) fn outer_offset(spec: &HingeSpec) -> f64 {
    let centre = spec.centre_width.unwrap_or(f64::NAN);
    let outer = spec.outer_width.unwrap_or(f64::NAN);
    0.5 * centre + spec.gap + 0.5 * outer
}

/// `centre_width` and `outer_width` given and thicker than the leaves; no `width`.
pub(super) fn check_keys(spec: &HingeSpec) -> Result<(), KeyIssue> {
    let kind = HingeType::Tfch;
    forbidden(spec.width.is_some(), "width", kind)?;
    let centre = required(spec.centre_width, "centre_width", kind)?;
    let outer = required(spec.outer_width, "outer_width", kind)?;
    thinner_than(spec, centre.min(outer))
}
