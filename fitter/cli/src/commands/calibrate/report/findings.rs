//! What the report says beyond the estimate: parameters aliasing others, the lost
//! motion's need of both approach directions, and the repeatability of the measured
//! pose at equal commands (and whether it, not the model, bounds the accuracy).

use flexfit_fitter::calibration::backlash::one_sided_arms;
use flexfit_fitter::calibration::procedure::Outcome;
use flexfit_fitter::calibration::{
    Alias, ErrorId, GeometricErrors, Identification, Options, Repeatability, Selection,
    repeatability,
};
use serde::Serialize;

/// A spread at equal commands beyond this many standard deviations of the set-up's
/// noise is not noise: the range of 20 Gaussian readings exceeds 6 σ with probability
/// below 1 %, and its difference of two poses' noise (√2 σ) rarely exceeds 4.3 σ.
pub const REPEATABILITY_SIGMAS: f64 = 6.0;

/// An alias with its text.
#[derive(Serialize)]
pub struct AliasJson {
    #[serde(flatten)]
    alias: Alias,
    text: String,
}

/// The repeatability of the file, and of the residual after calibration.
#[derive(Serialize)]
pub struct RepeatabilityJson {
    #[serde(flatten)]
    measured: Repeatability,
    /// Largest spread of the residual's x, y at equal commands after calibration, m: what
    /// the model does not explain (equal to `max_xy` when it predicts one pose per
    /// command).
    residual_max_xy: f64,
    /// Largest spread of the residual's a, b, rad.
    residual_max_ab: f64,
    /// The same within one approach pattern, m.
    residual_within_pattern_max_xy: f64,
    /// The same within one approach pattern, rad.
    residual_within_pattern_max_ab: f64,
    /// The set-up's noise (1 σ, the largest over the poses) of x, y (m) and a, b (rad).
    noise: [f64; 2],
    /// Whether the residual's spread, beyond [`REPEATABILITY_SIGMAS`] × the noise,
    /// bounds the achievable accuracy.
    limits_accuracy: bool,
}

/// The findings of a calibration.
#[derive(Serialize, Default)]
pub struct Findings {
    /// Parameters aliasing others to first order.
    aliases: Vec<AliasJson>,
    /// Repeated commands (absent when no pose is commanded twice).
    #[serde(skip_serializing_if = "Option::is_none")]
    repeatability: Option<RepeatabilityJson>,
    /// Arms whose lost motion is estimated but which are approached from one side only.
    approach_warnings: Vec<String>,
    /// Notes for the report's `notes`.
    #[serde(skip)]
    pub notes: Vec<String>,
}

impl Findings {
    /// The warnings to print.
    pub fn warning_lines(&self, file: &str) -> Vec<String> {
        self.approach_warnings
            .iter()
            .map(|w| format!("warning: {file}: {w}"))
            .collect()
    }

    /// The repeatability as printed lines (µm, µrad).
    pub fn repeatability_lines(&self) -> Vec<String> {
        let Some(r) = &self.repeatability else {
            return Vec::new();
        };
        let m = &r.measured;
        let mut out = vec![format!(
            "\nrepeatability ({} poses commanded more than once): spread of the measured pose \
             up to {:.2} µm (x, y), {:.1} µrad (a, b); within one approach pattern {:.2} µm, \
             {:.1} µrad; of the residual after calibration {:.2} µm, {:.1} µrad",
            m.poses.len(),
            m.max_xy * 1e6,
            m.max_ab * 1e6,
            m.within_pattern_max_xy * 1e6,
            m.within_pattern_max_ab * 1e6,
            r.residual_max_xy * 1e6,
            r.residual_max_ab * 1e6
        )];
        for p in &m.poses {
            let c = p.commanded;
            out.push(format!(
                "  x = {:.3} mm, y = {:.3} mm, a = {:.1} mrad, b = {:.1} mrad: rows {:?}, \
                 {} pattern{}, spread x {:.2} y {:.2} µm, a {:.1} b {:.1} µrad",
                c[0] * 1e3,
                c[1] * 1e3,
                c[3] * 1e3,
                c[4] * 1e3,
                p.rows,
                p.groups.len(),
                if p.groups.len() == 1 { "" } else { "s" },
                p.spread[0] * 1e6,
                p.spread[1] * 1e6,
                p.spread[2] * 1e6,
                p.spread[3] * 1e6
            ));
        }
        out
    }

    /// The aliases as text.
    pub fn alias_texts(&self) -> impl Iterator<Item = &str> {
        self.aliases.iter().map(|a| a.text.as_str())
    }
}

/// The arms whose lost motion `problem` estimates but approaches from one side only,
/// each as a sentence.
pub fn approach_warnings(problem: &Identification) -> Vec<String> {
    let estimated: Vec<usize> = problem
        .selection
        .0
        .iter()
        .filter_map(|id| match id {
            ErrorId::Backlash(i) => Some(*i),
            _ => None,
        })
        .collect();
    let dirs = problem.directions();
    one_sided_arms(dirs)
        .into_iter()
        .filter(|i| estimated.contains(i))
        .map(|i| {
            let side = match (dirs.iter().any(|d| d[i] > 0), dirs.iter().any(|d| d[i] < 0)) {
                (true, _) => "every move toward +r",
                (_, true) => "every move toward −r",
                _ => "it never moves",
            };
            format!(
                "arm {} is approached from one side only ({side}): its lost motion \
                 backlash[{}] cannot be told from its offset dz[{}]; visit each pose from \
                 both directions (flexfit plan-poses --both-directions)",
                i + 1,
                i + 1,
                i + 1
            )
        })
        .collect()
}

