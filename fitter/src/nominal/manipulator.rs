//! The kinematic parameters of a geometry: what `flexfit-kinematics` evaluates and what
//! `cargo xtask regenerate` bakes into the generated crate.

use crate::hinge::fit::HingeFit;
use crate::hinge::polynomial::PolyFit;
use crate::hinge::sweep::axis_name;
use flexfit_kinematics::{
    ArmParams, ArmSequence, HingeShift, Joint, LoadCorrection, MAX_TERMS, Manipulator,
    ParasiticRotation,
};
use flexfit_reference::geometry::{ArmLayout, Geometry, HingeAxis, JointKind};
use nalgebra::{Matrix3, Vector3};

/// Why parameters cannot be built.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ParamsError {
    /// A hinge of the arm has no fit.
    #[error(
        "no fit for hinge '{name}' about {axis}: run the sweep and fit for every distinct hinge"
    )]
    MissingFit {
        /// Hinge type.
        name: String,
        /// Axis.
        axis: String,
    },
    /// A fit's degree does not fit the fixed capacity of the kinematics crate.
    #[error(
        "the fit of hinge '{name}' has degree {degree}; the kinematics crate holds at most {max}"
    )]
    DegreeTooHigh {
        /// Hinge type.
        name: String,
        /// Degree.
        degree: usize,
        /// Capacity.
        max: usize,
    },
}

fn columns(m: &Matrix3<f64>) -> [[f64; 3]; 3] {
    [m.column(0).into(), m.column(1).into(), m.column(2).into()]
}

fn array(v: &Vector3<f64>) -> [f64; 3] {
    [v.x, v.y, v.z]
}

/// The pivot shift of one fitted hinge, in the arm axes before the joint, with its
/// parasitic rotation if the fit has one ([`ParasiticRotation::NONE`] otherwise).
pub fn shift(fit: &HingeFit) -> Result<HingeShift, ParamsError> {
    let (coefficients, degree) = table::<3>(fit, &fit.components)?;
    let parasitic = match &fit.parasitic {
        Some(p) => {
            let (coefficients, degree) = table::<2>(fit, &p.components)?;
            ParasiticRotation {
                coefficients,
                degree,
            }
        }
        None => ParasiticRotation::NONE,
    };
    Ok(HingeShift {
        coefficients,
        degree,
        range: [fit.range.0, fit.range.1],
        parasitic,
    })
}

/// The coefficients of `components` in the kinematics' fixed capacity, with their
/// highest degree.
fn table<const N: usize>(
    fit: &HingeFit,
    components: &[PolyFit; N],
) -> Result<([[f64; MAX_TERMS]; N], usize), ParamsError> {
    let degree = components.iter().map(|c| c.degree).max().unwrap_or(0);
    if degree >= MAX_TERMS {
        return Err(ParamsError::DegreeTooHigh {
            name: fit.name.clone(),
            degree,
            max: MAX_TERMS - 1,
        });
    }
    let mut out = [[0.0; MAX_TERMS]; N];
    for (k, c) in components.iter().enumerate() {
        for (i, v) in c.coefficients.iter().enumerate() {
            out[k][i] = *v;
        }
    }
    Ok((out, degree))
}

/// The kinematic joint of a layout joint.
fn joint(kind: &JointKind) -> Joint {
    match kind {
        JointKind::Actuator => Joint::Actuator,
        JointKind::Hinge {
            axis: HingeAxis::X, ..
        } => Joint::HingeX,
        JointKind::Hinge {
            axis: HingeAxis::Y, ..
        } => Joint::HingeY,
        JointKind::TorsionLink => Joint::Torsion,
    }
}

/// The pivot shifts of an arm's four hinges (in sequence order) from `fits`, ideal
/// without them.
fn arm_hinges(
    layout: &ArmLayout,
    fits: Option<&[HingeFit]>,
) -> Result<[HingeShift; 4], ParamsError> {
    let mut hinges = [HingeShift::IDEAL; 4];
    if let Some(fits) = fits {
        for (slot, h) in layout.hinges.iter().enumerate() {
            let axis = axis_name(h.axis);
            let fit = fits
                .iter()
                .find(|f| f.name == h.name && f.axis == axis)
                .ok_or_else(|| ParamsError::MissingFit {
                    name: h.name.clone(),
                    axis: axis.to_string(),
                })?;
            hinges[slot] = shift(fit)?;
        }
    }
    Ok(hinges)
}

/// The manipulator of `geometry`, each arm from its own layout (sequence, chain lengths,
/// hinges); with `fits` the hinges carry their pivot shifts (improved D-H), without them
/// they are ideal.
///
/// The chain starts at the arm's first joint: the base point b_i moved by l0 along the
/// base frame's z (l0 = 0 with the actuator first, so such arms start at b_i exactly).
pub fn manipulator(
    geometry: &Geometry,
    fits: Option<&[HingeFit]>,
) -> Result<Manipulator, ParamsError> {
    let layouts = geometry.arm_layouts();
    let hinges = layouts
        .iter()
        .map(|layout| arm_hinges(layout, fits))
        .collect::<Result<Vec<_>, _>>()?;
    let arms = std::array::from_fn(|i| {
        let (a, layout) = (&geometry.arms()[i], &layouts[i]);
        let base = if layout.l0 == 0.0 {
            a.base
        } else {
            a.base + a.base_rotation.column(2) * layout.l0
        };
        ArmParams {
            base: array(&base),
            attach: array(&a.attachment),
            frame: columns(&a.rotation),
            base_frame: columns(&a.base_rotation),
            lengths: layout.chain_lengths(),
            hinges: hinges[i],
            load_correction: LoadCorrection::NONE,
            sequence: ArmSequence {
                joints: layout.joints.each_ref().map(|j| joint(&j.kind)),
            },
        }
    });
    Ok(Manipulator { arms })
}

/// `m` with every arm's load-dependent set-point correction set to `shift` (the arms of
/// one geometry share their internal structure, so they share the correction).
pub fn with_load_correction(m: &Manipulator, shift: &LoadCorrection) -> Manipulator {
    let mut out = *m;
    for arm in &mut out.arms {
        arm.load_correction = *shift;
    }
    out
}
