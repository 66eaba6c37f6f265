//! The value checks of a geometry: every failure names the key path it is about, which
//! [`super::keypath`] turns into a line and column of the file.

use super::keypath::Seg;
use super::layout::{ArmLayout, arm_layout};
use super::placement::{check_arm, empty_placement};
use super::spec::{
    FitSpec, GeometrySpec, HingeSpec, MaterialSpec, MeasurementSpec, TorsionLinkSpec, WorkspaceSpec,
};
use super::{
    ARM_COUNT, Geometry, MAX_FIT_DEGREE_CAP, MAX_FIT_POINTS, MAX_LENGTH, MAX_YOUNGS_MODULUS,
    MIN_LENGTH,
};

impl Geometry {
    /// Checks `spec` and derives the placements: the checks listed on
    /// [`Geometry::new`], stopping at the first failure.
    pub(super) fn validate(spec: GeometrySpec) -> Result<Geometry, Issue> {
        check_material(&spec.material, &["material"])?;
        for (name, h) in &spec.hinge {
            check_hinge(name, h)?;
        }
        check_torsion(&spec.torsion_link)?;
        let shared = arm_layout(
            &spec,
            &spec.arm.sequence,
            &keys(&["arm", "sequence"]),
            "[arm] sequence",
        )?;
        if spec.arms.len() != ARM_COUNT {
            let fewer = if spec.arms.len() < ARM_COUNT {
                "; a mechanism with fewer arms has fewer than six DOF (a tip-tilt-piston mount, a planar stage), which is not supported yet"
            } else {
                ""
            };
            return Err(issue(
                &[Seg::key("arms")],
                format!(
                    "expected exactly {ARM_COUNT} [[arms]] entries, found {}{fewer}",
                    spec.arms.len()
                ),
            ));
        }
        let mut layouts: Vec<ArmLayout> = Vec::with_capacity(ARM_COUNT);
        for (i, a) in spec.arms.iter().enumerate() {
            layouts.push(match &a.sequence {
                None => shared.clone(),
                Some(seq) => arm_layout(
                    &spec,
                    seq,
                    &[Seg::key("arms"), Seg::Index(i), Seg::key("sequence")],
                    &format!("arm {}", i + 1),
                )?,
            });
        }
        check_hinges_used(&spec, &layouts)?;
        let mut arms = [empty_placement(); ARM_COUNT];
        for (i, (a, out)) in spec.arms.iter().zip(arms.iter_mut()).enumerate() {
            *out = check_arm(i, a, layouts[i].length)?;
        }
        let Ok(layouts) = <[ArmLayout; ARM_COUNT]>::try_from(layouts) else {
            return Err(issue(&[Seg::key("arms")], "internal: arm count".to_owned()));
        };
        check_workspace(&spec.workspace)?;
        check_fit(&spec.fit)?;
        if let Some(m) = &spec.measurement {
            check_measurement(m)?;
        }
        if let Some(m) = &spec.mirror {
            super::mirror::check_mirror(m)?;
        }
        Ok(Geometry {
            spec,
            layouts,
            arms,
        })
    }
}

/// Every `[hinge.<name>]` type must be used by some arm.
fn check_hinges_used(spec: &GeometrySpec, layouts: &[ArmLayout]) -> Result<(), Issue> {
    for name in spec.hinge.keys() {
        if !layouts
            .iter()
            .any(|l| l.hinges.iter().any(|h| &h.name == name))
        {
            return Err(issue(
                &[Seg::key("hinge"), Seg::key(name)],
                format!(
                    "hinge type `{name}` is not used by [arm] sequence or any [[arms]] sequence; remove it"
                ),
            ));
        }
    }
    Ok(())
}

/// A validation failure: where (key path) and what.
pub(super) struct Issue {
    pub(super) path: Vec<Seg>,
    pub(super) message: String,
}

pub(super) fn issue(path: &[Seg], message: String) -> Issue {
    Issue {
        path: path.to_vec(),
        message,
    }
}

pub(super) fn sub(path: &[Seg], key: &str) -> Vec<Seg> {
    let mut p = path.to_vec();
    p.push(Seg::key(key));
    p
}

