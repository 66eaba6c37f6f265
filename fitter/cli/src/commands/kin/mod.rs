//! `flexfit ik` and `flexfit fk`: inverse and forward kinematics of one input or of a
//! CSV batch, by any of the models. A batch is streamed a chunk of rows at a time (read,
//! solved, written), so time is linear and memory bounded in the rows.

mod solver;

use crate::error::CliError;
use crate::input::csv_table::{Table, parse_number};
use crate::model::{ConstantsArg, ModelArg};
use rayon::prelude::*;
use serde::Serialize;
use solver::Solver;
use std::fmt::Write as _;
use std::io::Write;
use std::path::{Path, PathBuf};

/// Column names of a pose file, in order (m, m, m, rad, rad, rad).
pub const POSE_COLUMNS: [&str; 6] = ["x", "y", "z", "a", "b", "c"];

/// Column names of a set-point file, in order (m).
pub const ACTUATOR_COLUMNS: [&str; 6] = ["r1", "r2", "r3", "r4", "r5", "r6"];

/// What `ik` and `fk` share: the model, its constants, the geometry, the output.
#[derive(Debug, clap::Args)]
pub struct KinArgs {
    /// Kinematic model, or `reference` for the full flexure model.
    #[arg(long, value_enum)]
    model: ModelArg,
    /// Where the fitted parts of the model come from.
    #[arg(long, value_enum, default_value_t = ConstantsArg::Auto)]
    constants: ConstantsArg,
    /// The geometry file [default: geometry/reference.toml].
    #[arg(long)]
    geometry: Option<PathBuf>,
    /// Print JSON (SI units) instead of a table.
    #[arg(long)]
    json: bool,
}

/// `flexfit ik --model M (--pose X,Y,Z,A,B,C | --poses FILE.csv) [--constants C]
/// [--geometry FILE] [--json]`.
#[derive(Debug, clap::Args)]
#[command(group(clap::ArgGroup::new("input").required(true).args(["pose", "poses"])))]
pub struct IkArgs {
    #[command(flatten)]
    kin: KinArgs,
    /// One pose: x, y, z (m) and a, b, c (rad), comma-separated, e.g. 1e-4,0,0,0,0,-2e-3.
    #[arg(long, value_name = "X,Y,Z,A,B,C", allow_hyphen_values = true, value_parser = parse_pose)]
    pose: Option<[f64; 6]>,
    /// A CSV file of poses: header `x,y,z,a,b,c`, one pose a row, m and rad.
    #[arg(long, value_name = "FILE.csv")]
    poses: Option<PathBuf>,
}

/// `flexfit fk --model M (--actuators R1,…,R6 | --actuators-file FILE.csv) [--constants C]
/// [--geometry FILE] [--json]`.
#[derive(Debug, clap::Args)]
#[command(group(clap::ArgGroup::new("input").required(true).args(["actuators", "actuators_file"])))]
pub struct FkArgs {
    #[command(flatten)]
    kin: KinArgs,
    /// One set of set-points r1 … r6 (m), comma-separated.
    #[arg(long, value_name = "R1,...,R6", allow_hyphen_values = true, value_parser = parse_actuators)]
    actuators: Option<[f64; 6]>,
    /// A CSV file of set-points: header `r1,r2,r3,r4,r5,r6`, one set a row, m.
    #[arg(long, value_name = "FILE.csv")]
    actuators_file: Option<PathBuf>,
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

    /// Up to `n` more inputs with their lines (none at the end), and the error of a row
    /// that could not be read, which ends the chunk: the rows before it are still
    /// solved and written.
    fn chunk(&mut self, n: usize) -> (Vec<(u64, [f64; 6])>, Option<CliError>) {
        match self {
            Inputs::Single(v) => (v.take().map(|v| vec![(1, v)]).unwrap_or_default(), None),
            Inputs::File(t) => {
                let mut out = Vec::with_capacity(n);
                while out.len() < n {
                    match t.next_row() {
                        Ok(Some((line, row))) => out.push((line, std::array::from_fn(|k| row[k]))),
                        Ok(None) => break,
                        Err(e) => return (out, Some(e)),
                    }
                }
                (out, None)
            }
        }
    }
}

