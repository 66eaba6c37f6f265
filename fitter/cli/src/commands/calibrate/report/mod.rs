//! What `flexfit calibrate` reports: the JSON (a struct per object, SI units) and the
//! tables for people.

use flexfit_fitter::calibration::procedure::{HUBER_K, HeldOut, Outcome, WARNING_SIGMAS};
use flexfit_fitter::calibration::setup::SetupKind;
use flexfit_fitter::calibration::{
    Combination, ErrorId, ErrorKind, ErrorStats, Identified, Observability, Selection, ZcStats,
};
use flexfit_fitter::nominal::Nominal;
use serde::Serialize;
use std::collections::BTreeMap;

/// What the report names besides the outcome.
pub struct Context {
    /// The measurement file.
    pub file: String,
    /// The geometry file.
    pub geometry: String,
    /// The validation file.
    pub validate: Option<String>,
    /// The calibrated geometry written.
    pub out: Option<String>,
    /// The line of each measurement.
    pub lines: Vec<u64>,
    /// `--model` as given.
    pub model_name: &'static str,
    /// Whether `--rank` fixed the rank.
    pub forced_rank: bool,
    /// How the file's rows became poses (repeated readings averaged).
    pub readings: crate::input::repeated_readings::ReadingsSummary,
    /// Aliases, approach directions and repeatability.
    pub findings: Findings,
}

/// One value per ERRORS.toml key: a number, or six for the per-arm keys.
#[derive(Serialize)]
#[serde(untagged)]
enum PerKey<T> {
    One(T),
    PerAxis([T; 2]),
    PerArm([T; 6]),
}

/// `{key: value}` for the selected keys (SI units).
type ParamMap<T> = BTreeMap<&'static str, PerKey<T>>;

/// The ERRORS.toml keys of `selection`, in order, each once.
pub fn keys(selection: &Selection) -> Vec<&'static str> {
    let mut out: Vec<&'static str> = Vec::new();
    for id in &selection.0 {
        if !out.contains(&id.key()) {
            out.push(id.key());
        }
    }
    out
}

fn param_map<T>(selection: &Selection, f: impl Fn(ErrorId) -> T) -> ParamMap<T> {
    keys(selection)
        .into_iter()
        .map(|k| {
            let v = match k {
                "dz" => PerKey::PerArm(std::array::from_fn(|i| f(ErrorId::Dz(i)))),
                "mount_rx" => PerKey::PerArm(std::array::from_fn(|i| f(ErrorId::MountRx(i)))),
                "mount_ry" => PerKey::PerArm(std::array::from_fn(|i| f(ErrorId::MountRy(i)))),
                "backlash" => PerKey::PerArm(std::array::from_fn(|i| f(ErrorId::Backlash(i)))),
                "psd1_scale" => PerKey::PerAxis(std::array::from_fn(|k| f(ErrorId::Psd1Scale(k)))),
                "psd2_scale" => PerKey::PerAxis(std::array::from_fn(|k| f(ErrorId::Psd2Scale(k)))),
                "setup_x" => PerKey::One(f(ErrorId::SetupX)),
                "setup_y" => PerKey::One(f(ErrorId::SetupY)),
                "setup_rx" => PerKey::One(f(ErrorId::SetupRx)),
                "setup_ry" => PerKey::One(f(ErrorId::SetupRy)),
                "setup_rz" => PerKey::One(f(ErrorId::SetupRz)),
                "dl1" => PerKey::One(f(ErrorId::Dl1)),
                "dl2" => PerKey::One(f(ErrorId::Dl2)),
                "dphiz1" => PerKey::One(f(ErrorId::Dphiz1)),
                _ => PerKey::One(f(ErrorId::Dphiz2)),
            };
            (k, v)
        })
        .collect()
}

/// The error statistics of a residual: x, y (m) and a, b (rad), and z (m), c (rad)
/// with the six-DOF set-up.
#[derive(Serialize, Clone, Copy)]
struct Summary {
    max_xy: f64,
    max_ab: f64,
    mean_xy: f64,
    mean_ab: f64,
    rms_xy: f64,
    rms_ab: f64,
    #[serde(skip_serializing_if = "Option::is_none")]
    max_z: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    max_c: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    mean_z: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    mean_c: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    rms_z: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    rms_c: Option<f64>,
}

