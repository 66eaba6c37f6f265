//! Flexure pivot types, one module each, and a hinge of any type as a structure.
//!
//! Every type provides, from its `[hinge.<name>]` table ([`HingeSpec`]): its leaves as
//! straight members between the base clamp and the moving clamp in the hinge frame
//! ([`leaves`]; origin at the base clamp centre, x the rotation axis, z along the arm),
//! its pivot height along z ([`pivot_height`]), and which of the table's keys it takes
//! (checked by the geometry validation). [`HingeModel`] builds any type from them; the
//! arm structures of [`crate::mechanism`] use the same leaves. A new type is a new module
//! here, a variant of [`HingeType`] and one arm in each `match` of this file.

mod cross_spring;
mod model;
mod tfch;

pub use model::{HingeError, HingeModel, HingeSample, add_leaf, orientation, peak_stress};

use crate::geometry::{HingeSpec, HingeType, Leaf, LeafRole};
use nalgebra::Vector3;

/// A key of a `[hinge.<name>]` table that its type does not accept, or a value that
/// its type rules out: the key (under the table) and what is wrong.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct KeyIssue {
    /// The key, e.g. `centre_width`.
    pub(crate) key: &'static str,
    /// The message.
    pub(crate) message: String,
}

/// The leaves of `spec` in the hinge frame, in the type's order (see its module).
pub fn leaves(spec: &HingeSpec) -> Vec<Leaf> {
    match spec.kind {
        HingeType::Tfch => tfch::leaves(spec).to_vec(),
        HingeType::CrossSpring => cross_spring::leaves(spec).to_vec(),
    }
}

/// Height of the pivot above the base clamp along hinge z, f·H, m: where the two
/// diagonals cross (the same for every type of this X-shaped family).
pub fn pivot_height(spec: &HingeSpec) -> f64 {
    spec.crossing_fraction * spec.height
}

/// Extent of the leaves along the rotation axis, m.
pub(crate) fn total_width(spec: &HingeSpec) -> f64 {
    match spec.kind {
        HingeType::Tfch => tfch::total_width(spec),
        HingeType::CrossSpring => cross_spring::total_width(spec),
    }
}

/// Width-centre offset of the off-centre leaves along the rotation axis, m.
pub(crate) fn outer_offset(spec: &HingeSpec) -> f64 {
    match spec.kind {
        HingeType::Tfch => tfch::outer_offset(spec),
        HingeType::CrossSpring => cross_spring::offset(spec),
    }
}

/// The type-specific keys of `spec`: present where the type needs them, absent where it
/// does not, and consistent with the shared ones (checked after those).
pub(crate) fn check_keys(spec: &HingeSpec) -> Result<(), KeyIssue> {
    match spec.kind {
        HingeType::Tfch => tfch::check_keys(spec),
        HingeType::CrossSpring => cross_spring::check_keys(spec),
    }
}

/// A width key that must be given for the type: its value, or the issue.
fn required(value: Option<f64>, key: &'static str, kind: HingeType) -> Result<f64, KeyIssue> {
    value.ok_or_else(|| KeyIssue {
        key,
        message: format!("a hinge of type `{}` needs `{key}` (m)", kind.name()),
    })
}

/// A key that the type does not take must be absent.
fn forbidden(present: bool, key: &'static str, kind: HingeType) -> Result<(), KeyIssue> {
    if present {
        Err(KeyIssue {
            key,
            message: format!(
                "key `{key}` does not apply to a hinge of type `{}`",
                kind.name()
            ),
        })
    } else {
        Ok(())
    }
}

/// One leaf on a diagonal of the X, at width centre `x` along the rotation axis.
///
/// Derivation: a leaf inclined by α to z rises H over a horizontal run of H·tan α, so
/// L = H / cos α. Both diagonals must pass through the pivot (0, 0, f·H), so the rising
/// diagonal (`sign` = +1) runs from y = −f·H·tan α at z = 0 to y = +(1 − f)·H·tan α at
/// z = H, and the falling one (`sign` = −1) is its mirror image in y. The base clamp is
/// therefore centred on y = 0, which makes the hinge-frame origin the base clamp centre
/// for every f.
fn diagonal_leaf(spec: &HingeSpec, role: LeafRole, sign: f64, x: f64, width: f64) -> Leaf {
    let alpha = spec.half_angle();
    let (s, c) = alpha.sin_cos();
    let h = spec.height;
    let f = spec.crossing_fraction;
    let run = h * alpha.tan();
    let x_hat = Vector3::x();
    let start = Vector3::new(x, -sign * f * run, 0.0);
    let end = Vector3::new(x, sign * (1.0 - f) * run, h);
    let direction = Vector3::new(0.0, sign * s, c);
    Leaf {
        role,
        start,
        end,
        direction,
        thickness_direction: direction.cross(&x_hat),
        width_direction: x_hat,
        length: spec.leaf_length(),
        width,
        width_offset: x,
        thickness: spec.thickness,
    }
}

/// The leaf thickness must be below the narrowest leaf width, else it is not a leaf.
fn thinner_than(spec: &HingeSpec, min_width: f64) -> Result<(), KeyIssue> {
    if spec.thickness >= min_width {
        return Err(KeyIssue {
            key: "thickness",
            message: format!(
                "leaf thickness {:?} m must be smaller than the leaf widths (narrowest {:?} m), else it is not a leaf",
                spec.thickness, min_width
            ),
        });
    }
    Ok(())
}
