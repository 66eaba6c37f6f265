//! Parameters that alias others to first order: a parameter of the measurement set-up
//! or of the actuators' play whose effect on the measurements a combination of the
//! manipulator's and the set-up's geometric parameters (Δz, Δl, Δφz, mountings)
//! reproduces, so that the poses see only their combination. Examples: a set-up offset
//! along x against a combination of the actuator offsets Δz (both shift the measured
//! pose by about a constant), the set-up's rotation about z against equal PSD rotations
//! Δφz1 = Δφz2, the lost motion of an arm approached from one side only against its Δz.
//!
//! Each such parameter's column of W Φ D is regressed on the columns of the others
//! (least squares by SVD, minimum norm where those are themselves rank deficient); the
//! fraction of its effect the regression leaves, ρ = ‖W Φ_j − W Φ_o x‖ / ‖W Φ_j‖, says
//! how well it is told apart. ρ below [`ALIAS_RESIDUAL`] is an alias.

use super::{
    CalibrationError, Combination, Decomposition, ErrorId, ErrorKind, GeometricErrors,
    Identification, Selection, Weights,
};
use faer::Mat;
use serde::Serialize;

/// A parameter whose effect the others reproduce to within this fraction (ρ) aliases
/// them: what the poses see of it apart from them is a twentieth of its effect, which
/// the noise swamps for errors of the expected size.
pub const ALIAS_RESIDUAL: f64 = 0.05;

/// A component smaller than this fraction of the largest (in units of each parameter's
/// expected error) is left out of an alias.
const NEGLIGIBLE: f64 = 0.05;

/// One parameter aliasing a combination of others.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Alias {
    /// The parameter that aliases the others.
    pub parameter: String,
    /// The others, each with the change (SI units) that, together, looks like a change
    /// of `parameter` by its expected error; sorted by decreasing size in units of each
    /// one's expected error.
    pub aliases: Vec<(String, f64)>,
    /// ρ: the fraction of its effect on the weighted measurements they leave.
    pub residual: f64,
}

impl Alias {
    /// The alias in words, components in units of each parameter's expected error:
    /// "setup_rz aliases +1.00·dphiz1 +1.00·dphiz2 … (ρ = 1.2e-3): …".
    pub fn text(&self, selection: &Selection) -> String {
        let parts: Vec<String> = self
            .aliases
            .iter()
            .map(|(n, c)| {
                let r = c / expected(selection, n);
                format!("{}{:.2}·{n}", if r < 0.0 { "−" } else { "+" }, r.abs())
            })
            .collect();
        format!(
            "{} aliases {} to first order (they leave ρ = {:.1e} of its effect): the poses \
             see only their combination, so these estimates are not the true values one by \
             one (a change of {} by its expected error looks like these changes, in units \
             of each one's expected error)",
            self.parameter,
            if parts.is_empty() {
                "nothing: the poses do not see it".to_string()
            } else {
                parts.join(" ")
            },
            self.residual,
            self.parameter
        )
    }
}

fn expected(selection: &Selection, name: &str) -> f64 {
    selection
        .0
        .iter()
        .find(|id| id.name() == name)
        .map_or(1.0, ErrorId::expected)
}

/// Whether `id` is one of the parameters checked for aliasing: the set-up frame's, the
/// PSD scales and the lost motions.
pub fn may_alias(id: ErrorId) -> bool {
    matches!(
        id.kind(),
        ErrorKind::SetupShift | ErrorKind::SetupRotation | ErrorKind::Scale | ErrorKind::Backlash
    )
}

