//! The C interface's generated files: the header `generated/include/flexfit.h` and the
//! f32 constants of `flexfit-capi` (`generated/capi/src/constants_f32.rs`).
//!
//! Both come from the model the fitter builds now (`nominal::build`, as for the
//! generated crate). The f32 constants are the f64 ones rounded to nearest (Rust's
//! `as f32`), each printed as the shortest literal that parses back to that f32, so the
//! `_f32` entry points convert nothing at run time. The status codes are listed here
//! once, for the header; `flexfit-capi` defines the same values and its tests read the
//! header back to check that they agree.

use askama::Template;
use flexfit_fitter::hinge::fit::HingeFit;
use flexfit_fitter::nominal::Nominal;
use flexfit_kinematics::{ArmSequence, FreeMirror, HingeShift, LoadCorrection, Manipulator};

/// Numbers per row of an f32 coefficient table (`-1.2345678e-10`, 14 characters, stays
/// under rustfmt's 100 columns nested two arrays deep).
const PER_ROW: usize = 5;

/// One status code of the C interface: stable, never renumbered.
pub struct Status {
    /// The macro's name.
    pub name: &'static str,
    /// Its value: 0 for success, negative for an error.
    pub value: i32,
    /// What it means (the `flexfit_kinematics::Error` variant, if it is one).
    pub meaning: &'static str,
    /// What a servo loop should do about it.
    pub action: &'static str,
}

/// Every status code the entry points return, in the header's order.
pub const STATUSES: &[Status] = &[
    Status {
        name: "FLEXFIT_OK",
        value: 0,
        meaning: "success: the output array holds the result",
        action: "use it",
    },
    Status {
        name: "FLEXFIT_ERR_NULL_POINTER",
        value: -1,
        meaning: "the input or the output pointer is NULL",
        action: "a programming error: fix the call; nothing was read or written",
    },
    Status {
        name: "FLEXFIT_ERR_NOT_FINITE",
        value: -2,
        meaning: "an input is NaN or infinite (Error::NotFinite)",
        action: "the command is corrupt: reject it and hold the last set-points",
    },
    Status {
        name: "FLEXFIT_ERR_NOT_REPRESENTABLE",
        value: -3,
        meaning: "the rotation has sin^2(a/2) + sin^2(b/2) + sin^2(c/2) > 1 (Error::NotRepresentable)",
        action: "the command is corrupt: reject it and hold the last set-points",
    },
    Status {
        name: "FLEXFIT_ERR_NOT_A_ROTATION",
        value: -4,
        meaning: "not a proper rotation (Error::NotARotation; not returned by these functions today)",
        action: "reject the command and hold",
    },
    Status {
        name: "FLEXFIT_ERR_FREE_MIRROR_NOT_CONVERGED",
        value: -5,
        meaning: "the free mirror's pose shift could not be inverted (Error::FreeMirrorNotConverged; \
                  the _free_mirror inverse only)",
        action: "the pose is far outside the fitted box: hold and flag a fault",
    },
    Status {
        name: "FLEXFIT_ERR_NOT_CONVERGED",
        value: -6,
        meaning: "Newton's method reached its iteration cap (Error::NotConverged)",
        action: "the pose or set-points are far outside the workspace: hold and flag a fault",
    },
    Status {
        name: "FLEXFIT_ERR_SINGULAR_JACOBIAN",
        value: -7,
        meaning: "a Jacobian is singular (Error::SingularJacobian)",
        action: "at or near a singular configuration, outside the workspace: hold and flag a fault",
    },
    Status {
        name: "FLEXFIT_ERR_OUTSIDE_FITTED_RANGE",
        value: -8,
        meaning: "a hinge angle leaves the range its pivot-shift fit covers (Error::OutsideFittedRange)",
        action: "outside the calibrated range: hold the last set-points",
    },
    Status {
        name: "FLEXFIT_ERR_OVERFLOW",
        value: -9,
        meaning: "a non-finite number appeared inside the computation, e.g. from an input of 1e300 m \
                  (Error::Overflow)",
        action: "the input is absurdly large: reject it, hold and flag a fault",
    },
    Status {
        name: "FLEXFIT_ERR_INVALID_PARAMETER",
        value: -10,
        meaning: "a parameter of the manipulator is invalid (Error::InvalidParameter; \
                  not returned for the generated constants)",
        action: "the library is broken: stop the axis and regenerate it",
    },
    Status {
        name: "FLEXFIT_ERR_OTHER",
        value: -100,
        meaning: "an error this version of the C interface does not know by name \
                  (one added to the kinematics later)",
        action: "treat as a fault: hold the last set-points and flag it",
    },
];

