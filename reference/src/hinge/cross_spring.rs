//! The classic two-leaf cross-spring pivot: one leaf on each diagonal of the X, side by
//! side along the rotation axis with a clear `gap` between them (rising leaf at −x,
//! falling leaf at +x, each `width` wide).
//!
//! Unlike the TFCH it is not symmetric about the mid-plane x = 0: the leaf on each
//! diagonal is on one side only, so a rotation about x comes with a small parasitic
//! rotation about the hinge's z (the two leaves' axial forces and bending moments do not
//! balance about the mid-plane).

use super::{KeyIssue, diagonal_leaf, forbidden, required, thinner_than};
use crate::geometry::{HingeSpec, HingeType, Leaf, LeafRole};

/// The two leaves: `[rising −x, falling +x]`.
pub(super) fn leaves(spec: &HingeSpec) -> [Leaf; 2] {
    let width = spec.width.unwrap_or(f64::NAN);
    let off = offset(spec);
    [
        diagonal_leaf(spec, LeafRole::RisingMinusX, 1.0, -off, width),
        diagonal_leaf(spec, LeafRole::FallingPlusX, -1.0, off, width),
    ]
}

/// 2 width + gap, m.
pub(super) fn total_width(spec: &HingeSpec) -> f64 {
    2.0 * spec.width.unwrap_or(f64::NAN) + spec.gap
}

/// Width-centre offset of each leaf from the mid-plane, (width + gap) / 2, m.
pub(super) fn offset(spec: &HingeSpec) -> f64 {
    0.5 * (spec.width.unwrap_or(f64::NAN) + spec.gap)
}

/// `width` given and thicker than the leaves; no `centre_width` or `outer_width`.
pub(super) fn check_keys(spec: &HingeSpec) -> Result<(), KeyIssue> {
    let kind = HingeType::CrossSpring;
    forbidden(spec.centre_width.is_some(), "centre_width", kind)?;
    forbidden(spec.outer_width.is_some(), "outer_width", kind)?;
    let width = required(spec.width, "width", kind)?;
    thinner_than(spec, width)
}
