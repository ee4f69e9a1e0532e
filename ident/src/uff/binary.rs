//! The binary form 58b: ASCII records 1–11, then the data as raw IEEE 754 numbers.

use super::{ascii, Cursor, Precision, Record58, UffError};

/// Read a dataset 58b whose number line is `number_line`, through its closing `-1`.
pub(super) fn read_record(cur: &mut Cursor, number_line: &str) -> Result<Record58, UffError> {
    let fields: Vec<&str> = number_line.split_whitespace().skip(1).collect();
    let int = |i: usize, field: &'static str| -> Result<i64, UffError> {
        let t = fields
            .get(i)
            .ok_or_else(|| cur.field(0, field, "missing from the 58b line".into()))?;
        t.parse()
            .map_err(|_| cur.field(0, field, format!("`{t}` is not an integer")))
    };
    let little_endian = match int(0, "byte ordering")? {
        1 => true,
        2 => false,
        c => {
            return Err(cur.field(
                0,
                "byte ordering",
                format!("{c} is neither 1 (little endian) nor 2 (big endian)"),
            ))
        }
    };
    match int(1, "floating-point format")? {
        2 => {}
        c => {
            return Err(cur.field(
                0,
                "floating-point format",
                format!("{c} is not 2 (IEEE 754); DEC and IBM formats are not supported"),
            ))
        }
    }
    let declared_bytes = int(3, "number of bytes")?;
    let header = ascii::read_header(cur)?;
    let form = &header.form;
    let size = match form.precision {
        Precision::Single => 4,
        Precision::Double => 8,
    };
    let n = form
        .nvalues()
        .ok_or_else(|| cur.field(7, "number of points", "too large".into()))?;
    let needed = n as u64 * size as u64;
    if needed > cur.remaining() as u64 {
        return Err(cur.truncated(
            format!(
                "the binary data ({} points of {} bytes, header declares {declared_bytes} bytes)",
                form.npts,
                size * form.per_point()
            ),
            needed,
        ));
    }
    let start = cur.pos;
    let data = &cur.bytes[start..start + n * size];
    let values: Vec<f64> = match (size, little_endian) {
        (4, true) => data
            .chunks_exact(4)
            .map(|c| f32::from_le_bytes([c[0], c[1], c[2], c[3]]) as f64)
            .collect(),
        (4, false) => data
            .chunks_exact(4)
            .map(|c| f32::from_be_bytes([c[0], c[1], c[2], c[3]]) as f64)
            .collect(),
        (_, true) => data
            .chunks_exact(8)
            .map(|c| f64::from_le_bytes(c.try_into().expect("8-byte chunk")))
            .collect(),
        (_, false) => data
            .chunks_exact(8)
            .map(|c| f64::from_be_bytes(c.try_into().expect("8-byte chunk")))
            .collect(),
    };
    // The closing `-1` follows the data, possibly after a CR/LF; when the declared byte count
    // disagrees with count and type, it may follow the declared length instead.
    let mut ends = vec![start + n * size];
    if let Ok(d) = usize::try_from(declared_bytes) {
        if d != n * size && d <= cur.remaining() {
            ends.push(start + d);
        }
    }
    let Some(after) = ends.iter().find_map(|&e| closing_minus_one(cur.bytes, e)) else {
        return Err(UffError::Framing {
            path: cur.path.to_path_buf(),
            line: cur.line,
            msg: format!(
                "byte {}: no closing `-1` after the {} data bytes of dataset 58b (header declares {declared_bytes})",
                start + n * size,
                n * size
            ),
        });
    };
    cur.line += cur.bytes[start..after]
        .iter()
        .filter(|&&b| b == b'\n')
        .count();
    cur.pos = after;
    Ok(header.into_record(values))
}

/// If blanks and line ends from `at` lead to a `-1` that ends its line, the position after it.
fn closing_minus_one(bytes: &[u8], at: usize) -> Option<usize> {
    let mut i = at;
    while i < bytes.len() && matches!(bytes[i], b' ' | b'\r' | b'\n' | b'\t') {
        i += 1;
    }
    if !bytes.get(i..)?.starts_with(b"-1") {
        return None;
    }
    i += 2;
    while i < bytes.len() && matches!(bytes[i], b' ' | b'\r' | b'\t') {
        i += 1;
    }
    match bytes.get(i) {
        None => Some(i),
        Some(b'\n') => Some(i + 1),
        Some(_) => None,
    }
}
