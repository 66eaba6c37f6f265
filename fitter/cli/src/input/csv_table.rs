//! The command line's CSV tables (pose and set-point batches, measurement files): a
//! header of exactly the expected columns (or, for a table of [`Columns`], of named
//! columns in any order), then rows of finite numbers, read as a stream in linear time
//! and bounded memory, with errors that name the file, the line (the header is line 1)
//! and the column.
//!
//! Lines end with LF or CRLF; a UTF-8 byte-order mark, blank lines, white space around
//! fields and quoted fields are accepted. Fields are split by `csv_core` line by line,
//! so that every line number is exact and nothing but the current line is held.

use crate::error::CliError;
use std::fs::File;
use std::io::{BufRead, BufReader, Read};
use std::path::Path;

/// Longest line (header or row) of a CSV table, bytes: a row of 18 numbers in their
/// longest form is ~450 bytes, so a longer line is not a table of numbers.
pub const MAX_LINE_BYTES: usize = 65_536;

/// Most fields a line may have before it is reported as having too many.
const MAX_FIELDS: usize = 256;

/// The columns a table matched by header name may have: every `required` one, any of
/// the `optional` ones, in any order, nothing else, none twice. The values of the
/// `integers` columns are integers (written without a fraction or exponent).
#[derive(Debug, Clone, Copy)]
pub struct Columns<'a> {
    /// Columns every file has.
    pub required: &'a [&'a str],
    /// Columns a file may have.
    pub optional: &'a [&'a str],
    /// Columns (of the two above) whose values are integers.
    pub integers: &'a [&'a str],
}

/// Largest integer a column of [`Columns::integers`] may hold: integers up to 2⁵³ are
/// exact as `f64`, which carries them in a row.
pub const MAX_INTEGER: i64 = 1 << 53;

/// A CSV table being read row by row.
pub struct Table<R> {
    reader: R,
    file: String,
    /// The columns in the file's order (the expected ones for an exact header).
    columns: Vec<String>,
    /// Whether each column of `columns` holds integers.
    integer: Vec<bool>,
    /// For a table matched by name: its allowed columns.
    named: Option<(Vec<String>, Vec<String>, Vec<String>)>,
    /// The last line read (1-based).
    line: u64,
    /// A row read ahead (the first one, read by [`Table::from_reader`]).
    ahead: Option<(u64, Vec<f64>)>,
    parser: csv_core::Reader,
    raw: Vec<u8>,
    out: Vec<u8>,
    ends: Vec<usize>,
}

impl Table<BufReader<File>> {
    /// Opens the table at `path` and checks its header against `columns` and that it
    /// has at least one row.
    pub fn open(path: &Path, columns: &[&str]) -> Result<Self, CliError> {
        let (f, file) = open_file(path)?;
        Table::from_reader(f, &file, columns)
    }

    /// Opens the table at `path` whose header names its columns in any order
    /// ([`Columns`]), and checks that it has at least one row; [`Table::columns`] gives
    /// the file's order, in which every row is.
    pub fn open_named(path: &Path, columns: Columns) -> Result<Self, CliError> {
        let (f, file) = open_file(path)?;
        Table::from_reader_named(f, &file, columns)
    }
}

/// The file at `path`, buffered, with its name for messages; a directory is refused by
/// name rather than failing later with an operating-system read error.
fn open_file(path: &Path) -> Result<(BufReader<File>, String), CliError> {
    let file = path.display().to_string();
    let f = File::open(path).map_err(|e| CliError::fail(format!("{file}: cannot read: {e}")))?;
    if f.metadata().is_ok_and(|m| m.is_dir()) {
        return Err(CliError::fail(format!(
            "{file}: is a directory, expected a CSV file"
        )));
    }
    Ok((BufReader::new(f), file))
}

