//! `flexfit calibrate`: identify the geometric errors of the improved D-H model from a
//! measurement file (paper sections 4–5) and optionally write the calibrated geometry.

use super::meas_file::{has_third_sensor, read_measurements, write_atomic};
use super::simulate::SetupArg;
use super::{CliError, DEFAULT_GEOMETRY, load_geometry};
use crate::calibration::setup::{Setup, SetupKind};
use crate::calibration::{
    CalibrationError, Decomposition, ErrorId, ErrorKind, ErrorStats, GeometricErrors,
    Identification, Options, RankPoint, Selection, ZcStats, choose_rank, observability,
    optimal_weights, t_quantile_95,
};
use crate::hinge::fit::ParityChoice;
use crate::hinge::polynomial::Objective;
use flexfit_kinematics::{FreeMirror, Manipulator, Model};
use flexfit_reference::geometry::{Geometry, fnv1a64};
use serde_json::{Map, Value, json};
use std::fmt::Write as _;
use std::path::Path;

/// The default `--params`: the paper's eight (Δz1 … Δz6, Δl1, Δφz2).
pub const DEFAULT_PARAMS: &str = "dz,dl1,dphiz2";

/// The nominal improved D-H manipulator of `g` (pivot shifts fitted now, with the
/// settings of `flexfit fit`'s defaults); `path` names the file in messages.
pub fn nominal_manipulator(g: &Geometry, path: &Path) -> Result<Manipulator, CliError> {
    let (_, fits) = super::fit::fit_geometry(g, path, Objective::L2, ParityChoice::Geometry, None)?;
    crate::nominal::manipulator::manipulator(g, Some(&fits))
        .map_err(|e| CliError(format!("{}: {e}", path.display())))
}

/// `--model`: the kinematic model that is calibrated (and that commands the set-points
/// in `flexfit simulate`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum ModelArg {
    /// The improved D-H model: pivot shifts of the hinges only.
    ImprovedDh,
    /// The improved D-H model with the load-dependent set-point correction
    /// (`flexfit_fitter::nominal::load_correction`): the generated crate's constants when the geometry
    /// file is the one it was generated from (same FNV-1a hash), else fitted now (~12 s).
    #[value(name = "improved-dh+load")]
    ImprovedDhLoad,
    /// `improved-dh+load` for a free mirror: its poses shifted by where the mirror
    /// settles when released at the held-mirror set-points (`flexfit_fitter::nominal::free_mirror`),
    /// the model of a real mount (actuators hold the sliders, the mirror is free). The
    /// generated crate's constants when the geometry file is the one it was generated
    /// from, else fitted now (~25 s).
    #[value(name = "improved-dh+load+free")]
    ImprovedDhLoadFree,
}

impl ModelArg {
    /// The name on the command line.
    pub fn name(self) -> &'static str {
        match self {
            ModelArg::ImprovedDh => "improved-dh",
            ModelArg::ImprovedDhLoad => "improved-dh+load",
            ModelArg::ImprovedDhLoadFree => "improved-dh+load+free",
        }
    }
}

/// The default `--model` of `flexfit simulate` and `flexfit calibrate`.
pub const DEFAULT_MODEL: ModelArg = ModelArg::ImprovedDh;

/// A nominal model: the manipulator and where its parameters came from.
#[derive(Debug, Clone)]
pub struct Nominal {
    /// The manipulator (evaluated with [`Model::ImprovedDh`]).
    pub manipulator: Manipulator,
    /// Which model.
    pub model: ModelArg,
    /// Where the load-dependent correction came from: `"generated"` (the generated
    /// crate's constants), `"fitted"` (fitted now) or `"none"`.
    pub load_correction: &'static str,
    /// The free mirror's pose shift added to the model's poses (only
    /// [`ModelArg::ImprovedDhLoadFree`]).
    pub free_mirror: Option<FreeMirror>,
    /// One line for the output.
    pub description: String,
}

