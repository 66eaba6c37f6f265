//! The index map of the Newton system: which unknowns (and equations, which share
//! indices) each free body DOF, member and partly held rotation has, and their scales.

use nalgebra::Matrix3;

use super::SolveError;
use crate::structure::Structure;

#[derive(Debug, Clone, Copy)]
pub(super) enum RotationDofs {
    Free([usize; 3]),
    Held,
    Partial([usize; 3]),
}

#[derive(Debug, Clone)]
pub(super) struct BodyLayout {
    pub(super) translation: [Option<usize>; 3],
    pub(super) rotation: RotationDofs,
    /// Constraint index and component holding translation k / rotation k.
    pub(super) held_by: [Option<usize>; 6],
    pub(super) force_scale: f64,
    pub(super) length_scale: f64,
    /// Axes of the translation unknowns and equations (columns, global).
    pub(super) axes: Matrix3<f64>,
}

#[derive(Debug, Clone, Copy)]
pub(super) struct Multiplier {
    pub(super) body: usize,
    pub(super) component: usize,
    pub(super) constraint: usize,
    pub(super) index: usize,
}

/// The index map of unknowns and equations (they share indices: equation i belongs to
/// unknown i, which keeps the pattern structurally symmetric).
#[derive(Debug, Clone)]
pub(super) struct Layout {
    pub(super) bodies: Vec<BodyLayout>,
    pub(super) members: Vec<usize>,
    pub(super) multipliers: Vec<Multiplier>,
    /// Per slider: the first of its six multiplier unknowns (and equations).
    pub(super) sliders: Vec<usize>,
    pub(super) size: usize,
}

pub(super) fn layout(structure: &Structure) -> Result<Layout, SolveError> {
    let nb = structure.bodies.len();
    let mut held: Vec<[Option<usize>; 6]> = vec![[None; 6]; nb];
    for (c, constraint) in structure.constraints.iter().enumerate() {
        let b = constraint.body.0;
        if b >= nb {
            return Err(SolveError::InvalidStructure(format!(
                "constraint {c} names body {b}, which does not exist"
            )));
        }
        for k in 0..6 {
            if constraint.dofs[k] {
                if held[b][k].is_some() {
                    return Err(SolveError::InvalidStructure(format!(
                        "DOF {} of body '{}' is held by two constraints",
                        ["ux", "uy", "uz", "rx", "ry", "rz"][k],
                        structure.bodies[b].name
                    )));
                }
                held[b][k] = Some(c);
            }
        }
    }
    // scales from the attached members
    let mut force_scale = vec![f64::INFINITY; nb];
    let mut length_scale = vec![0.0f64; nb];
    for member in &structure.members {
        let l = member.rod.length;
        let f = member.stiffness.min_bending() / (l * l);
        for body in [member.start.body.0, member.end.body.0] {
            if body >= nb {
                return Err(SolveError::InvalidStructure(format!(
                    "a member names body {body}, which does not exist"
                )));
            }
            force_scale[body] = force_scale[body].min(f);
            length_scale[body] = length_scale[body].max(l);
        }
    }
    for (k, slider) in structure.sliders.iter().enumerate() {
        for body in [slider.a.0, slider.b.0] {
            if body >= nb {
                return Err(SolveError::InvalidStructure(format!(
                    "slider {k} names body {body}, which does not exist"
                )));
            }
        }
        if slider.a == slider.b {
            return Err(SolveError::InvalidStructure(format!(
                "slider {k} joins body '{}' to itself",
                structure.bodies[slider.a.0].name
            )));
        }
    }
    for load in &structure.loads {
        if load.body.0 >= nb {
            return Err(SolveError::InvalidStructure(format!(
                "a load names body {}, which does not exist",
                load.body.0
            )));
        }
    }
    let mut next = 0usize;
    let mut bodies = Vec::with_capacity(nb);
    for b in 0..nb {
        let fully_held = held[b].iter().all(|h| h.is_some());
        if !force_scale[b].is_finite() && !fully_held {
            return Err(SolveError::Singular {
                body: structure.bodies[b].name.clone(),
                motion: "move (it has no members and not all six DOF are held)".to_owned(),
            });
        }
        let mut translation = [None; 3];
        for k in 0..3 {
            if held[b][k].is_none() {
                translation[k] = Some(next);
                next += 1;
            }
        }
        let held_rot = (0..3).filter(|k| held[b][3 + k].is_some()).count();
        let rotation = match held_rot {
            3 => RotationDofs::Held,
            0 => {
                let r = [next, next + 1, next + 2];
                next += 3;
                RotationDofs::Free(r)
            }
            _ => {
                let r = [next, next + 1, next + 2];
                next += 3;
                RotationDofs::Partial(r)
            }
        };
        // the translation axes of the constraint that holds a translation, if any
        let axes = (0..3)
            .find_map(|k| held[b][k])
            .map(|c| structure.constraints[c].axes)
            .unwrap_or_else(Matrix3::identity);
        bodies.push(BodyLayout {
            translation,
            rotation,
            axes,
            held_by: held[b],
            force_scale: if force_scale[b].is_finite() {
                force_scale[b]
            } else {
                1.0
            },
            length_scale: if length_scale[b] > 0.0 {
                length_scale[b]
            } else {
                1.0
            },
        });
    }
    let mut members = Vec::with_capacity(structure.members.len());
    for _ in &structure.members {
        members.push(next);
        next += 6;
    }
    let mut multipliers = vec![];
    for (b, bl) in bodies.iter().enumerate() {
        if let RotationDofs::Partial(_) = bl.rotation {
            for k in 0..3 {
                if let Some(c) = held[b][3 + k] {
                    multipliers.push(Multiplier {
                        body: b,
                        component: k,
                        constraint: c,
                        index: next,
                    });
                    next += 1;
                }
            }
        }
    }
    let mut sliders = Vec::with_capacity(structure.sliders.len());
    for _ in &structure.sliders {
        sliders.push(next);
        next += 6;
    }
    Ok(Layout {
        bodies,
        members,
        multipliers,
        sliders,
        size: next,
    })
}
