//! The command line's CSV tables (pose and set-point batches, measurement files): a
//! header of exactly the expected columns, then rows of finite numbers, with errors that
//! name the file, the line (the header is line 1) and the column.

use super::CliError;
use std::path::Path;

/// Reads a CSV file whose header is exactly `columns` (whitespace around fields allowed),
/// one row of finite numbers a line; returns each row with its 1-based line (the header
/// is line 1). Errors name the file, the line and the column.
pub fn read_table(path: &Path, columns: &[&str]) -> Result<Vec<(u64, Vec<f64>)>, CliError> {
    let file = path.display();
    let expected = columns.join(",");
    let n = columns.len();
    // Read whole (the files are small) so that lines can be counted from byte offsets:
    // csv's own record line numbers point before skipped blank lines and count CRLF late.
    let bytes = std::fs::read(path).map_err(|e| CliError(format!("{file}: cannot read: {e}")))?;
    let bytes = bytes.strip_prefix(b"\xEF\xBB\xBF").unwrap_or(&bytes);
    let mut reader = csv::ReaderBuilder::new()
        .has_headers(false)
        .trim(csv::Trim::All)
        .flexible(true)
        .from_reader(bytes);
    let line_at = |p: Option<&csv::Position>| p.map_or(0, |p| line_of_record(bytes, p.byte()));
    let csv_error = |e: csv::Error| match e.position() {
        Some(p) => CliError(format!(
            "{file}: line {}: {}",
            line_at(Some(p)),
            csv_cause(&e, columns)
        )),
        None => CliError(format!("{file}: {}", csv_cause(&e, columns))),
    };
    let mut records = reader
        .records()
        .filter(|r| !matches!(r, Ok(r) if r.len() == 1 && r[0].is_empty()));
    let header = match records.next() {
        None => {
            return Err(CliError(format!(
                "{file}: the file is empty; expected the header `{expected}` on line 1"
            )));
        }
        Some(r) => r.map_err(csv_error)?,
    };
    let got: Vec<&str> = header.iter().collect();
    if got != columns {
        let why = match columns.iter().zip(&got).position(|(a, b)| a != b) {
            Some(k) => format!(
                "column {} is `{}`, expected `{}`",
                k + 1,
                got[k],
                columns[k]
            ),
            None if got.len() < n => format!("column `{}` is missing", columns[got.len()]),
            None => format!("an extra column `{}` after `{}`", got[n], columns[n - 1]),
        };
        return Err(CliError(format!(
            "{file}: line {}: the header must be exactly `{expected}` (SI units): {why}",
            line_at(header.position())
        )));
    }
    let mut rows = Vec::new();
    for r in records {
        let r = r.map_err(csv_error)?;
        let line = line_at(r.position());
        if r.len() != n {
            let why = if r.len() < n {
                format!("column `{}` is missing (truncated row?)", columns[r.len()])
            } else {
                format!("an extra field after column `{}`", columns[n - 1])
            };
            return Err(CliError(format!(
                "{file}: line {line}: {} fields, expected {n} ({expected}): {why}",
                r.len()
            )));
        }
        let mut row = Vec::with_capacity(n);
        for (field, name) in r.iter().zip(columns) {
            row.push(
                parse_number(field).map_err(|why| {
                    CliError(format!("{file}: line {line}, column `{name}`: {why}"))
                })?,
            );
        }
        rows.push((line, row));
    }
    if rows.is_empty() {
        return Err(CliError(format!(
            "{file}: no rows after the header; expected one row of `{expected}` a line"
        )));
    }
    Ok(rows)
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
        Err(_) => Err(format!("`{field}` is not a number")),
    }
}

/// The 1-based line of the record whose csv position is `byte`: csv reports the offset just
/// after the previous record, so line breaks there (blank lines) are skipped first. `\n`,
/// `\r\n` and a lone `\r` each end a line, as for csv.
fn line_of_record(bytes: &[u8], byte: u64) -> u64 {
    let mut start = usize::try_from(byte).map_or(bytes.len(), |b| b.min(bytes.len()));
    while start < bytes.len() && matches!(bytes[start], b'\n' | b'\r') {
        start += 1;
    }
    let head = &bytes[..start];
    let breaks = head
        .iter()
        .enumerate()
        .filter(|&(i, &b)| b == b'\n' || (b == b'\r' && head.get(i + 1) != Some(&b'\n')))
        .count();
    1 + breaks as u64
}

/// The cause of a csv error, naming the column; the caller adds the file and line.
fn csv_cause(e: &csv::Error, columns: &[&str]) -> String {
    match e.kind() {
        csv::ErrorKind::Utf8 { err, .. } => match columns.get(err.field()) {
            Some(name) => format!("column `{name}`: not valid UTF-8"),
            None => format!("field {}: not valid UTF-8", err.field() + 1),
        },
        _ => e.to_string(),
    }
}
