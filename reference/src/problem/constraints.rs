//! The `[[support]]`, `[[prescribed]]` and `[[load]]` tables.

use std::collections::BTreeMap;

use nalgebra::Vector3;
use toml::Spanned;

use super::context::{Ctx, DOF_NAMES, Span, entries, find, finite3, parse_dofs, same_point};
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
        span: Span,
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

/// The DOF a constraint holds and their prescribed values (m and rad; zero where not
/// held), or why its entry is refused.
type Dofs = Result<([bool; 6], [f64; 6]), ProblemError>;

/// A `[[support]]` or `[[prescribed]]` entry: a constraint on the body of one node.
pub(super) trait Constraint {
    /// The table's name.
    const TABLE: &'static str;
    /// What the entries are to a body: how the message for one at a rigid body's node
    /// other than its reference point starts.
    const ON_BODY: &'static str;
    /// What entry `i` of the table holds.
    fn held(&self, ctx: &Ctx<'_>, span: Span, i: usize) -> Dofs;
    /// The node's coordinates, m.
    fn at(&self) -> &[f64; 3];
}

impl Constraint for RawSupport {
    const TABLE: &'static str = "support";
    const ON_BODY: &'static str = "supports on";

    fn held(&self, ctx: &Ctx<'_>, span: Span, i: usize) -> Dofs {
        let names = match &self.fix {
            RawFix::Word(w) => vec![w.clone()],
            RawFix::List(l) => l.clone(),
        };
        let dofs = parse_dofs(&names)
            .map_err(|m| ctx.err(span.clone(), format!("support[{i}].fix"), m))?;
        if !dofs.iter().any(|d| *d) {
            return Err(ctx.err(span, format!("support[{i}].fix"), "fixes no DOF"));
        }
        Ok((dofs, [0.0; 6]))
    }

    fn at(&self) -> &[f64; 3] {
        &self.at
    }
}

impl Constraint for RawPrescribed {
    const TABLE: &'static str = "prescribed";
    const ON_BODY: &'static str = "prescribed motions of";

    fn held(&self, ctx: &Ctx<'_>, span: Span, i: usize) -> Dofs {
        let mut dofs = [false; 6];
        let mut values = [0.0; 6];
        if let Some(d) = self.displacement {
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
        if let Some(r) = self.rotation {
            if !finite3(&r) {
                return Err(ctx.err(span, format!("prescribed[{i}].rotation"), "must be finite"));
            }
            for k in 0..3 {
                dofs[3 + k] = true;
                values[3 + k] = r[k];
            }
        }
        if let Some(list) = &self.dofs {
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
        Ok((dofs, values))
    }

    fn at(&self) -> &[f64; 3] {
        &self.at
    }
}

/// The node at `at` (the value of `key`), or the error that no member ends there.
fn node_at(
    ctx: &Ctx<'_>,
    span: Span,
    key: String,
    at: &[f64; 3],
    points: &[Vector3<f64>],
) -> Result<usize, ProblemError> {
    find(at, points).ok_or_else(|| ctx.err(span, key, format!("no member ends at {at:?}")))
}

/// Adds a constraint per entry of a `[[support]]` or `[[prescribed]]` table; returns their
/// prescribed values.
pub(super) fn add<T: Constraint>(
    ctx: &Ctx<'_>,
    raw: &[Spanned<T>],
    points: &[Vector3<f64>],
    nodes: &[NodeRef],
    held: &mut Held,
    structure: &mut Structure,
) -> Result<Vec<[f64; 6]>, ProblemError> {
    let mut prescribed = vec![];
    for (i, span, entry) in entries(raw) {
        let table = T::TABLE;
        let n = node_at(
            ctx,
            span.clone(),
            format!("{table}[{i}].at"),
            entry.at(),
            points,
        )?;
        let (dofs, values) = entry.held(ctx, span.clone(), i)?;
        let body = nodes[n].body;
        if !same_point(&points[n], &structure.bodies[body.0].origin) {
            return Err(ctx.err(
                span,
                format!("{table}[{i}].at"),
                format!(
                    "{} a rigid body must be at its first node (its reference point)",
                    T::ON_BODY
                ),
            ));
        }
        held.hold(ctx, body, &dofs, format!("{table}[{i}]"), span)?;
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
    for (i, span, ll) in entries(raw) {
        let n = node_at(ctx, span.clone(), format!("load[{i}].at"), &ll.at, points)?;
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