/// The nominal `model` of `g` read from `path`: [`nominal_manipulator`], with
/// [`ModelArg::ImprovedDhLoad`] plus the load-dependent correction, and with
/// [`ModelArg::ImprovedDhLoadFree`] also the free mirror's pose shift — the constants of
/// `flexfit_generated` when the file's bytes hash (FNV-1a 64) to
/// `flexfit_generated::GEOMETRY_HASH`, else fitted now against the reference (464
/// poses, ~12 s in release, and ~10 s more for the free mirror).
pub fn nominal_model(g: &Geometry, path: &Path, model: ModelArg) -> Result<Nominal, CliError> {
    let improved = nominal_manipulator(g, path)?;
    if model == ModelArg::ImprovedDh {
        return Ok(Nominal {
            manipulator: improved,
            model,
            load_correction: "none",
            free_mirror: None,
            description: "improved D-H (pivot shifts, no load-dependent correction)".into(),
        });
    }
    let bytes = std::fs::read(path)
        .map_err(|e| CliError(format!("{}: cannot read: {e}", path.display())))?;
    let hash = fnv1a64(&bytes);
    let generated = hash == flexfit_generated::GEOMETRY_HASH;
    let free = model == ModelArg::ImprovedDhLoadFree;
    let at = |e: &dyn std::fmt::Display| CliError(format!("{}: {e}", path.display()));
    let (manipulator, load_correction, free_mirror, mut description) = if generated {
        (
            crate::nominal::manipulator::with_load_correction(
                &improved,
                &flexfit_generated::LOAD_CORRECTION,
            ),
            "generated",
            free.then_some(flexfit_generated::FREE_MIRROR),
            format!(
                "improved D-H with the load-dependent set-point correction{} of the \
                 generated crate (geometry hash 0x{hash:016x} matches)",
                if free {
                    " and the free mirror's pose shift"
                } else {
                    ""
                }
            ),
        )
    } else {
        let fit =
            crate::nominal::load_correction::fit_geometry(g, &improved).map_err(|e| at(&e))?;
        let mut description = format!(
            "improved D-H with the load-dependent set-point correction fitted now \
             (geometry hash 0x{hash:016x}, not the generated crate's 0x{:016x}; {} samples, \
             max residual {:.2} nm)",
            flexfit_generated::GEOMETRY_HASH,
            fit.samples,
            fit.max_residual * 1e9
        );
        let mirror = if free {
            let m = crate::nominal::free_mirror::fit_geometry(g).map_err(|e| at(&e))?;
            let _ = write!(
                description,
                " and the free mirror's pose shift fitted now ({} poses, max residual {:.2} nm, \
                 {:.3} µrad)",
                m.samples,
                m.max_residual[0] * 1e9,
                m.max_residual[1] * 1e6
            );
            Some(m.mirror)
        } else {
            None
        };
        (
            crate::nominal::manipulator::with_load_correction(&improved, &fit.correction),
            "fitted",
            mirror,
            description,
        )
    };
    if free {
        description.push_str(" (a free mirror: the model's poses + δp)");
    }
    Ok(Nominal {
        manipulator,
        model,
        load_correction,
        free_mirror,
        description,
    })
}

/// A calibration error with its pose row replaced by `place(row)` (file and line).
pub fn locate(e: CalibrationError, place: &dyn Fn(usize) -> String) -> CliError {
    match e {
        CalibrationError::Kinematics { row, what, message } => {
            CliError(format!("{}: {what}: {message}", place(row)))
        }
        CalibrationError::Measure { row, source } => CliError(format!("{}: {source}", place(row))),
        other => CliError(other.to_string()),
    }
}

/// The arguments of `flexfit calibrate`.
#[derive(Debug, Clone, Copy)]
pub struct Args<'a> {
    /// MEAS.csv.
    pub measurements: &'a Path,
    /// Comma-separated ERRORS.toml keys to estimate.
    pub params: &'a str,
    /// A held-out measurement file.
    pub validate: Option<&'a Path>,
    /// JSON instead of tables.
    pub json: bool,
    /// The calibrated geometry file to write.
    pub out: Option<&'a Path>,
    /// The nominal geometry.
    pub geometry: Option<&'a Path>,
    /// Singular values to keep instead of the cross-validated choice.
    pub rank: Option<usize>,
    /// Huber reweighting of the equations, flagging outlier rows.
    pub robust: bool,
    /// The set-up; `None`: six-DOF if the file has PSD 3's columns.
    pub setup: Option<SetupArg>,
    /// The calibrated model.
    pub model: ModelArg,
}

