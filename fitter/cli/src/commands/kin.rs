//! `flexfit ik` and `flexfit fk`: inverse and forward kinematics of one input or a CSV
//! batch, by any of the models.

use super::csv_table::{parse_number, read_table};
use super::{CliError, DEFAULT_GEOMETRY, load_geometry};
use crate::hinge::fit::ParityChoice;
use crate::hinge::polynomial::Objective;
use flexfit_kinematics::{FreeMirror, Manipulator, Model, Pose};
use flexfit_reference::mechanism::{Forward, Inverse};
use flexfit_reference::solve::SolverOptions;
use serde::Serialize;
use std::fmt::Write;
use std::path::Path;

/// Column names of a pose file, in order (m, m, m, rad, rad, rad).
pub const POSE_COLUMNS: [&str; 6] = ["x", "y", "z", "a", "b", "c"];

/// Column names of a set-point file, in order (m).
pub const ACTUATOR_COLUMNS: [&str; 6] = ["r1", "r2", "r3", "r4", "r5", "r6"];

/// `--model` as the command line spells it.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum ModelArg {
    /// Rigid links between spherical joints (paper section 2.3).
    FirstOrder,
    /// Serial chains with ideal hinges.
    BasicDh,
    /// Serial chains with pivot-shifting hinges, fitted from the geometry's sweeps now.
    ImprovedDh,
    /// The improved model plus the load-dependent set-point correction, both fitted from
    /// the geometry now (the correction samples the full flexure model: ~12 s).
    #[value(name = "improved-dh+load")]
    ImprovedDhLoad,
    /// The improved model with the load-dependent correction and the constants baked into
    /// the flexfit-generated crate (`inverse`/`forward`: the mirror held, as the flexure
    /// model's inverse analysis).
    Generated,
    /// The generated crate for a free mirror (`inverse_free_mirror`/`forward_free_mirror`:
    /// the model plus the free mirror's pose shift, as the flexure model's forward
    /// analysis, i.e. a real mount).
    #[value(name = "generated+free")]
    GeneratedFree,
    /// The full flexure model (78 beam members), solved by the reference solver; batch
    /// rows continue from the previous row's solution.
    Reference,
}

impl ModelArg {
    /// The name used on the command line and in the JSON output.
    pub fn name(self) -> &'static str {
        match self {
            ModelArg::FirstOrder => "first-order",
            ModelArg::BasicDh => "basic-dh",
            ModelArg::ImprovedDh => "improved-dh",
            ModelArg::ImprovedDhLoad => "improved-dh+load",
            ModelArg::Generated => "generated",
            ModelArg::GeneratedFree => "generated+free",
            ModelArg::Reference => "reference",
        }
    }
}

/// Parses exactly six comma-separated finite numbers; `names` label them in messages.
fn parse_list(s: &str, names: [&str; 6], unit: &str) -> Result<[f64; 6], String> {
    let fields: Vec<&str> = s.split(',').map(str::trim).collect();
    if fields.len() != 6 {
        return Err(format!(
            "expected exactly 6 comma-separated numbers {} ({unit}), got {} field{}",
            names.join(","),
            fields.len(),
            if fields.len() == 1 { "" } else { "s" }
        ));
    }
    let mut out = [0.0; 6];
    for ((v, f), name) in out.iter_mut().zip(&fields).zip(names) {
        *v = parse_number(f).map_err(|why| format!("{name}: {why}"))?;
    }
    Ok(out)
}

/// clap value parser of `--pose X,Y,Z,A,B,C` (m, rad).
pub fn parse_pose(s: &str) -> Result<[f64; 6], String> {
    parse_list(s, POSE_COLUMNS, "m, m, m, rad, rad, rad")
}

/// clap value parser of `--actuators R1,...,R6` (m).
pub fn parse_actuators(s: &str) -> Result<[f64; 6], String> {
    parse_list(s, ACTUATOR_COLUMNS, "m")
}

/// Reads a CSV batch whose header is exactly `columns` (see [`read_table`]), one row
/// of six finite numbers a line; returns each row with its 1-based line.
pub fn read_batch(path: &Path, columns: [&str; 6]) -> Result<Vec<(u64, [f64; 6])>, CliError> {
    Ok(read_table(path, &columns)?
        .into_iter()
        .map(|(line, row)| (line, std::array::from_fn(|k| row[k])))
        .collect())
}