impl<R: BufRead> Table<R> {
    /// The table of `reader` (named `file` in messages): checks its header against
    /// `columns` and reads its first row ahead, so that a file without rows is an
    /// error before any work is done.
    pub fn from_reader(reader: R, file: &str, columns: &[&str]) -> Result<Self, CliError> {
        Table::start(reader, file, columns, None)
    }

    /// [`Table::from_reader`] for a header of named columns in any order ([`Columns`]).
    pub fn from_reader_named(reader: R, file: &str, columns: Columns) -> Result<Self, CliError> {
        let own = |v: &[&str]| v.iter().map(|c| c.to_string()).collect::<Vec<_>>();
        let named = (
            own(columns.required),
            own(columns.optional),
            own(columns.integers),
        );
        Table::start(reader, file, columns.required, Some(named))
    }

    /// The columns in the file's order (those of each row).
    pub fn columns(&self) -> &[String] {
        &self.columns
    }

    fn start(
        reader: R,
        file: &str,
        columns: &[&str],
        named: Option<(Vec<String>, Vec<String>, Vec<String>)>,
    ) -> Result<Self, CliError> {
        let mut t = Table {
            reader,
            file: file.to_string(),
            columns: columns.iter().map(|c| c.to_string()).collect(),
            integer: vec![false; columns.len()],
            named,
            line: 0,
            ahead: None,
            parser: csv_core::Reader::new(),
            raw: Vec::new(),
            out: vec![0; MAX_LINE_BYTES + 1],
            ends: vec![0; MAX_FIELDS],
        };
        t.header()?;
        t.ahead = t.read_row()?;
        if t.ahead.is_none() {
            return Err(CliError::fail(format!(
                "{}: no rows after the header; expected one row of `{}` a line",
                t.file,
                t.columns.join(",")
            )));
        }
        Ok(t)
    }

    /// The next row: its 1-based line and its values in column order; `None` at the end.
    pub fn next_row(&mut self) -> Result<Option<(u64, Vec<f64>)>, CliError> {
        match self.ahead.take() {
            Some(r) => Ok(Some(r)),
            None => self.read_row(),
        }
    }

    /// Every remaining row, refusing more than `max_rows` (a documented bound of the
    /// command that holds them all).
    pub fn collect(mut self, max_rows: usize) -> Result<Vec<(u64, Vec<f64>)>, CliError> {
        let mut rows = Vec::new();
        while let Some(r) = self.next_row()? {
            if rows.len() == max_rows {
                return Err(CliError::fail(format!(
                    "{}: line {}: more than {max_rows} rows; this command holds them all in \
                     memory and takes at most {max_rows}",
                    self.file, r.0
                )));
            }
            rows.push(r);
        }
        Ok(rows)
    }

    /// Reads the next non-blank line into `self.raw` (without its line end); `false` at
    /// the end of the file.
    fn next_line(&mut self) -> Result<bool, CliError> {
        loop {
            self.raw.clear();
            let n = (&mut self.reader)
                .take(MAX_LINE_BYTES as u64 + 1)
                .read_until(b'\n', &mut self.raw)
                .map_err(|e| {
                    CliError::fail(format!(
                        "{}: line {}: cannot read: {e}",
                        self.file,
                        self.line + 1
                    ))
                })?;
            if n == 0 {
                return Ok(false);
            }
            self.line += 1;
            if self.raw.last() == Some(&b'\n') {
                self.raw.pop();
            } else if self.raw.len() > MAX_LINE_BYTES {
                return Err(CliError::fail(format!(
                    "{}: line {}: longer than {MAX_LINE_BYTES} bytes; a table line holds a few \
                     numbers (is this the right file?)",
                    self.file, self.line
                )));
            }
            if self.raw.last() == Some(&b'\r') {
                self.raw.pop();
            }
            if self.line == 1 && self.raw.starts_with(b"\xEF\xBB\xBF") {
                self.raw.drain(..3);
            }
            if !self.raw.iter().all(u8::is_ascii_whitespace) {
                return Ok(true);
            }
        }
    }