struct HingeConst {
    name: String,
    /// Per component x, y, z: the rows of its coefficient array.
    coefficients: Vec<String>,
    degree: usize,
    range: String,
    /// Its parasitic rotation, for a hinge that has one.
    parasitic: Option<ParasiticConst>,
}

/// A hinge's parasitic rotation φ_a(θ), φ_b(θ) rounded to f32.
struct ParasiticConst {
    coefficients: Vec<String>,
    degree: usize,
}

struct LoadConst {
    name: String,
    coefficients: String,
    degree: usize,
    inverse_scale: String,
}

struct ArmConst {
    base: String,
    attach: String,
    frame: String,
    base_frame: String,
    lengths: String,
    hinges: String,
    load_correction: String,
    sequence: String,
}

#[derive(Template)]
#[template(path = "capi_f32.rs.j2", escape = "none")]
struct ConstantsTemplate {
    geometry_flag: String,
    geometry_name: String,
    geometry_hash: String,
    hinges: Vec<HingeConst>,
    loads: Vec<LoadConst>,
    arms: Vec<ArmConst>,
    fm_coefficients: Vec<String>,
    fm_degree: usize,
    fm_inverse_scale: String,
    uses_joint: bool,
    /// The set-point map rounded to f32: `Some(SetPointMap { … })` or `None`.
    map: String,
}

/// The `SET_POINT_MAP` literal of the f32 constants.
fn map32(search: &flexfit_fitter::nominal::set_point_map::Search) -> Result<String, String> {
    let Some(m) = &search.map else {
        return Ok("None".to_string());
    };
    let rows = crate::literals::pair_major(&m.coefficients, "        ", list32)?;
    let start_rows = crate::literals::pair_major(&m.start.coefficients, "            ", list32)?;
    let mut matrix = String::new();
    for row in &m.start.matrix {
        matrix.push_str(&format!("            [{}],\n", list32(row)?));
    }
    let weights: Vec<String> = m.weights.iter().map(|w| w.to_string()).collect();
    Ok(format!(
        "Some(SetPointMap {{\n    inv_half_range: [{}],\n    weights: [{}],\n    degree: {},\n    \
         coefficients: Pairs([\n{rows}    ]),\n    max_error: {},\n    curvature: {},\n    start: PoseStart {{\n        \
         matrix: [\n{matrix}        ],\n        degree: {},\n        coefficients: Pairs([\n{start_rows}        \
         ]),\n        max_error: {},\n    }},\n}})",
        list32(&m.inv_half_range)?,
        weights.join(", "),
        m.degree,
        list32(&[m.max_error])?,
        list32(&[m.curvature])?,
        m.start.degree,
        list32(&[m.start.max_error])?
    ))
}

struct StatusView {
    name: String,
    value: String,
    meaning: String,
    action: String,
}

#[derive(Template)]
#[template(path = "flexfit.h.j2", escape = "none")]
struct HeaderTemplate {
    geometry_flag: String,
    geometry_name: String,
    geometry_hash: String,
    version: String,
    version_major: String,
    version_minor: String,
    version_patch: String,
    summary: Vec<String>,
    statuses: Vec<StatusView>,
}

/// The generated files of the C interface.
pub struct Files {
    /// `generated/capi/src/constants_f32.rs`, before rustfmt.
    pub constants_f32: String,
    /// `generated/include/flexfit.h`.
    pub header: String,
}

/// A Rust literal that parses back to exactly `v` as an f32 (the shortest round-trip
/// form; ±∞ as the named constants, which an ideal hinge's range uses).
fn lit32(v: f32) -> Result<String, String> {
    if v.is_nan() {
        return Err("refusing to write a NaN constant".into());
    }
    if v.is_infinite() {
        let sign = if v > 0.0 { "" } else { "NEG_" };
        return Ok(format!("f32::{sign}INFINITY"));
    }
    let s = format!("{v:?}");
    debug_assert_eq!(s.parse::<f32>().ok().map(f32::to_bits), Some(v.to_bits()));
    Ok(s)
}

/// `values` (f64) rounded to f32, as a comma-separated list of literals. A finite f64
/// beyond f32's range is refused rather than written as ±∞.
fn list32(values: &[f64]) -> Result<String, String> {
    values
        .iter()
        .map(|&v| {
            let r = v as f32;
            if v.is_finite() && !r.is_finite() {
                return Err(format!("the constant {v:e} does not fit in an f32"));
            }
            lit32(r)
        })
        .collect::<Result<Vec<_>, _>>()
        .map(|v| v.join(", "))
}

