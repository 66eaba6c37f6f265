//! The serde image of a problem file: plain data with spans, checked by the table
//! readers of the parent module.

use serde::Deserialize;
use toml::Spanned;

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct RawProblem {
    #[serde(default)]
    pub(super) material: Vec<Spanned<RawMaterial>>,
    #[serde(default)]
    pub(super) section: Vec<Spanned<RawSection>>,
    #[serde(default)]
    pub(super) member: Vec<Spanned<RawMember>>,
    #[serde(default)]
    pub(super) rigid_body: Vec<Spanned<RawRigidBody>>,
    #[serde(default)]
    pub(super) support: Vec<Spanned<RawSupport>>,
    #[serde(default)]
    pub(super) prescribed: Vec<Spanned<RawPrescribed>>,
    #[serde(default)]
    pub(super) load: Vec<Spanned<RawLoad>>,
    pub(super) solver: Option<Spanned<RawSolver>>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct RawMaterial {
    pub(super) name: String,
    #[serde(rename = "E")]
    pub(super) e: f64,
    pub(super) nu: Option<f64>,
    #[serde(rename = "G")]
    pub(super) g: Option<f64>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct RawSection {
    pub(super) name: String,
    pub(super) material: Spanned<String>,
    pub(super) width: Option<f64>,
    pub(super) thickness: Option<f64>,
    #[serde(rename = "A")]
    pub(super) a: Option<f64>,
    #[serde(rename = "Iy")]
    pub(super) iy: Option<f64>,
    #[serde(rename = "Iz")]
    pub(super) iz: Option<f64>,
    #[serde(rename = "J")]
    pub(super) j: Option<f64>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct RawMember {
    pub(super) from: Spanned<[f64; 3]>,
    pub(super) to: Spanned<[f64; 3]>,
    pub(super) section: Spanned<String>,
    pub(super) z: Spanned<[f64; 3]>,
    pub(super) elements: Option<Spanned<usize>>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct RawRigidBody {
    pub(super) nodes: Vec<[f64; 3]>,
}

#[derive(Debug, Deserialize)]
#[serde(untagged)]
pub(super) enum RawFix {
    Word(String),
    List(Vec<String>),
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct RawSupport {
    pub(super) at: [f64; 3],
    pub(super) fix: RawFix,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct RawPrescribed {
    pub(super) at: [f64; 3],
    pub(super) displacement: Option<[f64; 3]>,
    pub(super) rotation: Option<[f64; 3]>,
    pub(super) dofs: Option<Vec<String>>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct RawLoad {
    pub(super) at: [f64; 3],
    #[serde(default)]
    pub(super) force: [f64; 3],
    #[serde(default)]
    pub(super) moment: [f64; 3],
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct RawSolver {
    pub(super) steps: Option<usize>,
    pub(super) tolerance: Option<f64>,
    pub(super) max_iterations: Option<usize>,
}