    /// Splits the current line into fields (unquoted, trimmed); returns their count,
    /// their bytes being `self.out[self.ends[k - 1]..self.ends[k]]`.
    fn split(&mut self) -> Result<usize, CliError> {
        self.raw.push(b'\n');
        let (result, _, _, n) = self
            .parser
            .read_record(&self.raw, &mut self.out, &mut self.ends);
        self.raw.pop();
        match result {
            csv_core::ReadRecordResult::Record => Ok(n),
            csv_core::ReadRecordResult::OutputEndsFull => {
                self.parser.reset();
                Err(CliError::fail(format!(
                    "{}: line {}: more than {MAX_FIELDS} fields, expected {} ({})",
                    self.file,
                    self.line,
                    self.columns.len(),
                    self.columns.join(",")
                )))
            }
            _ => {
                self.parser.reset();
                Err(CliError::fail(format!(
                    "{}: line {}: a quoted field is not closed on its line",
                    self.file, self.line
                )))
            }
        }
    }

    /// Field `k` of the current line, trimmed, as text; `column` names it in messages.
    fn field(&self, k: usize, column: &str) -> Result<&str, CliError> {
        let start = if k == 0 { 0 } else { self.ends[k - 1] };
        let bytes = self.out[start..self.ends[k]].trim_ascii();
        std::str::from_utf8(bytes).map_err(|_| {
            CliError::fail(format!(
                "{}: line {}, column `{column}`: not valid UTF-8",
                self.file, self.line
            ))
        })
    }

    fn header(&mut self) -> Result<(), CliError> {
        let expected = self.columns.join(",");
        if !self.next_line()? {
            return Err(CliError::fail(format!(
                "{}: the file is empty; expected the header `{expected}` on line 1",
                self.file
            )));
        }
        let count = self.split()?;
        let got: Vec<String> = (0..count)
            .map(|k| self.field(k, &format!("{}", k + 1)).map(str::to_string))
            .collect::<Result<_, _>>()?;
        if let Some((required, optional, integers)) = &self.named {
            let listing = || {
                let mut s = format!("the columns are {}", required.join(","));
                if !optional.is_empty() {
                    s += &format!(" and optionally {}", optional.join(", "));
                }
                s + " (SI units, in any order)"
            };
            for (k, name) in got.iter().enumerate() {
                if !required.contains(name) && !optional.contains(name) {
                    return Err(CliError::fail(format!(
                        "{}: line {}, column {}: unknown column `{}`; {}",
                        self.file,
                        self.line,
                        k + 1,
                        shorten(name),
                        listing()
                    )));
                }
                if got[..k].contains(name) {
                    return Err(CliError::fail(format!(
                        "{}: line {}, column {}: `{name}` a second time; each column once",
                        self.file,
                        self.line,
                        k + 1
                    )));
                }
            }
            if let Some(missing) = required.iter().find(|c| !got.contains(c)) {
                return Err(CliError::fail(format!(
                    "{}: line {}: column `{missing}` is missing; {}",
                    self.file,
                    self.line,
                    listing()
                )));
            }
            self.integer = got.iter().map(|c| integers.contains(c)).collect();
            self.columns = got;
            return Ok(());
        }
        if got != self.columns {
            let n = self.columns.len();
            let why = match self.columns.iter().zip(&got).position(|(a, b)| a != b) {
                Some(k) => format!(
                    "column {} is `{}`, expected `{}`",
                    k + 1,
                    got[k],
                    self.columns[k]
                ),
                None if got.len() < n => format!("column `{}` is missing", self.columns[got.len()]),
                None => format!(
                    "an extra column `{}` after `{}`",
                    got[n],
                    self.columns[n - 1]
                ),
            };
            return Err(CliError::fail(format!(
                "{}: line {}: the header must be exactly `{expected}` (SI units): {why}",
                self.file, self.line
            )));
        }
        Ok(())
    }