impl Summary {
    fn of(s: &ErrorStats) -> Summary {
        let zc = s.zc;
        Summary {
            max_xy: s.max[0].max(s.max[1]),
            max_ab: s.max[2].max(s.max[3]),
            mean_xy: 0.5 * (s.mean[0] + s.mean[1]),
            mean_ab: 0.5 * (s.mean[2] + s.mean[3]),
            rms_xy: (0.5 * (s.rms[0].powi(2) + s.rms[1].powi(2))).sqrt(),
            rms_ab: (0.5 * (s.rms[2].powi(2) + s.rms[3].powi(2))).sqrt(),
            max_z: zc.map(|z| z.max[0]),
            max_c: zc.map(|z| z.max[1]),
            mean_z: zc.map(|z| z.mean[0]),
            mean_c: zc.map(|z| z.mean[1]),
            rms_z: zc.map(|z| z.rms[0]),
            rms_c: zc.map(|z| z.rms[1]),
        }
    }
}

/// Per-coordinate values: x, y, a, b and, if measured, z, c.
#[derive(Serialize)]
struct Coords {
    x: f64,
    y: f64,
    a: f64,
    b: f64,
    #[serde(skip_serializing_if = "Option::is_none")]
    z: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    c: Option<f64>,
}

impl Coords {
    fn of(v: [f64; 4], zc: Option<[f64; 2]>) -> Coords {
        Coords {
            x: v[0],
            y: v[1],
            a: v[2],
            b: v[3],
            z: zc.map(|z| z[0]),
            c: zc.map(|z| z[1]),
        }
    }
}

#[derive(Serialize)]
struct WeightsJson {
    /// Weight of the translation rows, rad/m.
    translation: f64,
    /// Column weight per parameter kind.
    columns: BTreeMap<&'static str, f64>,
}

#[derive(Serialize)]
struct RankPointJson {
    kept: usize,
    fit_norm: f64,
    check_norm: f64,
    check: Summary,
}

#[derive(Serialize)]
struct SkippedJson {
    kept: usize,
    error: String,
}

#[derive(Serialize)]
struct RankSelection {
    method: String,
    forced: bool,
    points: Vec<RankPointJson>,
    /// Ranks of the scan whose calibration failed (left out of the choice).
    skipped: Vec<SkippedJson>,
}

#[derive(Serialize)]
struct IterationJson {
    mean: Coords,
    max: Coords,
    update: ParamMap<f64>,
}

#[derive(Serialize)]
struct Residual {
    calibration: Summary,
    held_out: Summary,
    held_out_source: String,
}

#[derive(Serialize)]
struct Validation {
    max_xy: f64,
    max_ab: f64,
    mean_xy: f64,
    mean_ab: f64,
    before: Summary,
    after: Summary,
}

#[derive(Serialize)]
struct Flagged {
    line: u64,
    standardized: f64,
    weight: f64,
}

#[derive(Serialize)]
struct RobustJson {
    huber_k: f64,
    scale: f64,
    iterations: usize,
    flagged: Vec<Flagged>,
}

#[derive(Serialize)]
struct ModelJson {
    name: &'static str,
    /// Where the load correction came from (the key keeps its historical name).
    load_shift: &'static str,
    load_correction: &'static str,
    pivot_shifts: &'static str,
    free_mirror: &'static str,
    description: String,
}