/// `values` rounded to f32 as the rows of an array literal, [`PER_ROW`] a line.
fn rows32(values: &[f64], indent: &str) -> Result<String, String> {
    values
        .chunks(PER_ROW)
        .map(|c| list32(c).map(|s| format!("{indent}{s},")))
        .collect::<Result<Vec<_>, _>>()
        .map(|v| v.join("\n"))
}

fn frame32(f: &[[f64; 3]; 3]) -> Result<String, String> {
    Ok(f.iter()
        .map(|c| list32(c).map(|s| format!("[{s}]")))
        .collect::<Result<Vec<_>, _>>()?
        .join(", "))
}

/// `ArmSequence::REFERENCE`, or the literal of another sequence.
fn sequence_literal(s: &ArmSequence) -> String {
    if s.is_reference() {
        return "ArmSequence::REFERENCE".to_string();
    }
    let joints: Vec<String> = s.joints.iter().map(|j| format!("Joint::{j:?}")).collect();
    format!("ArmSequence {{ joints: [{}] }}", joints.join(", "))
}

/// The index of `item` in `distinct`, appended if new: arms sharing a hinge type (or
/// the load correction) share one constant.
fn intern<T: PartialEq + Copy>(distinct: &mut Vec<T>, item: T) -> usize {
    match distinct.iter().position(|d| *d == item) {
        Some(i) => i,
        None => {
            distinct.push(item);
            distinct.len() - 1
        }
    }
}

fn hinge_const(i: usize, h: &HingeShift) -> Result<HingeConst, String> {
    Ok(HingeConst {
        name: format!("HINGE_{}", i + 1),
        coefficients: h
            .coefficients
            .iter()
            .map(|c| rows32(c, "            "))
            .collect::<Result<_, _>>()?,
        degree: h.degree,
        range: list32(&h.range)?,
        parasitic: if h.parasitic.is_none() {
            None
        } else {
            Some(ParasiticConst {
                coefficients: h
                    .parasitic
                    .coefficients
                    .iter()
                    .map(|c| rows32(c, "                "))
                    .collect::<Result<_, _>>()?,
                degree: h.parasitic.degree,
            })
        },
    })
}

fn load_const(i: usize, l: &LoadCorrection) -> Result<LoadConst, String> {
    Ok(LoadConst {
        name: format!("LOAD_CORRECTION_{}", i + 1),
        coefficients: rows32(&l.coefficients, "        ")?,
        degree: l.degree,
        inverse_scale: list32(&[l.inverse_scale])?,
    })
}

fn constants(
    m: &Manipulator,
    fm: &FreeMirror,
    map: &flexfit_fitter::nominal::set_point_map::Search,
    hash: &str,
    shown: &str,
    flag: &str,
) -> Result<ConstantsTemplate, String> {
    let (mut hinges, mut loads) = (vec![], vec![]);
    let mut arms = vec![];
    for (n, a) in m.arms.iter().enumerate() {
        let at = |e: String| format!("arm {}: {e}", n + 1);
        let slots: Vec<String> = a
            .hinges
            .iter()
            .map(|h| format!("HINGE_{}", intern(&mut hinges, *h) + 1))
            .collect();
        arms.push(ArmConst {
            base: list32(&a.base).map_err(at)?,
            attach: list32(&a.attach).map_err(at)?,
            frame: frame32(&a.frame).map_err(at)?,
            base_frame: frame32(&a.base_frame).map_err(at)?,
            lengths: list32(&a.lengths).map_err(at)?,
            hinges: slots.join(", "),
            load_correction: format!(
                "LOAD_CORRECTION_{}",
                intern(&mut loads, a.load_correction) + 1
            ),
            sequence: sequence_literal(&a.sequence),
        });
    }
    Ok(ConstantsTemplate {
        geometry_flag: flag.to_string(),
        geometry_name: shown.to_string(),
        geometry_hash: hash.to_string(),
        hinges: hinges
            .iter()
            .enumerate()
            .map(|(i, h)| hinge_const(i, h))
            .collect::<Result<_, _>>()?,
        loads: loads
            .iter()
            .enumerate()
            .map(|(i, l)| load_const(i, l))
            .collect::<Result<_, _>>()?,
        uses_joint: m.arms.iter().any(|a| !a.sequence.is_reference()),
        arms,
        fm_coefficients: fm
            .coefficients
            .iter()
            .map(|c| rows32(c, "            "))
            .collect::<Result<_, _>>()?,
        fm_degree: fm.degree,
        fm_inverse_scale: list32(&fm.inverse_scale)?,
        map: map32(map)?,
    })
}