/// Whether the undetermined combinations `undetermined` of the weighted Jacobian
/// `phi_w` (columns in selection order) come from parameters of the set-up aliasing the
/// others exactly, rather than from poses that cannot determine them: the other
/// parameters' columns alone have full rank (singular values above `rtol` × the largest
/// and above `floor`), every undetermined combination [`is_alias`], and none involves a
/// lost motion (an arm approached from one side only, which other poses cure).
pub fn only_set_up_aliases(
    selection: &Selection,
    phi_w: &Mat<f64>,
    undetermined: &[Combination],
    rtol: f64,
    floor: f64,
) -> bool {
    let base: Vec<usize> = (0..selection.len())
        .filter(|&j| !may_alias(selection.0[j]))
        .collect();
    let full = base.is_empty()
        || Decomposition::of(&Mat::from_fn(phi_w.nrows(), base.len(), |i, k| {
            phi_w[(i, base[k])]
        }))
        .is_ok_and(|d| {
            d.s.iter()
                .filter(|&&v| v > rtol * d.s[0] && v > floor)
                .count()
                == base.len()
        });
    let backlash = |c: &Combination| {
        c.parameters.iter().any(|(n, v)| {
            selection
                .0
                .iter()
                .find(|id| id.name() == *n)
                .is_some_and(|id| {
                    id.kind() == ErrorKind::Backlash && (v / id.expected()).abs() >= NEGLIGIBLE
                })
        })
    };
    full && undetermined
        .iter()
        .all(|c| is_alias(c, selection) && !backlash(c))
}

/// Whether the combination `c` (of an undetermined singular value) involves a parameter
/// of [`may_alias`] by at least a twentieth of its largest component (in units of each
/// parameter's expected error): an alias among the parameters rather than a pose set
/// that cannot determine them.
pub fn is_alias(c: &Combination, selection: &Selection) -> bool {
    c.parameters.iter().any(|(name, v)| {
        selection
            .0
            .iter()
            .find(|id| id.name() == *name)
            .is_some_and(|id| may_alias(*id) && (v / id.expected()).abs() >= NEGLIGIBLE)
    })
}

impl Identification<'_> {
    /// The aliases among the selected parameters at the errors `p`, with the column
    /// weights `weights` (module docs): each parameter of [`may_alias`] regressed on the
    /// others that are not of that group. Empty when none is selected.
    pub fn aliases(
        &self,
        p: &GeometricErrors,
        weights: &Weights,
        step_factor: f64,
    ) -> Result<Vec<Alias>, CalibrationError> {
        let ids = &self.selection.0;
        let (checked, base): (Vec<usize>, Vec<usize>) =
            (0..ids.len()).partition(|&j| may_alias(ids[j]));
        if checked.is_empty() || base.is_empty() {
            return Ok(Vec::new());
        }
        let phi = self.weighted(&self.jacobian(p, step_factor)?, weights);
        let n = phi.nrows();
        let a = Mat::from_fn(n, base.len(), |i, k| phi[(i, base[k])]);
        let dec = Decomposition::of(&a)?;
        let rank = dec.rank(1e-10);
        let mut out = Vec::new();
        for &j in &checked {
            let col: Vec<f64> = (0..n).map(|i| phi[(i, j)]).collect();
            let norm = col.iter().map(|v| v * v).sum::<f64>().sqrt();
            if norm.is_nan() || norm <= 0.0 {
                continue;
            }
            let x = dec.solve(&col, rank);
            let fitted: Vec<f64> = (0..n)
                .map(|i| (0..base.len()).map(|k| a[(i, k)] * x[k]).sum::<f64>())
                .collect();
            let left = col
                .iter()
                .zip(&fitted)
                .map(|(c, f)| (c - f) * (c - f))
                .sum::<f64>()
                .sqrt();
            let residual = left / norm;
            if residual >= ALIAS_RESIDUAL {
                continue;
            }
            // weighted units: θ = c θ′, so a change of parameter j by e_j (θ′_j = e_j /
            // c_j) looks like θ′_k = x_k e_j / c_j, θ_k = c_k x_k e_j / c_j
            let lead = ids[j];
            let scale = lead.expected() / weights.column(lead);
            let mut aliases: Vec<(String, f64, f64)> = base
                .iter()
                .zip(&x)
                .map(|(&k, xk)| {
                    let change = weights.column(ids[k]) * xk * scale;
                    (ids[k].name(), change, (change / ids[k].expected()).abs())
                })
                .collect();
            let big = aliases.iter().map(|a| a.2).fold(0.0, f64::max);
            aliases.retain(|a| a.2 >= NEGLIGIBLE * big && a.2 > 0.0);
            aliases.sort_by(|a, b| b.2.total_cmp(&a.2));
            out.push(Alias {
                parameter: lead.name(),
                aliases: aliases.into_iter().map(|(n, c, _)| (n, c)).collect(),
                residual,
            });
        }
        Ok(out)
    }
}