    fn read_row(&mut self) -> Result<Option<(u64, Vec<f64>)>, CliError> {
        if !self.next_line()? {
            return Ok(None);
        }
        let count = self.split()?;
        let n = self.columns.len();
        if count != n {
            let why = if count < n {
                format!(
                    "column `{}` is missing (truncated row?)",
                    self.columns[count]
                )
            } else {
                format!("an extra field after column `{}`", self.columns[n - 1])
            };
            return Err(CliError::fail(format!(
                "{}: line {}: {count} fields, expected {n} ({}): {why}",
                self.file,
                self.line,
                self.columns.join(",")
            )));
        }
        let mut row = Vec::with_capacity(n);
        for (k, name) in self.columns.iter().enumerate() {
            let field = self.field(k, name)?;
            let parse = if self.integer[k] {
                parse_integer
            } else {
                parse_number
            };
            row.push(parse(field).map_err(|why| {
                CliError::fail(format!(
                    "{}: line {}, column `{name}`: {why}",
                    self.file, self.line
                ))
            })?);
        }
        Ok(Some((self.line, row)))
    }
}

/// One finite number, or why not.
pub fn parse_number(field: &str) -> Result<f64, String> {
    if field.is_empty() {
        return Err("empty field, expected a number".into());
    }
    // Rust's parser also accepts "nan" and "inf"; neither is a usable input.
    match field.parse::<f64>() {
        Ok(v) if v.is_finite() => Ok(v),
        Ok(_) => Err(format!("`{field}` is not finite")),
        Err(_) => Err(format!("`{}` is not a number", shorten(field))),
    }
}

/// One integer of at most [`MAX_INTEGER`] in magnitude (digits with an optional sign),
/// as `f64` (exact), or why not.
pub fn parse_integer(field: &str) -> Result<f64, String> {
    if field.is_empty() {
        return Err("empty field, expected an integer".into());
    }
    match field.parse::<i64>() {
        Ok(v) if v.unsigned_abs() <= MAX_INTEGER as u64 => Ok(v as f64),
        Ok(_) => Err(format!(
            "`{field}` is beyond ±2^53, the largest integer this column holds"
        )),
        Err(_) => Err(format!(
            "`{}` is not an integer (digits with an optional sign)",
            shorten(field)
        )),
    }
}