/// The header's fit summary, one comment line each.
fn summary(nominal: &Nominal, fits: &[HingeFit]) -> Vec<String> {
    let mut out = vec![];
    for f in fits {
        let degrees: Vec<String> = f.components.iter().map(|c| c.degree.to_string()).collect();
        out.push(format!(
            "hinge {} about {}: pivot-shift degrees (x, y, z) = ({}), over {:.3} .. {:.3} rad, \
             max fit error {:.3} nm",
            f.name,
            f.axis,
            degrees.join(", "),
            f.range.0,
            f.range.1,
            f.max_error * 1e9
        ));
    }
    if let Some(l) = &nominal.fits.load_correction {
        out.push(format!(
            "load correction: degree {}, {} samples, residual max {:.2} nm, RMS {:.2} nm",
            l.correction.degree,
            l.samples,
            l.max_residual * 1e9,
            l.rms_residual * 1e9
        ));
    }
    if let Some(f) = &nominal.fits.free_mirror {
        out.push(format!(
            "free mirror's pose shift: degree {}, {} poses, residual max {:.2} nm, {:.3} urad",
            f.mirror.degree,
            f.samples,
            f.max_residual[0] * 1e9,
            f.max_residual[1] * 1e6
        ));
    }
    out
}

/// The C interface's files for a model built with `ModelKind::ImprovedDhLoadFree` and
/// everything fitted now (as the generated crate's).
pub fn render_model(
    model: &crate::render::Model,
    shown: &str,
    flag: &str,
) -> Result<Files, String> {
    let nominal = &model.nominal;
    let missing = |what: &str| format!("{shown}: the model has no {what} fitted now");
    let fits = nominal
        .fits
        .hinges
        .as_deref()
        .ok_or_else(|| missing("pivot shifts"))?;
    let fm = nominal
        .free_mirror
        .as_ref()
        .ok_or_else(|| missing("free mirror"))?;
    let hash_text = format!("0x{:016x}", nominal.geometry_hash);
    let constants_f32 = constants(
        &nominal.manipulator,
        fm,
        &model.choice.search,
        &hash_text,
        shown,
        flag,
    )?
    .render()
    .map_err(|e| format!("template: {e}"))?;
    let version = env!("CARGO_PKG_VERSION");
    let mut parts = version.split('.').map(|p| p.to_string());
    let mut part = || parts.next().unwrap_or_else(|| "0".into());
    let header = HeaderTemplate {
        geometry_flag: flag.to_string(),
        geometry_name: shown.to_string(),
        geometry_hash: hash_text,
        version: version.to_string(),
        version_major: part(),
        version_minor: part(),
        version_patch: part(),
        summary: summary(nominal, fits),
        statuses: STATUSES
            .iter()
            .map(|s| StatusView {
                name: s.name.to_string(),
                value: if s.value < 0 {
                    format!("({})", s.value)
                } else {
                    s.value.to_string()
                },
                meaning: s.meaning.to_string(),
                action: s.action.to_string(),
            })
            .collect(),
    }
    .render()
    .map_err(|e| format!("template: {e}"))?;
    Ok(Files {
        constants_f32,
        header,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn f32_literals_parse_back_to_the_nearest_f32() {
        for v in [
            0.0,
            -0.0,
            0.074,
            1.0 / 3.0,
            -1.85844181641e-9,
            1e-40,
            3.4e38,
        ] {
            let s = list32(&[v]).unwrap();
            let back: f32 = s.parse().unwrap();
            assert_eq!(back.to_bits(), (v as f32).to_bits(), "{v:e} → {s}");
            // nearest: no other f32 is closer to v than the one written
            let below = f32::from_bits(back.to_bits().wrapping_sub(1));
            let above = f32::from_bits(back.to_bits().wrapping_add(1));
            let d = |x: f32| (f64::from(x) - v).abs();
            if v != 0.0 {
                assert!(d(back) <= d(below) && d(back) <= d(above), "{v:e}");
            }
        }
        assert_eq!(lit32(f32::NEG_INFINITY).unwrap(), "f32::NEG_INFINITY");
        assert!(lit32(f32::NAN).is_err());
        assert!(list32(&[1e39]).unwrap_err().contains("does not fit"));
    }

    #[test]
    fn status_codes_are_distinct_and_negative_for_errors() {
        let mut values: Vec<i32> = STATUSES.iter().map(|s| s.value).collect();
        values.sort_unstable();
        values.dedup();
        assert_eq!(values.len(), STATUSES.len());
        assert!(
            STATUSES
                .iter()
                .all(|s| (s.value == 0) == (s.name == "FLEXFIT_OK"))
        );
        assert!(STATUSES.iter().all(|s| s.value <= 0));
    }

    #[test]
    fn rows_stay_under_rustfmt_width() {
        let row = rows32(&[-1.234_567_8e-10; PER_ROW], "            ").unwrap();
        assert!(row.chars().count() <= 100, "{row}");
    }
}
