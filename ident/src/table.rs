//! The numeric CSV layer shared by the time-record and FRF files (ARCHITECTURE.md, "File formats").
//!
//! A table is: optional `#` comment lines (anywhere), one header row of names, then rows of
//! decimal numbers, all of the header's width, separated by a [`Delimiter`]: comma, tab or
//! semicolon, given or detected from the header row (the most frequent of the three outside
//! quotes; comma when it has none). Fields may be quoted (`"ldv/piezo1.re"`, RFC 4180, through
//! the `csv` crate); spaces around a field are ignored. Blank lines are skipped; a UTF-8
//! byte-order mark, CRLF line ends and trailing separators (`1,2,`) are accepted. Decimal commas
//! (`1,5;2,25` or `1,5,2,25`) are refused with a hint, never misread. Numbers are parsed with
//! Rust's `f64` parser, so `NaN` and `inf` are accepted here; whether a non-finite value is
//! allowed is the caller's decision (coherence may be NaN, samples may not).
//! Line numbers are 1-based lines of the file; columns are 1-based field positions.
//!
//! Writers use [`fmt_f64`]: the shortest decimal that reads back to the same `f64`, so a
//! written file round-trips exactly and the same data always gives the same bytes.

use std::fmt::Write;

/// The field separator of a table, or `Auto` to detect it from the header row.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Delimiter {
    #[default]
    Auto,
    Comma,
    Tab,
    Semicolon,
}

impl Delimiter {
    /// The separator byte (`Auto` is resolved by [`Delimiter::detect`] first).
    fn byte(self) -> u8 {
        match self {
            Delimiter::Auto | Delimiter::Comma => b',',
            Delimiter::Tab => b'\t',
            Delimiter::Semicolon => b';',
        }
    }

    /// The separator of a header row: the most frequent of comma, tab and semicolon outside
    /// double quotes (ties: comma, then tab); comma when the row has none.
    pub fn detect(header: &str) -> Delimiter {
        let (mut quoted, mut n) = (false, [0usize; 3]);
        for c in header.chars() {
            match c {
                '"' => quoted = !quoted,
                ',' if !quoted => n[0] += 1,
                '\t' if !quoted => n[1] += 1,
                ';' if !quoted => n[2] += 1,
                _ => {}
            }
        }
        let best = (0..3).fold(0, |b, k| if n[k] > n[b] { k } else { b });
        [Delimiter::Comma, Delimiter::Tab, Delimiter::Semicolon][best]
    }
}

impl std::str::FromStr for Delimiter {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        match s {
            "auto" => Ok(Delimiter::Auto),
            "comma" | "," => Ok(Delimiter::Comma),
            "tab" | "\\t" | "\t" => Ok(Delimiter::Tab),
            "semicolon" | ";" => Ok(Delimiter::Semicolon),
            _ => Err(format!(
                "unknown delimiter `{s}` (auto, comma, tab, semicolon)"
            )),
        }
    }
}

/// A parsed table, stored column by column.
#[derive(Debug, Clone)]
pub struct Table {
    /// Comment lines without the leading `#` and surrounding spaces, with their line numbers.
    pub comments: Vec<(usize, String)>,
    /// Header names (trimmed, unquoted).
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

/// Whether a line (trimmed) is a `#` comment.
fn is_comment(l: &str) -> bool {
    l.starts_with('#')
}

impl Table {
    /// Parse `text`, detecting the delimiter ([`Table::parse_with`] with [`Delimiter::Auto`]).
    pub fn parse(text: &str) -> Result<Table, TableError> {
        Table::parse_with(text, Delimiter::Auto)
    }

