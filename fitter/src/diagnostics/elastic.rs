//! Diagnostic model: the improved D-H chain of one arm made elastic.
//!
//! What keeps the improved D-H model from the full flexure model? The pivot
//! shift ε(θ) is fitted on a hinge turned by a pure moment, but inside an arm every hinge
//! also carries the wrench W that balances the joint stiffnesses (J_armᵀ W = τ, with no
//! axial force on the free slider), dominated by the torsion link's torque k₃θ₃. Here each
//! hinge and the torsion link is replaced by its own reference model (the same leaves as
//! in the mechanism), loaded at its joint by W and held at its joint angle; its deflection
//! is inserted into the chain after the joint frame, W is recomputed on the deflected
//! chain, and the chain is re-solved for the same end frame until the deflections settle.
//!
//! [`Response::Exact`] uses the element's full nonlinear response to W: this reproduces
//! the 78-member reference to a few nm. [`Response::Linear`] uses the response
//! linearised in W at the element's actual angle (its compliance C(θ)): it does not,
//! because at large θ the hinges shorten *quadratically* in the transmitted twisting
//! moment. Both are host-only diagnostics (tens of reference solves per arm), not
//! firmware models; they show what a load-dependent hinge fit must contain.

use crate::nominal::manipulator::ParamsError;
use flexfit_kinematics::ArmParams;
use flexfit_reference::geometry::{Geometry, HingeAxis};
use flexfit_reference::hinge::{add_leaf, orientation};
use flexfit_reference::rotation;
use flexfit_reference::section::Section;
use flexfit_reference::solve::{SolveError, Solver, SolverOptions, State};
use flexfit_reference::structure::{BodyId, Structure, StructureError};
use nalgebra::{Matrix3, Matrix6, Rotation3, Vector3, Vector6};

/// How an element answers the wrench it carries.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Response {
    /// Full nonlinear response of the element's reference model.
    Exact,
    /// Response linearised in the wrench at the element's actual angle, C(θ) W.
    Linear,
    /// Only what the linear response misses, and only its displacement part (no
    /// rotation): the quadratic shortening of the hinges.
    NonlinearDisplacement,
}

