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
mod stiffness;

use crate::input::{ReadError, read_bounded, utf8};
use crate::rotation;
use crate::solve::{Report, SolveError, Solver, SolverOptions};
use crate::structure::{Actions, BodyId, Structure};
use context::{Ctx, Span};
use nalgebra::Vector3;
use raw::RawProblem;
use serde::Serialize;
use toml::Spanned;

pub use crate::input::MAX_FILE_BYTES;
pub use stiffness::NodeStiffness;

/// Points closer than this are the same node, m.
pub const POINT_TOLERANCE: f64 = 1e-12;

/// Largest magnitude of a coordinate, prescribed displacement or section dimension in a
/// problem file, m. Beyond it the rounding of a coordinate (1.1e-13 m at 1 km) nears
/// [`POINT_TOLERANCE`], so nodes would no longer be matched reliably and short members
/// would lose their length to rounding.
pub const MAX_COORDINATE: f64 = 1e3;

/// Most integration segments a `[[member]] elements` may fix: the same as the automatic
/// refinement's own maximum ([`SolverOptions::max_segments`], 512 by default). The
/// order-12 integrator meets the default discretisation tolerance with a few segments
/// on any member it can solve; a billion would only run without end.
pub const MAX_ELEMENTS: usize = 512;

/// Most entries of any one table (`[[material]]`, `[[section]]`, `[[member]]`,
/// `[[rigid_body]]`, `[[support]]`, `[[prescribed]]`, `[[load]]`) and most nodes of one
/// rigid body. The full six-arm mechanism has 78 members; nodes are matched pairwise,
/// so far larger structures belong in code, not in a hand-written file.
pub const MAX_TABLE_ENTRIES: usize = 10_000;

/// Most load steps `[solver] steps` may ask for.
pub const MAX_LOAD_STEPS: usize = 100_000;

/// Most Newton iterations per load step `[solver] max_iterations` may allow.
pub const MAX_ITERATIONS: usize = 1_000;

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
    ///
    /// At most [`MAX_FILE_BYTES`] are read: a longer file (or a device such as
    /// `/dev/zero`) is an error naming the file and the limit.
    pub fn from_path(path: &std::path::Path) -> Result<Problem, ProblemError> {
        let file = path.display().to_string();
        let whole = |message: String| ProblemError {
            file: file.clone(),
            location: String::new(),
            key: String::new(),
            message,
        };
        let bytes = read_bounded(path).map_err(|e| match e {
            ReadError::Io(e) => whole(format!("cannot read the file: {e}")),
            ReadError::TooLarge => whole(format!(
                "the file is longer than {MAX_FILE_BYTES} bytes, the most a problem file may have (MAX_FILE_BYTES); is it the problem file?"
            )),
        })?;
        let text = utf8(bytes).map_err(|at| ProblemError {
            file: file.clone(),
            location: format!(":{at}"),
            key: String::new(),
            message: "cannot read the file: not UTF-8 text".to_owned(),
        })?;
        Problem::from_str(&text, &file)
    }

    /// Parses and validates problem text; `file` names it in messages.
    pub fn from_str(text: &str, file: &str) -> Result<Problem, ProblemError> {
        let ctx = Ctx { text, file };
        let raw: RawProblem = toml::from_str(text)
            .map_err(|e| ctx.err(e.span(), String::new(), e.message().trim().to_string()))?;

        check_table_sizes(&ctx, &raw)?;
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
        let mut prescribed = constraints::add(
            &ctx,
            &raw.support,
            points,
            &nodes,
            &mut held,
            &mut structure,
        )?;
        prescribed.extend(constraints::add(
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
            actions: Actions {
                loads,
                prescribed,
                sliders: vec![],
            },
            options,
            nodes,
            file: file.to_string(),
        })
    }

    /// Solves the problem from the undeformed state.
    pub fn solve(&self) -> Result<ProblemSolution, ProblemError> {
        self.solved().map(|(_, solution)| solution)
    }

    /// Solves the problem from the undeformed state, keeping the solver at the solution.
    fn solved(&self) -> Result<(Solver, ProblemSolution), ProblemError> {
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
        let solution = ProblemSolution {
            nodes,
            reactions,
            iterations: report.iterations,
            load_steps: report.load_steps,
            discretisation: Discretisation {
                scheme: "exact extensible Kirchhoff rod per member, Gragg-Bulirsch-Stoer order 12 on equal segments".into(),
                segments_per_member: report.segments,
                estimated_error: report.discretisation_error,
            },
        };
        Ok((solver, solution))
    }
}

/// Every table within [`MAX_TABLE_ENTRIES`] entries, and every rigid body within as many
/// nodes, before nodes are matched (pairwise) and bodies built.
fn check_table_sizes(ctx: &Ctx<'_>, raw: &RawProblem) -> Result<(), ProblemError> {
    /// A table's name, length and the span of its first entry beyond the bound.
    fn size<'t, T>(name: &'t str, entries: &[Spanned<T>]) -> (&'t str, usize, Span) {
        let first_extra = entries.get(MAX_TABLE_ENTRIES).map(|t| t.span());
        (name, entries.len(), first_extra)
    }
    let tables = [
        size("material", &raw.material),
        size("section", &raw.section),
        size("member", &raw.member),
        size("rigid_body", &raw.rigid_body),
        size("support", &raw.support),
        size("prescribed", &raw.prescribed),
        size("load", &raw.load),
    ];
    for (name, len, first_extra) in tables {
        if len > MAX_TABLE_ENTRIES {
            return Err(ctx.err(
                first_extra,
                format!("{name}[{MAX_TABLE_ENTRIES}]"),
                format!(
                    "the file has {len} [[{name}]] entries; at most {MAX_TABLE_ENTRIES} are accepted (MAX_TABLE_ENTRIES)"
                ),
            ));
        }
    }
    for (i, rb) in raw.rigid_body.iter().enumerate() {
        let n = rb.get_ref().nodes.len();
        if n > MAX_TABLE_ENTRIES {
            return Err(ctx.err(
                Some(rb.span()),
                format!("rigid_body[{i}].nodes"),
                format!(
                    "the rigid body ties {n} nodes; at most {MAX_TABLE_ENTRIES} are accepted (MAX_TABLE_ENTRIES)"
                ),
            ));
        }
    }
    Ok(())
}