    /// Parse `text` with fields separated by `delimiter`. An empty header field, a row of the
    /// wrong width, or a field that is not a number is an error naming its line and column.
    pub fn parse_with(text: &str, delimiter: Delimiter) -> Result<Table, TableError> {
        let text = text.strip_prefix('\u{feff}').unwrap_or(text);
        let mut comments = Vec::new();
        let mut first_row = None;
        // The reader gives the byte where its search for a record began, before the blank and
        // comment lines it skips: the record's line is the first other line from there.
        let line_starts: Vec<usize> = std::iter::once(0)
            .chain(text.match_indices('\n').map(|(i, _)| i + 1))
            .collect();
        let mut skipped = Vec::with_capacity(line_starts.len());
        for (i, raw) in text.lines().enumerate() {
            let l = raw.trim();
            if let Some(c) = l.strip_prefix('#') {
                comments.push((i + 1, c.trim().to_string()));
            } else if first_row.is_none() && !l.is_empty() {
                first_row = Some(l);
            }
            skipped.push(l.is_empty() || is_comment(l));
        }
        let line_of = |byte: u64| {
            let b = (byte as usize).min(text.len());
            let rest = text.as_bytes()[b..].iter();
            let b = b + rest.take_while(|&&c| c == b'\r' || c == b'\n').count();
            let mut line = line_starts.partition_point(|&s| s <= b).max(1);
            while skipped.get(line - 1) == Some(&true) {
                line += 1;
            }
            line
        };
        let delimiter = match delimiter {
            Delimiter::Auto => Delimiter::detect(first_row.unwrap_or("")),
            d => d,
        };
        let mut reader = csv::ReaderBuilder::new()
            .delimiter(delimiter.byte())
            .has_headers(false)
            .flexible(true)
            .trim(csv::Trim::All)
            .comment(Some(b'#'))
            .from_reader(text.as_bytes());
        let mut header: Option<(usize, Vec<String>)> = None;
        let mut columns: Vec<Vec<f64>> = Vec::new();
        let mut row_lines = Vec::new();
        let mut record = csv::StringRecord::new();
        loop {
            match reader.read_record(&mut record) {
                Ok(true) => {}
                Ok(false) => break,
                Err(e) => {
                    return Err(TableError {
                        line: e.position().map_or(1, |p| line_of(p.byte())),
                        column: 1,
                        msg: e.to_string(),
                    })
                }
            }
            let line = record.position().map_or(1, |p| line_of(p.byte()));
            // Trailing separators, as some spreadsheets write them.
            let width = (0..record.len())
                .rev()
                .find(|&k| !record[k].is_empty())
                .map_or(0, |k| k + 1);
            if width == 0 || is_comment(&record[0]) {
                continue;
            }
            let fields = record.iter().take(width);
            match &header {
                None => {
                    let names: Vec<String> = fields.map(str::to_string).collect();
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
                    if width > names.len() {
                        return Err(TableError {
                            line,
                            column: names.len() + 1,
                            msg: format!(
                                "more fields than the {} header columns (decimal commas? use `.` as the decimal point)",
                                names.len()
                            ),
                        });
                    }
                    for (k, f) in fields.enumerate() {
                        let v = f.parse::<f64>().map_err(|_| TableError {
                            line,
                            column: k + 1,
                            msg: not_a_number(f, &names[k]),
                        })?;
                        columns[k].push(v);
                    }
                    if width < names.len() {
                        return Err(TableError {
                            line,
                            column: width + 1,
                            msg: format!(
                                "{width} fields, the header has {} (missing `{}`)",
                                names.len(),
                                names[width]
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

/// Why `field` of column `name` is not a number, with the decimal-comma hint when it is one.
fn not_a_number(field: &str, name: &str) -> String {
    if field.contains(',') && field.replace(',', ".").parse::<f64>().is_ok() {
        format!("`{field}` in column `{name}` has a decimal comma: write `.` as the decimal point")
    } else if let Some(sep) = [';', '\t', ','].into_iter().find(|&c| field.contains(c)) {
        let shown: String = field.chars().take(40).collect();
        format!("`{shown}...` in column `{name}` is not a number (fields separated by {sep:?}? another delimiter)")
    } else {
        format!("`{field}` in column `{name}` is not a number")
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

    #[test]
    fn bom_crlf_trailing_separators_and_decimal_commas() {
        let t = Table::parse("\u{feff}# c\r\na,b,\r\n1,2,\r\n3,4\r\n").unwrap();
        assert_eq!(t.header, ["a", "b"]);
        assert_eq!(t.columns[1], [2.0, 4.0]);
        let e = Table::parse("a;b\n1,5;2,5\n").unwrap_err();
        assert!(
            e.msg.contains("decimal comma") && (e.line, e.column) == (2, 1),
            "{e}"
        );
        let e = Table::parse("a,b\n1,5,2,5\n").unwrap_err();
        assert!(e.msg.contains("decimal commas") && e.line == 2, "{e}");
    }

    #[test]
    fn dialects_and_quotes_give_the_same_table() {
        let comma = Table::parse("# c\nt,\"a b\",c\n0,1.5,2\n1,-3,4e2\n").unwrap();
        for (text, d) in [
            (
                "# c\n\"t\"\t\"a b\"\t\"c\"\n0\t1.5\t2\n1\t-3\t4e2\n",
                Delimiter::Auto,
            ),
            (
                "# c\n\"t\";\"a b\";c\r\n0;1.5;2\r\n\r\n1;\"-3\";4e2;\r\n",
                Delimiter::Auto,
            ),
            ("# c\nt;a b;c\n0;1.5;2\n1;-3;4e2\n", Delimiter::Semicolon),
            (
                "# c\nt,a b,c\n# mid, \"x\n0,1.5,2\n1,-3,4e2\n",
                Delimiter::Comma,
            ),
        ] {
            let t = Table::parse_with(text, d).unwrap();
            assert_eq!(t.header, comma.header, "{text:?}");
            assert_eq!(t.columns, comma.columns, "{text:?}");
            assert_eq!(t.comments[0], (1, "c".to_string()));
        }
        assert_eq!(comma.header, ["t", "a b", "c"]);
        assert_eq!(comma.row_lines, [3, 4]);
        // A tab file read as comma-separated is one column per row: the header's width tells.
        let e = Table::parse_with("a\tb\n1\t2\n", Delimiter::Comma).unwrap_err();
        assert_eq!((e.line, e.column), (2, 1), "{e}");
        let e = Table::parse("a\tb\n1\t2,5\n").unwrap_err();
        assert!(e.msg.contains("decimal comma") && e.column == 2, "{e}");
        assert_eq!(Delimiter::detect("\"a;b\",c"), Delimiter::Comma);
        assert_eq!("tab".parse::<Delimiter>(), Ok(Delimiter::Tab));
        assert!("|".parse::<Delimiter>().is_err());
    }
}
