//! The nominal model of a geometry → the askama template of `generated/src/lib.rs`.
//!
//! The model is built by the one model-building path of the fitter
//! (`flexfit_fitter::nominal::build`, with everything fitted now, rounded to 12
//! significant digits); this module only lays its constants out as Rust.

use crate::literals::{const_name, list, lit, rows};
use askama::Template;
use flexfit_fitter::hinge::fit::HingeFit;
use flexfit_fitter::hinge::sweep::axis_name;
use flexfit_fitter::nominal::manipulator::shift;
use flexfit_fitter::nominal::rounding::DIGITS;
use flexfit_fitter::nominal::{Constants, ModelKind, Nominal, build};
use flexfit_kinematics::{ArmConstants, ArmSequence, HingeShift, Prepared};
use flexfit_reference::geometry::Geometry;

/// Indentation of the rows of a coefficient table nested two arrays deep.
const NESTED: &str = "            ";
/// Indentation of the rows of a flat coefficient table.
const FLAT: &str = "        ";
/// Indentation of the rows of a coefficient table nested three deep (a hinge's
/// parasitic rotation).
const PARASITIC: &str = "                ";

struct HingeView {
    name: String,
    axis: String,
    const_name: String,
    degrees: String,
    max_error_nm: String,
    rms_nm: String,
    /// Per component x, y, z: the rows of its coefficient array.
    coefficients: Vec<String>,
    degree: usize,
    range_lo: String,
    range_hi: String,
    /// The parasitic rotation, for a hinge that has one.
    parasitic: Option<ParasiticView>,
}

struct ParasiticView {
    /// "y, z" or "x, z".
    axes: String,
    degrees: String,
    max_urad: String,
    max_error_nrad: String,
    /// Per component φ_a, φ_b: the rows of its coefficient array.
    coefficients: Vec<String>,
    degree: usize,
}

struct ArmView {
    base: String,
    attach: String,
    frame: String,
    base_frame: String,
    lengths: String,
    hinges: String,
    /// The `ArmSequence` literal.
    sequence: String,
}

#[derive(Template)]
#[template(path = "lib.rs.j2", escape = "none")]
struct LibTemplate {
    geometry_flag: String,
    geometry_name: String,
    geometry_hash: String,
    objective: String,
    points: usize,
    range_deg: String,
    required_nm: String,
    digits: usize,
    range: String,
    max_error: String,
    hinges: Vec<HingeView>,
    arms: Vec<ArmView>,
    /// `Prepared::specialised` of the manipulator.
    specialised: bool,
    /// `Prepared::parasitic` of the manipulator.
    parasitic: bool,
    ls_degree: usize,
    ls_terms: usize,
    ls_samples: usize,
    ls_max_correction_nm: String,
    ls_max_residual_nm: String,
    ls_rms_residual_nm: String,
    ls_coefficients: String,
    ls_inverse_scale: String,
    fm_degree: usize,
    fm_terms: usize,
    fm_samples: usize,
    fm_max_shift: String,
    fm_max_residual: String,
    fm_coefficients: Vec<String>,
    fm_inverse_scale: String,
    arm_constants: Vec<String>,
}

fn hinge_view(fit: &HingeFit, hs: &HingeShift) -> Result<HingeView, String> {
    let coefficients = hs
        .coefficients
        .iter()
        .map(|c| rows(c, NESTED))
        .collect::<Result<Vec<_>, _>>()?;
    let rms = fit
        .components
        .iter()
        .fold(0.0f64, |a, c| a.max(c.rms_error));
    let parasitic = match &fit.parasitic {
        Some(p) => Some(ParasiticView {
            axes: p.axes.join(", "),
            degrees: p
                .components
                .iter()
                .map(|c| c.degree.to_string())
                .collect::<Vec<_>>()
                .join(", "),
            max_urad: format!("{:.1}", p.max_rotation * 1e6),
            max_error_nrad: format!("{:.3}", p.max_error * 1e9),
            coefficients: hs
                .parasitic
                .coefficients
                .iter()
                .map(|c| rows(c, PARASITIC))
                .collect::<Result<Vec<_>, _>>()?,
            degree: hs.parasitic.degree,
        }),
        None => None,
    };
    Ok(HingeView {
        parasitic,
        name: fit.name.clone(),
        axis: fit.axis.clone(),
        const_name: const_name(&fit.name, &fit.axis),
        degrees: fit
            .components
            .iter()
            .map(|c| c.degree.to_string())
            .collect::<Vec<_>>()
            .join(", "),
        max_error_nm: format!("{:.3}", fit.max_error * 1e9),
        rms_nm: format!("{:.3}", rms * 1e9),
        coefficients,
        degree: hs.degree,
        range_lo: lit(hs.range[0])?,
        range_hi: lit(hs.range[1])?,
    })
}

/// An `ArmConstants { … }` literal of `c`.
fn constants_literal(c: &ArmConstants) -> Result<String, String> {
    let rows = c
        .rot
        .iter()
        .map(|r| list(r).map(|s| format!("[{s}]")))
        .collect::<Result<Vec<_>, _>>()?
        .join(", ");
    Ok(format!(
        "ArmConstants {{ length: {}, inv_length: {}, offset: [{}], rot: [{rows}], mounted: {}, \
         shifting: {:?}, parity: {:?} }}",
        lit(c.length)?,
        lit(c.inv_length)?,
        list(&c.offset)?,
        c.mounted,
        c.shifting,
        c.parity
    ))
}