/// The calibration's report: the JSON fields, and what the tables need besides.
#[derive(Serialize)]
pub struct Report<'a> {
    estimate: ParamMap<f64>,
    std: ParamMap<f64>,
    /// The 95 % interval of each true value (`null` where the residual leaves no degree
    /// of freedom to estimate the noise).
    interval95: ParamMap<Option<[f64; 2]>>,
    /// The residual's size in units of the set-up's noise model (1: as `[measurement]`
    /// says); what the standard deviations are scaled by.
    noise_scale: f64,
    /// Degrees of freedom of the residual (Student's t of the intervals).
    dof: f64,
    /// What the numbers above need said about them (rank, intervals, fit).
    notes: Vec<String>,
    setup: &'static str,
    measured: &'static [&'static str],
    singular_values: &'a [f64],
    condition_number: f64,
    rank: usize,
    numerical_rank: usize,
    weights: WeightsJson,
    observability: Observability,
    rank_selection: RankSelection,
    iterations: Vec<IterationJson>,
    converged: bool,
    sigma: f64,
    residual: Residual,
    validation: Option<Validation>,
    robust: Option<RobustJson>,
    /// Poses whose residual is beyond the warning threshold (without `--robust`).
    warnings: Vec<Flagged>,
    identifiable: &'a [Identified],
    combinations: &'a [Combination],
    poses: usize,
    /// How the rows of the file became the poses (repeated readings averaged).
    readings: crate::input::repeated_readings::ReadingsSummary,
    model: ModelJson,
    time: f64,
    #[serde(flatten)]
    findings: Findings,
    #[serde(skip)]
    outcome: &'a Outcome,
    #[serde(skip)]
    selection: &'a Selection,
    #[serde(skip)]
    kind: SetupKind,
    #[serde(skip)]
    context: Context,
}

fn kind_name(k: ErrorKind) -> &'static str {
    match k {
        ErrorKind::Dz => "dz",
        ErrorKind::Length => "length",
        ErrorKind::Angle => "angle",
        ErrorKind::Mount => "mount",
        ErrorKind::Scale => "scale",
        ErrorKind::SetupShift => "setup_shift",
        ErrorKind::SetupRotation => "setup_rotation",
        ErrorKind::Backlash => "backlash",
    }
}

impl<'a> Report<'a> {
    /// The report of `outcome`, a calibration of `nominal`.
    pub fn new(
        outcome: &'a Outcome,
        nominal: &Nominal,
        selection: &'a Selection,
        kind: SetupKind,
        mut context: Context,
    ) -> Report<'a> {
        let findings = std::mem::take(&mut context.findings);
        let aliased = findings::aliased_ids(outcome, selection);
        let cal = &outcome.calibration;
        let line = |pose: usize| context.lines.get(pose).copied().unwrap_or(0);
        let flagged = |robust: bool| -> Vec<Flagged> {
            outcome
                .outliers
                .iter()
                .filter(|_| robust == outcome.robust.is_some())
                .map(|o| Flagged {
                    line: line(o.pose),
                    standardized: o.standardized,
                    weight: o.weight,
                })
                .collect()
        };
        let method = method(outcome, &context);
        Report {
            estimate: param_map(selection, |id| id.get(&cal.estimate)),
            std: param_map(selection, |id| id.get(&cal.std)),
            interval95: param_map(selection, |id| {
                outcome
                    .interval
                    .as_ref()
                    .filter(|_| !aliased.contains(&id))
                    .map(|i| [id.get(&i.low), id.get(&i.high)])
            }),
            noise_scale: cal.noise_scale,
            dof: outcome.dof,
            notes: notes(outcome, &context)
                .into_iter()
                .chain(findings.notes.iter().cloned())
                .collect(),
            setup: kind.name(),
            measured: kind.coordinates(),
            singular_values: &outcome.decomposition.s,
            condition_number: outcome.decomposition.condition_number(),
            rank: outcome.chosen,
            numerical_rank: outcome.numerical_rank,
            weights: WeightsJson {
                translation: cal.weights.translation,
                columns: cal
                    .weights
                    .kinds
                    .iter()
                    .map(|(k, w)| (kind_name(*k), *w))
                    .collect(),
            },
            observability: outcome.observability,
            rank_selection: RankSelection {
                method: method.clone(),
                forced: context.forced_rank,
                points: outcome
                    .points
                    .iter()
                    .map(|p| RankPointJson {
                        kept: p.kept,
                        fit_norm: p.fit_norm,
                        check_norm: p.check_norm,
                        check: Summary::of(&p.check),
                    })
                    .collect(),
                skipped: outcome
                    .skipped
                    .iter()
                    .map(|s| SkippedJson {
                        kept: s.kept,
                        error: s.error.to_string(),
                    })
                    .collect(),
            },
            iterations: cal
                .iterations
                .iter()
                .map(|it| IterationJson {
                    mean: Coords::of(it.mean, it.zc.map(|z: ZcStats| z.mean)),
                    max: Coords::of(it.max, it.zc.map(|z: ZcStats| z.max)),
                    update: param_map(selection, |id| id.get(&it.update)),
                })
                .collect(),
            converged: cal.converged,
            sigma: cal.sigma,
            residual: Residual {
                calibration: Summary::of(&outcome.fit_stats),
                held_out: Summary::of(&outcome.held_stats),
                held_out_source: method,
            },
            validation: outcome.validation.as_ref().map(|(b, a)| {
                let (sb, sa) = (Summary::of(b), Summary::of(a));
                Validation {
                    max_xy: sa.max_xy,
                    max_ab: sa.max_ab,
                    mean_xy: sa.mean_xy,
                    mean_ab: sa.mean_ab,
                    before: sb,
                    after: sa,
                }
            }),
            robust: outcome.robust.as_ref().map(|r| RobustJson {
                huber_k: HUBER_K,
                scale: r.scale,
                iterations: r.iterations,
                flagged: flagged(true),
            }),
            warnings: flagged(false),
            identifiable: &cal.identified,
            combinations: &outcome.small,
            poses: context.lines.len(),
            readings: context.readings.clone(),
            model: ModelJson {
                name: context.model_name,
                load_shift: nominal.sources.load_correction.name(),
                load_correction: nominal.sources.load_correction.name(),
                pivot_shifts: nominal.sources.pivot_shifts.name(),
                free_mirror: nominal.sources.free_mirror.name(),
                description: nominal.description(),
            },
            time: outcome.seconds,
            findings,
            outcome,
            selection,
            kind,
            context,
        }
    }
}