pub(super) fn keys(path: &[&str]) -> Vec<Seg> {
    path.iter().map(|k| Seg::key(k)).collect()
}

/// `v` must be finite and > 0.
pub(super) fn positive(path: &[Seg], v: f64, what: &str) -> Result<(), Issue> {
    if v.is_finite() && v > 0.0 {
        Ok(())
    } else {
        Err(issue(
            path,
            format!("{what} must be finite and > 0, got {v:?}"),
        ))
    }
}

/// `v` must be finite and ≥ 0.
pub(super) fn non_negative(path: &[Seg], v: f64, what: &str) -> Result<(), Issue> {
    if v.is_finite() && v >= 0.0 {
        Ok(())
    } else {
        Err(issue(
            path,
            format!("{what} must be finite and >= 0, got {v:?}"),
        ))
    }
}

/// `v` must be finite and in [[`MIN_LENGTH`], [`MAX_LENGTH`]] raised to `power` (1 for a
/// length, 2 for an area, 4 for a second moment); `unit` names its unit.
pub(super) fn size(path: &[Seg], v: f64, what: &str, power: i32, unit: &str) -> Result<(), Issue> {
    positive(path, v, what)?;
    let (low, high) = (MIN_LENGTH.powi(power), MAX_LENGTH.powi(power));
    if v > high {
        let bound = if power == 1 {
            "MAX_LENGTH".to_owned()
        } else {
            format!("MAX_LENGTH^{power}")
        };
        return Err(issue(
            path,
            format!(
                "{what} must be at most {high:e} {unit} ({bound}; the parts of a flexure manipulator are far smaller, and a larger value swamps the others in sums along the arm), got {v:?}"
            ),
        ));
    }
    if v < low {
        let bound = if power == 1 {
            "MIN_LENGTH".to_owned()
        } else {
            format!("MIN_LENGTH^{power}")
        };
        return Err(issue(
            path,
            format!(
                "{what} must be at least {low:e} {unit} ({bound}; a thinner or smaller part is not a machined flexure, and the solver cannot resolve its stiffness against the others), got {v:?}"
            ),
        ));
    }
    Ok(())
}

/// A length of `size` with the unit m.
pub(super) fn length(path: &[Seg], v: f64, what: &str) -> Result<(), Issue> {
    size(path, v, what, 1, "m")
}

/// `v` must be finite with |v| ≤ [`MAX_LENGTH`] (a coordinate or offset, m).
pub(super) fn coordinate(path: &[Seg], v: f64, what: &str) -> Result<(), Issue> {
    finite(path, v, what)?;
    if v.abs() > MAX_LENGTH {
        return Err(issue(
            path,
            format!(
                "{what} must be at most {MAX_LENGTH} m in magnitude (MAX_LENGTH; a flexure manipulator is far smaller), got {v:?}"
            ),
        ));
    }
    Ok(())
}

/// Every component of `v` a [`coordinate`].
pub(super) fn coordinate3(path: &[Seg], v: &[f64; 3], what: &str) -> Result<(), Issue> {
    finite3(path, v, what)?;
    if let Some(c) = v.iter().find(|c| c.abs() > MAX_LENGTH) {
        return Err(issue(
            path,
            format!(
                "{what} must have components of at most {MAX_LENGTH} m in magnitude (MAX_LENGTH; a flexure manipulator is far smaller), got {c:?} in {v:?}"
            ),
        ));
    }
    Ok(())
}

pub(super) fn finite(path: &[Seg], v: f64, what: &str) -> Result<(), Issue> {
    if v.is_finite() {
        Ok(())
    } else {
        Err(issue(path, format!("{what} must be finite, got {v:?}")))
    }
}

pub(super) fn finite3(path: &[Seg], v: &[f64; 3], what: &str) -> Result<(), Issue> {
    if v.iter().all(|c| c.is_finite()) {
        Ok(())
    } else {
        Err(issue(
            path,
            format!("{what} must have finite components, got {v:?}"),
        ))
    }
}

