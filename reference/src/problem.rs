//! Standalone problem files for `flexfit beam`: materials, sections, members, rigid
//! bodies, supports, prescribed motions and dead loads in TOML, SI units.
//!
//! Members meeting at the same point (within [`POINT_TOLERANCE`]) share a node; every
//! other table refers to nodes by their coordinates.

use crate::rotation;
use crate::section::{Material, Section};
use crate::solve::{Report, SolveError, Solver, SolverOptions};
use crate::structure::{Actions, BodyId, Structure};
use nalgebra::Vector3;
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use toml::Spanned;

/// Points closer than this are the same node, m.
pub const POINT_TOLERANCE: f64 = 1e-12;

/// A problem that cannot be read or solved; `Display` is one line naming the file, the
/// table and key, and the line and column where they are known.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{file}{location}: {key}{message}")]
pub struct ProblemError {
    /// The file (or the name given for the text).
    pub file: String,
    /// `:line:column`, or empty.
    pub location: String,
    /// `table[index].key: `, or empty.
    pub key: String,
    /// What is wrong.
    pub message: String,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawProblem {
    #[serde(default)]
    material: Vec<Spanned<RawMaterial>>,
    #[serde(default)]
    section: Vec<Spanned<RawSection>>,
    #[serde(default)]
    member: Vec<Spanned<RawMember>>,
    #[serde(default)]
    rigid_body: Vec<Spanned<RawRigidBody>>,
    #[serde(default)]
    support: Vec<Spanned<RawSupport>>,
    #[serde(default)]
    prescribed: Vec<Spanned<RawPrescribed>>,
    #[serde(default)]
    load: Vec<Spanned<RawLoad>>,
    solver: Option<Spanned<RawSolver>>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawMaterial {
    name: String,
    #[serde(rename = "E")]
    e: f64,
    nu: Option<f64>,
    #[serde(rename = "G")]
    g: Option<f64>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawSection {
    name: String,
    material: Spanned<String>,
    width: Option<f64>,
    thickness: Option<f64>,
    #[serde(rename = "A")]
    a: Option<f64>,
    #[serde(rename = "Iy")]
    iy: Option<f64>,
    #[serde(rename = "Iz")]
    iz: Option<f64>,
    #[serde(rename = "J")]
    j: Option<f64>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawMember {
    from: [f64; 3],
    to: [f64; 3],
    section: Spanned<String>,
    z: [f64; 3],
    elements: Option<usize>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawRigidBody {
    nodes: Vec<[f64; 3]>,
}

#[derive(Debug, Deserialize)]
#[serde(untagged)]
enum RawFix {
    Word(String),
    List(Vec<String>),
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawSupport {
    at: [f64; 3],
    fix: RawFix,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawPrescribed {
    at: [f64; 3],
    displacement: Option<[f64; 3]>,
    rotation: Option<[f64; 3]>,
    dofs: Option<Vec<String>>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawLoad {
    at: [f64; 3],
    #[serde(default)]
    force: [f64; 3],
    #[serde(default)]
    moment: [f64; 3],
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawSolver {
    steps: Option<usize>,
    tolerance: Option<f64>,
    max_iterations: Option<usize>,
}

/// A parsed, validated problem.
#[derive(Debug, Clone)]
pub struct Problem {
    /// The structure with its constraints and loads.
    pub structure: Structure,
    /// The actions to apply (from zero).
    pub actions: Actions,
    /// Solver settings.
    pub options: SolverOptions,
    /// Node points in input order and the body and offset each belongs to.
    pub nodes: Vec<NodeRef>,
    file: String,
}

/// A node of a problem: its initial point and the body it belongs to.
#[derive(Debug, Clone, Copy)]
pub struct NodeRef {
    /// Initial position, m.
    pub point: Vector3<f64>,
    /// The body.
    pub body: BodyId,
}

/// A solved node, SI units.
#[derive(Debug, Clone, Serialize)]
pub struct NodeResult {
    /// Deformed position, m.
    pub position: [f64; 3],
    /// Displacement from the initial position, m.
    pub displacement: [f64; 3],
    /// Rotation from the initial to the deformed orientation, unit quaternion [w, x, y, z].
    pub rotation: [f64; 4],
}

/// A support reaction, SI units.
#[derive(Debug, Clone, Serialize)]
pub struct ReactionResult {
    /// Initial position of the supported node (the body's reference point), m.
    pub at: [f64; 3],
    /// Reaction force, N.
    pub force: [f64; 3],
    /// Reaction moment about the node, N m.
    pub moment: [f64; 3],
}

/// The discretisation the solver used.
#[derive(Debug, Clone, Serialize)]
pub struct Discretisation {
    /// The scheme.
    pub scheme: String,
    /// Integration segments per member, in input order.
    pub segments_per_member: Vec<usize>,
    /// Largest estimated discretisation error: end position error / length + rotation error (rad).
    pub estimated_error: f64,
}

/// The solution of a problem (what `flexfit beam --json` prints).
#[derive(Debug, Clone, Serialize)]
pub struct ProblemSolution {
    /// Per node, in order of first appearance.
    pub nodes: Vec<NodeResult>,
    /// Per supported or prescribed node.
    pub reactions: Vec<ReactionResult>,
    /// Newton iterations.
    pub iterations: usize,
    /// Accepted load steps.
    pub load_steps: usize,
    /// The discretisation.
    pub discretisation: Discretisation,
}

fn line_col(text: &str, offset: usize) -> (usize, usize) {
    let before = &text[..offset.min(text.len())];
    let line = before.matches('\n').count() + 1;
    let col = before
        .rsplit('\n')
        .next()
        .map(|l| l.chars().count())
        .unwrap_or(0)
        + 1;
    (line, col)
}

struct Ctx<'a> {
    text: &'a str,
    file: &'a str,
}

impl Ctx<'_> {
    fn err(
        &self,
        span: Option<std::ops::Range<usize>>,
        key: String,
        message: impl Into<String>,
    ) -> ProblemError {
        let location = span
            .map(|s| {
                let (l, c) = line_col(self.text, s.start);
                format!(":{l}:{c}")
            })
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

fn finite3(v: &[f64; 3]) -> bool {
    v.iter().all(|x| x.is_finite())
}

fn same_point(a: &Vector3<f64>, b: &Vector3<f64>) -> bool {
    (a - b).norm() <= POINT_TOLERANCE
}

const DOF_NAMES: [&str; 6] = ["ux", "uy", "uz", "rx", "ry", "rz"];

fn parse_dofs(names: &[String]) -> Result<[bool; 6], String> {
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

impl Problem {
    /// Reads and validates a problem file.
    pub fn from_path(path: &std::path::Path) -> Result<Problem, ProblemError> {
        let file = path.display().to_string();
        let text = std::fs::read_to_string(path).map_err(|e| ProblemError {
            file: file.clone(),
            location: String::new(),
            key: String::new(),
            message: format!("cannot read the file: {e}"),
        })?;
        Problem::from_str(&text, &file)
    }

    /// Parses and validates problem text; `file` names it in messages.
    pub fn from_str(text: &str, file: &str) -> Result<Problem, ProblemError> {
        let ctx = Ctx { text, file };
        let raw: RawProblem = toml::from_str(text)
            .map_err(|e| ctx.err(e.span(), String::new(), e.message().trim().to_string()))?;

        let mut materials: BTreeMap<String, Material> = BTreeMap::new();
        for (i, m) in raw.material.iter().enumerate() {
            let span = Some(m.span());
            let m = m.get_ref();
            let key = |k: &str| format!("material[{i}].{k}");
            if !(m.e.is_finite() && m.e > 0.0) {
                return Err(ctx.err(
                    span,
                    key("E"),
                    format!("Young's modulus must be positive and finite, got {}", m.e),
                ));
            }
            let g = match (m.nu, m.g) {
                (Some(nu), None) => {
                    if !(nu.is_finite() && nu > -1.0 && nu < 0.5) {
                        return Err(ctx.err(
                            span,
                            key("nu"),
                            format!("Poisson's ratio must lie in (-1, 0.5), got {nu}"),
                        ));
                    }
                    Material::from_poisson(m.e, nu).shear_modulus
                }
                (None, Some(g)) => {
                    if !(g.is_finite() && g > 0.0) {
                        return Err(ctx.err(
                            span,
                            key("G"),
                            format!("shear modulus must be positive and finite, got {g}"),
                        ));
                    }
                    g
                }
                (Some(_), Some(_)) => {
                    return Err(ctx.err(span, key("G"), "give either nu or G, not both"));
                }
                (None, None) => {
                    return Err(ctx.err(
                        span,
                        key("nu"),
                        "missing: give nu (Poisson's ratio) or G (shear modulus)",
                    ));
                }
            };
            if materials
                .insert(
                    m.name.clone(),
                    Material {
                        youngs_modulus: m.e,
                        shear_modulus: g,
                    },
                )
                .is_some()
            {
                return Err(ctx.err(
                    span,
                    key("name"),
                    format!("material '{}' is defined twice", m.name),
                ));
            }
        }

        struct Sec {
            section: Section,
            material: Material,
            half_extent: (f64, f64),
        }
        let mut sections: BTreeMap<String, Sec> = BTreeMap::new();
        for (i, s) in raw.section.iter().enumerate() {
            let span = Some(s.span());
            let s = s.get_ref();
            let key = |k: &str| format!("section[{i}].{k}");
            let Some(material) = materials.get(s.material.get_ref()) else {
                let known: Vec<&str> = materials.keys().map(|k| k.as_str()).collect();
                return Err(ctx.err(
                    Some(s.material.span()),
                    key("material"),
                    format!(
                        "no material named '{}' (defined: {})",
                        s.material.get_ref(),
                        known.join(", ")
                    ),
                ));
            };
            let check = |name: &str, v: f64| -> Result<f64, ProblemError> {
                if v.is_finite() && v > 0.0 {
                    Ok(v)
                } else {
                    Err(ctx.err(
                        span.clone(),
                        key(name),
                        format!("must be positive and finite, got {v}"),
                    ))
                }
            };
            let (section, half_extent) = match (s.width, s.thickness, s.a, s.iy, s.iz, s.j) {
                (Some(w), Some(t), None, None, None, None) => {
                    let w = check("width", w)?;
                    let t = check("thickness", t)?;
                    (Section::rectangle(w, t), (0.5 * w, 0.5 * t))
                }
                (None, None, Some(a), Some(iy), Some(iz), Some(j)) => {
                    let a = check("A", a)?;
                    let iy = check("Iy", iy)?;
                    let iz = check("Iz", iz)?;
                    let j = check("J", j)?;
                    // outer fibre of an explicit section: that of the equivalent rectangle
                    let t = (12.0 * iy / a).sqrt();
                    let w = (12.0 * iz / a).sqrt();
                    (Section { area: a, iy, iz, j }, (0.5 * w, 0.5 * t))
                }
                _ => {
                    return Err(ctx.err(
                        span,
                        key("width"),
                        "give either width and thickness (a rectangle) or all of A, Iy, Iz and J",
                    ));
                }
            };
            if sections
                .insert(
                    s.name.clone(),
                    Sec {
                        section,
                        material: *material,
                        half_extent,
                    },
                )
                .is_some()
            {
                return Err(ctx.err(
                    span,
                    key("name"),
                    format!("section '{}' is defined twice", s.name),
                ));
            }
        }

        // nodes: member ends in order of appearance, merged by position
        let mut points: Vec<Vector3<f64>> = vec![];
        let node_of = |p: Vector3<f64>, points: &mut Vec<Vector3<f64>>| -> usize {
            if let Some(i) = points.iter().position(|q| same_point(q, &p)) {
                i
            } else {
                points.push(p);
                points.len() - 1
            }
        };
        if raw.member.is_empty() {
            return Err(ctx.err(None, "member".into(), "the problem has no [[member]]"));
        }
        let mut member_nodes = vec![];
        for (i, m) in raw.member.iter().enumerate() {
            let span = Some(m.span());
            let mm = m.get_ref();
            for (k, v) in [("from", &mm.from), ("to", &mm.to), ("z", &mm.z)] {
                if !finite3(v) {
                    return Err(ctx.err(
                        span,
                        format!("member[{i}].{k}"),
                        format!("coordinates must be finite, got {v:?}"),
                    ));
                }
            }
            let a = node_of(Vector3::from(mm.from), &mut points);
            let b = node_of(Vector3::from(mm.to), &mut points);
            if a == b {
                return Err(ctx.err(
                    span,
                    format!("member[{i}].to"),
                    "the member has zero length (from and to are the same point)",
                ));
            }
            if mm.elements == Some(0) {
                return Err(ctx.err(span, format!("member[{i}].elements"), "must be at least 1"));
            }
            member_nodes.push((a, b));
        }
        let find = |p: &[f64; 3], points: &[Vector3<f64>]| {
            points
                .iter()
                .position(|q| same_point(q, &Vector3::from(*p)))
        };

        // rigid bodies tie nodes: union them, the first node is the body's reference point
        let mut owner: Vec<usize> = (0..points.len()).collect();
        for (i, rb) in raw.rigid_body.iter().enumerate() {
            let span = Some(rb.span());
            let nodes = &rb.get_ref().nodes;
            if nodes.len() < 2 {
                return Err(ctx.err(
                    span,
                    format!("rigid_body[{i}].nodes"),
                    "a rigid body ties at least two nodes",
                ));
            }
            let mut ids = vec![];
            for (k, p) in nodes.iter().enumerate() {
                let Some(n) = find(p, &points) else {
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
        let mut structure = Structure::new();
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
        for (i, (m, (a, b))) in raw.member.iter().zip(&member_nodes).enumerate() {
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
                    Vector3::from(mm.z),
                    sec.section,
                    sec.material.youngs_modulus,
                    sec.material.shear_modulus,
                    sec.half_extent,
                    mm.elements,
                )
                .map_err(|e| ctx.err(span, format!("member[{i}]"), e.to_string()))?;
        }

        let mut prescribed = vec![];
        let mut held: BTreeMap<(usize, usize), String> = BTreeMap::new();
        let mut hold = |body: BodyId,
                        dofs: &[bool; 6],
                        what: String,
                        span: Option<std::ops::Range<usize>>|
         -> Result<(), ProblemError> {
            for k in 0..6 {
                if dofs[k]
                    && let Some(prev) = held.insert((body.0, k), what.clone())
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
        };
        for (i, s) in raw.support.iter().enumerate() {
            let span = Some(s.span());
            let ss = s.get_ref();
            let Some(n) = find(&ss.at, &points) else {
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
            hold(body, &dofs, format!("support[{i}]"), span)?;
            structure.add_constraint(body, dofs);
            prescribed.push([0.0; 6]);
        }
        for (i, s) in raw.prescribed.iter().enumerate() {
            let span = Some(s.span());
            let ss = s.get_ref();
            let Some(n) = find(&ss.at, &points) else {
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
                for k in 0..3 {
                    dofs[k] = true;
                    values[k] = d[k];
                }
            }
            if let Some(r) = ss.rotation {
                if !finite3(&r) {
                    return Err(ctx.err(
                        span,
                        format!("prescribed[{i}].rotation"),
                        "must be finite",
                    ));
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
            hold(body, &dofs, format!("prescribed[{i}]"), span)?;
            structure.add_constraint(body, dofs);
            prescribed.push(values);
        }
        let mut loads = vec![];
        for (i, l) in raw.load.iter().enumerate() {
            let span = Some(l.span());
            let ll = l.get_ref();
            let Some(n) = find(&ll.at, &points) else {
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
        let mut options = SolverOptions::default();
        if let Some(s) = &raw.solver {
            let span = Some(s.span());
            let s = s.get_ref();
            if let Some(steps) = s.steps {
                if steps == 0 || steps > 100_000 {
                    return Err(ctx.err(
                        span,
                        "solver.steps".into(),
                        format!("must be in 1..=100000, got {steps}"),
                    ));
                }
                options.initial_steps = steps;
            }
            if let Some(t) = s.tolerance {
                if !(t.is_finite() && (1e-15..1.0).contains(&t)) {
                    return Err(ctx.err(
                        span,
                        "solver.tolerance".into(),
                        format!("must lie in [1e-15, 1), got {t}"),
                    ));
                }
                options.tolerance = t;
            }
            if let Some(m) = s.max_iterations {
                if m == 0 || m > 1000 {
                    return Err(ctx.err(
                        span,
                        "solver.max_iterations".into(),
                        format!("must be in 1..=1000, got {m}"),
                    ));
                }
                options.max_iterations = m;
            }
        }
        Ok(Problem {
            structure,
            actions: Actions { loads, prescribed },
            options,
            nodes,
            file: file.to_string(),
        })
    }

    /// Solves the problem from the undeformed state.
    pub fn solve(&self) -> Result<ProblemSolution, ProblemError> {
        let wrap = |e: SolveError| ProblemError {
            file: self.file.clone(),
            location: String::new(),
            key: String::new(),
            message: e.to_string(),
        };
        let mut solver = Solver::new(self.structure.clone(), self.options).map_err(wrap)?;
        let report: Report = solver.solve(&self.actions).map_err(wrap)?;
        let state = solver.state();
        let nodes = self
            .nodes
            .iter()
            .map(|n| {
                let pose = state.bodies[n.body.0];
                let offset = n.point - self.structure.bodies[n.body.0].origin;
                let position = pose.position + pose.rotation * offset;
                NodeResult {
                    position: position.into(),
                    displacement: (position - n.point).into(),
                    rotation: rotation::to_wxyz(&pose.rotation),
                }
            })
            .collect();
        let reactions = solver
            .reactions()
            .into_iter()
            .map(|(b, g)| ReactionResult {
                at: self.structure.bodies[b.0].origin.into(),
                force: [g[0], g[1], g[2]],
                moment: [g[3], g[4], g[5]],
            })
            .collect();
        Ok(ProblemSolution {
            nodes,
            reactions,
            iterations: report.iterations,
            load_steps: report.load_steps,
            discretisation: Discretisation {
                scheme: "exact extensible Kirchhoff rod per member, Gragg-Bulirsch-Stoer order 12 on equal segments".into(),
                segments_per_member: report.segments,
                estimated_error: report.discretisation_error,
            },
        })
    }
}
