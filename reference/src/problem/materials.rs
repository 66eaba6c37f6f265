//! The `[[material]]` and `[[section]]` tables.

use std::collections::BTreeMap;

use toml::Spanned;

use super::context::{Ctx, entries};
use super::raw::{RawMaterial, RawSection};
use super::{MAX_COORDINATE, ProblemError};
use crate::section::{Material, Section};

/// A section with its material and outer fibre.
pub(super) struct Sec {
    pub(super) section: Section,
    pub(super) material: Material,
    /// Half-extents along local y and z, m.
    pub(super) half_extent: (f64, f64),
}

/// The materials by name.
pub(super) fn materials(
    ctx: &Ctx<'_>,
    raw: &[Spanned<RawMaterial>],
) -> Result<BTreeMap<String, Material>, ProblemError> {
    let mut materials: BTreeMap<String, Material> = BTreeMap::new();
    for (i, span, m) in entries(raw) {
        let key = |k: &str| format!("material[{i}].{k}");
        if !(m.e.is_finite() && m.e > 0.0) {
            return Err(ctx.err(
                span,
                key("E"),
                format!("Young's modulus must be positive and finite, got {}", m.e),
            ));
        }
        let g = match (m.nu, m.g) {
            (Some(nu), None) => {
                if !(nu.is_finite() && nu > -1.0 && nu < 0.5) {
                    return Err(ctx.err(
                        span,
                        key("nu"),
                        format!("Poisson's ratio must lie in (-1, 0.5), got {nu}"),
                    ));
                }
                Material::from_poisson(m.e, nu).shear_modulus
            }
            (None, Some(g)) => {
                if !(g.is_finite() && g > 0.0) {
                    return Err(ctx.err(
                        span,
                        key("G"),
                        format!("shear modulus must be positive and finite, got {g}"),
                    ));
                }
                g
            }
            (Some(_), Some(_)) => {
                return Err(ctx.err(span, key("G"), "give either nu or G, not both"));
            }
            (None, None) => {
                return Err(ctx.err(
                    span,
                    key("nu"),
                    "missing: give nu (Poisson's ratio) or G (shear modulus)",
                ));
            }
        };
        let material = Material {
            youngs_modulus: m.e,
            shear_modulus: g,
        };
        insert_once(&mut materials, &m.name, material, "material")
            .map_err(|message| ctx.err(span, key("name"), message))?;
    }
    Ok(materials)
}

/// The sections by name, each with its material.
pub(super) fn sections(
    ctx: &Ctx<'_>,
    raw: &[Spanned<RawSection>],
    materials: &BTreeMap<String, Material>,
) -> Result<BTreeMap<String, Sec>, ProblemError> {
    let mut sections: BTreeMap<String, Sec> = BTreeMap::new();
    for (i, span, s) in entries(raw) {
        let key = |k: &str| format!("section[{i}].{k}");
        let Some(material) = materials.get(s.material.get_ref()) else {
            let known: Vec<&str> = materials.keys().map(|k| k.as_str()).collect();
            return Err(ctx.err(
                Some(s.material.span()),
                key("material"),
                format!(
                    "no material named '{}' (defined: {})",
                    s.material.get_ref(),
                    known.join(", ")
                ),
            ));
        };
        let check = |name: &str, v: f64| -> Result<f64, ProblemError> {
            if v.is_finite() && v > 0.0 {
                Ok(v)
            } else {
                Err(ctx.err(
                    span.clone(),
                    key(name),
                    format!("must be positive and finite, got {v}"),
                ))
            }
        };
        let dimension = |name: &str, v: f64| -> Result<f64, ProblemError> {
            let v = check(name, v)?;
            if v > MAX_COORDINATE {
                return Err(ctx.err(
                    span.clone(),
                    key(name),
                    format!("must be at most {MAX_COORDINATE:e} m (MAX_COORDINATE), got {v}"),
                ));
            }
            Ok(v)
        };
        let (section, half_extent) = match (s.width, s.thickness, s.a, s.iy, s.iz, s.j) {
            (Some(w), Some(t), None, None, None, None) => {
                let w = dimension("width", w)?;
                let t = dimension("thickness", t)?;
                (Section::rectangle(w, t), (0.5 * w, 0.5 * t))
            }
            (None, None, Some(a), Some(iy), Some(iz), Some(j)) => {
                let a = check("A", a)?;
                let iy = check("Iy", iy)?;
                let iz = check("Iz", iz)?;
                let j = check("J", j)?;
                // outer fibre of an explicit section: that of the equivalent rectangle
                let t = (12.0 * iy / a).sqrt();
                let w = (12.0 * iz / a).sqrt();
                (Section { area: a, iy, iz, j }, (0.5 * w, 0.5 * t))
            }
            _ => {
                return Err(ctx.err(
                    span,
                    key("width"),
                    "give either width and thickness (a rectangle) or all of A, Iy, Iz and J",
                ));
            }
        };
        let sec = Sec {
            section,
            material: *material,
            half_extent,
        };
        insert_once(&mut sections, &s.name, sec, "section")
            .map_err(|message| ctx.err(span, key("name"), message))?;
    }
    Ok(sections)
}

/// Adds `value` as the `what` named `name`, or says that a second one is defined.
fn insert_once<T>(
    map: &mut BTreeMap<String, T>,
    name: &str,
    value: T,
    what: &str,
) -> Result<(), String> {
    match map.insert(name.to_owned(), value) {
        None => Ok(()),
        Some(_) => Err(format!("{what} '{name}' is defined twice")),
    }
}