fn frame(f: &[[f64; 3]; 3]) -> Result<String, String> {
    Ok(f.iter()
        .map(|c| list(c).map(|s| format!("[{s}]")))
        .collect::<Result<Vec<_>, _>>()?
        .join(", "))
}

/// The model every generated file is rendered from: the improved D-H model with the
/// load correction and the free mirror, everything fitted now. Built once per
/// regeneration and shared by the Rust crate and the C interface.
pub fn model(geometry: &Geometry, hash: u64, shown: &str) -> Result<Nominal, String> {
    build(
        geometry,
        hash,
        ModelKind::ImprovedDhLoadFree,
        Constants::Fit,
        None,
        false,
    )
    .map_err(|e| format!("{shown}: {e}"))
}

/// The generated crate's `lib.rs` (before rustfmt) for `geometry` and its model built by
/// [`model`]; `shown` names the file in the header, `flag` is the `--geometry …` part of
/// the command that regenerates it.
pub fn render_model(
    geometry: &Geometry,
    nominal: &Nominal,
    shown: &str,
    flag: &str,
) -> Result<String, String> {
    template(geometry, nominal, shown, flag)?
        .render()
        .map_err(|e| format!("template: {e}"))
}

fn template(
    geometry: &Geometry,
    nominal: &Nominal,
    shown: &str,
    flag: &str,
) -> Result<LibTemplate, String> {
    let missing = |what: &str| format!("{shown}: the model has no {what} fitted now");
    let fits = nominal
        .fits
        .hinges
        .as_ref()
        .ok_or_else(|| missing("pivot shifts"))?;
    let load = nominal
        .fits
        .load_correction
        .as_ref()
        .ok_or_else(|| missing("load correction"))?;
    let free = nominal
        .fits
        .free_mirror
        .as_ref()
        .ok_or_else(|| missing("free mirror"))?;
    let (ls, fm) = (&load.correction, &free.mirror);
    let fit = geometry.fit();
    let hinges = fits
        .iter()
        .map(|f| hinge_view(f, &shift(f).map_err(|e| e.to_string())?))
        .collect::<Result<Vec<_>, _>>()?;
    let mut arms = vec![];
    for (i, a) in nominal.manipulator.arms.iter().enumerate() {
        let slot_names: Vec<String> = geometry
            .arm_hinges()
            .iter()
            .map(|h| const_name(&h.name, axis_name(h.axis)))
            .collect();
        arms.push(ArmView {
            base: list(&a.base).map_err(|e| format!("arm {}: {e}", i + 1))?,
            attach: list(&a.attach)?,
            frame: frame(&a.frame)?,
            base_frame: frame(&a.base_frame)?,
            lengths: list(&a.lengths)?,
            hinges: slot_names.join(", "),
            sequence: sequence_literal(&a.sequence),
        });
    }
    let max_error = fits.iter().fold(0.0f64, |a, f| a.max(f.max_error));
    let prepared = Prepared::new(&nominal.manipulator);
    let arm_constants = prepared
        .arms
        .iter()
        .map(constants_literal)
        .collect::<Result<Vec<_>, _>>()?;
    Ok(LibTemplate {
        geometry_flag: flag.to_string(),
        geometry_name: shown.to_string(),
        geometry_hash: format!("0x{:016x}", nominal.geometry_hash),
        objective: "least squares (L2), ε(0) = 0, parity from the hinge's symmetry".into(),
        points: fit.points,
        range_deg: format!("{:.3}", fit.range.to_degrees()),
        required_nm: format!("{:.3}", fit.max_error * 1e9),
        digits: DIGITS,
        range: lit(fit.range)?,
        max_error: lit(max_error)?,
        hinges,
        arms,
        specialised: prepared.specialised,
        parasitic: prepared.parasitic,
        ls_degree: ls.degree,
        ls_terms: ls.terms(),
        ls_samples: load.samples,
        ls_max_correction_nm: format!("{:.1}", load.max_correction * 1e9),
        ls_max_residual_nm: format!("{:.2}", load.max_residual * 1e9),
        ls_rms_residual_nm: format!("{:.2}", load.rms_residual * 1e9),
        ls_coefficients: rows(&ls.coefficients, FLAT)?,
        ls_inverse_scale: lit(ls.inverse_scale)?,
        fm_degree: fm.degree,
        fm_terms: fm.terms(),
        fm_samples: free.samples,
        fm_max_shift: format!(
            "{:.1} nm, {:.2} µrad",
            free.max_shift[0] * 1e9,
            free.max_shift[1] * 1e6
        ),
        fm_max_residual: format!(
            "{:.2} nm, {:.3} µrad",
            free.max_residual[0] * 1e9,
            free.max_residual[1] * 1e6
        ),
        fm_coefficients: fm
            .coefficients
            .iter()
            .map(|c| rows(c, NESTED))
            .collect::<Result<Vec<_>, _>>()?,
        fm_inverse_scale: list(&fm.inverse_scale)?,
        arm_constants,
    })
}

/// `ArmSequence::REFERENCE`, or the literal of another sequence.
fn sequence_literal(s: &ArmSequence) -> String {
    if s.is_reference() {
        return "ArmSequence::REFERENCE".to_string();
    }
    let joints: Vec<String> = s.joints.iter().map(|j| format!("Joint::{j:?}")).collect();
    format!("ArmSequence {{ joints: [{}] }}", joints.join(", "))
}
