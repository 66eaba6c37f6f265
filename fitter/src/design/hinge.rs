//! Each hinge type's rotational stiffness about its axis at θ = 0: the moving clamp
//! free in its six DOF, the base clamp held, the compliance at the pivot from the
//! solver's tangent.

use flexfit_reference::geometry::Geometry;
use flexfit_reference::hinge::add_leaf;
use flexfit_reference::solve::{Solver, SolverOptions};
use flexfit_reference::structure::Structure;
use nalgebra::{Matrix3, Vector3};
use serde::Serialize;

/// One hinge type's stiffness at rest.
#[derive(Debug, Clone, Serialize)]
pub struct HingeStiffness {
    /// The hinge type (`[hinge.<name>]`).
    pub name: String,
    /// 1 / C(rx, rx) at the pivot: the moment per rotation about the hinge axis with
    /// every other DOF of the moving clamp free, N m/rad.
    pub rotational: f64,
    /// The 6 × 6 stiffness of the moving clamp at the pivot in the hinge frame (x the
    /// rotation axis), rows N and N m per (m, rad).
    pub matrix: [[f64; 6]; 6],
}

/// The stiffness of every hinge type of `geometry`, in name order.
pub fn hinge_stiffness(
    geometry: &Geometry,
    options: SolverOptions,
) -> Result<Vec<HingeStiffness>, String> {
    let mut out = Vec::new();
    for (name, spec) in geometry.hinge_types() {
        let material = geometry
            .hinge_material(name)
            .ok_or_else(|| format!("no hinge type '{name}'"))?;
        let mut structure = Structure::new();
        let base = structure.add_body(Vector3::zeros(), format!("{name} base clamp"));
        let moving = structure.add_body(spec.pivot(), format!("{name} moving clamp"));
        for leaf in spec.leaves() {
            add_leaf(
                &mut structure,
                base,
                moving,
                &leaf,
                material,
                &Matrix3::identity(),
                |p| *p,
            )
            .map_err(|e| format!("hinge '{name}': {e}"))?;
        }
        structure.add_constraint(base, [true; 6]);
        let mut solver =
            Solver::new(structure, options).map_err(|e| format!("hinge '{name}': {e}"))?;
        let rest = solver.structure().zero_actions();
        solver
            .solve(&rest)
            .map_err(|e| format!("hinge '{name}': {e}"))?;
        let compliance = solver
            .compliance_at(moving, spec.pivot())
            .map_err(|e| format!("hinge '{name}': {e}"))?;
        let k = compliance
            .try_inverse()
            .ok_or_else(|| format!("hinge '{name}': singular compliance"))?;
        out.push(HingeStiffness {
            name: name.clone(),
            rotational: 1.0 / compliance[(3, 3)],
            matrix: std::array::from_fn(|i| std::array::from_fn(|j| k[(i, j)])),
        });
    }
    Ok(out)
}