/// Rows read, solved and written at a time: memory stays bounded whatever the file's
/// length, and a kinematic model solves a chunk on every core.
const CHUNK: usize = 4096;

/// Inputs with the line of each: a pose or six set-points (SI units).
type Rows = [(u64, [f64; 6])];

/// Reads `inputs` a chunk at a time, solves each chunk with `solve`, and writes the
/// rows in order: as JSON (`{"model": …, "results": [row, …]}`, each row serialised on
/// a line of its own) or as the table of `header` and `line` (which formats a row
/// with its input's line). A row that cannot be read ends the batch with its error,
/// after the rows before it are written (and the JSON document closed, so that what
/// was computed can still be parsed).
fn run_batch<R: Serialize + Sync>(
    inputs: &mut Inputs,
    json: bool,
    model: &str,
    header: &str,
    solve: &mut dyn FnMut(&Rows) -> Vec<R>,
    line: &(dyn Fn(u64, &R) -> String + Sync),
    out: &mut dyn Write,
) -> Result<(), CliError> {
    let text = |e: serde_json::Error| CliError::fail(format!("cannot write the JSON output: {e}"));
    if json {
        let name = serde_json::to_string(model).map_err(text)?;
        write(out, &format!("{{\n  \"model\": {name},\n  \"results\": ["))?;
    } else {
        write(out, header)?;
    }
    let mut first = true;
    let mut failure = None;
    while failure.is_none() {
        let (chunk, error) = inputs.chunk(CHUNK);
        failure = error;
        if chunk.is_empty() {
            break;
        }
        let rows = solve(&chunk);
        let texts: Vec<String> = if json {
            rows.par_iter()
                .map(serde_json::to_string)
                .collect::<Result<_, _>>()
                .map_err(text)?
        } else {
            chunk
                .par_iter()
                .zip(&rows)
                .map(|((l, _), r)| line(*l, r))
                .collect()
        };
        let mut block = String::new();
        for t in &texts {
            if json {
                block.push_str(if first { "\n    " } else { ",\n    " });
            }
            block.push_str(t);
            first = false;
        }
        write(out, &block)?;
    }
    if json {
        write(out, if first { "]\n}\n" } else { "\n  ]\n}\n" })?;
    }
    failure.map_or(Ok(()), Err)
}

fn write(out: &mut dyn Write, text: &str) -> Result<(), CliError> {
    out.write_all(text.as_bytes())
        .map_err(|e| CliError::output("the output", &e))
}