/// Why the elastic chain cannot be built or solved.
#[derive(Debug, thiserror::Error)]
pub enum ElasticError {
    /// The geometry names no such hinge type.
    #[error("the geometry has no hinge type '{0}'")]
    UnknownHinge(String),
    /// An element model could not be built.
    #[error("building an element model: {0}")]
    Build(#[from] StructureError),
    /// An element solve failed.
    #[error("solving an element model: {0}")]
    Solve(#[from] SolveError),
    /// The parameters of the chain are unusable.
    #[error(transparent)]
    Params(#[from] ParamsError),
    /// The arm Jacobian is singular at the joints given.
    #[error("the arm Jacobian is singular")]
    Singular,
    /// The deflected chain did not settle.
    #[error("the elastic chain did not converge")]
    NotConverged,
}

/// One element (hinge or torsion link) as its own reference model: base body fixed,
/// moving body at the joint (pivot or torsion-joint point), rotation about `axis` held.
struct Element {
    solver: Solver,
    /// The undeformed state, to start again from.
    initial: State,
    axis: usize,
}

impl Element {
    fn new(mut model: Structure, axis: usize) -> Result<Self, ElasticError> {
        model.add_constraint(BodyId(0), [true; 6]);
        let mut dofs = [false; 6];
        dofs[3 + axis] = true;
        model.add_constraint(BodyId(1), dofs);
        model.add_load(BodyId(1), Vector3::zeros());
        // A TFCH loaded at a large angle (0.17 rad under the arm wrench) has a residual
        // noise of 4e-11 … 1e-10 (relative), above the default tolerance of 1e-12, and
        // Newton can stall there. The study resolves nanometres of set-point (1e-8 of
        // the arm), so 1e-10 is ample.
        let options = SolverOptions {
            tolerance: 1e-10,
            ..SolverOptions::default()
        };
        let solver = Solver::new(model, options)?;
        Ok(Element {
            initial: solver.state().clone(),
            solver,
            axis,
        })
    }

    /// (position, rotation, moment about the axis) of the moving body at angle θ (rad)
    /// under `w` (force N, moment N m, at the joint, element base axes).
    fn solve(
        &mut self,
        theta: f64,
        w: &Vector6<f64>,
    ) -> Result<(Vector3<f64>, nalgebra::UnitQuaternion<f64>, f64), ElasticError> {
        let mut a = self.solver.structure().zero_actions();
        a.prescribed[1][3 + self.axis] = theta;
        a.loads[0] = (
            Vector3::new(w[0], w[1], w[2]),
            Vector3::new(w[3], w[4], w[5]),
        );
        if self.solver.solve(&a).is_err() {
            // a path warm-started from the previous call can fail where the path from
            // the undeformed state succeeds (as in the mechanism's analyses)
            self.solver.set_state(self.initial.clone());
            self.solver.solve(&a)?;
        }
        let s = self.solver.state();
        Ok((s.bodies[1].position, s.bodies[1].rotation, s.multipliers[0]))
    }

    /// Elastic moment about the axis at θ, unloaded, N m.
    fn moment(&mut self, theta: f64) -> Result<f64, ElasticError> {
        Ok(self.solve(theta, &Vector6::zeros())?.2)
    }

    /// Deflection (displacement m, rotation vector rad; base axes) of the moving body
    /// under `w` relative to the unloaded state at θ.
    fn deflection(
        &mut self,
        theta: f64,
        w: &Vector6<f64>,
        response: Response,
    ) -> Result<Vector6<f64>, ElasticError> {
        let mut w = *w;
        w[3 + self.axis] = 0.0; // taken by the joint, not by the element's compliance
        let (p0, r0, _) = self.solve(theta, &Vector6::zeros())?;
        let mut at = |w: &Vector6<f64>| -> Result<Vector6<f64>, ElasticError> {
            let (p, r, _) = self.solve(theta, w)?;
            let d = p - p0;
            let phi = rotation::log(&(r * r0.inverse()));
            Ok(Vector6::new(d.x, d.y, d.z, phi.x, phi.y, phi.z))
        };
        match response {
            Response::Exact => at(&w),
            Response::Linear | Response::NonlinearDisplacement => {
                let norm = w.norm();
                if norm == 0.0 {
                    return Ok(Vector6::zeros());
                }
                // central difference along w: C(θ) w without its quadratic part
                let s = 1e-3 / norm;
                let linear = (at(&(w * s))? - at(&(-w * s))?) / (2.0 * s);
                if response == Response::Linear {
                    return Ok(linear);
                }
                let mut d = at(&w)? - linear;
                d[3] = 0.0;
                d[4] = 0.0;
                d[5] = 0.0;
                Ok(d)
            }
        }
    }
}

fn hinge_model(g: &Geometry, name: &str, axis: HingeAxis) -> Result<Structure, ElasticError> {
    let spec = g
        .hinge(name)
        .ok_or_else(|| ElasticError::UnknownHinge(name.to_string()))?;
    let mat = g
        .hinge_material(name)
        .ok_or_else(|| ElasticError::UnknownHinge(name.to_string()))?;
    let rot = orientation(axis);
    let mut m = Structure::new();
    let base = m.add_body(Vector3::zeros(), "base clamp");
    let moving = m.add_body(rot * spec.pivot(), "moving clamp (at the pivot)");
    for leaf in spec.leaves() {
        add_leaf(&mut m, base, moving, &leaf, mat, &rot, |p| rot * p)?;
    }
    Ok(m)
}

fn torsion_model(g: &Geometry) -> Result<Structure, ElasticError> {
    let link = g.torsion_link();
    let mat = g.torsion_link_material();
    let half = 0.5 * link.length;
    let mut m = Structure::new();
    let base = m.add_body(Vector3::new(0.0, 0.0, -half), "link start");
    // the joint Rz(θ3) sits at the middle of the link
    let tip = m.add_body(Vector3::zeros(), "link end (reference point at the middle)");
    m.add_member(
        base,
        Vector3::new(0.0, 0.0, -half),
        tip,
        Vector3::new(0.0, 0.0, half),
        Vector3::y(),
        Section {
            area: link.area,
            iy: link.iy,
            iz: link.iz,
            j: link.j,
        },
        mat.youngs_modulus,
        mat.shear_modulus(),
        (
            0.5 * (12.0 * link.iz / link.area).sqrt(),
            0.5 * (12.0 * link.iy / link.area).sqrt(),
        ),
        None,
    )?;
    Ok(m)
}

/// The elastic chain of an arm of one geometry (every arm has the same elements).
pub struct ElasticChain {
    /// x-hinges, y-hinges (first and second of each pair use the same type), link.
    elements: Vec<Element>,
    /// Element of joint θ1 … θ5.
    slot: [usize; 5],
}

/// The joint frames of a chain: (rotation, origin) before each rotational joint, and the
/// end frame; arm base coordinates.
type Frames = (
    [(Matrix3<f64>, Vector3<f64>); 5],
    (Matrix3<f64>, Vector3<f64>),
);

fn frames(arm: &ArmParams, q: &[f64; 6], defl: &[Vector6<f64>; 5]) -> Frames {
    let l = arm.lengths;
    let mut r = Matrix3::identity();
    let mut o = Vector3::new(0.0, 0.0, q[0] + l[0]);
    let mut out = [(r, o); 5];
    let hinge_slot = [Some(0), Some(1), None, Some(2), Some(3)];
    for k in 0..5 {
        out[k] = (r, o);
        let d = defl[k];
        o += r * Vector3::new(d[0], d[1], d[2]);
        r *= Rotation3::new(Vector3::new(d[3], d[4], d[5])).matrix();
        let th = q[k + 1];
        if let Some(h) = hinge_slot[k] {
            let e = arm.hinges[h].shift(th);
            o += r * Vector3::new(e[0], e[1], e[2]);
        }
        let axis = match [0, 1, 2, 0, 1][k] {
            0 => Vector3::x_axis(),
            1 => Vector3::y_axis(),
            _ => Vector3::z_axis(),
        };
        r *= Rotation3::from_axis_angle(&axis, th).matrix();
        o += r * Vector3::new(0.0, 0.0, l[k + 1]);
    }
    (out, (r, o))
}

/// Rotation vector of a near-identity rotation matrix (its skew part; exact to second
/// order, which is all a Newton residual and a finite difference need).
fn vee(m: &Matrix3<f64>) -> Vector3<f64> {
    0.5 * Vector3::new(
        m[(2, 1)] - m[(1, 2)],
        m[(0, 2)] - m[(2, 0)],
        m[(1, 0)] - m[(0, 1)],
    )
}

/// Jacobian of the end frame (displacement, rotation vector; base coordinates) with
/// respect to q, by central differences.
fn jacobian(arm: &ArmParams, q: &[f64; 6], defl: &[Vector6<f64>; 5]) -> Matrix6<f64> {
    let h = 1e-7;
    let mut j = Matrix6::zeros();
    for c in 0..6 {
        let (mut qp, mut qm) = (*q, *q);
        qp[c] += h;
        qm[c] -= h;
        let (rp, pp) = frames(arm, &qp, defl).1;
        let (rm, pm) = frames(arm, &qm, defl).1;
        let dp = (pp - pm) / (2.0 * h);
        let phi = vee(&(rp * rm.transpose())) / (2.0 * h);
        j.set_column(c, &Vector6::new(dp.x, dp.y, dp.z, phi.x, phi.y, phi.z));
    }
    j
}

impl ElasticChain {
    /// The elements of `geometry`'s arm.
    pub fn new(geometry: &Geometry) -> Result<Self, ElasticError> {
        let mut elements = vec![];
        let mut slot = [0usize; 5];
        let hinges = geometry.arm_hinges();
        let mut kinds: Vec<(String, HingeAxis)> = vec![];
        for (k, h) in hinges.iter().enumerate() {
            let key = (h.name.clone(), h.axis);
            let index = match kinds.iter().position(|x| *x == key) {
                Some(i) => i,
                None => {
                    let axis = match h.axis {
                        HingeAxis::X => 0,
                        HingeAxis::Y => 1,
                    };
                    elements.push(Element::new(hinge_model(geometry, &h.name, h.axis)?, axis)?);
                    kinds.push(key);
                    kinds.len() - 1
                }
            };
            slot[[0, 1, 3, 4][k]] = index;
        }
        elements.push(Element::new(torsion_model(geometry)?, 2)?);
        slot[2] = elements.len() - 1;
        Ok(ElasticChain { elements, slot })
    }

    /// The set-point (m) of `arm` for the end frame its chain reaches at the rigid joints
    /// `q0` = (r, θ1 … θ5) (e.g. the improved D-H inverse kinematics of a pose), once the
    /// elements deflect under the wrench that balances their stiffness.
    pub fn setpoint(
        &mut self,
        arm: &ArmParams,
        q0: &[f64; 6],
        response: Response,
    ) -> Result<f64, ElasticError> {
        let none = [Vector6::zeros(); 5];
        let (rt, pt) = frames(arm, q0, &none).1;
        let mut q = *q0;
        let mut defl = none;
        let mut last = f64::NAN;
        for _ in 0..12 {
            defl = self.deflections(arm, &q, &defl, response)?;
            // re-solve the deflected chain for the same end frame
            for _ in 0..8 {
                let (r, p) = frames(arm, &q, &defl).1;
                let dp = pt - p;
                let phi = vee(&(rt * r.transpose()));
                let res = Vector6::new(dp.x, dp.y, dp.z, phi.x, phi.y, phi.z);
                let dq = jacobian(arm, &q, &defl)
                    .lu()
                    .solve(&res)
                    .ok_or(ElasticError::Singular)?;
                for (qi, d) in q.iter_mut().zip(dq.iter()) {
                    *qi += d;
                }
                if dq.amax() < 1e-15 {
                    break;
                }
            }
            // settled when the set-point stops moving (the element solves are accurate to
            // ~1e-12 relative, so the deflections themselves jitter at that level)
            if (q[0] - last).abs() < 1e-13 {
                return Ok(q[0]);
            }
            last = q[0];
        }
        Err(ElasticError::NotConverged)
    }

    /// Element deflections (their base axes) at joints `q` of the chain deflected by
    /// `defl`: the wrench balancing the elements' moments, moved to each joint.
    fn deflections(
        &mut self,
        arm: &ArmParams,
        q: &[f64; 6],
        defl: &[Vector6<f64>; 5],
        response: Response,
    ) -> Result<[Vector6<f64>; 5], ElasticError> {
        let (fr, (_, pe)) = frames(arm, q, defl);
        let mut tau = Vector6::zeros();
        for k in 0..5 {
            tau[k + 1] = self.elements[self.slot[k]].moment(q[k + 1])?;
        }
        let w = jacobian(arm, q, defl)
            .transpose()
            .lu()
            .solve(&tau)
            .ok_or(ElasticError::Singular)?;
        let (f, m) = (
            Vector3::new(w[0], w[1], w[2]),
            Vector3::new(w[3], w[4], w[5]),
        );
        let mut out = [Vector6::zeros(); 5];
        for k in 0..5 {
            let (rk, ok) = fr[k];
            let fl = rk.transpose() * f;
            let ml = rk.transpose() * (m + (pe - ok).cross(&f));
            let wl = Vector6::new(fl.x, fl.y, fl.z, ml.x, ml.y, ml.z);
            out[k] = self.elements[self.slot[k]].deflection(q[k + 1], &wl, response)?;
        }
        Ok(out)
    }
}