pub(super) fn check_material(m: &MaterialSpec, at: &[&str]) -> Result<(), Issue> {
    let at = keys(at);
    positive(
        &sub(&at, "youngs_modulus"),
        m.youngs_modulus,
        "Young's modulus (Pa)",
    )?;
    if m.youngs_modulus > MAX_YOUNGS_MODULUS {
        return Err(issue(
            &sub(&at, "youngs_modulus"),
            format!(
                "Young's modulus must be at most {MAX_YOUNGS_MODULUS:e} Pa (MAX_YOUNGS_MODULUS; diamond has 1.2e12 Pa), got {:?}",
                m.youngs_modulus
            ),
        ));
    }
    let nu = m.poisson_ratio;
    if !(nu > -1.0 && nu < 0.5) {
        return Err(issue(
            &sub(&at, "poisson_ratio"),
            format!("Poisson's ratio must lie in (-1, 0.5), got {nu:?}"),
        ));
    }
    if let Some(rho) = m.density {
        positive(&sub(&at, "density"), rho, "density (kg/m^3)")?;
    }
    if let Some(s) = m.allowable_stress {
        positive(&sub(&at, "allowable_stress"), s, "allowable stress (Pa)")?;
    }
    Ok(())
}

pub(super) fn check_hinge(name: &str, h: &HingeSpec) -> Result<(), Issue> {
    let at = [Seg::key("hinge"), Seg::key(name)];
    for (key, v) in [
        ("height", Some(h.height)),
        ("thickness", Some(h.thickness)),
        ("centre_width", h.centre_width),
        ("outer_width", h.outer_width),
        ("width", h.width),
    ] {
        if let Some(v) = v {
            length(&sub(&at, key), v, "length (m)")?;
        }
    }
    let angle = h.crossing_angle_deg;
    if !(angle > 0.0 && angle < 180.0) {
        return Err(issue(
            &sub(&at, "crossing_angle_deg"),
            format!("crossing angle must lie in (0, 180) degrees, got {angle:?}"),
        ));
    }
    let f = h.crossing_fraction;
    if !(f > 0.0 && f < 1.0) {
        return Err(issue(
            &sub(&at, "crossing_fraction"),
            format!(
                "crossing fraction must lie in (0, 1) (the crossing point must lie between the clamps), got {f:?}"
            ),
        ));
    }
    if !(h.gap.is_finite() && h.gap > 0.0) {
        return Err(issue(
            &sub(&at, "gap"),
            format!(
                "gap must be finite and > 0, got {:?}: the centre leaf and the outer leaves would intersect where the diagonals cross",
                h.gap
            ),
        ));
    }
    if h.gap < h.thickness {
        return Err(issue(
            &sub(&at, "gap"),
            format!(
                "gap {:?} m is smaller than the leaf thickness {:?} m: neighbouring leaves would touch under the small out-of-plane deflections the model ignores, and such a slot cannot be cut",
                h.gap, h.thickness
            ),
        ));
    }
    length(&sub(&at, "gap"), h.gap, "gap (m)")?;
    // the keys of the hinge's type: present, absent, and wider than the leaf is thick
    crate::hinge::check_keys(h).map_err(|k| issue(&sub(&at, k.key), k.message))?;
    let length = h.leaf_length();
    if !(length.is_finite() && h.thickness <= 0.1 * length) {
        return Err(issue(
            &sub(&at, "thickness"),
            format!(
                "leaf thickness {:?} m exceeds a tenth of the leaf length {:?} m: the slender-beam model does not apply",
                h.thickness, length
            ),
        ));
    }
    if let Some(m) = &h.material {
        check_material(m, &["hinge", name, "material"])?;
    }
    Ok(())
}

pub(super) fn check_torsion(t: &TorsionLinkSpec) -> Result<(), Issue> {
    let at = keys(&["torsion_link"]);
    length(&sub(&at, "length"), t.length, "length (m)")?;
    size(&sub(&at, "area"), t.area, "section area (m^2)", 2, "m^2")?;
    size(
        &sub(&at, "iy"),
        t.iy,
        "second moment of area (m^4)",
        4,
        "m^4",
    )?;
    size(
        &sub(&at, "iz"),
        t.iz,
        "second moment of area (m^4)",
        4,
        "m^4",
    )?;
    size(&sub(&at, "j"), t.j, "torsion constant (m^4)", 4, "m^4")?;
    if let Some(w) = t.torsion_modulus {
        size(
            &sub(&at, "torsion_modulus"),
            w,
            "torsion modulus (m^3)",
            3,
            "m^3",
        )?;
    }
    if let Some(m) = &t.material {
        check_material(m, &["torsion_link", "material"])?;
    }
    Ok(())
}

