//! `flexfit ik` and `flexfit fk`: inverse and forward kinematics of one input or of a
//! CSV batch, by any of the models. A batch is streamed: each row is read, solved and
//! written before the next, so time is linear and memory bounded in the rows.

use crate::error::CliError;
use crate::input::csv_table::{Table, parse_number};
use crate::model::{ConstantsArg, ModelArg, build_model, generated, read_geometry};
use flexfit_fitter::nominal::{Constants, Nominal, from_generated};
use flexfit_kinematics::Pose;
use flexfit_reference::geometry::GeometryFile;
use flexfit_reference::mechanism::{Forward, Inverse};
use flexfit_reference::solve::SolverOptions;
use serde::Serialize;
use serde::ser::{SerializeSeq, SerializeStruct};
use std::cell::RefCell;
use std::fmt::Write as _;
use std::io::Write;
use std::path::{Path, PathBuf};

/// Column names of a pose file, in order (m, m, m, rad, rad, rad).
pub const POSE_COLUMNS: [&str; 6] = ["x", "y", "z", "a", "b", "c"];

/// Column names of a set-point file, in order (m).
pub const ACTUATOR_COLUMNS: [&str; 6] = ["r1", "r2", "r3", "r4", "r5", "r6"];

/// `flexfit ik --model M (--pose X,Y,Z,A,B,C | --poses FILE.csv) [--constants C]
/// [--geometry FILE] [--json]`.
#[derive(Debug, clap::Args)]
#[command(group(clap::ArgGroup::new("input").required(true).args(["pose", "poses"])))]
pub struct IkArgs {
    /// Kinematic model, or `reference` for the full flexure model.
    #[arg(long, value_enum)]
    model: ModelArg,
    /// Where the fitted parts of the model come from.
    #[arg(long, value_enum, default_value_t = ConstantsArg::Auto)]
    constants: ConstantsArg,
    /// One pose: x, y, z (m) and a, b, c (rad), comma-separated, e.g. 1e-4,0,0,0,0,-2e-3.
    #[arg(long, value_name = "X,Y,Z,A,B,C", allow_hyphen_values = true, value_parser = parse_pose)]
    pose: Option<[f64; 6]>,
    /// A CSV file of poses: header `x,y,z,a,b,c`, one pose a row, m and rad.
    #[arg(long, value_name = "FILE.csv")]
    poses: Option<PathBuf>,
    /// The geometry file [default: geometry/reference.toml].
    #[arg(long)]
    geometry: Option<PathBuf>,
    /// Print JSON (SI units) instead of a table.
    #[arg(long)]
    json: bool,
}

