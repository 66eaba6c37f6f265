//! Materials and beam cross-sections.

use serde::{Deserialize, Serialize};

/// A linear elastic isotropic material.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Material {
    /// Young's modulus E, Pa.
    pub youngs_modulus: f64,
    /// Shear modulus G, Pa.
    pub shear_modulus: f64,
}

impl Material {
    /// A material from E (Pa) and Poisson's ratio ν (dimensionless): G = E / (2 (1 + ν)).
    pub fn from_poisson(youngs_modulus: f64, poisson: f64) -> Self {
        Material {
            youngs_modulus,
            shear_modulus: youngs_modulus / (2.0 * (1.0 + poisson)),
        }
    }
}

/// Section properties of a straight beam in its local frame
/// (local x along the beam axis, y and z the principal axes of the section).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Section {
    /// Area A, m².
    pub area: f64,
    /// Second moment of area about local y, Iy = ∫ z² dA, m⁴ (bending in the x–z plane).
    pub iy: f64,
    /// Second moment of area about local z, Iz = ∫ y² dA, m⁴ (bending in the x–y plane).
    pub iz: f64,
    /// Torsion constant J, m⁴.
    pub j: f64,
}

impl Section {
    /// A solid rectangle: `width` along local y, `thickness` along local z (both m).
    /// J uses the exact series of Saint-Venant torsion of a rectangle.
    pub fn rectangle(width: f64, thickness: f64) -> Self {
        Section {
            area: width * thickness,
            iy: width * thickness.powi(3) / 12.0,
            iz: thickness * width.powi(3) / 12.0,
            j: rectangle_torsion_constant(width, thickness),
        }
    }
}

/// Saint-Venant torsion constant of a solid rectangle b × t, m⁴:
/// J = b t³/3 · [1 − (192/π⁵)(t/b) Σ_{n odd} tanh(nπb/2t)/n⁵] with b ≥ t.
/// The series converges like n⁻⁵; it is summed until the terms no longer change the sum.
pub fn rectangle_torsion_constant(width: f64, thickness: f64) -> f64 {
    let (b, t) = if width >= thickness {
        (width, thickness)
    } else {
        (thickness, width)
    };
    let pi = std::f64::consts::PI;
    let mut sum = 0.0;
    let mut n = 1.0_f64;
    loop {
        let term = (n * pi * b / (2.0 * t)).tanh() / n.powi(5);
        let next = sum + term;
        if next == sum || n > 1.0e4 {
            break;
        }
        sum = next;
        n += 2.0;
    }
    b * t.powi(3) / 3.0 * (1.0 - 192.0 / pi.powi(5) * (t / b) * sum)
}

/// Stiffnesses of a member: what the rod equations need, in SI units.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Stiffness {
    /// Axial stiffness EA, N.
    pub ea: f64,
    /// Torsional stiffness GJ, N m².
    pub gj: f64,
    /// Bending stiffness about local y, E Iy, N m².
    pub eiy: f64,
    /// Bending stiffness about local z, E Iz, N m².
    pub eiz: f64,
}

impl Stiffness {
    /// The stiffnesses of `section` made of `material`.
    pub fn new(material: &Material, section: &Section) -> Self {
        Stiffness {
            ea: material.youngs_modulus * section.area,
            gj: material.shear_modulus * section.j,
            eiy: material.youngs_modulus * section.iy,
            eiz: material.youngs_modulus * section.iz,
        }
    }

    /// The smaller bending stiffness, N m²: the scale of the member's forces.
    pub fn min_bending(&self) -> f64 {
        self.eiy.min(self.eiz)
    }
}