/// Huber's tuning constant (95 % efficiency for Gaussian errors).
pub const HUBER_K: f64 = 1.345;

/// A row is flagged as an outlier when one of its equations is beyond this many robust
/// standard deviations.
pub const OUTLIER_SIGMAS: f64 = 4.0;

/// (unit label, factor from SI) of a parameter in the printed tables.
fn unit(id: ErrorId) -> (&'static str, f64) {
    match id.kind() {
        ErrorKind::Dz | ErrorKind::Length => ("µm", 1e6),
        ErrorKind::Angle | ErrorKind::Mount => ("µrad", 1e6),
    }
}

/// The ERRORS.toml keys of `selection`, in order, each once.
fn keys(selection: &Selection) -> Vec<&'static str> {
    let mut out: Vec<&'static str> = Vec::new();
    for id in &selection.0 {
        let k = match id {
            ErrorId::Dz(_) => "dz",
            ErrorId::Dl1 => "dl1",
            ErrorId::Dl2 => "dl2",
            ErrorId::Dphiz1 => "dphiz1",
            ErrorId::Dphiz2 => "dphiz2",
            ErrorId::MountRx(_) => "mount_rx",
            ErrorId::MountRy(_) => "mount_ry",
        };
        if !out.contains(&k) {
            out.push(k);
        }
    }
    out
}

/// `{key: value}` for the selected keys, arrays for the per-arm ones (SI units).
fn param_map(selection: &Selection, f: impl Fn(ErrorId) -> Value) -> Value {
    let mut m = Map::new();
    for k in keys(selection) {
        let v = match k {
            "dz" => Value::Array((0..6).map(|i| f(ErrorId::Dz(i))).collect()),
            "mount_rx" => Value::Array((0..6).map(|i| f(ErrorId::MountRx(i))).collect()),
            "mount_ry" => Value::Array((0..6).map(|i| f(ErrorId::MountRy(i))).collect()),
            "dl1" => f(ErrorId::Dl1),
            "dl2" => f(ErrorId::Dl2),
            "dphiz1" => f(ErrorId::Dphiz1),
            _ => f(ErrorId::Dphiz2),
        };
        m.insert(k.to_string(), v);
    }
    Value::Object(m)
}

fn summary(s: &ErrorStats) -> Value {
    let mut v = json!({
        "max_xy": s.max[0].max(s.max[1]),
        "max_ab": s.max[2].max(s.max[3]),
        "mean_xy": 0.5 * (s.mean[0] + s.mean[1]),
        "mean_ab": 0.5 * (s.mean[2] + s.mean[3]),
        "rms_xy": (0.5 * (s.rms[0].powi(2) + s.rms[1].powi(2))).sqrt(),
        "rms_ab": (0.5 * (s.rms[2].powi(2) + s.rms[3].powi(2))).sqrt(),
    });
    if let Some(zc) = &s.zc {
        v["max_z"] = json!(zc.max[0]);
        v["max_c"] = json!(zc.max[1]);
        v["mean_z"] = json!(zc.mean[0]);
        v["mean_c"] = json!(zc.mean[1]);
        v["rms_z"] = json!(zc.rms[0]);
        v["rms_c"] = json!(zc.rms[1]);
    }
    v
}

/// Per-coordinate values as JSON: x, y, a, b and, if measured, z, c.
fn coords(v: [f64; 4], zc: Option<[f64; 2]>) -> Value {
    let mut o = json!({"x": v[0], "y": v[1], "a": v[2], "b": v[3]});
    if let Some(zc) = zc {
        o["z"] = json!(zc[0]);
        o["c"] = json!(zc[1]);
    }
    o
}

