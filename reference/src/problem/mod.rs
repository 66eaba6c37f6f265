//! Standalone problem files for `flexfit beam`: materials, sections, members, rigid
//! bodies, supports, prescribed motions and dead loads in TOML, SI units.
//!
//! Members meeting at the same point (within [`POINT_TOLERANCE`]) share a node; every
//! other table refers to nodes by their coordinates.

mod constraints;
mod context;
mod materials;
mod nodes;
mod raw;
mod solver;

use crate::rotation;
use crate::solve::{Report, SolveError, Solver, SolverOptions};
use crate::structure::{Actions, BodyId, Structure};
use context::Ctx;
use nalgebra::Vector3;
use raw::RawProblem;
use serde::Serialize;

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

        let materials = materials::materials(&ctx, &raw.material)?;
        let sections = materials::sections(&ctx, &raw.section, &materials)?;
        let member_nodes = nodes::member_nodes(&ctx, &raw.member)?;
        let owner = nodes::rigid_bodies(&ctx, &raw.rigid_body, &member_nodes.0)?;
        let mut structure = Structure::new();
        let nodes = nodes::bodies(&mut structure, &member_nodes.0, &owner);
        nodes::members(
            &ctx,
            &raw.member,
            &member_nodes,
            &sections,
            &nodes,
            &mut structure,
        )?;
        let points = &member_nodes.0;
        let mut held = constraints::Held::default();
        let mut prescribed = constraints::supports(
            &ctx,
            &raw.support,
            points,
            &nodes,
            &mut held,
            &mut structure,
        )?;
        prescribed.extend(constraints::prescribed(
            &ctx,
            &raw.prescribed,
            points,
            &nodes,
            &mut held,
            &mut structure,
        )?);
        let loads = constraints::loads(&ctx, &raw.load, points, &nodes, &mut structure)?;
        let options = solver::options(&ctx, raw.solver.as_ref())?;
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