/// `flexfit fk --model M (--actuators R1,…,R6 | --actuators-file FILE.csv) [--constants C]
/// [--geometry FILE] [--json]`.
#[derive(Debug, clap::Args)]
#[command(group(clap::ArgGroup::new("input").required(true).args(["actuators", "actuators_file"])))]
pub struct FkArgs {
    /// Kinematic model, or `reference` for the full flexure model.
    #[arg(long, value_enum)]
    model: ModelArg,
    /// Where the fitted parts of the model come from.
    #[arg(long, value_enum, default_value_t = ConstantsArg::Auto)]
    constants: ConstantsArg,
    /// One set of set-points r1 … r6 (m), comma-separated.
    #[arg(long, value_name = "R1,...,R6", allow_hyphen_values = true, value_parser = parse_actuators)]
    actuators: Option<[f64; 6]>,
    /// A CSV file of set-points: header `r1,r2,r3,r4,r5,r6`, one set a row, m.
    #[arg(long, value_name = "FILE.csv")]
    actuators_file: Option<PathBuf>,
    /// The geometry file [default: geometry/reference.toml].
    #[arg(long)]
    geometry: Option<PathBuf>,
    /// Print JSON (SI units) instead of a table.
    #[arg(long)]
    json: bool,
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

/// What evaluates the kinematics: a nominal model, or the full flexure model (whose
/// analyses are built on first use and then continue from the previous row).
enum Solver {
    Kinematic(Box<Nominal>),
    Reference {
        geometry: Box<GeometryFile>,
        inverse: Option<Box<Inverse>>,
        forward: Option<Box<Forward>>,
    },
}

/// Largest |hinge angle| of the full flexure model's rows, rad: the geometry's fitted
/// range, beyond which a flexure hinge is not an elastic joint any more (the kinematic
/// models refuse such poses themselves).
fn check_hinge_angles(joints: &[[f64; 6]; 6], range: f64) -> Result<(), String> {
    for (arm, q) in joints.iter().enumerate() {
        for (k, th) in q[1..].iter().enumerate() {
            if th.abs() > range {
                return Err(format!(
                    "hinge angle θ{} of arm {} is {:.1}°, beyond the geometry's fitted range \
                     ±{:.1}° ([fit] range): no flexure bends that far elastically",
                    k + 1,
                    arm + 1,
                    th.to_degrees(),
                    range.to_degrees()
                ));
            }
        }
    }
    Ok(())
}

impl Solver {
    fn new(
        model: ModelArg,
        constants: ConstantsArg,
        geometry: Option<&Path>,
    ) -> Result<(Solver, String), CliError> {
        // the generated crate's constants are a model of their own: no file needed
        if let (Some(kind), None) = (model.kind(), geometry)
            && model.constants(constants)? == Constants::Generated
        {
            let nominal = from_generated(kind, &generated());
            let source = format!(
                "the constants baked into flexfit-generated: {}",
                nominal.description()
            );
            return Ok((Solver::Kinematic(Box::new(nominal)), source));
        }
        let g = read_geometry(geometry)?;
        match model.kind() {
            None => {
                let source = format!("{}, full flexure model", g.path.display());
                Ok((
                    Solver::Reference {
                        geometry: Box::new(g),
                        inverse: None,
                        forward: None,
                    },
                    source,
                ))
            }
            Some(kind) => {
                let nominal = build_model(&g, kind, model.constants(constants)?)?;
                let source = format!("{}: {}", g.path.display(), nominal.description());
                Ok((Solver::Kinematic(Box::new(nominal)), source))
            }
        }
    }

    /// Set-points (m) and joints of every arm for `pose`.
    fn ik(&mut self, pose: &[f64; 6]) -> Result<([f64; 6], [[f64; 6]; 6]), String> {
        match self {
            Solver::Kinematic(n) => {
                let held = n
                    .held_pose(&Pose::from_array(*pose))
                    .map_err(|e| e.to_string())?;
                n.manipulator
                    .inverse_with_stats(n.model(), &held)
                    .map(|s| (s.actuators, s.joints))
                    .map_err(|e| e.to_string())
            }
            Solver::Reference {
                geometry, inverse, ..
            } => {
                if inverse.is_none() {
                    *inverse = Some(Box::new(
                        Inverse::new(&geometry.geometry, SolverOptions::default())
                            .map_err(|e| e.to_string())?,
                    ));
                }
                let inv = inverse.as_mut().ok_or("no inverse analysis")?;
                let r = inv.solve(pose).map_err(|e| e.to_string())?;
                check_hinge_angles(&r.joints, geometry.geometry.fit().range)?;
                Ok((r.actuators, r.joints))
            }
        }
    }