/// A combination as text, components in units of each parameter's expected error.
fn combination_text(parameters: &[(String, f64)], selection: &Selection) -> String {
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

/// Runs the calibration; returns the tables or the JSON.
pub fn run(args: &Args) -> Result<String, CliError> {
    let gpath = args.geometry.unwrap_or(Path::new(DEFAULT_GEOMETRY));
    let g = load_geometry(gpath)?;
    let spec = g.measurement().ok_or_else(|| {
        CliError(format!(
            "{}: no [measurement] table: the set-up (laser, l1, l2, PSDs) is needed",
            gpath.display()
        ))
    })?;
    let file = args.measurements.display().to_string();
    let six_in_file = has_third_sensor(args.measurements);
    let kind = match args.setup {
        Some(a) => a.kind(),
        None if six_in_file => SetupKind::SixDof,
        None => SetupKind::TwoPsd,
    };
    if kind == SetupKind::SixDof && !six_in_file && args.measurements.is_file() {
        return Err(CliError(format!(
            "{file}: --setup six-dof needs PSD 3's readings, but the header has no columns \
             y3, z3; simulate with `flexfit simulate --setup six-dof` or use --setup two-psd"
        )));
    }
    if let Some(p) = args.validate
        && kind == SetupKind::SixDof
        && !has_third_sensor(p)
        && p.is_file()
    {
        return Err(CliError(format!(
            "{}: the calibration uses the six-DOF set-up but the held-out file has no PSD 3 \
             columns y3, z3; give a six-DOF file or --setup two-psd",
            p.display()
        )));
    }
    let setup = Setup::from_spec(spec).with_kind(kind);
    let rows_per_pose = kind.rows();
    let keys_given: Vec<&str> = args.params.split(',').collect();
    let selection =
        Selection::from_keys(&keys_given).map_err(|e| CliError(format!("--params: {e}")))?;
    let (meas, lines) = read_measurements(args.measurements, setup.half_size)?;
    let held = match args.validate {
        Some(p) => Some(read_measurements(p, setup.half_size)?),
        None => None,
    };
    let d = selection.len();
    if rows_per_pose * meas.len() < d {
        return Err(CliError(format!(
            "{file}: {} poses give {} equations ({rows_per_pose} per pose) for {d} parameters ({}): give at least {} poses",
            meas.len(),
            rows_per_pose * meas.len(),
            keys(&selection).join(", "),
            d.div_ceil(rows_per_pose)
        )));
    }
    if let Some(k) = args.rank
        && (k == 0 || k > d)
    {
        return Err(CliError(format!(
            "--rank {k}: between 1 and the number of parameters, {d}"
        )));
    }
    let nominal_model = nominal_model(&g, gpath, args.model)?;
    let nominal = nominal_model.manipulator;
    let place = |row: usize| {
        format!(
            "{file}: line {}",
            lines.get(row.wrapping_sub(1)).copied().unwrap_or(0)
        )
    };
    let problem = Identification::new(&nominal, Model::ImprovedDh, setup, selection.clone(), &meas)
        .map_err(|e| locate(e, &place))?
        .with_free_mirror(nominal_model.free_mirror);
    let check = match (&held, args.validate) {
        (Some((m, l)), Some(p)) => {
            let name = p.display().to_string();
            let place = |row: usize| {
                format!(
                    "{name}: line {}",
                    l.get(row.wrapping_sub(1)).copied().unwrap_or(0)
                )
            };
            Some(
                Identification::new(&nominal, Model::ImprovedDh, setup, selection.clone(), m)
                    .map_err(|e| locate(e, &place))?
                    .with_free_mirror(nominal_model.free_mirror),
            )
        }
        _ => None,
    };
    let check_place = |row: usize| match (&held, args.validate) {
        (Some((_, l)), Some(p)) => format!(
            "{}: line {}",
            p.display(),
            l.get(row.wrapping_sub(1)).copied().unwrap_or(0)
        ),
        _ => format!("held-out pose {row}"),
    };
    let started = std::time::Instant::now();
    let initial = GeometricErrors::default();
    let defaults = Options::default();
    let phi0 = problem
        .jacobian(&initial, defaults.step_factor)
        .map_err(|e| locate(e, &place))?;
    let weights = optimal_weights(&phi0, kind, &selection);
    let dec0 = Decomposition::of(&problem.weighted(&phi0, &weights))
        .map_err(|e| CliError(e.to_string()))?;
    let numerical_rank = dec0.rank(defaults.rank_rtol);
    if numerical_rank < d {
        let combos: Vec<String> = (numerical_rank..d)
            .map(|j| {
                let c = problem.combination(&dec0, j, &weights, &initial);
                let motion = c.motion.map_or(String::new(), |m| {
                    format!(
                        "; it moves the mirror by ({:.1}, {:.1}, {:.1}) µm, ({:.1}, {:.1}, {:.1}) µrad",
                        m[0] * 1e6,
                        m[1] * 1e6,
                        m[2] * 1e6,
                        m[3] * 1e6,
                        m[4] * 1e6,
                        m[5] * 1e6
                    )
                });
                format!(
                    "[{}] (σ{}/σ1 = {:.1e}{motion})",
                    combination_text(&c.parameters, &selection),
                    c.index,
                    c.relative
                )
            })
            .collect();
        let hint = match kind {
            SetupKind::TwoPsd => {
                " (the two-PSD set-up does not measure z and c; --setup six-dof adds PSD 3, \
                 which does)"
            }
            SetupKind::SixDof => "",
        };
        return Err(CliError(format!(
            "{file}: the {} poses cannot identify the {d} parameters with the {} set-up: \
             the identification Jacobian has rank {numerical_rank}; not determined (in \
             units of each parameter's expected error): {}. Add poses that excite them \
             (e.g. rotations about x and y at several positions) or leave them out with \
             --params{hint}",
            meas.len(),
            kind.name(),
            combos.join("; ")
        )));
    }
    let options = Options {
        weights: Some(weights.clone()),
        ..defaults.clone()
    };
    let points: Vec<RankPoint> = problem
        .rank_scan(&initial, &options, d, check.as_ref())
        .map_err(|e| locate(e, &place))?;
    let chosen = args
        .rank
        .or_else(|| choose_rank(&points))
        .unwrap_or(numerical_rank);
    let point = &points[chosen - 1];
    let robust = if args.robust {
        let opts = Options {
            rank: Some(chosen),
            ..options.clone()
        };
        Some(
            problem
                .calibrate_robust(&initial, &opts, HUBER_K)
                .map_err(|e| locate(e, &place))?,
        )
    } else {
        None
    };
    let cal = robust
        .as_ref()
        .map_or(&point.calibration, |r| &r.calibration);
    // Held-out errors of the reported estimate (recomputed when reweighted).
    let held_stats = match (&robust, &check) {
        (None, _) => point.check,
        (Some(_), Some(c)) => c.error_stats(
            &c.residual(&cal.estimate)
                .map_err(|e| locate(e, &check_place))?,
        ),
        (Some(_), None) => problem.error_stats(
            &problem
                .leave_one_out(&cal.estimate, &cal.weights, defaults.step_factor, chosen)
                .map_err(|e| locate(e, &place))?,
        ),
    };
    let flagged: Vec<(u64, f64, f64)> = robust.as_ref().map_or(Vec::new(), |r| {
        r.standardized
            .iter()
            .enumerate()
            .filter(|(_, u)| **u > OUTLIER_SIGMAS)
            .map(|(i, u)| {
                let w = r.row_weights[rows_per_pose * i..rows_per_pose * (i + 1)]
                    .iter()
                    .copied()
                    .fold(1.0, f64::min);
                (lines.get(i).copied().unwrap_or(0), *u, w)
            })
            .collect()
    });
    let elapsed = started.elapsed().as_secs_f64();
    let fit_eps = problem
        .residual(&cal.estimate)
        .map_err(|e| locate(e, &place))?;
    let fit = problem.error_stats(&fit_eps);
    let method = match args.validate {
        Some(p) => format!("held-out poses of {}", p.display()),
        None => format!("leave-one-out over the {} calibration poses", meas.len()),
    };
    let validation = match &check {
        Some(c) => {
            let before = c.residual(&initial).map_err(|e| locate(e, &check_place))?;
            let after = c
                .residual(&cal.estimate)
                .map_err(|e| locate(e, &check_place))?;
            Some((c.error_stats(&before), c.error_stats(&after)))
        }
        None => None,
    };
    // Singular values and small combinations at the final estimate.
    let phi = problem
        .jacobian(&cal.estimate, defaults.step_factor)
        .map_err(|e| locate(e, &place))?;
    let dec = Decomposition::of(&problem.weighted(&phi, &cal.weights))
        .map_err(|e| CliError(e.to_string()))?;
    let small: Vec<_> = (0..d)
        .filter(|&j| j + 1 == d || j >= chosen || dec.s[j] < 0.1 * dec.s[0])
        .map(|j| problem.combination(&dec, j, &cal.weights, &cal.estimate))
        .collect();
    let obs = observability(&dec.s, meas.len());
    let equations = rows_per_pose * meas.len();
    let dof = equations - chosen.min(equations - 1);
    let t = t_quantile_95(dof);
    if let Some(out) = args.out {
        write_calibrated(gpath, &g, &cal.estimate, out, args.measurements)?;
    }
    if args.json {
        let weights_json = {
            let mut cols = Map::new();
            for (k, w) in &cal.weights.kinds {
                let name = match k {
                    ErrorKind::Dz => "dz",
                    ErrorKind::Length => "length",
                    ErrorKind::Angle => "angle",
                    ErrorKind::Mount => "mount",
                };
                cols.insert(name.into(), json!(w));
            }
            json!({"translation": cal.weights.translation, "columns": cols})
        };
        let value = json!({
            "estimate": param_map(&selection, |id| json!(id.get(&cal.estimate))),
            "std": param_map(&selection, |id| json!(id.get(&cal.std))),
            "interval95": param_map(&selection, |id| {
                let (v, s) = (id.get(&cal.estimate), id.get(&cal.std));
                json!([v - t * s, v + t * s])
            }),
            "setup": kind.name(),
            "measured": kind.coordinates(),
            "singular_values": dec.s,
            "condition_number": dec.condition_number(),
            "rank": chosen,
            "numerical_rank": numerical_rank,
            "weights": weights_json,
            "observability": obs,
            "rank_selection": {
                "method": method,
                "forced": args.rank.is_some(),
                "points": points.iter().map(|p| json!({
                    "kept": p.kept,
                    "fit_norm": p.fit_norm,
                    "check_norm": p.check_norm,
                    "check": summary(&p.check),
                })).collect::<Vec<_>>(),
            },
            "iterations": cal.iterations.iter().map(|it| json!({
                "mean": coords(it.mean, it.zc.map(|z: ZcStats| z.mean)),
                "max": coords(it.max, it.zc.map(|z: ZcStats| z.max)),
                "update": param_map(&selection, |id| json!(id.get(&it.update))),
            })).collect::<Vec<_>>(),
            "converged": cal.converged,
            "sigma": cal.sigma,
            "residual": {
                "calibration": summary(&fit),
                "held_out": summary(&held_stats),
                "held_out_source": method,
            },
            "validation": validation.map(|(b, a)| {
                let (sb, sa) = (summary(&b), summary(&a));
                json!({
                    "max_xy": sa["max_xy"], "max_ab": sa["max_ab"],
                    "mean_xy": sa["mean_xy"], "mean_ab": sa["mean_ab"],
                    "before": sb, "after": sa,
                })
            }),
            "robust": robust.as_ref().map(|r| json!({
                "huber_k": HUBER_K,
                "scale": r.scale,
                "iterations": r.iterations,
                "flagged": flagged.iter().map(|(line, u, w)| json!({
                    "line": line, "standardized": u, "weight": w,
                })).collect::<Vec<_>>(),
            })),
            "identifiable": cal.identified,
            "combinations": small,
            "poses": meas.len(),
            "model": {
                "name": nominal_model.model.name(),
                "load_shift": nominal_model.load_correction,
                // generated or fitted together with the load-dependent correction
                "free_mirror": if nominal_model.free_mirror.is_some() {
                    nominal_model.load_correction
                } else {
                    "none"
                },
                "description": nominal_model.description,
            },
            "time": elapsed,
        });
        let mut s = serde_json::to_string_pretty(&value).map_err(|e| CliError(e.to_string()))?;
        s.push('\n');
        return Ok(s);
    }
    // Tables.
    let mut o = String::new();
    let _ = writeln!(
        o,
        "calibration of the {} model of {} from {} ({} poses, {} equations: {} of the {} set-up), parameters: {}",
        nominal_model.model.name(),
        gpath.display(),
        file,
        meas.len(),
        equations,
        kind.coordinates().join(", "),
        kind.name(),
        selection
            .0
            .iter()
            .map(|id| id.name())
            .collect::<Vec<_>>()
            .join(", ")
    );
    let _ = writeln!(o, "model: {}", nominal_model.description);
    let _ = writeln!(
        o,
        "\nweights (chosen to minimise the condition number of W Φ D):"
    );
    let _ = writeln!(
        o,
        "  {} rows: {:.4} rad/m ({} rows: 1)",
        if kind == SetupKind::SixDof {
            "x, y, z"
        } else {
            "x, y"
        },
        cal.weights.translation,
        if kind == SetupKind::SixDof {
            "a, b, c"
        } else {
            "a, b"
        }
    );
    for (k, w) in &cal.weights.kinds {
        let _ = writeln!(o, "  column {k:?}: {w:.4}");
    }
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
    for c in &small {
        let _ = write!(
            o,
            "  σ{}: {}",
            c.index,
            combination_text(&c.parameters, &selection)
        );
        if let Some(m) = c.motion {
            let _ = write!(
                o,
                "\n       moves x, y, z by {:.2}, {:.2}, {:.2} µm; a, b, c by {:.2}, {:.2}, {:.2} µrad",
                m[0] * 1e6,
                m[1] * 1e6,
                m[2] * 1e6,
                m[3] * 1e6,
                m[4] * 1e6,
                m[5] * 1e6
            );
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
    for p in &points {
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
    let _ = writeln!(
        o,
        "rank {chosen} {} (numerical rank {numerical_rank})",
        if args.rank.is_some() {
            "as given by --rank".to_string()
        } else {
            format!("chosen by {method}: the fewest within 1 % of the smallest held-out norm")
        }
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
    if kind == SetupKind::SixDof {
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
    for id in &selection.0 {
        let (u, f) = unit(*id);
        let _ = write!(o, "  {:>12}", format!("{} [{u}]", id.name()));
        for it in &cal.iterations {
            let _ = write!(o, " {:>12.5}", id.get(&it.update) * f);
        }
        o.push('\n');
    }
    let _ = writeln!(
        o,
        "\nestimate (σ̂ = {:.4} µrad weighted RMS residual; std from the {chosen} kept SVD components, 95 % intervals with Student's t, {dof} dof, t = {t:.3}):",
        cal.sigma * 1e6
    );
    let _ = writeln!(
        o,
        "  {:>16} {:>14} {:>12} {:>30}",
        "parameter", "estimate", "std", "95 % interval"
    );
    for id in &selection.0 {
        let (u, f) = unit(*id);
        let (v, s) = (id.get(&cal.estimate), id.get(&cal.std));
        let _ = writeln!(
            o,
            "  {:>16} {:>14.4} {:>12.4} {:>30}",
            format!("{} [{u}]", id.name()),
            v * f,
            s * f,
            format!("[{:.4}, {:.4}]", (v - t * s) * f, (v + t * s) * f)
        );
    }
    residual_lines(&mut o, "\nresidual on the calibration poses", &fit);
    residual_lines(&mut o, &format!("held out ({method})"), &held_stats);
    if let Some(r) = &robust {
        let _ = writeln!(
            o,
            "\nrobust (Huber, k = {HUBER_K}) reweighting: {} iterations, robust σ of W ε {:.4} µrad",
            r.iterations,
            r.scale * 1e6
        );
        if flagged.is_empty() {
            let _ = writeln!(o, "  no row beyond {OUTLIER_SIGMAS} robust σ");
        }
        for (line, u, w) in &flagged {
            let _ = writeln!(
                o,
                "  outlier: {file}: line {line}: {u:.1} robust σ, weight {w:.3}"
            );
        }
    }
    if let Some((b, a)) = &validation {
        let _ = writeln!(
            o,
            "\nvalidation on {}:",
            args.validate
                .map_or(String::new(), |p| p.display().to_string())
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
    if let Some(out) = args.out {
        let _ = writeln!(o, "\nwrote the calibrated geometry to {}", out.display());
    }
    let _ = writeln!(o, "\ntime: {elapsed:.3} s");
    Ok(o)
}

/// Writes the geometry file at `gpath` with the estimate applied: `dz`, `mount_rx`,
/// `mount_ry` added to each `[[arms]]` entry, Δl1, Δl2, Δφz1, Δφz2 to `[measurement]`'s
/// l1, l2, phi_z1, phi_z2; the rest of the file (comments, layout) is kept. (Exact for a
/// file with zero mounting rotations; otherwise the rotations compose to first order.)
pub fn write_calibrated(
    gpath: &Path,
    g: &Geometry,
    estimate: &GeometricErrors,
    out: &Path,
    measurements: &Path,
) -> Result<(), CliError> {
    let file = gpath.display();
    let text = std::fs::read_to_string(gpath)
        .map_err(|e| CliError(format!("{file}: cannot read: {e}")))?;
    let mut doc: toml_edit::DocumentMut = text
        .parse()
        .map_err(|e| CliError(format!("{file}: malformed TOML: {e}")))?;
    fn set(table: &mut dyn toml_edit::TableLike, key: &str, v: f64) {
        match table.get_mut(key).and_then(|i| i.as_value_mut()) {
            Some(old) => {
                let decor = old.decor().clone();
                *old = toml_edit::Value::from(v);
                *old.decor_mut() = decor;
            }
            None => {
                table.insert(key, toml_edit::value(v));
            }
        }
    }
    let spec = g.spec();
    {
        let arms = doc
            .get_mut("arms")
            .and_then(|a| a.as_array_of_tables_mut())
            .ok_or_else(|| CliError(format!("{file}: no [[arms]] array of tables to update")))?;
        for (i, t) in arms.iter_mut().enumerate().take(6) {
            let a = &spec.arms[i];
            set(t, "dz", a.dz + estimate.dz[i]);
            set(t, "mount_rx", a.mount_rx + estimate.mount_rx[i]);
            set(t, "mount_ry", a.mount_ry + estimate.mount_ry[i]);
        }
    }
    if let Some(m) = spec.measurement {
        let t = doc
            .get_mut("measurement")
            .and_then(|t| t.as_table_like_mut())
            .ok_or_else(|| CliError(format!("{file}: no [measurement] table to update")))?;
        set(t, "l1", m.l1 + estimate.dl1);
        set(t, "l2", m.l2 + estimate.dl2);
        set(t, "phi_z1", m.phi_z1 + estimate.dphiz1);
        set(t, "phi_z2", m.phi_z2 + estimate.dphiz2);
    }
    let header = format!(
        "# Calibrated by `flexfit calibrate {}` from {file}: dz, mount_rx, mount_ry of\n\
         # [[arms]] and l1, l2, phi_z1, phi_z2 of [measurement] carry the estimate.\n",
        measurements.display()
    );
    let new_text = format!("{header}{doc}");
    let name = out.display().to_string();
    Geometry::from_str(&new_text, &name)
        .map_err(|e| CliError(format!("the calibrated geometry does not validate: {e}")))?;
    write_atomic(out, new_text.as_bytes())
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
