//! The ASCII parts of dataset 58: the header records 1–11 (also used by 58b) and the
//! free-format data record of the ASCII form.

use super::{AxisInfo, Cursor, DataForm, Dof, FunctionType, Header, Precision, UffError};

/// Read records 1–11 after the dataset-number line.
pub(super) fn read_header(cur: &mut Cursor) -> Result<Header, UffError> {
    let mut id_lines: [String; 5] = Default::default();
    for (i, id) in id_lines.iter_mut().enumerate() {
        let l = cur.expect_line(&format!("ID line {} (record {})", i + 1, i + 1))?;
        *id = l.trim_end().to_string();
    }
    let r6 = cur.expect_line("record 6 (function and DOF identification)")?;
    let int6 = |cur: &Cursor, a: usize, b: usize, field| fixed_int(cur, &r6, 6, a, b, field);
    let function = FunctionType::from_code(int6(cur, 0, 5, "function type")?);
    let function_id = int6(cur, 5, 15, "function id")?;
    let version = int6(cur, 15, 20, "version")?;
    let load_case = int6(cur, 20, 30, "load case")?;
    let response = Dof {
        entity: fixed_text(&r6, 31, 41),
        node: int6(cur, 41, 51, "response node")?,
        direction: int6(cur, 51, 55, "response direction")?,
    };
    let reference = Dof {
        entity: fixed_text(&r6, 56, 66),
        node: int6(cur, 66, 76, "reference node")?,
        direction: int6(cur, 76, 80, "reference direction")?,
    };
    let r7 = cur.expect_line("record 7 (data form)")?;
    let form = read_form(cur, &r7)?;
    let mut axes: [AxisInfo; 4] = Default::default();
    for (i, axis) in axes.iter_mut().enumerate() {
        let record = 8 + i;
        let l = cur.expect_line(&format!("record {record} (axis data characteristics)"))?;
        let int = |cur: &Cursor, a, b, field| fixed_int(cur, &l, record, a, b, field);
        *axis = AxisInfo {
            data_type: int(cur, 0, 10, "specific data type")?,
            length_exp: int(cur, 10, 15, "length units exponent")?,
            force_exp: int(cur, 15, 20, "force units exponent")?,
            temperature_exp: int(cur, 20, 25, "temperature units exponent")?,
            label: fixed_text(&l, 26, 46),
            units: fixed_text(&l, 47, 67),
        };
    }
    Ok(Header {
        id_lines,
        function,
        function_id,
        version,
        load_case,
        response,
        reference,
        form,
        axes,
    })
}

/// Record 7: `3I10,3E13.5`, read as blank-separated numbers (writers differ in widths).
fn read_form(cur: &Cursor, line: &str) -> Result<DataForm, UffError> {
    let tokens = tokens(line);
    let tok = |i: usize, field: &'static str| {
        tokens
            .get(i)
            .copied()
            .ok_or_else(|| cur.field(7, field, "missing".into()))
    };
    let int = |i, field| {
        let t = tok(i, field)?;
        t.parse::<i64>()
            .map_err(|_| cur.field(7, field, format!("`{t}` is not an integer")))
    };
    let real = |i, field| {
        let t = tok(i, field)?;
        parse_real(t).ok_or_else(|| cur.field(7, field, format!("`{t}` is not a number")))
    };
    let (precision, complex) = match int(0, "ordinate data type")? {
        2 => (Precision::Single, false),
        4 => (Precision::Double, false),
        5 => (Precision::Single, true),
        6 => (Precision::Double, true),
        c => {
            return Err(cur.field(
                7,
                "ordinate data type",
                format!("{c} is not 2, 4, 5 or 6 (real/complex, single/double)"),
            ))
        }
    };
    let npts = int(1, "number of points")?;
    let npts = usize::try_from(npts)
        .map_err(|_| cur.field(7, "number of points", format!("{npts} is negative")))?;
    let even = match int(2, "abscissa spacing")? {
        1 => true,
        0 => false,
        c => {
            return Err(cur.field(
                7,
                "abscissa spacing",
                format!("{c} is neither 1 (even) nor 0 (uneven)"),
            ))
        }
    };
    let start = real(3, "abscissa minimum")?;
    let step = real(4, "abscissa increment")?;
    // The z value is optional in practice.
    let z_value = match tokens.get(5) {
        Some(_) => real(5, "z-axis value")?,
        None => 0.0,
    };
    if even && !(start.is_finite() && step.is_finite() && step > 0.0) {
        return Err(cur.field(
            7,
            "abscissa increment",
            format!("an even abscissa needs a finite start and a positive increment, found {start} and {step}"),
        ));
    }
    Ok(DataForm {
        precision,
        complex,
        npts,
        even,
        start,
        step,
        z_value,
    })
}