    /// The pose (m, rad) for the set-points `actuators` (m).
    fn fk(&mut self, actuators: &[f64; 6]) -> Result<[f64; 6], String> {
        match self {
            Solver::Kinematic(n) => n
                .forward(actuators)
                .map(|p| p.to_array())
                .map_err(|e| e.to_string()),
            Solver::Reference {
                geometry, forward, ..
            } => {
                if forward.is_none() {
                    *forward = Some(Box::new(
                        Forward::new(&geometry.geometry, SolverOptions::default())
                            .map_err(|e| e.to_string())?,
                    ));
                }
                let f = forward.as_mut().ok_or("no forward analysis")?;
                f.solve(actuators)
                    .map(|r| r.pose)
                    .map_err(|e| e.to_string())
            }
        }
    }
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

/// The inputs of a run: the single value given on the command line (row 1), or the
/// rows of a file, read one at a time (labelled by their line, so that a failed row is
/// easy to find).
enum Inputs {
    Single(Option<[f64; 6]>),
    File(Box<Table<std::io::BufReader<std::fs::File>>>),
}

impl Inputs {
    fn open(
        single: Option<[f64; 6]>,
        file: Option<&Path>,
        columns: [&str; 6],
    ) -> Result<Inputs, CliError> {
        match (single, file) {
            (Some(v), None) => Ok(Inputs::Single(Some(v))),
            (None, Some(path)) => Ok(Inputs::File(Box::new(Table::open(path, &columns)?))),
            // clap's argument group makes exactly one of them present
            _ => Err(CliError::fail("give exactly one input")),
        }
    }

    fn label(&self) -> &'static str {
        match self {
            Inputs::Single(_) => "row",
            Inputs::File(_) => "line",
        }
    }

    fn next(&mut self) -> Result<Option<(u64, [f64; 6])>, CliError> {
        match self {
            Inputs::Single(v) => Ok(v.take().map(|v| (1, v))),
            Inputs::File(t) => Ok(t
                .next_row()?
                .map(|(line, row)| (line, std::array::from_fn(|k| row[k])))),
        }
    }
}

/// The rows of a run as they are solved, serialised as a JSON array while the input
/// is read; the first input error stops the array and is kept for the caller.
struct Streamed<'a, R> {
    rows: RefCell<&'a mut dyn FnMut() -> Result<Option<R>, CliError>>,
    failure: RefCell<Option<CliError>>,
}

impl<R: Serialize> Serialize for Streamed<'_, R> {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        let mut seq = s.serialize_seq(None)?;
        loop {
            let next = (self.rows.borrow_mut())();
            match next {
                Ok(Some(row)) => seq.serialize_element(&row)?,
                Ok(None) => break,
                Err(e) => {
                    *self.failure.borrow_mut() = Some(e);
                    break;
                }
            }
        }
        seq.end()
    }
}

/// `{"model": …, "results": [rows…]}`, pretty, written while `next` yields rows.
fn stream_json<R: Serialize>(
    model: &str,
    next: &mut dyn FnMut() -> Result<Option<R>, CliError>,
    out: &mut dyn Write,
) -> Result<(), CliError> {
    struct Output<'a, R> {
        model: &'a str,
        results: Streamed<'a, R>,
    }
    impl<R: Serialize> Serialize for Output<'_, R> {
        fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
            let mut st = s.serialize_struct("Output", 2)?;
            st.serialize_field("model", self.model)?;
            st.serialize_field("results", &self.results)?;
            st.end()
        }
    }
    let output = Output {
        model,
        results: Streamed {
            rows: RefCell::new(next),
            failure: RefCell::new(None),
        },
    };
    let written = serde_json::to_writer_pretty(&mut *out, &output);
    if let Some(e) = output.results.failure.into_inner() {
        return Err(e);
    }
    written.map_err(|e| match e.io_error_kind() {
        Some(std::io::ErrorKind::BrokenPipe) => CliError::Closed,
        _ => CliError::fail(format!("cannot write the output: {e}")),
    })?;
    out.write_all(b"\n")
        .map_err(|e| CliError::output("the output", &e))
}

fn write(out: &mut dyn Write, text: &str) -> Result<(), CliError> {
    out.write_all(text.as_bytes())
        .map_err(|e| CliError::output("the output", &e))
}

