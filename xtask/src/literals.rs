//! Rust literals of the generated constants: exact, short, and laid out in compact rows.

/// Numbers per row of a coefficient table: rows stay under rustfmt's 100 columns at the
/// widest literal (`-1.23456789012e-10`, 18 characters) with the indentation of a
/// nested array.
pub const PER_ROW: usize = 4;

/// A literal that parses back to exactly `v` (Rust's shortest round-trip form).
pub fn lit(v: f64) -> Result<String, String> {
    if !v.is_finite() {
        return Err(format!("refusing to write the non-finite constant {v}"));
    }
    let s = format!("{v:?}");
    debug_assert_eq!(s.parse::<f64>().ok(), Some(v));
    Ok(s)
}

/// `values` as a comma-separated list of [`lit`]s.
pub fn list(values: &[f64]) -> Result<String, String> {
    Ok(values
        .iter()
        .map(|v| lit(*v))
        .collect::<Result<Vec<_>, _>>()?
        .join(", "))
}

/// `values` as the body of an array literal, [`PER_ROW`] numbers a line, each line
/// indented by `indent` and ending in a comma: for a `#[rustfmt::skip]` constant, which
/// rustfmt would otherwise explode to one number a line.
pub fn rows(values: &[f64], indent: &str) -> Result<String, String> {
    let lines = values
        .chunks(PER_ROW)
        .map(|c| list(c).map(|s| format!("{indent}{s},")))
        .collect::<Result<Vec<_>, _>>()?;
    Ok(lines.join("\n"))
}

/// Six lanes per coefficient as the body of a pair-major table literal
/// (`flexfit_kinematics::Pairs`): one `[…],` block per lane pair, three `P2([a, b])`
/// a line, each line indented by `indent`; `pair` writes a pair's two numbers (f64
/// [`list`], or the C interface's f32 list).
pub fn pair_major(
    coefficients: &[[f64; 6]],
    indent: &str,
    pair: impl Fn(&[f64]) -> Result<String, String>,
) -> Result<String, String> {
    let mut rows = String::new();
    for p in 0..3 {
        rows.push_str(&format!("{indent}[\n"));
        for chunk in coefficients.chunks(3) {
            let entries = chunk
                .iter()
                .map(|c| Ok(format!("P2([{}])", pair(&c[2 * p..2 * p + 2])?)))
                .collect::<Result<Vec<_>, String>>()?;
            rows.push_str(&format!("{indent}    {},\n", entries.join(", ")));
        }
        rows.push_str(&format!("{indent}],\n"));
    }
    Ok(rows)
}

/// The Rust constant name of a hinge type's fit: `HINGE_<NAME>_<AXIS>`, the name
/// upper-cased with every character that is not ASCII alphanumeric as `_`.
pub fn const_name(name: &str, axis: &str) -> String {
    let clean: String = name
        .chars()
        .map(|c| {
            if c.is_ascii_alphanumeric() {
                c.to_ascii_uppercase()
            } else {
                '_'
            }
        })
        .collect();
    format!("HINGE_{}_{}", clean, axis.to_ascii_uppercase())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn literals_parse_back_exactly() {
        for v in [
            0.0,
            -0.0,
            1.0,
            0.1,
            -1.8584418164e-9,
            f64::MIN_POSITIVE,
            5e-324,
            f64::MAX,
            1.0 / 3.0,
        ] {
            let s = lit(v).unwrap();
            assert_eq!(s.parse::<f64>().unwrap().to_bits(), v.to_bits(), "{s}");
        }
        // a literal of an integral value stays a float literal
        assert_eq!(lit(2.0).unwrap(), "2.0");
    }

    #[test]
    fn non_finite_constants_are_refused() {
        for v in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
            assert!(lit(v).unwrap_err().contains("non-finite"));
            assert!(list(&[1.0, v]).is_err());
            assert!(rows(&[v], "").is_err());
        }
    }

    #[test]
    fn rows_hold_per_row_numbers_and_every_value_once() {
        let values: Vec<f64> = (0..10).map(|i| i as f64 * 0.5 - 1.0).collect();
        let text = rows(&values, "    ").unwrap();
        let lines: Vec<&str> = text.lines().collect();
        assert_eq!(lines.len(), 3);
        assert_eq!(lines[0], "    -1.0, -0.5, 0.0, 0.5,");
        assert_eq!(lines[2], "    3.0, 3.5,");
        let back: Vec<f64> = text
            .split(',')
            .map(str::trim)
            .filter(|s| !s.is_empty())
            .map(|s| s.parse().unwrap())
            .collect();
        assert_eq!(back, values);
        assert_eq!(rows(&[], "  ").unwrap(), "");
    }

    #[test]
    fn widest_rows_stay_under_rustfmt_width() {
        let row = rows(&[-1.23456789012e-10; PER_ROW], "            ").unwrap();
        assert!(
            row.chars().count() <= 100,
            "{} columns",
            row.chars().count()
        );
    }

    #[test]
    fn constant_names_are_identifiers() {
        assert_eq!(const_name("tfch", "x"), "HINGE_TFCH_X");
        assert_eq!(const_name("cross-spring 2", "y"), "HINGE_CROSS_SPRING_2_Y");
        // one non-ASCII character, one underscore
        assert_eq!(const_name("é", "x"), "HINGE___X");
    }
}