/// A model ready to evaluate, and what it was built from (for the table header).
struct Solver {
    backend: Backend,
    source: String,
}

/// What evaluates the kinematics: a kinematic model over its parameters, or the full
/// flexure model (whose analyses are built on first use and then warm-started).
enum Backend {
    /// The model over its parameters, with the free mirror's pose shift for a free mirror.
    Kinematic(Box<Manipulator>, Model, Option<Box<FreeMirror>>),
    Reference {
        geometry: Box<flexfit_reference::geometry::Geometry>,
        inverse: Option<Box<Inverse>>,
        forward: Option<Box<Forward>>,
    },
}

impl Solver {
    /// Set-points (m) and joints of every arm for `pose`.
    fn ik(&mut self, pose: &[f64; 6]) -> Result<([f64; 6], [[f64; 6]; 6]), String> {
        match &mut self.backend {
            Backend::Kinematic(m, model, free) => {
                let mut p = Pose::from_array(*pose);
                if let Some(f) = free {
                    p = f.held_pose(&p).map_err(|e| e.to_string())?;
                }
                m.inverse_with_stats(*model, &p)
                    .map(|s| (s.actuators, s.joints))
                    .map_err(|e| e.to_string())
            }
            Backend::Reference {
                geometry, inverse, ..
            } => {
                if inverse.is_none() {
                    *inverse = Some(Box::new(
                        Inverse::new(geometry, SolverOptions::default())
                            .map_err(|e| e.to_string())?,
                    ));
                }
                let inv = inverse.as_mut().expect("built above");
                inv.solve(pose)
                    .map(|r| (r.actuators, r.joints))
                    .map_err(|e| e.to_string())
            }
        }
    }

    /// The pose (m, rad) for the set-points `actuators` (m).
    fn fk(&mut self, actuators: &[f64; 6]) -> Result<[f64; 6], String> {
        match &mut self.backend {
            Backend::Kinematic(m, model, free) => {
                let mut p = m.forward(*model, actuators).map_err(|e| e.to_string())?;
                if let Some(f) = free {
                    p = f.free_pose(&p).map_err(|e| e.to_string())?;
                }
                Ok(p.to_array())
            }
            Backend::Reference {
                geometry, forward, ..
            } => {
                if forward.is_none() {
                    *forward = Some(Box::new(
                        Forward::new(geometry, SolverOptions::default())
                            .map_err(|e| e.to_string())?,
                    ));
                }
                let f = forward.as_mut().expect("built above");
                f.solve(actuators)
                    .map(|r| r.pose)
                    .map_err(|e| e.to_string())
            }
        }
    }
}

fn solver(model: ModelArg, geometry: Option<&Path>) -> Result<Solver, CliError> {
    let kinematic = match model {
        ModelArg::FirstOrder => Model::FirstOrder,
        ModelArg::BasicDh => Model::BasicDh,
        ModelArg::ImprovedDh | ModelArg::ImprovedDhLoad => Model::ImprovedDh,
        ModelArg::Generated | ModelArg::GeneratedFree => return generated(model, geometry),
        ModelArg::Reference => {
            let path = geometry.unwrap_or(Path::new(DEFAULT_GEOMETRY));
            return Ok(Solver {
                backend: Backend::Reference {
                    geometry: Box::new(load_geometry(path)?),
                    inverse: None,
                    forward: None,
                },
                source: format!("{}, full flexure model", path.display()),
            });
        }
    };
    let path = geometry.unwrap_or(Path::new(DEFAULT_GEOMETRY));
    let g = load_geometry(path)?;
    let fits = if kinematic.pivot_shift() {
        // the same fit settings as `flexfit fit` with its defaults
        let (_, fits) =
            super::fit::fit_geometry(&g, path, Objective::L2, ParityChoice::Geometry, None)?;
        Some(fits)
    } else {
        None
    };
    let mut manipulator = crate::nominal::manipulator::manipulator(&g, fits.as_deref())
        .map_err(|e| CliError(format!("{}: {e}", path.display())))?;
    let load = model == ModelArg::ImprovedDhLoad;
    if load {
        let fit = crate::nominal::load_correction::fit_geometry(&g, &manipulator)
            .map_err(|e| CliError(format!("{}: {e}", path.display())))?;
        manipulator = crate::nominal::manipulator::with_load_correction(&manipulator, &fit.correction);
    }
    Ok(Solver {
        backend: Backend::Kinematic(Box::new(manipulator), kinematic, None),
        source: format!(
            "{}{}",
            path.display(),
            match (fits.is_some(), load) {
                (_, true) => ", pivot shifts and load-dependent correction fitted now",
                (true, false) => ", pivot shifts fitted now",
                (false, false) => "",
            }
        ),
    })
}