pub(super) fn check_workspace(w: &WorkspaceSpec) -> Result<(), Issue> {
    let at = keys(&["workspace"]);
    for (key, v, unit) in [
        ("x", w.x, "m"),
        ("y", w.y, "m"),
        ("z", w.z, "m"),
        ("a", w.a, "rad"),
        ("b", w.b, "rad"),
        ("c", w.c, "rad"),
    ] {
        let what = format!("workspace half-range ({unit})");
        positive(&sub(&at, key), v, &what)?;
        if unit == "m" {
            coordinate(&sub(&at, key), v, &what)?;
        }
    }
    Ok(())
}

pub(super) fn check_fit(f: &FitSpec) -> Result<(), Issue> {
    let at = keys(&["fit"]);
    let r = f.range;
    if !(r > 0.0 && r < std::f64::consts::FRAC_PI_2) {
        return Err(issue(
            &sub(&at, "range"),
            format!("fit range must lie in (0, pi/2) rad, got {r:?}"),
        ));
    }
    if f.points > MAX_FIT_POINTS {
        return Err(issue(
            &sub(&at, "points"),
            format!(
                "points must be at most {MAX_FIT_POINTS} (MAX_FIT_POINTS, the bound of `flexfit hinge --points`: each point is a solve of the hinge), got {}",
                f.points
            ),
        ));
    }
    if f.points < 3 || f.points.is_multiple_of(2) {
        return Err(issue(
            &sub(&at, "points"),
            format!(
                "points must be odd and >= 3 (theta = 0 must be a sample of the symmetric grid), got {}",
                f.points
            ),
        ));
    }
    positive(&sub(&at, "max_error"), f.max_error, "max_error (m)")?;
    if f.max_degree == 0 || f.max_degree > MAX_FIT_DEGREE_CAP || f.max_degree >= f.points {
        return Err(issue(
            &sub(&at, "max_degree"),
            format!(
                "max_degree must lie in 1..={MAX_FIT_DEGREE_CAP} and be below points ({}), got {}",
                f.points, f.max_degree
            ),
        ));
    }
    Ok(())
}

pub(super) fn check_measurement(m: &MeasurementSpec) -> Result<(), Issue> {
    let at = keys(&["measurement"]);
    coordinate3(
        &sub(&at, "laser_offset"),
        &m.laser_offset,
        "laser offset (m)",
    )?;
    positive(&sub(&at, "l1"), m.l1, "path length l1 (m)")?;
    coordinate(&sub(&at, "l1"), m.l1, "path length l1 (m)")?;
    positive(&sub(&at, "l2"), m.l2, "path length l2 (m)")?;
    coordinate(&sub(&at, "l2"), m.l2, "path length l2 (m)")?;
    if m.l2 <= m.l1 {
        return Err(issue(
            &sub(&at, "l2"),
            format!(
                "l2 must exceed l1 (the angles follow from the spot difference over l2 - l1), got l1 = {:?}, l2 = {:?}",
                m.l1, m.l2
            ),
        ));
    }
    finite(&sub(&at, "phi_z1"), m.phi_z1, "phi_z1 (rad)")?;
    finite(&sub(&at, "phi_z2"), m.phi_z2, "phi_z2 (rad)")?;
    positive(
        &sub(&at, "psd_half_size"),
        m.psd_half_size,
        "PSD half-size (m)",
    )?;
    coordinate(
        &sub(&at, "psd_half_size"),
        m.psd_half_size,
        "PSD half-size (m)",
    )?;
    for (key, v, what) in [
        ("noise_psd1", m.noise_psd1, "noise (m)"),
        ("noise_psd2", m.noise_psd2, "noise (m)"),
        (
            "encoder_resolution",
            m.encoder_resolution,
            "encoder resolution (m)",
        ),
    ] {
        non_negative(&sub(&at, key), v, what)?;
        coordinate(&sub(&at, key), v, what)?;
    }
    Ok(())
}
