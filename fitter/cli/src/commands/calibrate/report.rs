//! What `flexfit calibrate` reports: the JSON (a struct per object, SI units) and the
//! tables for people.

use crate::output;
use flexfit_fitter::calibration::procedure::{
    HUBER_K, HeldOut, OUTLIER_SIGMAS, Outcome, WARNING_SIGMAS,
};
use flexfit_fitter::calibration::setup::SetupKind;
use flexfit_fitter::calibration::{
    Combination, ErrorId, ErrorKind, ErrorStats, Identified, Observability, Selection, ZcStats,
};
use flexfit_fitter::nominal::Nominal;
use serde::Serialize;
use std::collections::BTreeMap;
use std::fmt::Write as _;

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
}

/// One value per ERRORS.toml key: a number, or six for the per-arm keys.
#[derive(Serialize)]
#[serde(untagged)]
enum PerKey<T> {
    One(T),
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
    model: ModelJson,
    time: f64,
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
    }
}

impl<'a> Report<'a> {
    /// The report of `outcome`, a calibration of `nominal`.
    pub fn new(
        outcome: &'a Outcome,
        nominal: &Nominal,
        selection: &'a Selection,
        kind: SetupKind,
        context: Context,
    ) -> Report<'a> {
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
                    .map(|i| [id.get(&i.low), id.get(&i.high)])
            }),
            noise_scale: cal.noise_scale,
            dof: outcome.dof,
            notes: notes(outcome, &context),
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
            model: ModelJson {
                name: context.model_name,
                load_shift: nominal.sources.load_correction.name(),
                load_correction: nominal.sources.load_correction.name(),
                pivot_shifts: nominal.sources.pivot_shifts.name(),
                free_mirror: nominal.sources.free_mirror.name(),
                description: nominal.description(),
            },
            time: outcome.seconds,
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
        self.warnings
            .iter()
            .map(|f| {
                format!(
                    "warning: {}: line {}: its residual is {:.1} robust σ (beyond \
                     {WARNING_SIGMAS}): an outlier? Check the row, or calibrate with --robust",
                    self.context.file, f.line, f.standardized
                )
            })
            .collect()
    }
}

/// (unit label, factor from SI) of a parameter in the printed tables.
fn unit(id: ErrorId) -> (&'static str, f64) {
    match id.kind() {
        ErrorKind::Dz | ErrorKind::Length => ("µm", 1e6),
        ErrorKind::Angle | ErrorKind::Mount => ("µrad", 1e6),
    }
}

/// A mirror motion [x, y, z, a, b, c] (m, rad) as text in µm and µrad, `decimals` each.
pub fn motion_text(m: &[f64; 6], decimals: usize) -> String {
    let v = m.map(|x| format!("{:.*}", decimals, x * 1e6));
    format!(
        "x, y, z by {}, {}, {} µm; a, b, c by {}, {}, {} µrad",
        v[0], v[1], v[2], v[3], v[4], v[5]
    )
}

/// A combination as text, components in units of each parameter's expected error.
pub fn combination_text(parameters: &[(String, f64)], selection: &Selection) -> String {
    let mut s = String::new();
    for (name, c) in parameters {
        let expected = selection
            .0
            .iter()
            .find(|id| &id.name() == name)
            .map_or(1.0, |id| id.expected());
        let r = c / expected;
        if r.abs() < 0.05 {
            continue;
        }
        let _ = write!(
            s,
            " {}{:.2}·{name}",
            if r < 0.0 { "−" } else { "+" },
            r.abs()
        );
    }
    s.trim_start().to_string()
}

/// "LABEL: RMS x, y … µm, a, b … µrad; max …" of `s`, plus z, c with a third sensor.
fn residual_lines(o: &mut String, label: &str, s: &ErrorStats) {
    let rms = |a: usize| (0.5 * (s.rms[a].powi(2) + s.rms[a + 1].powi(2))).sqrt();
    let _ = writeln!(
        o,
        "{label}: RMS x, y {:.4} µm, a, b {:.4} µrad; max x, y {:.4} µm, a, b {:.4} µrad",
        rms(0) * 1e6,
        rms(2) * 1e6,
        s.max[0].max(s.max[1]) * 1e6,
        s.max[2].max(s.max[3]) * 1e6
    );
    if let Some(z) = s.zc {
        let _ = writeln!(
            o,
            "  z, c: RMS {:.4} µm, {:.4} µrad; max {:.4} µm, {:.4} µrad",
            z.rms[0] * 1e6,
            z.rms[1] * 1e6,
            z.max[0] * 1e6,
            z.max[1] * 1e6
        );
    }
}

