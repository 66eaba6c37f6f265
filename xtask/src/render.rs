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
use flexfit_fitter::nominal::set_point_map;
use flexfit_fitter::nominal::set_point_map::choice::{self, Choice, MapSource};
use flexfit_fitter::nominal::set_point_map::flexure_model::FLEXURE_MODEL_GOAL;
use flexfit_fitter::nominal::{Constants, ModelKind, Nominal, build};
use flexfit_kinematics::{
    ArmConstants, ArmSequence, HingeShift, LOAD_CORRECTION_SET_POINT, LoadCorrection, Prepared,
};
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
    /// The name of its kind's `LoadCorrection` constant.
    load_correction: String,
    /// The `ArmSequence` literal.
    sequence: String,
}

/// The load correction of a kind of arm other than arm 1's.
struct KindView {
    const_name: String,
    /// The arms, 1-based, comma-separated.
    arms: String,
    arguments: &'static str,
    scaled: &'static str,
    variables: &'static str,
    total_degree: usize,
    terms: usize,
    samples: usize,
    max_correction_nm: String,
    max_residual_nm: String,
    rms_residual_nm: String,
    coefficients: String,
    degree: usize,
    inverse_scale: String,
}

/// How the header and the doc comments name a correction's variables: (arguments of
/// Δr, what is scaled, the variables in words).
fn variables_of(c: &LoadCorrection) -> (&'static str, &'static str, &'static str) {
    if c.has_set_point() {
        ("θ1 … θ5, r", "(θ, r)", "θ1 … θ5 and the set-point r")
    } else {
        ("θ1 … θ5", "θ", "θ1 … θ5")
    }
}

/// The total degree of a correction (its `degree` without the set-point flag).
fn total_degree(c: &LoadCorrection) -> usize {
    c.degree & !LOAD_CORRECTION_SET_POINT
}

fn arm_list(arms: &[usize]) -> String {
    arms.iter()
        .map(|a| (a + 1).to_string())
        .collect::<Vec<_>>()
        .join(", ")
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
    ls_total_degree: usize,
    ls_variables: &'static str,
    ls_arguments: &'static str,
    ls_scaled: &'static str,
    /// "every arm", or the arms of arm 1's kind when there are several kinds.
    ls_whose: String,
    /// Empty, or " of arms …" when there are several kinds.
    ls_whose_header: String,
    /// The corrections of the other kinds of arm (none when every arm is of one kind).
    ls_kinds: Vec<KindView>,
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
    map: MapView,
}

/// The set-point map as the template lays it out.
struct MapView {
    /// Whether a candidate met the goal (else `SET_POINT_MAP` is `None`).
    found: bool,
    terms: usize,
    inv_half_range: String,
    weights: String,
    degree: u8,
    /// One `[P2([…]), P2([…]), P2([…])],` row per coefficient.
    rows: String,
    max_error: String,
    curvature: String,
    /// The header's line.
    summary: String,
    /// What the map was fitted to, for its doc comment.
    fitted_to: &'static str,
    /// The crate's worst error against the full flexure model (a literal, m) and the
    /// header's line on it.
    flexure_error: String,
    flexure_summary: String,
    /// The straight-line Horner code of the value and of the value with its gradient.
    value_body: String,
    dual_body: String,
    /// The start of the map's inverse: its term count, matrix rows, degree, coefficient
    /// rows, worst error and straight-line code.
    start_terms: usize,
    start_matrix: String,
    start_degree: u8,
    start_rows: String,
    start_max_error: String,
    start_body: String,
}