/// `s`, cut to 40 characters for a message.
fn shorten(s: &str) -> String {
    if s.chars().count() <= 40 {
        s.to_string()
    } else {
        format!("{}…", s.chars().take(40).collect::<String>())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn table(text: &str) -> Result<Vec<(u64, Vec<f64>)>, CliError> {
        Table::from_reader(text.as_bytes(), "t.csv", &["a", "b"])?.collect(usize::MAX)
    }

    fn message(r: Result<Vec<(u64, Vec<f64>)>, CliError>) -> String {
        match r {
            Err(CliError::Fail(m)) => m,
            other => panic!("expected an error, got {other:?}"),
        }
    }

    #[test]
    fn rows_carry_their_line_numbers() {
        let rows = table("\u{feff}a, b\r\n1,2\r\n\r\n  \n\"3\" , 4e-3\n5,6").unwrap();
        assert_eq!(
            rows,
            vec![
                (2, vec![1.0, 2.0]),
                (5, vec![3.0, 4e-3]),
                (6, vec![5.0, 6.0])
            ]
        );
    }

    #[test]
    fn errors_name_the_line_and_the_column() {
        assert_eq!(
            message(table("a,b\n1,2\n\n1,x\n")),
            "t.csv: line 4, column `b`: `x` is not a number"
        );
        assert!(message(table("a,b\n1\n")).contains("line 2: 1 fields, expected 2"));
        assert!(message(table("a,b\n1,2,3\n")).contains("an extra field after column `b`"));
        assert!(message(table("a,c\n1,2\n")).contains("line 1: the header must be exactly"));
        assert!(message(table("")).contains("the file is empty"));
        assert!(message(table("a,b\n\n")).contains("no rows after the header"));
        assert!(message(table("a,b\n1,nan\n")).contains("`nan` is not finite"));
        assert!(message(table("a,b\n1,\"2\n")).contains("line 2: a quoted field is not closed"));
        assert!(message(table("a,b\n1,\u{ff}\n")).contains("is not a number"));
    }

    #[test]
    fn long_lines_and_many_fields_are_refused_without_reading_on() {
        let long = format!("a,b\n1,{}\n", "1".repeat(MAX_LINE_BYTES + 10));
        assert!(message(table(&long)).contains("line 2: longer than 65536 bytes"));
        let commas = ",".repeat(1000);
        assert!(message(table(&commas)).contains("line 1: more than 256 fields"));
        // an endless line is cut at the limit: reading /dev/zero stops there
        let zeros = std::io::BufReader::new(std::io::repeat(0).take(10 * MAX_LINE_BYTES as u64));
        let e = Table::from_reader(zeros, "zero", &["a", "b"])
            .err()
            .unwrap();
        assert!(e.to_string().contains("line 1: longer than"), "{e}");
    }

    #[test]
    fn collect_refuses_more_rows_than_its_bound() {
        let r = Table::from_reader("a,b\n1,2\n3,4\n5,6\n".as_bytes(), "t.csv", &["a", "b"])
            .unwrap()
            .collect(2);
        assert!(message(r).contains("line 4: more than 2 rows"));
    }

    /// A table's columns and rows.
    type Named = (Vec<String>, Vec<(u64, Vec<f64>)>);

    fn named(text: &str) -> Result<Named, CliError> {
        let t = Table::from_reader_named(
            text.as_bytes(),
            "n.csv",
            Columns {
                required: &["a", "b"],
                optional: &["id", "t"],
                integers: &["id"],
            },
        )?;
        let columns = t.columns().to_vec();
        Ok((columns, t.collect(usize::MAX)?))
    }

    fn named_message(text: &str) -> String {
        match named(text) {
            Err(CliError::Fail(m)) => m,
            other => panic!("expected an error, got {other:?}"),
        }
    }

    #[test]
    fn named_columns_in_any_order_with_integers() {
        let (columns, rows) = named("t, b,id,a\n0.5,2,-7,1\n").unwrap();
        assert_eq!(columns, ["t", "b", "id", "a"]);
        assert_eq!(rows, vec![(2, vec![0.5, 2.0, -7.0, 1.0])]);
        // the largest integer kept exact, one more refused
        let (_, rows) = named("a,b,id\n1,2,9007199254740992\n").unwrap();
        assert_eq!(rows[0].1[2], 9_007_199_254_740_992.0);
        assert!(
            named_message("a,b,id\n1,2,9007199254740993\n").contains("beyond ±2^53"),
            "{}",
            named_message("a,b,id\n1,2,9007199254740993\n")
        );
        assert!(named_message("a,b,id\n1,2,-9223372036854775808\n").contains("beyond"));
        assert_eq!(
            named_message("a,b,id\n1,2,3.0\n"),
            "n.csv: line 2, column `id`: `3.0` is not an integer (digits with an optional sign)"
        );
        assert_eq!(
            named_message("a,b,c\n1,2,3\n"),
            "n.csv: line 1, column 3: unknown column `c`; the columns are a,b and \
             optionally id, t (SI units, in any order)"
        );
        assert!(named_message("b,t\n1,2\n").contains("line 1: column `a` is missing"));
        assert!(named_message("a,b,a\n1,2,3\n").contains("column 3: `a` a second time"));
        assert!(named_message("b,a\n1\n").contains("line 2: 1 fields, expected 2 (b,a)"));
    }
}
