//! The `[[member]]` and `[[rigid_body]]` tables: nodes, bodies and members.

use std::collections::BTreeMap;

use nalgebra::Vector3;
use toml::Spanned;

use super::context::{Ctx, entries, find, finite3, same_point};
use super::materials::Sec;
use super::raw::{RawMember, RawRigidBody};
use super::{MAX_COORDINATE, MAX_ELEMENTS, NodeRef, POINT_TOLERANCE, ProblemError};
use crate::structure::{BodyId, Structure};

/// The member ends in order of appearance, merged by position, and each member's
/// (start, end) node.
pub(super) type MemberNodes = (Vec<Vector3<f64>>, Vec<(usize, usize)>);

/// The nodes of the members' ends (merged within [`super::POINT_TOLERANCE`]).
pub(super) fn member_nodes(
    ctx: &Ctx<'_>,
    raw: &[Spanned<RawMember>],
) -> Result<MemberNodes, ProblemError> {
    let mut points: Vec<Vector3<f64>> = vec![];
    let node_of = |p: Vector3<f64>, points: &mut Vec<Vector3<f64>>| -> usize {
        if let Some(i) = points.iter().position(|q| same_point(q, &p)) {
            i
        } else {
            points.push(p);
            points.len() - 1
        }
    };
    if raw.is_empty() {
        return Err(ctx.err(None, "member".into(), "the problem has no [[member]]"));
    }
    let mut member_nodes = vec![];
    for (i, span, mm) in entries(raw) {
        for (k, v) in [("from", &mm.from), ("to", &mm.to), ("z", &mm.z)] {
            let (at, v) = (Some(v.span()), v.get_ref());
            if !finite3(v) {
                return Err(ctx.err(
                    at,
                    format!("member[{i}].{k}"),
                    format!("coordinates must be finite, got {v:?}"),
                ));
            }
        }
        for (k, v) in [("from", &mm.from), ("to", &mm.to)] {
            let (at, v) = (Some(v.span()), v.get_ref());
            if let Some(c) = v.iter().find(|c| c.abs() > MAX_COORDINATE) {
                return Err(ctx.err(
                    at,
                    format!("member[{i}].{k}"),
                    format!(
                        "coordinates must be at most {MAX_COORDINATE:e} m in magnitude (MAX_COORDINATE: beyond it their rounding nears the node tolerance of {POINT_TOLERANCE:e} m and member lengths are lost to it), got {c:?} in {v:?}"
                    ),
                ));
            }
        }
        let a = node_of(Vector3::from(*mm.from.get_ref()), &mut points);
        let b = node_of(Vector3::from(*mm.to.get_ref()), &mut points);
        if a == b {
            return Err(ctx.err(
                span,
                format!("member[{i}].to"),
                "the member has zero length (from and to are the same point)",
            ));
        }
        if let Some(n) = &mm.elements
            && !(1..=MAX_ELEMENTS).contains(n.get_ref())
        {
            let n = *n.get_ref();
            return Err(ctx.err(
                mm.elements.as_ref().map(|e| e.span()),
                format!("member[{i}].elements"),
                format!(
                    "must be in 1..={MAX_ELEMENTS} (MAX_ELEMENTS, the automatic refinement's own maximum of segments), got {n}"
                ),
            ));
        }
        member_nodes.push((a, b));
    }
    Ok((points, member_nodes))
}

/// Per node, the node whose body it belongs to: rigid bodies tie nodes (a union of
/// them), the first node of a body is its reference point.
pub(super) fn rigid_bodies(
    ctx: &Ctx<'_>,
    raw: &[Spanned<RawRigidBody>],
    points: &[Vector3<f64>],
) -> Result<Vec<usize>, ProblemError> {
    let mut owner: Vec<usize> = (0..points.len()).collect();
    for (i, span, rb) in entries(raw) {
        let nodes = &rb.nodes;
        if nodes.len() < 2 {
            return Err(ctx.err(
                span,
                format!("rigid_body[{i}].nodes"),
                "a rigid body ties at least two nodes",
            ));
        }
        let mut ids = vec![];
        for (k, p) in nodes.iter().enumerate() {
            let Some(n) = find(p, points) else {
                return Err(ctx.err(
                    span,
                    format!("rigid_body[{i}].nodes[{k}]"),
                    format!("no member ends at {p:?}"),
                ));
            };
            ids.push(n);
        }
        let root = owner[ids[0]];
        for n in ids {
            let old = owner[n];
            for o in owner.iter_mut() {
                if *o == old {
                    *o = root;
                }
            }
        }
    }
    Ok(owner)
}

/// Adds one body per group of tied nodes to `structure`; returns every node's body.
pub(super) fn bodies(
    structure: &mut Structure,
    points: &[Vector3<f64>],
    owner: &[usize],
) -> Vec<NodeRef> {
    let mut body_of_owner: BTreeMap<usize, BodyId> = BTreeMap::new();
    let mut nodes = vec![];
    for (n, p) in points.iter().enumerate() {
        let root = owner[n];
        let body = *body_of_owner.entry(root).or_insert_with(|| {
            structure.add_body(
                points[root],
                format!(
                    "node at ({}, {}, {})",
                    points[root].x, points[root].y, points[root].z
                ),
            )
        });
        nodes.push(NodeRef { point: *p, body });
    }
    nodes
}

/// Adds the members between their nodes' bodies to `structure`.
pub(super) fn members(
    ctx: &Ctx<'_>,
    raw: &[Spanned<RawMember>],
    (points, member_nodes): &MemberNodes,
    sections: &BTreeMap<String, Sec>,
    nodes: &[NodeRef],
    structure: &mut Structure,
) -> Result<(), ProblemError> {
    for (i, (m, (a, b))) in raw.iter().zip(member_nodes).enumerate() {
        let span = Some(m.span());
        let mm = m.get_ref();
        let Some(sec) = sections.get(mm.section.get_ref()) else {
            let known: Vec<&str> = sections.keys().map(|k| k.as_str()).collect();
            return Err(ctx.err(
                Some(mm.section.span()),
                format!("member[{i}].section"),
                format!(
                    "no section named '{}' (defined: {})",
                    mm.section.get_ref(),
                    known.join(", ")
                ),
            ));
        };
        structure
            .add_member(
                nodes[*a].body,
                points[*a],
                nodes[*b].body,
                points[*b],
                Vector3::from(*mm.z.get_ref()),
                sec.section,
                sec.material.youngs_modulus,
                sec.material.shear_modulus,
                sec.half_extent,
                mm.elements.as_ref().map(|e| *e.get_ref()),
            )
            .map_err(|e| ctx.err(span, format!("member[{i}]"), e.to_string()))?;
    }
    Ok(())
}
