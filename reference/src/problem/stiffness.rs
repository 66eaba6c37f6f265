//! The tangent stiffness at a node of a solved problem (`flexfit beam --stiffness`).

use super::context::same_point;
use super::{Problem, ProblemError, ProblemSolution};
use crate::solve::STIFFNESS_ORDER;
use nalgebra::Vector3;
use serde::Serialize;

/// The 6 × 6 tangent stiffness at a node at the problem's loaded equilibrium, SI units.
#[derive(Debug, Clone, Serialize)]
pub struct NodeStiffness {
    /// The node's initial position, m.
    pub at: [f64; 3],
    /// The names of rows and columns: translations of the node and spatial rotation
    /// increments, global axes.
    pub order: [&'static str; 6],
    /// Rows of the matrix: force (N) and moment about the node (N m) per displacement
    /// (m) and rotation (rad); not symmetrised.
    pub matrix: [[f64; 6]; 6],
}

impl Problem {
    /// Solves the problem and the tangent stiffness at the node at `at` (initial
    /// position, m; matched within [`super::POINT_TOLERANCE`]).
    ///
    /// # Errors
    /// Those of [`Problem::solve`]; no node at `at` (the message names the nearest);
    /// a node with a held DOF, or a singular tangent.
    pub fn solve_with_stiffness(
        &self,
        at: [f64; 3],
    ) -> Result<(ProblemSolution, NodeStiffness), ProblemError> {
        let whole = |message: String| ProblemError {
            file: self.file.clone(),
            location: String::new(),
            key: String::new(),
            message,
        };
        let point = Vector3::from(at);
        let Some(node) = self.nodes.iter().find(|n| same_point(&n.point, &point)) else {
            let nearest = self
                .nodes
                .iter()
                .min_by(|a, b| {
                    (a.point - point)
                        .norm()
                        .total_cmp(&(b.point - point).norm())
                })
                .map(|n| format!("; the nearest node is at {:?} m", <[f64; 3]>::from(n.point)))
                .unwrap_or_default();
            return Err(whole(format!(
                "--stiffness: no node at {at:?} m (nodes match within 1e-12 m){nearest}"
            )));
        };
        let (solver, solution) = self.solved()?;
        let k = solver
            .stiffness_at(node.body, node.point)
            .map_err(|e| whole(format!("--stiffness at {at:?} m: {e}")))?;
        let matrix = std::array::from_fn(|i| std::array::from_fn(|j| k[(i, j)]));
        Ok((
            solution,
            NodeStiffness {
                at,
                order: STIFFNESS_ORDER,
                matrix,
            },
        ))
    }
}
