//! The numeric CSV layer shared by the time-record and FRF files (ARCHITECTURE.md, "File formats").
//!
//! A table is: optional `#` comment lines (anywhere), one header row of names, then rows of
//! comma-separated decimal numbers, all of the header's width. Blank lines are skipped. Numbers
//! are parsed with Rust's `f64` parser, so `NaN` and `inf` are accepted here; whether a
//! non-finite value is allowed is the caller's decision (coherence may be NaN, samples may not).
//! Line numbers are 1-based lines of the file; columns are 1-based field positions.
//!
//! Writers use [`fmt_f64`]: the shortest decimal that reads back to the same `f64`, so a
//! written file round-trips exactly and the same data always gives the same bytes.

use std::fmt::Write;

/// A parsed table, stored column by column.
#[derive(Debug, Clone)]
pub struct Table {
    /// Comment lines without the leading `#` and surrounding spaces, with their line numbers.
    pub comments: Vec<(usize, String)>,
    /// Header names (trimmed).
    pub header: Vec<String>,
    /// Line number of the header.
    pub header_line: usize,
    /// One vector per header column.
    pub columns: Vec<Vec<f64>>,
    /// Line number of each data row.
    pub row_lines: Vec<usize>,
}

/// A syntax problem at a place in the text.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{line}:{column}: {msg}")]
pub struct TableError {
    pub line: usize,
    pub column: usize,
    pub msg: String,
}

impl Table {
    /// Parse `text`. An empty header field, a row of the wrong width, or a field that is not a
    /// number is an error naming its line and column.
    pub fn parse(text: &str) -> Result<Table, TableError> {
        let mut comments = Vec::new();
        let mut header: Option<(usize, Vec<String>)> = None;
        let mut columns: Vec<Vec<f64>> = Vec::new();
        let mut row_lines = Vec::new();
        for (i, raw) in text.lines().enumerate() {
            let line = i + 1;
            let l = raw.trim();
            if l.is_empty() {
                continue;
            }
            if let Some(c) = l.strip_prefix('#') {
                comments.push((line, c.trim().to_string()));
                continue;
            }
            match &header {
                None => {
                    let names: Vec<String> = l.split(',').map(|s| s.trim().to_string()).collect();
                    if let Some(k) = names.iter().position(|n| n.is_empty()) {
                        return Err(TableError {
                            line,
                            column: k + 1,
                            msg: "empty column name in the header".into(),
                        });
                    }
                    columns = vec![Vec::new(); names.len()];
                    header = Some((line, names));
                }
                Some((_, names)) => {
                    let mut n = 0;
                    for (k, field) in l.split(',').enumerate() {
                        if k >= names.len() {
                            return Err(TableError {
                                line,
                                column: k + 1,
                                msg: format!("more fields than the {} header columns", names.len()),
                            });
                        }
                        let f = field.trim();
                        let v = f.parse::<f64>().map_err(|_| TableError {
                            line,
                            column: k + 1,
                            msg: format!("`{f}` in column `{}` is not a number", names[k]),
                        })?;
                        columns[k].push(v);
                        n = k + 1;
                    }
                    if n < names.len() {
                        return Err(TableError {
                            line,
                            column: n + 1,
                            msg: format!(
                                "{n} fields, the header has {} (missing `{}`)",
                                names.len(),
                                names[n]
                            ),
                        });
                    }
                    row_lines.push(line);
                }
            }
        }
        let Some((header_line, header)) = header else {
            return Err(TableError {
                line: text.lines().count().max(1),
                column: 1,
                msg: "no header row".into(),
            });
        };
        Ok(Table {
            comments,
            header,
            header_line,
            columns,
            row_lines,
        })
    }

    /// The value of a `# key=value` comment, with its line number (the first one wins).
    pub fn meta(&self, key: &str) -> Option<(usize, &str)> {
        self.comments.iter().find_map(|(line, c)| {
            let (k, v) = c.split_once('=')?;
            (k.trim() == key).then_some((*line, v.trim()))
        })
    }
}

/// The shortest decimal that reads back to exactly `x` (positional for moderate magnitudes,
/// scientific otherwise, `NaN`/`inf`/`-inf` for non-finite values).
pub fn fmt_f64(x: f64) -> String {
    let mut s = String::new();
    push_f64(&mut s, x);
    s
}

/// Append [`fmt_f64`]`(x)` to `out`.
pub fn push_f64(out: &mut String, x: f64) {
    let a = x.abs();
    // Both forms print the shortest round-trip digits; only the layout differs.
    if a == 0.0 || (1e-5..1e16).contains(&a) || !x.is_finite() {
        let _ = write!(out, "{x}");
    } else {
        let _ = write!(out, "{x:e}");
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parses_comments_header_rows_and_reports_positions() {
        let t = Table::parse("# fs_hz = 10\n\na, b\n1,2\n# mid\n3, NaN\n").unwrap();
        assert_eq!(t.header, ["a", "b"]);
        assert_eq!(t.header_line, 3);
        assert_eq!(t.columns[0], [1.0, 3.0]);
        assert!(t.columns[1][1].is_nan());
        assert_eq!(t.row_lines, [4, 6]);
        assert_eq!(t.meta("fs_hz"), Some((1, "10")));
        assert_eq!(t.meta("x"), None);
        let e = Table::parse("a,b\n1,2\n1,x\n").unwrap_err();
        assert_eq!((e.line, e.column), (3, 2));
        assert!(e.msg.contains("`b`"), "{e}");
        let e = Table::parse("a,b\n1\n").unwrap_err();
        assert_eq!((e.line, e.column), (2, 2));
        let e = Table::parse("a,b\n1,2,3\n").unwrap_err();
        assert_eq!((e.line, e.column), (2, 3));
        let e = Table::parse("a,,b\n").unwrap_err();
        assert_eq!((e.line, e.column), (1, 2));
        assert!(Table::parse("# only\n").is_err());
    }

    #[test]
    fn floats_round_trip_in_shortest_form() {
        for x in [
            0.0,
            -0.0,
            0.1,
            1.0 / 3.0,
            2048.0,
            1e-300,
            -4.9e-324,
            1.7976931348623157e308,
            123456789.125,
            3e-5,
            9.99e-6,
        ] {
            let s = fmt_f64(x);
            assert_eq!(s.parse::<f64>().unwrap().to_bits(), x.to_bits(), "{s}");
        }
        assert_eq!(fmt_f64(0.5), "0.5");
        assert_eq!(fmt_f64(1e-300), "1e-300");
        assert_eq!(fmt_f64(2048.0), "2048");
        assert_eq!(fmt_f64(f64::NAN), "NaN");
    }
}