/// An integer in the 0-based columns `a..b` of a fixed-format line; blank reads as 0 (Fortran).
fn fixed_int(
    cur: &Cursor,
    line: &str,
    record: usize,
    a: usize,
    b: usize,
    field: &'static str,
) -> Result<i32, UffError> {
    let t = fixed_text(line, a, b);
    if t.is_empty() {
        return Ok(0);
    }
    t.parse::<i32>()
        .map_err(|_| cur.field(record, field, format!("`{t}` is not an integer")))
}

/// The trimmed characters in columns `a..b` (short lines are blank-padded).
fn fixed_text(line: &str, a: usize, b: usize) -> String {
    line.chars()
        .skip(a)
        .take(b - a)
        .collect::<String>()
        .trim()
        .to_string()
}

/// The numbers of a free-format data line: blank-separated, and also split before a sign that
/// follows a digit or a point, because Fortran `E13.5` fields of negative numbers touch
/// (`-1.0E+00-2.0E+00`).
pub(super) fn tokens(line: &str) -> Vec<&str> {
    let mut out = Vec::new();
    for word in line.split_ascii_whitespace() {
        let b = word.as_bytes();
        let mut start = 0;
        for i in 1..b.len() {
            if (b[i] == b'-' || b[i] == b'+') && (b[i - 1].is_ascii_digit() || b[i - 1] == b'.') {
                out.push(&word[start..i]);
                start = i;
            }
        }
        out.push(&word[start..]);
    }
    out
}

/// A Fortran real: `1.5E+00`, `1.5D+00`, `NaN`, ...
pub(super) fn parse_real(t: &str) -> Option<f64> {
    if t.bytes().any(|c| c == b'D' || c == b'd') {
        t.replace(['D', 'd'], "E").parse().ok()
    } else {
        t.parse().ok()
    }
}

/// Read an ASCII dataset 58 after its number line, through its closing `-1`.
pub(super) fn read_record(cur: &mut Cursor) -> Result<super::Record58, UffError> {
    let header = read_header(cur)?;
    let n = header
        .form
        .nvalues()
        .ok_or_else(|| cur.field(7, "number of points", "too large".into()))?;
    // Every value takes at least two bytes (a digit and a separator): refuse a count the file
    // cannot hold before allocating for it.
    let needed = 2 * n as u64;
    if needed > cur.remaining() as u64 {
        return Err(cur.truncated(
            format!("the data record ({} points)", header.form.npts),
            needed,
        ));
    }
    let mut values = Vec::with_capacity(n);
    loop {
        let Some(line) = cur.next_line() else {
            return Err(cur.framing(format!(
                "file ends inside the data record after {} of {n} values (no closing `-1`)",
                values.len()
            )));
        };
        if line.trim() == "-1" {
            break;
        }
        for t in tokens(&line) {
            if values.len() == n {
                return Err(cur.data(format!(
                    "more values than the {} points of record 7 declare",
                    header.form.npts
                )));
            }
            let v = parse_real(t).ok_or_else(|| cur.data(format!("`{t}` is not a number")))?;
            values.push(v);
        }
    }
    if values.len() != n {
        return Err(cur.data(format!(
            "{} values before the closing `-1`, record 7 declares {n}",
            values.len()
        )));
    }
    Ok(header.into_record(values))
}