impl output::Report for Report<'_> {
    fn table(&self) -> String {
        let (oc, cal, ctx, kind) = (
            self.outcome,
            &self.outcome.calibration,
            &self.context,
            self.kind,
        );
        let (chosen, dec, t, dof) = (oc.chosen, &oc.decomposition, oc.t, oc.dof);
        let method = &self.rank_selection.method;
        let mut o = String::new();
        let equations = kind.rows() * ctx.lines.len();
        let _ = writeln!(
            o,
            "calibration of the {} model of {} from {} ({} poses, {} equations: {} of the {} set-up), parameters: {}",
            ctx.model_name,
            ctx.geometry,
            ctx.file,
            ctx.lines.len(),
            equations,
            kind.coordinates().join(", "),
            kind.name(),
            self.selection
                .0
                .iter()
                .map(|id| id.name())
                .collect::<Vec<_>>()
                .join(", ")
        );
        let _ = writeln!(o, "model: {}", self.model.description);
        let _ = writeln!(
            o,
            "\nweights (chosen to minimise the condition number of W Φ D):"
        );
        let six = kind == SetupKind::SixDof;
        let _ = writeln!(
            o,
            "  {} rows: {:.4} rad/m ({} rows: 1)",
            if six { "x, y, z" } else { "x, y" },
            cal.weights.translation,
            if six { "a, b, c" } else { "a, b" }
        );
        for (k, w) in &cal.weights.kinds {
            let _ = writeln!(o, "  column {k:?}: {w:.4}");
        }
        let obs = &oc.observability;
        let _ = writeln!(
            o,
            "condition number {:.2}; observability O1 (Borm–Menq) {:.4e}, O3 (σmin/σmax) {:.4e}, O4 (σmin²/σmax) {:.4e}",
            dec.condition_number(),
            obs.o1,
            obs.o3,
            obs.o4
        );
        let _ = writeln!(o, "\nsingular values of W Φ D:");
        for (j, s) in dec.s.iter().enumerate() {
            let _ = writeln!(
                o,
                "  σ{:<2} {:>12.5e}  (σ/σ1 {:.3e}){}",
                j + 1,
                s,
                s / dec.s[0],
                if j < chosen { "" } else { "  dropped" }
            );
        }
        let _ = writeln!(
            o,
            "\nsmall singular values: combination (in units of each parameter's expected error) and the mirror motion at the neutral set-points when applied at 10 × that size:"
        );
        for c in &oc.small {
            let _ = write!(
                o,
                "  σ{}: {}",
                c.index,
                combination_text(&c.parameters, self.selection)
            );
            if let Some(m) = c.motion {
                let _ = write!(o, "\n       moves {}", motion_text(&m, 2));
            }
            o.push('\n');
        }
        let _ = writeln!(
            o,
            "\nerror norm against the number of singular values kept (RMS of W ε; held out: {method}):"
        );
        let _ = writeln!(
            o,
            "  {:>4} {:>14} {:>14} {:>14} {:>14}",
            "kept", "fit [µrad]", "held out [µrad]", "max xy [µm]", "max ab [µrad]"
        );
        for p in &oc.points {
            let _ = writeln!(
                o,
                "  {:>4} {:>14.4} {:>14.4} {:>14.4} {:>14.4}{}",
                p.kept,
                p.fit_norm * 1e6,
                p.check_norm * 1e6,
                p.check.max[0].max(p.check.max[1]) * 1e6,
                p.check.max[2].max(p.check.max[3]) * 1e6,
                if p.kept == chosen { "  <- chosen" } else { "" }
            );
        }
        for s in &oc.skipped {
            let _ = writeln!(o, "  {:>4} skipped: {}", s.kept, s.error);
        }
        let _ = writeln!(
            o,
            "rank {chosen} {} (numerical rank {})",
            if ctx.forced_rank {
                "as given by --rank".to_string()
            } else if oc.held_out == HeldOut::None {
                "the numerical rank (too few poses to leave one out)".to_string()
            } else {
                format!("chosen by {method}: the fewest within 1 % of the smallest held-out norm")
            },
            oc.numerical_rank
        );
        let _ = writeln!(
            o,
            "\niterations (errors before each update; mean / max of |ε|):"
        );
        let _ = write!(
            o,
            "  {:>4} {:>10} {:>10} {:>10} {:>10} {:>10} {:>10} {:>10} {:>10}",
            "it", "x [µm]", "", "y [µm]", "", "a [µrad]", "", "b [µrad]", ""
        );
        if six {
            let _ = write!(
                o,
                " {:>10} {:>10} {:>10} {:>10}",
                "z [µm]", "", "c [µrad]", ""
            );
        }
        o.push('\n');
        let row = |o: &mut String, mean: &[f64; 4], max: &[f64; 4], zc: Option<ZcStats>| {
            for k in 0..4 {
                let _ = write!(o, " {:>10.4} {:>10.4}", mean[k] * 1e6, max[k] * 1e6);
            }
            if let Some(z) = zc {
                for k in 0..2 {
                    let _ = write!(o, " {:>10.4} {:>10.4}", z.mean[k] * 1e6, z.max[k] * 1e6);
                }
            }
            o.push('\n');
        };
        for (i, it) in cal.iterations.iter().enumerate() {
            let _ = write!(o, "  {:>4}", i + 1);
            row(&mut o, &it.mean, &it.max, it.zc);
        }
        let fit = &oc.fit_stats;
        let _ = write!(o, "  {:>4}", "end");
        row(&mut o, &fit.mean, &fit.max, fit.zc);
        let _ = writeln!(
            o,
            "{} after {} iterations",
            if cal.converged {
                "converged"
            } else {
                "NOT converged"
            },
            cal.iterations.len()
        );
        let _ = writeln!(o, "\nparameter updates per iteration:");
        let _ = write!(o, "  {:>12}", "parameter");
        for i in 0..cal.iterations.len() {
            let _ = write!(o, " {:>12}", format!("it {}", i + 1));
        }
        o.push('\n');
        for id in &self.selection.0 {
            let (u, f) = unit(*id);
            let _ = write!(o, "  {:>12}", format!("{} [{u}]", id.name()));
            for it in &cal.iterations {
                let _ = write!(o, " {:>12.5}", id.get(&it.update) * f);
            }
            o.push('\n');
        }
        let _ = writeln!(
            o,
            "\nestimate (σ̂ = {:.4} µrad weighted RMS residual, {:.2} × the set-up's noise model; std from the {chosen} kept SVD components; 95 % intervals with Student's t, {dof:.1} dof, t = {t:.3}):",
            cal.sigma * 1e6,
            cal.noise_scale
        );
        let _ = writeln!(
            o,
            "  {:>16} {:>14} {:>12} {:>30}",
            "parameter", "estimate", "std", "95 % interval"
        );
        for id in &self.selection.0 {
            let (u, f) = unit(*id);
            let (v, s) = (id.get(&cal.estimate), id.get(&cal.std));
            let interval = match &oc.interval {
                Some(i) => format!("[{:.4}, {:.4}]", id.get(&i.low) * f, id.get(&i.high) * f),
                None => "-".into(),
            };
            let _ = writeln!(
                o,
                "  {:>16} {:>14.4} {:>12.4} {:>30}",
                format!("{} [{u}]", id.name()),
                v * f,
                s * f,
                interval
            );
        }
        for n in &self.notes {
            let _ = writeln!(o, "note: {n}");
        }
        residual_lines(&mut o, "\nresidual on the calibration poses", fit);
        residual_lines(&mut o, &format!("held out ({method})"), &oc.held_stats);
        if let (Some(r), Some(j)) = (&oc.robust, &self.robust) {
            let _ = writeln!(
                o,
                "\nrobust (Huber, k = {HUBER_K}) reweighting: {} iterations, robust σ of W ε {:.4} µrad",
                r.iterations,
                r.scale * 1e6
            );
            if j.flagged.is_empty() {
                let _ = writeln!(o, "  no row beyond {OUTLIER_SIGMAS} robust σ");
            }
            for f in &j.flagged {
                let _ = writeln!(
                    o,
                    "  outlier: {}: line {}: {:.1} robust σ, weight {:.3}",
                    ctx.file, f.line, f.standardized, f.weight
                );
            }
        }
        for w in self.warning_lines() {
            let _ = writeln!(o, "\n{w}");
        }
        if let Some((b, a)) = &oc.validation {
            let _ = writeln!(
                o,
                "\nvalidation on {}:",
                ctx.validate.clone().unwrap_or_default()
            );
            let _ = writeln!(
                o,
                "  {:>8} {:>12} {:>12} {:>12} {:>12} {:>12} {:>12} {:>12} {:>12}",
                "",
                "mean x [µm]",
                "max x [µm]",
                "mean y [µm]",
                "max y [µm]",
                "mean a [µrad]",
                "max a [µrad]",
                "mean b [µrad]",
                "max b [µrad]"
            );
            for (name, s) in [("before", b), ("after", a)] {
                let _ = write!(o, "  {name:>8}");
                for k in 0..4 {
                    let _ = write!(o, " {:>12.4} {:>12.4}", s.mean[k] * 1e6, s.max[k] * 1e6);
                }
                o.push('\n');
            }
        }
        if let Some(out) = &ctx.out {
            let _ = writeln!(o, "\nwrote the calibrated geometry to {out}");
        }
        let _ = writeln!(o, "\ntime: {:.3} s", oc.seconds);
        o
    }
}