/// The model baked into flexfit-generated: its parameters with the improved D–H model,
/// which is what `flexfit_generated::inverse`/`forward` evaluate (here also the joints).
fn generated(model: ModelArg, geometry: Option<&Path>) -> Result<Solver, CliError> {
    // Silently ignoring the file would print numbers of a different geometry.
    if let Some(g) = geometry {
        return Err(CliError(format!(
            "--model {} uses the constants baked into the flexfit-generated crate, so \
             --geometry {} does not apply; regenerate it with `cargo xtask regenerate \
             --geometry {}` or use --model improved-dh+load",
            model.name(),
            g.display(),
            g.display()
        )));
    }
    let free = model == ModelArg::GeneratedFree;
    Ok(Solver {
        backend: Backend::Kinematic(
            Box::new(flexfit_generated::MANIPULATOR),
            Model::ImprovedDh,
            free.then(|| Box::new(flexfit_generated::FREE_MIRROR)),
        ),
        source: if free {
            "the constants baked into flexfit-generated, free mirror".into()
        } else {
            "the constants baked into flexfit-generated".into()
        },
    })
}

/// JSON output of both commands, SI units.
#[derive(Serialize)]
struct Output<R> {
    model: &'static str,
    results: Vec<R>,
}

/// One row of `flexfit ik --json`: either actuators and joints, or an error.
#[derive(Serialize)]
struct IkRow {
    /// x, y, z (m), a, b, c (rad).
    pose: [f64; 6],
    /// Set-points r1 … r6, m.
    #[serde(skip_serializing_if = "Option::is_none")]
    actuators: Option<[f64; 6]>,
    /// Per arm (r \[m\], θ1 … θ5 \[rad\]).
    #[serde(skip_serializing_if = "Option::is_none")]
    joints: Option<[[f64; 6]; 6]>,
    #[serde(skip_serializing_if = "Option::is_none")]
    error: Option<String>,
}

/// One row of `flexfit fk --json`: either the pose, or an error.
#[derive(Serialize)]
struct FkRow {
    /// Set-points r1 … r6, m.
    actuators: [f64; 6],
    /// x, y, z (m), a, b, c (rad).
    #[serde(skip_serializing_if = "Option::is_none")]
    pose: Option<[f64; 6]>,
    #[serde(skip_serializing_if = "Option::is_none")]
    error: Option<String>,
}

/// The inputs of a run with their labels for the table: the single value given on the
/// command line (row 1), or the file's rows (labelled by their line in the file, so that a
/// failed row is easy to find).
struct Inputs {
    label: &'static str,
    rows: Vec<(u64, [f64; 6])>,
}

fn inputs(
    single: Option<[f64; 6]>,
    file: Option<&Path>,
    columns: [&str; 6],
) -> Result<Inputs, CliError> {
    match (single, file) {
        (Some(v), None) => Ok(Inputs {
            label: "row",
            rows: vec![(1, v)],
        }),
        (None, Some(path)) => Ok(Inputs {
            label: "line",
            rows: read_batch(path, columns)?,
        }),
        // clap's argument group makes exactly one of them present
        _ => Err(CliError("give exactly one input".into())),
    }
}

fn to_json<T: Serialize>(value: &T) -> Result<String, CliError> {
    let mut s = serde_json::to_string_pretty(value).map_err(|e| CliError(e.to_string()))?;
    s.push('\n');
    Ok(s)
}

