//! The `[[support]]`, `[[prescribed]]` and `[[load]]` tables.

use std::collections::BTreeMap;

use nalgebra::Vector3;
use toml::Spanned;

use super::context::{Ctx, DOF_NAMES, find, finite3, parse_dofs, same_point};
use super::raw::{RawFix, RawLoad, RawPrescribed, RawSupport};
use super::{MAX_COORDINATE, NodeRef, ProblemError};
use crate::structure::{BodyId, Structure};

/// Which table entry holds each (body, DOF), so that a DOF held twice is named.
#[derive(Default)]
pub(super) struct Held(BTreeMap<(usize, usize), String>);

impl Held {
    fn hold(
        &mut self,
        ctx: &Ctx<'_>,
        body: BodyId,
        dofs: &[bool; 6],
        what: String,
        span: Option<std::ops::Range<usize>>,
    ) -> Result<(), ProblemError> {
        for k in 0..6 {
            if dofs[k]
                && let Some(prev) = self.0.insert((body.0, k), what.clone())
            {
                return Err(ctx.err(
                    span.clone(),
                    what.clone(),
                    format!(
                        "DOF {} of this node is already held by {prev}",
                        DOF_NAMES[k]
                    ),
                ));
            }
        }
        Ok(())
    }
}

/// Adds a constraint per support; returns their prescribed values (zero).
pub(super) fn supports(
    ctx: &Ctx<'_>,
    raw: &[Spanned<RawSupport>],
    points: &[Vector3<f64>],
    nodes: &[NodeRef],
    held: &mut Held,
    structure: &mut Structure,
) -> Result<Vec<[f64; 6]>, ProblemError> {
    let mut prescribed = vec![];
    for (i, s) in raw.iter().enumerate() {
        let span = Some(s.span());
        let ss = s.get_ref();
        let Some(n) = find(&ss.at, points) else {
            return Err(ctx.err(
                span,
                format!("support[{i}].at"),
                format!("no member ends at {:?}", ss.at),
            ));
        };
        let names = match &ss.fix {
            RawFix::Word(w) => vec![w.clone()],
            RawFix::List(l) => l.clone(),
        };
        let dofs = parse_dofs(&names)
            .map_err(|m| ctx.err(span.clone(), format!("support[{i}].fix"), m))?;
        if !dofs.iter().any(|d| *d) {
            return Err(ctx.err(span, format!("support[{i}].fix"), "fixes no DOF"));
        }
        let body = nodes[n].body;
        if !same_point(&points[n], &structure.bodies[body.0].origin) {
            return Err(ctx.err(
                span,
                format!("support[{i}].at"),
                "supports on a rigid body must be at its first node (its reference point)",
            ));
        }
        held.hold(ctx, body, &dofs, format!("support[{i}]"), span)?;
        structure.add_constraint(body, dofs);
        prescribed.push([0.0; 6]);
    }
    Ok(prescribed)
}

/// Adds a constraint per prescribed motion; returns their prescribed values.
pub(super) fn prescribed(
    ctx: &Ctx<'_>,
    raw: &[Spanned<RawPrescribed>],
    points: &[Vector3<f64>],
    nodes: &[NodeRef],
    held: &mut Held,
    structure: &mut Structure,
) -> Result<Vec<[f64; 6]>, ProblemError> {
    let mut prescribed = vec![];
    for (i, s) in raw.iter().enumerate() {
        let span = Some(s.span());
        let ss = s.get_ref();
        let Some(n) = find(&ss.at, points) else {
            return Err(ctx.err(
                span,
                format!("prescribed[{i}].at"),
                format!("no member ends at {:?}", ss.at),
            ));
        };
        let mut dofs = [false; 6];
        let mut values = [0.0; 6];
        if let Some(d) = ss.displacement {
            if !finite3(&d) {
                return Err(ctx.err(
                    span,
                    format!("prescribed[{i}].displacement"),
                    "must be finite",
                ));
            }
            if let Some(c) = d.iter().find(|c| c.abs() > MAX_COORDINATE) {
                return Err(ctx.err(
                    span,
                    format!("prescribed[{i}].displacement"),
                    format!(
                        "must be at most {MAX_COORDINATE:e} m in magnitude (MAX_COORDINATE), got {c:?}"
                    ),
                ));
            }
            for k in 0..3 {
                dofs[k] = true;
                values[k] = d[k];
            }
        }
        if let Some(r) = ss.rotation {
            if !finite3(&r) {
                return Err(ctx.err(span, format!("prescribed[{i}].rotation"), "must be finite"));
            }
            for k in 0..3 {
                dofs[3 + k] = true;
                values[3 + k] = r[k];
            }
        }
        if let Some(list) = &ss.dofs {
            let chosen = parse_dofs(list)
                .map_err(|m| ctx.err(span.clone(), format!("prescribed[{i}].dofs"), m))?;
            for k in 0..6 {
                if chosen[k] && !dofs[k] {
                    return Err(ctx.err(
                        span,
                        format!("prescribed[{i}].dofs"),
                        format!("{} is listed but no value is given for it", DOF_NAMES[k]),
                    ));
                }
                dofs[k] = chosen[k];
            }
        }
        if !dofs.iter().any(|d| *d) {
            return Err(ctx.err(
                span,
                format!("prescribed[{i}]"),
                "give displacement and/or rotation",
            ));
        }
        let body = nodes[n].body;
        if !same_point(&points[n], &structure.bodies[body.0].origin) {
            return Err(ctx.err(span, format!("prescribed[{i}].at"), "prescribed motions of a rigid body must be at its first node (its reference point)"));
        }
        held.hold(ctx, body, &dofs, format!("prescribed[{i}]"), span)?;
        structure.add_constraint(body, dofs);
        prescribed.push(values);
    }
    Ok(prescribed)
}

/// Per load: force (N) and moment (N m), global components.
type Loads = Vec<(Vector3<f64>, Vector3<f64>)>;

/// Adds the dead loads; returns their force (N) and moment (N m).
pub(super) fn loads(
    ctx: &Ctx<'_>,
    raw: &[Spanned<RawLoad>],
    points: &[Vector3<f64>],
    nodes: &[NodeRef],
    structure: &mut Structure,
) -> Result<Loads, ProblemError> {
    let mut loads = vec![];
    for (i, l) in raw.iter().enumerate() {
        let span = Some(l.span());
        let ll = l.get_ref();
        let Some(n) = find(&ll.at, points) else {
            return Err(ctx.err(
                span,
                format!("load[{i}].at"),
                format!("no member ends at {:?}", ll.at),
            ));
        };
        for (k, v) in [("force", &ll.force), ("moment", &ll.moment)] {
            if !finite3(v) {
                return Err(ctx.err(
                    span,
                    format!("load[{i}].{k}"),
                    format!("must be finite, got {v:?}"),
                ));
            }
        }
        let body = nodes[n].body;
        structure.add_load(body, points[n] - structure.bodies[body.0].origin);
        loads.push((Vector3::from(ll.force), Vector3::from(ll.moment)));
    }
    Ok(loads)
}