/// `flexfit ik`: set-points for each pose.
pub fn run_ik(args: &IkArgs, out: &mut dyn Write) -> Result<(), CliError> {
    // Read the header first: a malformed file should not wait for the fits.
    let mut inputs = Inputs::open(args.pose, args.poses.as_deref(), POSE_COLUMNS)?;
    let label = inputs.label();
    let (mut s, source) = Solver::new(args.model, args.constants, args.geometry.as_deref())?;
    let mut next = || -> Result<Option<(u64, IkRow)>, CliError> {
        let Some((line, p)) = inputs.next()? else {
            return Ok(None);
        };
        let row = match s.ik(&p) {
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
        };
        Ok(Some((line, row)))
    };
    if args.json {
        return stream_json(
            args.model.name(),
            &mut || next().map(|r| r.map(|(_, row)| row)),
            out,
        );
    }
    let mut header = format!("model {} ({source})\n{label:>5}", args.model.name());
    for h in [
        "x [mm]", "y [mm]", "z [mm]", "a [mrad]", "b [mrad]", "c [mrad]",
    ] {
        let _ = write!(header, " {h:>12}");
    }
    for i in 1..=6 {
        let _ = write!(header, " {:>13}", format!("r{i} [µm]"));
    }
    header.push('\n');
    write(out, &header)?;
    let mut line_text = String::new();
    while let Some((line, r)) = next()? {
        line_text.clear();
        let _ = write!(line_text, "{line:>5}");
        // mm and mrad: both are 1e3 × the SI value
        for v in &r.pose {
            let _ = write!(line_text, " {:>12.6}", v * 1e3);
        }
        match (&r.actuators, &r.error) {
            (Some(a), _) => {
                for v in a {
                    let _ = write!(line_text, " {:>13.6}", v * 1e6);
                }
            }
            (None, Some(e)) => line_text.push_str(&format!(" error: {e}")),
            (None, None) => {}
        }
        line_text.push('\n');
        write(out, &line_text)?;
    }
    Ok(())
}

/// `flexfit fk`: the pose for each set of set-points.
pub fn run_fk(args: &FkArgs, out: &mut dyn Write) -> Result<(), CliError> {
    let mut inputs = Inputs::open(
        args.actuators,
        args.actuators_file.as_deref(),
        ACTUATOR_COLUMNS,
    )?;
    let label = inputs.label();
    let (mut s, source) = Solver::new(args.model, args.constants, args.geometry.as_deref())?;
    let mut next = || -> Result<Option<(u64, FkRow)>, CliError> {
        let Some((line, a)) = inputs.next()? else {
            return Ok(None);
        };
        let row = match s.fk(&a) {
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
        };
        Ok(Some((line, row)))
    };
    if args.json {
        return stream_json(
            args.model.name(),
            &mut || next().map(|r| r.map(|(_, row)| row)),
            out,
        );
    }
    let mut header = format!("model {} ({source})\n{label:>5}", args.model.name());
    for i in 1..=6 {
        let _ = write!(header, " {:>13}", format!("r{i} [µm]"));
    }
    for h in [
        "x [mm]", "y [mm]", "z [mm]", "a [mrad]", "b [mrad]", "c [mrad]",
    ] {
        let _ = write!(header, " {h:>12}");
    }
    header.push('\n');
    write(out, &header)?;
    let mut line_text = String::new();
    while let Some((line, r)) = next()? {
        line_text.clear();
        let _ = write!(line_text, "{line:>5}");
        for v in &r.actuators {
            let _ = write!(line_text, " {:>13.6}", v * 1e6);
        }
        match (&r.pose, &r.error) {
            // mm and mrad: both are 1e3 × the SI value
            (Some(p), _) => {
                for v in p {
                    let _ = write!(line_text, " {:>12.6}", v * 1e3);
                }
            }
            (None, Some(e)) => line_text.push_str(&format!(" error: {e}")),
            (None, None) => {}
        }
        line_text.push('\n');
        write(out, &line_text)?;
    }
    Ok(())
}

/// A pose file's rows, for the commands that hold a (small) pose set: at most
/// `max_rows`, each with its 1-based line.
pub fn read_poses(path: &Path, max_rows: usize) -> Result<Vec<(u64, [f64; 6])>, CliError> {
    Ok(Table::open(path, &POSE_COLUMNS)?
        .collect(max_rows)?
        .into_iter()
        .map(|(line, row)| (line, std::array::from_fn(|k| row[k])))
        .collect())
}