fn map_view(choice: &Choice) -> Result<MapView, String> {
    let search = &choice.search;
    let fitted_to = match choice.source {
        MapSource::ImprovedModel => {
            "the improved D-H model with its load correction (its Newton solution)"
        }
        MapSource::FlexureModel => {
            "the full flexure model (the reference solver's inverse analysis), because the\n\
             /// improved D-H model with its load correction misses the accuracy goal against it"
        }
    };
    // three significant digits: a measurement, not a constant the kinematics uses
    let flexure_error = format!("{:.2e}", choice.flexure_error);
    let flexure_summary = format!(
        "max {:.2} nm over the comparison grid{} (goal {:.0} nm{}); the improved model with its \
         load correction {:.2} nm",
        choice.flexure_error * 1e9,
        match choice.source {
            MapSource::ImprovedModel => "",
            MapSource::FlexureModel => " and the map's unseen check poses",
        },
        FLEXURE_MODEL_GOAL * 1e9,
        if choice.accepted {
            ", missed and accepted by --accept-error"
        } else {
            ""
        },
        choice.improved_error * 1e9
    );
    let tried = search
        .tried
        .iter()
        .map(|c| format!("{} terms {:.2} nm", c.terms, c.max_error * 1e9))
        .collect::<Vec<_>>()
        .join(", ");
    let Some(m) = &search.map else {
        let why = match &search.unreachable {
            Some(e) => format!("none: {e}, so `inverse` and `forward` solve the model"),
            None => format!(
                "none: no polynomial of up to {} terms per arm met {:.0} nm (tried: {tried}), so \
                 `inverse` and `forward` solve the model",
                search.tried.iter().map(|c| c.terms).max().unwrap_or(0),
                set_point_map::SET_POINT_MAP_MAX_ERROR * 1e9
            ),
        };
        return Ok(MapView {
            found: false,
            terms: 0,
            inv_half_range: String::new(),
            weights: String::new(),
            degree: 0,
            rows: String::new(),
            max_error: String::new(),
            curvature: String::new(),
            summary: why,
            fitted_to,
            flexure_error,
            flexure_summary,
            value_body: String::new(),
            dual_body: String::new(),
            start_terms: 0,
            start_matrix: String::new(),
            start_degree: 0,
            start_rows: String::new(),
            start_max_error: String::new(),
            start_body: String::new(),
        });
    };
    let rows = crate::literals::pair_major(&m.coefficients, FLAT, list)?;
    let start_rows = crate::literals::pair_major(&m.start.coefficients, FLAT, list)?;
    let mut start_matrix = String::new();
    for row in &m.start.matrix {
        start_matrix.push_str(&format!("{FLAT}    [{}],\n", list(row)?));
    }
    let (start_body, n3) = crate::horner::value_body(&[1; 6], m.start.degree);
    if n3 != m.start.coefficients.len() {
        return Err(format!(
            "set-point map's start: the code reads {n3} coefficients of {}",
            m.start.coefficients.len()
        ));
    }
    let (value_body, n) = crate::horner::value_body(&m.weights, m.degree);
    let (dual_body, n2) = crate::horner::dual_body(&m.weights, m.degree);
    if n != m.coefficients.len() || n2 != n {
        return Err(format!(
            "set-point map: the code reads {n} coefficients of {}",
            m.coefficients.len()
        ));
    }
    Ok(MapView {
        found: true,
        terms: m.coefficients.len(),
        inv_half_range: list(&m.inv_half_range)?,
        weights: m
            .weights
            .iter()
            .map(|w| w.to_string())
            .collect::<Vec<_>>()
            .join(", "),
        degree: m.degree,
        rows,
        max_error: lit(m.max_error)?,
        curvature: lit(m.curvature)?,
        fitted_to,
        flexure_error,
        flexure_summary,
        summary: format!(
            "weighted degree {} (weights {:?} for x, y, z, a, b, c), {} terms per arm; against \
             the {} over {} check poses max {:.2} nm, RMS {:.3} nm (tried: {tried}); the \
             forward start of degree {} ({} terms) within {:.1e} of the box",
            m.degree,
            m.weights,
            m.coefficients.len(),
            match choice.source {
                MapSource::ImprovedModel => "model",
                MapSource::FlexureModel => "full flexure model (fitted to it)",
            },
            m.checks,
            m.max_error * 1e9,
            m.rms_error * 1e9,
            m.start.degree,
            m.start.coefficients.len(),
            m.start.max_error
        ),
        value_body,
        dual_body,
        start_terms: m.start.coefficients.len(),
        start_matrix,
        start_degree: m.start.degree,
        start_rows,
        start_max_error: lit(m.start.max_error)?,
        start_body,
    })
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

/// What every generated file is rendered from: the improved D-H model with the load
/// correction and the free mirror, everything fitted now, and its set-point map over
/// the workspace. Built once per regeneration and shared by the Rust crate and the C
/// interface.
pub struct Model {
    /// The model.
    pub nominal: Nominal,
    /// The set-point map, chosen and checked against the full flexure model.
    pub choice: Choice,
}

/// The [`Model`] of `geometry`.
///
/// `accept_error` (m) lets a design whose generated model misses the accuracy goal
/// against the full flexure model be written anyway, up to that error.
pub fn model(
    geometry: &Geometry,
    hash: u64,
    shown: &str,
    accept_error: Option<f64>,
) -> Result<Model, String> {
    let nominal = build(
        geometry,
        hash,
        ModelKind::ImprovedDhLoadFree,
        Constants::Fit,
        None,
        false,
    )
    .map_err(|e| format!("{shown}: {e}"))?;
    let choice =
        choice::choose(geometry, &nominal, accept_error).map_err(|e| format!("{shown}: {e}"))?;
    Ok(Model { nominal, choice })
}

/// The generated crate's `lib.rs` (before rustfmt) for `geometry` and its model built by
/// [`model`]; `shown` names the file in the header, `flag` is the `--geometry …` part of
/// the command that regenerates it.
pub fn render_model(
    geometry: &Geometry,
    model: &Model,
    shown: &str,
    flag: &str,
) -> Result<String, String> {
    template(geometry, model, shown, flag)?
        .render()
        .map_err(|e| format!("template: {e}"))
}

/// The names of the pivot-shift constants of arm `i`'s four hinges in chain order: its
/// own layout's, since an arm with its own `sequence` may use other hinges or axes
/// than arm 1.
fn hinge_constant_names(geometry: &Geometry, i: usize) -> Vec<String> {
    geometry
        .arm_layout(i)
        .hinges
        .iter()
        .map(|h| const_name(&h.name, axis_name(h.axis)))
        .collect()
}

fn template(
    geometry: &Geometry,
    model: &Model,
    shown: &str,
    flag: &str,
) -> Result<LibTemplate, String> {
    let nominal = &model.nominal;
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
    // kind k ≥ 1 of arm is `LOAD_CORRECTION_{k + 1}`
    let kind_name = |k: usize| {
        if k == 0 {
            "LOAD_CORRECTION".to_string()
        } else {
            format!("LOAD_CORRECTION_{}", k + 1)
        }
    };
    let mut arm_kind = [0usize; 6];
    for (k, kind) in load.kinds.iter().enumerate() {
        for &a in &kind.arms {
            if let Some(slot) = arm_kind.get_mut(a) {
                *slot = k;
            }
        }
    }
    let mut ls_kinds = vec![];
    for (k, kind) in load.kinds.iter().enumerate().skip(1) {
        let c = &kind.correction;
        let (arguments, scaled, variables) = variables_of(c);
        ls_kinds.push(KindView {
            const_name: kind_name(k),
            arms: arm_list(&kind.arms),
            arguments,
            scaled,
            variables,
            total_degree: total_degree(c),
            terms: c.terms(),
            samples: kind.samples,
            max_correction_nm: format!("{:.1}", kind.max_correction * 1e9),
            max_residual_nm: format!("{:.2}", kind.max_residual * 1e9),
            rms_residual_nm: format!("{:.2}", kind.rms_residual * 1e9),
            coefficients: rows(&c.coefficients, FLAT)?,
            degree: c.degree,
            inverse_scale: lit(c.inverse_scale)?,
        });
    }
    // arm 1's kind: the aggregate is its own when every arm is of that kind
    let (ls_samples, ls_max_correction, ls_max_residual, ls_rms_residual) = match load.kinds.first()
    {
        Some(k) if load.kinds.len() > 1 => {
            (k.samples, k.max_correction, k.max_residual, k.rms_residual)
        }
        _ => (
            load.samples,
            load.max_correction,
            load.max_residual,
            load.rms_residual,
        ),
    };
    let (ls_whose, ls_whose_header) = match load.kinds.first() {
        Some(k) if load.kinds.len() > 1 => {
            let arms = arm_list(&k.arms);
            (format!("arms {arms}"), format!(" of arms {arms}"))
        }
        _ => ("every arm".to_string(), String::new()),
    };
    let (ls_arguments, ls_scaled, ls_variables) = variables_of(ls);
    let mut arms = vec![];
    for (i, a) in nominal.manipulator.arms.iter().enumerate() {
        let slot_names = hinge_constant_names(geometry, i);
        arms.push(ArmView {
            base: list(&a.base).map_err(|e| format!("arm {}: {e}", i + 1))?,
            attach: list(&a.attach)?,
            frame: frame(&a.frame)?,
            base_frame: frame(&a.base_frame)?,
            lengths: list(&a.lengths)?,
            hinges: slot_names.join(", "),
            load_correction: kind_name(arm_kind[i]),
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
        ls_total_degree: total_degree(ls),
        ls_variables,
        ls_arguments,
        ls_scaled,
        ls_whose,
        ls_whose_header,
        ls_kinds,
        ls_terms: ls.terms(),
        ls_samples,
        ls_max_correction_nm: format!("{:.1}", ls_max_correction * 1e9),
        ls_max_residual_nm: format!("{:.2}", ls_max_residual * 1e9),
        ls_rms_residual_nm: format!("{:.2}", ls_rms_residual * 1e9),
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
        map: map_view(&model.choice)?,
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

#[cfg(test)]
mod tests {
    use super::{axis_name, hinge_constant_names};
    use flexfit_reference::geometry::Geometry;
    use std::path::Path;

    #[test]
    fn every_arm_names_its_own_hinges() {
        // arms 1–3 of this design have their base joint hinge(y) before hinge(x), arms 4–6
        // the reference order
        let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../tests/geometry/mixed-arms.toml");
        let g = Geometry::from_path(&path).unwrap();
        let names: Vec<Vec<String>> = (0..6).map(|i| hinge_constant_names(&g, i)).collect();
        for (i, n) in names.iter().enumerate() {
            let axes: Vec<&str> = g
                .arm_layout(i)
                .hinges
                .iter()
                .map(|h| axis_name(h.axis))
                .collect();
            let expect = if i < 3 {
                ["y", "x", "x", "y"]
            } else {
                ["x", "y", "x", "y"]
            };
            assert_eq!(axes, expect, "arm {}", i + 1);
            assert_eq!(names[if i < 3 { 0 } else { 3 }], *n, "arm {}", i + 1);
        }
        assert_ne!(names[0], names[3]);
    }
}
