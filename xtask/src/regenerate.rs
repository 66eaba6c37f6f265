//! geometry file → hinge sweeps and fits → askama template → `generated/src/lib.rs`.
//!
//! The output is deterministic (no time stamps, fixed order, rustfmt), written atomically
//! (a temporary file renamed over the old one only when everything succeeded).

use askama::Template;
use flexfit_fitter::hinge::fit::{HingeFit, ParityChoice, fit_geometry};
use flexfit_fitter::hinge::polynomial::Objective;
use flexfit_fitter::nominal::manipulator::{manipulator, shift};
use flexfit_kinematics::HingeShift;
use flexfit_reference::geometry::{Geometry, fnv1a64};
use std::path::Path;

struct HingeView {
    name: String,
    axis: String,
    const_name: String,
    degrees: String,
    max_error_nm: String,
    rms_nm: String,
    coefficients: Vec<String>,
    degree: usize,
    range_lo: String,
    range_hi: String,
}

struct ArmView {
    base: String,
    attach: String,
    frame: String,
    base_frame: String,
    lengths: String,
    hinges: String,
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
    range: String,
    max_error: String,
    hinges: Vec<HingeView>,
    arms: Vec<ArmView>,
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

/// A literal that parses back to exactly `v`.
fn lit(v: f64) -> Result<String, String> {
    if !v.is_finite() {
        return Err(format!("refusing to write the non-finite constant {v}"));
    }
    let s = format!("{v:?}");
    debug_assert_eq!(s.parse::<f64>().ok(), Some(v));
    Ok(s)
}

/// `v` rounded to 12 significant digits.
fn round12(v: f64) -> f64 {
    format!("{v:.11e}").parse().unwrap_or(v)
}

fn list(values: &[f64]) -> Result<String, String> {
    Ok(values
        .iter()
        .map(|v| lit(*v))
        .collect::<Result<Vec<_>, _>>()?
        .join(", "))
}

fn rounded(fit: &HingeFit) -> HingeFit {
    let mut f = fit.clone();
    for c in f.components.iter_mut() {
        for v in c.coefficients.iter_mut() {
            *v = round12(*v);
        }
    }
    f
}

fn const_name(fit: &HingeFit) -> String {
    let clean: String = fit
        .name
        .chars()
        .map(|c| {
            if c.is_ascii_alphanumeric() {
                c.to_ascii_uppercase()
            } else {
                '_'
            }
        })
        .collect();
    format!("HINGE_{}_{}", clean, fit.axis.to_ascii_uppercase())
}

fn hinge_view(fit: &HingeFit, hs: &HingeShift) -> Result<HingeView, String> {
    let coefficients = hs
        .coefficients
        .iter()
        .map(|c| list(c))
        .collect::<Result<Vec<_>, _>>()?;
    let rms = fit
        .components
        .iter()
        .fold(0.0f64, |a, c| a.max(c.rms_error));
    Ok(HingeView {
        name: fit.name.clone(),
        axis: fit.axis.clone(),
        const_name: const_name(fit),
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
fn constants_literal(c: &flexfit_kinematics::ArmConstants) -> Result<String, String> {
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

/// Renders the generated crate's `lib.rs` for `geometry` (read from `path`).
pub fn render(path: &Path, shown: &str, flag: &str) -> Result<String, String> {
    let bytes = std::fs::read(path)
        .map_err(|e| format!("{}: cannot read the geometry file: {e}", path.display()))?;
    let geometry = Geometry::from_path(path).map_err(|e| e.to_string())?;
    let fit = geometry.fit();
    let (_, raw) = fit_geometry(
        &geometry,
        Objective::L2,
        ParityChoice::Geometry,
        fit.max_error,
        false,
    )
    .map_err(|e| format!("{}: {e}", path.display()))?;
    let fits: Vec<HingeFit> = raw.iter().map(rounded).collect();
    let m = manipulator(&geometry, Some(&fits)).map_err(|e| e.to_string())?;
    // fitted against the model with the rounded pivot shifts, i.e. the crate's own
    // two independent series of reference analyses: one thread each
    let (load, free) = std::thread::scope(|s| {
        let free = s.spawn(|| flexfit_fitter::nominal::free_mirror::fit_geometry(&geometry));
        let load = flexfit_fitter::nominal::load_correction::fit_geometry(&geometry, &m);
        let free = free.join().unwrap_or(Err(
            flexfit_fitter::nominal::free_mirror::FreeMirrorError::Panicked,
        ));
        (load, free)
    });
    let load = load.map_err(|e| format!("{}: {e}", path.display()))?;
    let free = free.map_err(|e| format!("{}: {e}", path.display()))?;
    let mut fm = free.mirror;
    for c in fm.coefficients.iter_mut().flatten() {
        *c = round12(*c);
    }
    for v in fm.inverse_scale.iter_mut() {
        *v = round12(*v);
    }
    let mut ls = load.shift;
    for c in ls.coefficients.iter_mut() {
        *c = round12(*c);
    }
    ls.inverse_scale = round12(ls.inverse_scale);
    let mut hinges = vec![];
    for f in &fits {
        hinges.push(hinge_view(f, &shift(f).map_err(|e| e.to_string())?)?);
    }
    let mut arms = vec![];
    for (i, a) in m.arms.iter().enumerate() {
        let slot_names: Vec<String> = geometry
            .arm_hinges()
            .iter()
            .map(|h| {
                let f = fits
                    .iter()
                    .find(|f| {
                        f.name == h.name
                            && f.axis == flexfit_fitter::hinge::sweep::axis_name(h.axis)
                    })
                    .expect("every hinge was fitted");
                const_name(f)
            })
            .collect();
        let frame = |f: &[[f64; 3]; 3]| -> Result<String, String> {
            Ok(f.iter()
                .map(|c| list(c).map(|s| format!("[{s}]")))
                .collect::<Result<Vec<_>, _>>()?
                .join(", "))
        };
        arms.push(ArmView {
            base: list(&a.base).map_err(|e| format!("arm {}: {e}", i + 1))?,
            attach: list(&a.attach)?,
            frame: frame(&a.frame)?,
            base_frame: frame(&a.base_frame)?,
            lengths: list(&a.lengths)?,
            hinges: slot_names.join(", "),
        });
    }
    let max_error = fits.iter().fold(0.0f64, |a, f| a.max(f.max_error));
    let arm_constants = flexfit_kinematics::Prepared::new(&m)
        .arms
        .iter()
        .map(constants_literal)
        .collect::<Result<Vec<_>, _>>()?;
    let t = LibTemplate {
        geometry_flag: flag.to_string(),
        geometry_name: shown.to_string(),
        geometry_hash: format!("0x{:016x}", fnv1a64(&bytes)),
        objective: "least squares (L2), ε(0) = 0, parity from the hinge's symmetry".into(),
        points: fit.points,
        range_deg: format!("{:.3}", fit.range.to_degrees()),
        required_nm: format!("{:.3}", fit.max_error * 1e9),
        range: lit(fit.range)?,
        max_error: lit(max_error)?,
        hinges,
        arms,
        ls_degree: ls.degree,
        ls_terms: ls.terms(),
        ls_samples: load.samples,
        ls_max_correction_nm: format!("{:.1}", load.max_correction * 1e9),
        ls_max_residual_nm: format!("{:.2}", load.max_residual * 1e9),
        ls_rms_residual_nm: format!("{:.2}", load.rms_residual * 1e9),
        ls_coefficients: list(&ls.coefficients)?,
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
            .map(|c| list(c))
            .collect::<Result<Vec<_>, _>>()?,
        fm_inverse_scale: list(&fm.inverse_scale)?,
        arm_constants,
    };
    t.render().map_err(|e| format!("template: {e}"))
}

fn rustfmt(path: &Path) -> Result<(), String> {
    let status = std::process::Command::new("rustfmt")
        .args(["--edition", "2024"])
        .arg(path)
        .status()
        .map_err(|e| {
            format!("cannot run rustfmt (install it with `rustup component add rustfmt`): {e}")
        })?;
    if status.success() {
        Ok(())
    } else {
        Err(format!("rustfmt failed on {}", path.display()))
    }
}

/// Regenerates (or with `check` verifies) `generated/src/lib.rs`.
pub fn run(geometry: Option<&Path>, check: bool) -> Result<String, String> {
    let root = crate::root();
    let (path, shown, flag) = match geometry {
        None => (
            root.join("geometry/reference.toml"),
            "geometry/reference.toml".to_string(),
            String::new(),
        ),
        Some(p) => {
            let shown = p.display().to_string();
            (
                p.to_path_buf(),
                shown.clone(),
                format!(" --geometry {shown}"),
            )
        }
    };
    let text = render(&path, &shown, &flag)?;
    let target = root.join("generated/src/lib.rs");
    let tmp = root.join("generated/src/.lib.rs.tmp");
    std::fs::write(&tmp, text).map_err(|e| format!("{}: {e}", tmp.display()))?;
    if let Err(e) = rustfmt(&tmp) {
        let _ = std::fs::remove_file(&tmp);
        return Err(e);
    }
    if check {
        let new = std::fs::read(&tmp).map_err(|e| format!("{}: {e}", tmp.display()))?;
        let _ = std::fs::remove_file(&tmp);
        let old = std::fs::read(&target).unwrap_or_default();
        if new == old {
            Ok(format!("{} is up to date with {shown}", target.display()))
        } else {
            Err(format!(
                "{} differs from what {shown} generates: run `cargo xtask regenerate{flag}` and commit the result",
                target.display()
            ))
        }
    } else {
        std::fs::rename(&tmp, &target)
            .map_err(|e| format!("cannot replace {}: {e}", target.display()))?;
        Ok(format!("wrote {} from {shown}", target.display()))
    }
}