/// The parameters with a component (≥ 5 % of the largest, in units of each one's
/// expected error) along a combination that exact aliases leave undetermined: their
/// estimates are the minimum-norm part, and no interval covers their true values.
pub fn aliased_ids(outcome: &Outcome, selection: &Selection) -> Vec<ErrorId> {
    selection
        .0
        .iter()
        .copied()
        .filter(|id| {
            outcome.aliased.iter().any(|c| {
                let big = c
                    .parameters
                    .iter()
                    .filter_map(|(n, v)| {
                        selection
                            .0
                            .iter()
                            .find(|i| i.name() == *n)
                            .map(|i| (v / i.expected()).abs())
                    })
                    .fold(0.0, f64::max);
                c.parameters
                    .iter()
                    .any(|(n, v)| *n == id.name() && (v / id.expected()).abs() >= 0.05 * big)
            })
        })
        .collect()
}

/// The findings of `outcome`, a calibration of `problem`.
pub fn findings(problem: &Identification, outcome: &Outcome) -> Findings {
    let selection = &problem.selection;
    let cal = &outcome.calibration;
    // a failure here (the kinematics at a step) leaves only the aliases out
    let aliases = problem
        .aliases(&cal.estimate, &cal.weights, Options::default().step_factor)
        .unwrap_or_default()
        .into_iter()
        .map(|alias| AliasJson {
            text: alias.text(selection),
            alias,
        })
        .collect();
    let mut notes = Vec::new();
    let aliased = aliased_ids(outcome, selection);
    if !aliased.is_empty() {
        notes.push(format!(
            "{} alias each other exactly (the identification Jacobian has rank {} for {} \
             parameters): only the identifiable part is estimated (no component along the \
             undetermined combination{}), so their estimates and std are not the true values \
             one by one and their intervals are left out (null)",
            aliased
                .iter()
                .map(|i| i.name())
                .collect::<Vec<_>>()
                .join(", "),
            outcome.numerical_rank,
            selection.len(),
            if outcome.aliased.len() == 1 { "" } else { "s" }
        ));
    }
    let repeatability = repeated(problem, &outcome.calibration.estimate, &mut notes);
    Findings {
        aliases,
        repeatability,
        approach_warnings: approach_warnings(problem),
        notes,
    }
}

fn repeated(
    problem: &Identification,
    estimate: &GeometricErrors,
    notes: &mut Vec<String>,
) -> Option<RepeatabilityJson> {
    let kind = problem.kind();
    let m = kind.rows();
    let commanded: Vec<[f64; 6]> = problem
        .measurements
        .iter()
        .map(|x| x.commanded.to_array())
        .collect();
    let dirs = problem.directions();
    let measured = repeatability(&commanded, problem.measured(), dirs, kind)?;
    let residual: Vec<[f64; 6]> = problem
        .residual(estimate)
        .ok()?
        .chunks(m)
        .map(|c| std::array::from_fn(|k| c.get(k).copied().unwrap_or(0.0)))
        .collect();
    let explained = repeatability(&commanded, &residual, dirs, kind)?;
    let noise = problem
        .noise_covariance(estimate)
        .ok()?
        .iter()
        .fold([0.0f64; 2], |n, c| {
            [
                n[0].max(c[(0, 0)].sqrt()).max(c[(1, 1)].sqrt()),
                n[1].max(c[(2, 2)].sqrt()).max(c[(3, 3)].sqrt()),
            ]
        });
    let over_xy = explained.max_xy > REPEATABILITY_SIGMAS * noise[0];
    let over_ab = explained.max_ab > REPEATABILITY_SIGMAS * noise[1];
    let limits = over_xy || over_ab;
    if limits {
        notes.push(format!(
            "repeatability bounds the accuracy: at equal commands the residual spreads by up \
             to {:.2} µm in x, y and {:.1} µrad in a, b, beyond {REPEATABILITY_SIGMAS} × the \
             sensors' noise ({:.2} µm, {:.1} µrad): the mechanism does not return to the same \
             pose, so this model cannot predict the measured pose better than about half that",
            explained.max_xy * 1e6,
            explained.max_ab * 1e6,
            noise[0] * 1e6,
            noise[1] * 1e6
        ));
        let within = explained.within_pattern_max_xy <= REPEATABILITY_SIGMAS * noise[0]
            && explained.within_pattern_max_ab <= REPEATABILITY_SIGMAS * noise[1];
        notes.push(if within {
            format!(
                "the spread follows the arms' approach directions (within one direction \
                 pattern at most {:.2} µm, {:.1} µrad): hysteresis, lost motion in the \
                 actuators, is the limit; estimate it with --params …,backlash on poses \
                 visited from both directions (flexfit plan-poses --both-directions)",
                explained.within_pattern_max_xy * 1e6,
                explained.within_pattern_max_ab * 1e6
            )
        } else {
            format!(
                "the spread remains within one approach-direction pattern ({:.2} µm, \
                 {:.1} µrad): not hysteresis alone (drift, or a part that moves)",
                explained.within_pattern_max_xy * 1e6,
                explained.within_pattern_max_ab * 1e6
            )
        });
    }
    Some(RepeatabilityJson {
        residual_max_xy: explained.max_xy,
        residual_max_ab: explained.max_ab,
        residual_within_pattern_max_xy: explained.within_pattern_max_xy,
        residual_within_pattern_max_ab: explained.within_pattern_max_ab,
        measured,
        noise,
        limits_accuracy: limits,
    })
}