/// A group of six table columns: headers, width, and the factor from SI (mm and mrad are
/// both 1e3 × the SI value).
struct Columns {
    names: [&'static str; 6],
    width: usize,
    factor: f64,
}

const POSE_TABLE: Columns = Columns {
    names: [
        "x [mm]", "y [mm]", "z [mm]", "a [mrad]", "b [mrad]", "c [mrad]",
    ],
    width: 12,
    factor: 1e3,
};

const SETPOINT_TABLE: Columns = Columns {
    names: [
        "r1 [µm]", "r2 [µm]", "r3 [µm]", "r4 [µm]", "r5 [µm]", "r6 [µm]",
    ],
    width: 13,
    factor: 1e6,
};

/// The table's header: the model and its source, then the label (`row` or `line`) and
/// the input's and the output's columns.
fn header(model: &str, source: &str, label: &str, input: &Columns, output: &Columns) -> String {
    let mut h = format!("model {model} ({source})\n{label:>5}");
    for c in [input, output] {
        for n in c.names {
            let _ = write!(h, " {n:>w$}", w = c.width);
        }
    }
    h.push('\n');
    h
}

/// A table row: the input's line, its values, and the result's or the error.
fn table_row(
    line: u64,
    input: (&[f64; 6], &Columns),
    output: (Option<&[f64; 6]>, &Columns),
    error: Option<&str>,
) -> String {
    let mut t = format!("{line:>5}");
    let (values, c) = input;
    for v in values {
        let _ = write!(t, " {:>w$.6}", v * c.factor, w = c.width);
    }
    match (output, error) {
        ((Some(values), c), _) => {
            for v in values {
                let _ = write!(t, " {:>w$.6}", v * c.factor, w = c.width);
            }
        }
        ((None, _), Some(e)) => {
            let _ = write!(t, " error: {e}");
        }
        ((None, _), None) => {}
    }
    t.push('\n');
    t
}

/// A row of a batch's output: its input, its result or its error.
trait Row: Serialize + Sync {
    /// The input's values (SI units).
    fn input(&self) -> &[f64; 6];
    /// The result's values (SI units), if solved.
    fn output(&self) -> Option<&[f64; 6]>;
    /// Why it was not solved.
    fn error(&self) -> Option<&str>;
}

impl Row for IkRow {
    fn input(&self) -> &[f64; 6] {
        &self.pose
    }
    fn output(&self) -> Option<&[f64; 6]> {
        self.actuators.as_ref()
    }
    fn error(&self) -> Option<&str> {
        self.error.as_deref()
    }
}

impl Row for FkRow {
    fn input(&self) -> &[f64; 6] {
        &self.actuators
    }
    fn output(&self) -> Option<&[f64; 6]> {
        self.pose.as_ref()
    }
    fn error(&self) -> Option<&str> {
        self.error.as_deref()
    }
}

/// A batch of `inputs` through the solver of `kin`: `solve` a chunk at a time, the
/// table's input and output columns `tables`.
fn run<R: Row>(
    kin: &KinArgs,
    mut inputs: Inputs,
    tables: (&Columns, &Columns),
    solve: fn(&mut Solver, &Rows) -> Vec<R>,
    out: &mut dyn Write,
) -> Result<(), CliError> {
    let (mut s, source) = Solver::new(kin.model, kin.constants, kin.geometry.as_deref())?;
    let name = kin.model.name();
    let header = header(name, &source, inputs.label(), tables.0, tables.1);
    let line = |line: u64, r: &R| {
        table_row(
            line,
            (r.input(), tables.0),
            (r.output(), tables.1),
            r.error(),
        )
    };
    run_batch(
        &mut inputs,
        kin.json,
        name,
        &header,
        &mut |c| solve(&mut s, c),
        &line,
        out,
    )
}

/// `flexfit ik`: set-points for each pose.
pub fn run_ik(args: &IkArgs, out: &mut dyn Write) -> Result<(), CliError> {
    // Read the header first: a malformed file should not wait for the fits.
    let inputs = Inputs::open(args.pose, args.poses.as_deref(), POSE_COLUMNS)?;
    let solve = |s: &mut Solver, chunk: &Rows| -> Vec<IkRow> {
        s.ik_all(chunk)
            .into_iter()
            .zip(chunk)
            .map(|(r, (_, p))| {
                let (actuators, joints, error) = match r {
                    Ok((a, j)) => (Some(a), Some(j), None),
                    Err(e) => (None, None, Some(e)),
                };
                IkRow {
                    pose: *p,
                    actuators,
                    joints,
                    error,
                }
            })
            .collect()
    };
    run(
        &args.kin,
        inputs,
        (&POSE_TABLE, &SETPOINT_TABLE),
        solve,
        out,
    )
}

/// `flexfit fk`: the pose for each set of set-points.
pub fn run_fk(args: &FkArgs, out: &mut dyn Write) -> Result<(), CliError> {
    let inputs = Inputs::open(
        args.actuators,
        args.actuators_file.as_deref(),
        ACTUATOR_COLUMNS,
    )?;
    let solve = |s: &mut Solver, chunk: &Rows| -> Vec<FkRow> {
        s.fk_all(chunk)
            .into_iter()
            .zip(chunk)
            .map(|(r, (_, a))| FkRow {
                actuators: *a,
                pose: r.as_ref().ok().copied(),
                error: r.err(),
            })
            .collect()
    };
    run(
        &args.kin,
        inputs,
        (&SETPOINT_TABLE, &POSE_TABLE),
        solve,
        out,
    )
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