/// Largest noise scale taken as the set-up's noise: beyond it the residual says the
/// model does not explain the measurements.
const NOISE_SCALE_WARNING: f64 = 3.0;

/// What the report must say about its numbers.
fn notes(outcome: &Outcome, context: &Context) -> Vec<String> {
    let cal = &outcome.calibration;
    let mut out = vec![];
    match &outcome.interval {
        None => out.push(format!(
            "the {} poses leave no degree of freedom to estimate the noise, so no interval \
             is given and the std are not determined; measure more poses",
            context.lines.len()
        )),
        Some(i) if i.rank != cal.kept => out.push(format!(
            "the estimate keeps {} singular values; the 95 % intervals come from the fit \
             keeping all {}, which has no truncation bias, so they need not be centred on \
             the estimate",
            cal.kept, i.rank
        )),
        Some(_) => {}
    }
    if outcome.dof.is_finite() && outcome.dof > 0.0 && outcome.dof < 3.0 {
        out.push(format!(
            "only {:.1} degrees of freedom are left to estimate the noise: the intervals \
             are wide (t = {:.2}); more poses narrow them",
            outcome.dof, outcome.t
        ));
    }
    if cal.noise_scale > NOISE_SCALE_WARNING {
        out.push(format!(
            "the residual is {:.1} × the set-up's noise model ([measurement] noise and \
             encoder resolution): errors that are not estimated, a model error or noisier \
             sensors; the std are scaled by it",
            cal.noise_scale
        ));
    }
    if outcome.held_out == HeldOut::None {
        out.push(format!(
            "{} poses are too few to leave one out, so the rank is the numerical rank",
            context.lines.len()
        ));
    }
    out
}

/// How the rank was checked, in words.
fn method(outcome: &Outcome, context: &Context) -> String {
    match (outcome.held_out, &context.validate) {
        (HeldOut::Validation, Some(p)) => format!("held-out poses of {p}"),
        (HeldOut::None, _) => "none (too few poses to leave one out)".to_string(),
        _ => format!(
            "leave-one-out over the {} calibration poses",
            context.lines.len()
        ),
    }
}

impl Report<'_> {
    /// One line per pose whose residual stands out without robust reweighting.
    pub fn warning_lines(&self) -> Vec<String> {
        let approach = self.findings.warning_lines(&self.context.file);
        self.warnings
            .iter()
            .map(|f| {
                format!(
                    "warning: {}: line {}: its residual is {:.1} robust σ (beyond \
                     {WARNING_SIGMAS}): an outlier? Check the row, or calibrate with --robust",
                    self.context.file, f.line, f.standardized
                )
            })
            .chain(approach)
            .collect()
    }
}

mod findings;
mod table;
pub use findings::{Findings, approach_warnings, findings};
pub use table::{combination_text, motion_text, unit};