/// `flexfit ik`: set-points for each pose (`pose` or the rows of `poses`).
pub fn run_ik(
    model: ModelArg,
    pose: Option<[f64; 6]>,
    poses: Option<&Path>,
    geometry: Option<&Path>,
    json: bool,
) -> Result<String, CliError> {
    // Read the input first: a malformed file should not wait for the sweeps.
    let inputs = inputs(pose, poses, POSE_COLUMNS)?;
    let mut s = solver(model, geometry)?;
    let results: Vec<IkRow> = inputs
        .rows
        .iter()
        .map(|&(_, p)| match s.ik(&p) {
            Ok((actuators, joints)) => IkRow {
                pose: p,
                actuators: Some(actuators),
                joints: Some(joints),
                error: None,
            },
            Err(e) => IkRow {
                pose: p,
                actuators: None,
                joints: None,
                error: Some(e),
            },
        })
        .collect();
    if json {
        return to_json(&Output {
            model: model.name(),
            results,
        });
    }
    let mut out = String::new();
    let _ = writeln!(out, "model {} ({})", model.name(), s.source);
    let _ = write!(out, "{:>5}", inputs.label);
    for h in ["x [mm]", "y [mm]", "z [mm]"] {
        let _ = write!(out, " {h:>12}");
    }
    for h in ["a [mrad]", "b [mrad]", "c [mrad]"] {
        let _ = write!(out, " {h:>12}");
    }
    for i in 1..=6 {
        let _ = write!(out, " {:>13}", format!("r{i} [µm]"));
    }
    out.push('\n');
    for ((line, _), r) in inputs.rows.iter().zip(&results) {
        let _ = write!(out, "{line:>5}");
        // mm and mrad: both are 1e3 × the SI value
        for v in &r.pose {
            let _ = write!(out, " {:>12.6}", v * 1e3);
        }
        match (&r.actuators, &r.error) {
            (Some(a), _) => {
                for v in a {
                    let _ = write!(out, " {:>13.6}", v * 1e6);
                }
            }
            (None, Some(e)) => {
                let _ = write!(out, " error: {e}");
            }
            (None, None) => {}
        }
        out.push('\n');
    }
    Ok(out)
}

/// `flexfit fk`: the pose for each set of set-points (`actuators` or the rows of `file`).
pub fn run_fk(
    model: ModelArg,
    actuators: Option<[f64; 6]>,
    file: Option<&Path>,
    geometry: Option<&Path>,
    json: bool,
) -> Result<String, CliError> {
    let inputs = inputs(actuators, file, ACTUATOR_COLUMNS)?;
    let mut s = solver(model, geometry)?;
    let results: Vec<FkRow> = inputs
        .rows
        .iter()
        .map(|&(_, a)| match s.fk(&a) {
            Ok(p) => FkRow {
                actuators: a,
                pose: Some(p),
                error: None,
            },
            Err(e) => FkRow {
                actuators: a,
                pose: None,
                error: Some(e),
            },
        })
        .collect();
    if json {
        return to_json(&Output {
            model: model.name(),
            results,
        });
    }
    let mut out = String::new();
    let _ = writeln!(out, "model {} ({})", model.name(), s.source);
    let _ = write!(out, "{:>5}", inputs.label);
    for i in 1..=6 {
        let _ = write!(out, " {:>13}", format!("r{i} [µm]"));
    }
    for h in [
        "x [mm]", "y [mm]", "z [mm]", "a [mrad]", "b [mrad]", "c [mrad]",
    ] {
        let _ = write!(out, " {h:>12}");
    }
    out.push('\n');
    for ((line, _), r) in inputs.rows.iter().zip(&results) {
        let _ = write!(out, "{line:>5}");
        for v in &r.actuators {
            let _ = write!(out, " {:>13.6}", v * 1e6);
        }
        match (&r.pose, &r.error) {
            (Some(p), _) => {
                // mm and mrad: both are 1e3 × the SI value
                for v in p {
                    let _ = write!(out, " {:>12.6}", v * 1e3);
                }
            }
            (None, Some(e)) => {
                let _ = write!(out, " error: {e}");
            }
            (None, None) => {}
        }
        out.push('\n');
    }
    Ok(out)
}
