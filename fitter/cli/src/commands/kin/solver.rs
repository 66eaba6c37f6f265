//! What evaluates `ik` and `fk`: a kinematic model, stateless and so solved a chunk of
//! rows at a time on every core, or the full flexure model, whose analyses continue from
//! the previous row and so run in order.

use crate::error::CliError;
use crate::model::{ConstantsArg, ModelArg, build_model, generated, read_geometry};
use flexfit_fitter::nominal::{Constants, Nominal, from_generated};
use flexfit_kinematics::{Pose, Prepared};
use flexfit_reference::geometry::GeometryFile;
use flexfit_reference::mechanism::{Forward, Inverse};
use flexfit_reference::solve::SolverOptions;
use rayon::prelude::*;
use std::path::Path;

/// Set-points (m) and the joints of every arm (r [m], θ1 … θ5 [rad]).
pub type IkResult = Result<([f64; 6], [[f64; 6]; 6]), String>;

/// What evaluates the kinematics: a nominal model, or the full flexure model (whose
/// analyses are built on first use and then continue from the previous row).
pub enum Solver {
    /// A kinematic model, with its inverse-kinematics constants worked out once.
    Kinematic(Box<Nominal>, Box<Prepared>),
    Reference {
        geometry: Box<GeometryFile>,
        inverse: Option<Box<Inverse>>,
        forward: Option<Box<Forward>>,
    },
}

/// Largest |hinge angle| of the full flexure model's rows, rad: the geometry's fitted
/// range, beyond which a flexure hinge is not an elastic joint any more (the kinematic
/// models refuse such poses themselves).
fn check_hinge_angles(joints: &[[f64; 6]; 6], range: f64) -> Result<(), String> {
    for (arm, q) in joints.iter().enumerate() {
        for (k, th) in q[1..].iter().enumerate() {
            if th.abs() > range {
                return Err(format!(
                    "hinge angle θ{} of arm {} is {:.1}°, beyond the geometry's fitted range \
                     ±{:.1}° ([fit] range): no flexure bends that far elastically",
                    k + 1,
                    arm + 1,
                    th.to_degrees(),
                    range.to_degrees()
                ));
            }
        }
    }
    Ok(())
}

impl Solver {
    pub fn new(
        model: ModelArg,
        constants: ConstantsArg,
        geometry: Option<&Path>,
    ) -> Result<(Solver, String), CliError> {
        // the generated crate's constants are a model of their own: no file needed
        if let (Some(kind), None) = (model.kind(), geometry)
            && model.constants(constants)? == Constants::Generated
        {
            let nominal = from_generated(kind, &generated());
            let source = format!(
                "the constants baked into flexfit-generated: {}",
                nominal.description()
            );
            return Ok((Solver::kinematic(nominal), source));
        }
        let g = read_geometry(geometry)?;
        match model.kind() {
            None => {
                let source = format!("{}, full flexure model", g.path.display());
                Ok((
                    Solver::Reference {
                        geometry: Box::new(g),
                        inverse: None,
                        forward: None,
                    },
                    source,
                ))
            }
            Some(kind) => {
                let nominal = build_model(&g, kind, model.constants(constants)?)?;
                let source = format!("{}: {}", g.path.display(), nominal.description());
                Ok((Solver::kinematic(nominal), source))
            }
        }
    }

    fn kinematic(nominal: Nominal) -> Solver {
        let prepared = Prepared::new(&nominal.manipulator);
        Solver::Kinematic(Box::new(nominal), Box::new(prepared))
    }

    /// Set-points (m) and joints of every arm for `pose`.
    fn ik(&mut self, pose: &[f64; 6]) -> IkResult {
        match self {
            Solver::Kinematic(n, prepared) => kinematic_ik(n, prepared, pose),
            Solver::Reference {
                geometry, inverse, ..
            } => {
                let inv = built(inverse, || {
                    Inverse::new(&geometry.geometry, SolverOptions::default())
                })?;
                let r = inv.solve(pose).map_err(|e| e.to_string())?;
                check_hinge_angles(&r.joints, geometry.geometry.fit().range)?;
                Ok((r.actuators, r.joints))
            }
        }
    }

    /// The pose (m, rad) for the set-points `actuators` (m).
    fn fk(&mut self, actuators: &[f64; 6]) -> Result<[f64; 6], String> {
        match self {
            Solver::Kinematic(n, _) => n
                .forward(actuators)
                .map(|p| p.to_array())
                .map_err(|e| e.to_string()),
            Solver::Reference {
                geometry, forward, ..
            } => {
                let f = built(forward, || {
                    Forward::new(&geometry.geometry, SolverOptions::default())
                })?;
                f.solve(actuators)
                    .map(|r| r.pose)
                    .map_err(|e| e.to_string())
            }
        }
    }
}

impl Solver {
    /// [`Solver::ik`] of every pose of `rows`, in order: in parallel for a kinematic
    /// model (each row is independent), in order for the full flexure model.
    pub fn ik_all(&mut self, rows: &[(u64, [f64; 6])]) -> Vec<IkResult> {
        match self {
            Solver::Kinematic(n, prepared) => rows
                .par_iter()
                .map(|(_, p)| kinematic_ik(n, prepared, p))
                .collect(),
            Solver::Reference { .. } => rows.iter().map(|(_, p)| self.ik(p)).collect(),
        }
    }

    /// [`Solver::fk`] of every set of set-points of `rows`, as [`Solver::ik_all`].
    pub fn fk_all(&mut self, rows: &[(u64, [f64; 6])]) -> Vec<Result<[f64; 6], String>> {
        match self {
            Solver::Kinematic(n, _) => rows
                .par_iter()
                .map(|(_, a)| {
                    n.forward(a)
                        .map(|p| p.to_array())
                        .map_err(|e| e.to_string())
                })
                .collect(),
            Solver::Reference { .. } => rows.iter().map(|(_, a)| self.fk(a)).collect(),
        }
    }
}

/// The inverse of a kinematic model, through its prepared constants.
fn kinematic_ik(n: &Nominal, prepared: &Prepared, pose: &[f64; 6]) -> IkResult {
    let held = n
        .held_pose(&Pose::from_array(*pose))
        .map_err(|e| e.to_string())?;
    prepared
        .inverse_with_stats(n.model(), &held)
        .map(|s| (s.actuators, s.joints))
        .map_err(|e| e.to_string())
}

/// The analysis in `slot`, made by `make` on first use.
fn built<T, E: std::fmt::Display>(
    slot: &mut Option<Box<T>>,
    make: impl FnOnce() -> Result<T, E>,
) -> Result<&mut T, String> {
    if slot.is_none() {
        *slot = Some(Box::new(make().map_err(|e| e.to_string())?));
    }
    slot.as_deref_mut().ok_or_else(|| "no analysis".to_string())
}
