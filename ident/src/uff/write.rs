//! Writing dataset 58 in the ASCII or the binary (58b, little-endian IEEE 754) form.
//!
//! Written precision: ASCII single precision `E13.5` (6 significant digits), double `E20.12`
//! (13 digits); binary keeps every bit of the ordinate precision. The record-7 abscissa start and
//! increment and the uneven abscissa values of ASCII files are `E13.5` as the format fixes them.

use super::{Abscissa, AxisInfo, Dof, Ordinate, Precision, Record58, UffError};
use std::fmt::Write as _;
use std::path::Path;

/// The form in which datasets 58 are written.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Encoding {
    /// Dataset 58, values as text.
    Ascii,
    /// Dataset 58b, values as little-endian IEEE 754 numbers.
    Binary,
}

/// Write records to a UFF file atomically.
pub fn write_uff(path: &Path, records: &[Record58], encoding: Encoding) -> Result<(), UffError> {
    let bytes = uff_bytes(records, encoding)?;
    crate::fsio::write_atomic(path, &bytes)?;
    Ok(())
}

/// The bytes of a UFF file holding `records`.
pub fn uff_bytes(records: &[Record58], encoding: Encoding) -> Result<Vec<u8>, UffError> {
    let mut out = Vec::new();
    for r in records {
        write_record(&mut out, r, encoding)?;
    }
    Ok(out)
}

fn unrep(msg: String) -> UffError {
    UffError::Unrepresentable(msg)
}

/// Latin-1 bytes of a text field of at most `width` characters.
fn text(s: &str, width: usize, what: &str) -> Result<String, UffError> {
    if s.chars().count() > width {
        return Err(unrep(format!(
            "{what} `{s}` is longer than {width} characters"
        )));
    }
    if let Some(c) = s
        .chars()
        .find(|&c| (c as u32) > 0xFF || c == '\n' || c == '\r')
    {
        return Err(unrep(format!(
            "{what} `{s}` holds `{c}`, which a UFF (Latin-1) line cannot hold"
        )));
    }
    Ok(s.to_string())
}

/// Fortran `Ew.d`: `-1.23450E-02`, right-aligned in `width` columns (one blank is prepended
/// when a three-digit exponent fills the field, so that values stay separated).
fn fortran_e(x: f64, width: usize, decimals: usize) -> String {
    if !x.is_finite() {
        return format!("{:>width$}", x.to_string());
    }
    let s = format!("{x:.decimals$e}");
    let (mantissa, exp) = s.split_once('e').expect("`e` formatting has an exponent");
    let exp: i32 = exp.parse().expect("`e` formatting has an integer exponent");
    let sign = if exp < 0 { '-' } else { '+' };
    let body = format!("{mantissa}E{sign}{:02}", exp.abs());
    if body.len() >= width {
        format!(" {body}")
    } else {
        format!("{body:>width$}")
    }
}

fn dof_fields(d: &Dof, what: &str) -> Result<String, UffError> {
    let name = text(&d.entity, 10, &format!("{what} entity name"))?;
    Ok(format!("{name:<10}{:>10}{:>4}", d.node, d.direction))
}

fn axis_line(a: &AxisInfo) -> Result<String, UffError> {
    Ok(format!(
        "{:>10}{:>5}{:>5}{:>5} {:<20} {:<20}",
        a.data_type,
        a.length_exp,
        a.force_exp,
        a.temperature_exp,
        text(&a.label, 20, "axis label")?,
        text(&a.units, 20, "axis units label")?
    ))
}

/// The values of the data record in file order (abscissa value first when uneven).
fn values(r: &Record58) -> Result<Vec<f64>, UffError> {
    let n = r.len();
    let x = match &r.abscissa {
        Abscissa::Even { .. } => None,
        Abscissa::Uneven(x) if x.len() == n => Some(x),
        Abscissa::Uneven(x) => {
            return Err(unrep(format!(
                "{} abscissa values for {n} ordinate values",
                x.len()
            )))
        }
    };
    let mut v = Vec::with_capacity(n * 3);
    for k in 0..n {
        if let Some(x) = x {
            v.push(x[k]);
        }
        match &r.ordinate {
            Ordinate::Real(y) => v.push(y[k]),
            Ordinate::Complex(y) => {
                v.push(y[k].re);
                v.push(y[k].im);
            }
        }
    }
    Ok(v)
}

fn write_record(out: &mut Vec<u8>, r: &Record58, encoding: Encoding) -> Result<(), UffError> {
    let complex = matches!(r.ordinate, Ordinate::Complex(_));
    let data_type = match (r.precision, complex) {
        (Precision::Single, false) => 2,
        (Precision::Double, false) => 4,
        (Precision::Single, true) => 5,
        (Precision::Double, true) => 6,
    };
    let (even, start, step) = match r.abscissa {
        Abscissa::Even { start, step } => {
            if !(start.is_finite() && step.is_finite() && step > 0.0) {
                return Err(unrep(format!(
                    "even abscissa needs a finite start and a positive step, found {start} and {step}"
                )));
            }
            (1, start, step)
        }
        Abscissa::Uneven(_) => (0, 0.0, 0.0),
    };
    let vals = values(r)?;
    let size = match r.precision {
        Precision::Single => 4,
        Precision::Double => 8,
    };
    let mut h = String::new();
    match encoding {
        Encoding::Ascii => h.push_str("    -1\n    58\n"),
        Encoding::Binary => {
            let nbytes = vals.len() * size;
            writeln!(
                h,
                "    -1\n{:>6}b{:>6}{:>6}{:>12}{:>12}{:>6}{:>6}{:>12}{:>12}",
                58, 1, 2, 11, nbytes, 0, 0, 0, 0
            )
            .expect("writing to a String");
        }
    }
    for (i, l) in r.id_lines.iter().enumerate() {
        let l = text(l, 80, &format!("ID line {}", i + 1))?;
        h.push_str(if l.is_empty() { "NONE" } else { &l });
        h.push('\n');
    }
    let w = |h: &mut String, s: String| {
        h.push_str(&s);
        h.push('\n');
    };
    w(
        &mut h,
        format!(
            "{:>5}{:>10}{:>5}{:>10} {} {}",
            r.function.code(),
            r.function_id,
            r.version,
            r.load_case,
            dof_fields(&r.response, "response")?,
            dof_fields(&r.reference, "reference")?
        ),
    );
    w(
        &mut h,
        format!(
            "{:>10}{:>10}{:>10}{}{}{}",
            data_type,
            r.len(),
            even,
            fortran_e(start, 13, 5),
            fortran_e(step, 13, 5),
            fortran_e(r.z_value, 13, 5)
        ),
    );
    for a in &r.axes {
        w(&mut h, axis_line(a)?);
    }
    out.extend(h.chars().map(|c| c as u8)); // Latin-1, checked by `text`
    match encoding {
        Encoding::Ascii => {
            let pp = (even == 0) as usize + if complex { 2 } else { 1 };
            let per_line = match (r.precision, even) {
                (Precision::Single, _) => 6,
                (Precision::Double, 1) => 4,
                (Precision::Double, _) => pp * if complex { 1 } else { 2 },
            };
            let mut line = String::new();
            for (i, &v) in vals.iter().enumerate() {
                let abscissa = even == 0 && i % pp == 0;
                line.push_str(&match (r.precision, abscissa) {
                    (Precision::Single, _) | (_, true) => fortran_e(v, 13, 5),
                    (Precision::Double, false) => fortran_e(v, 20, 12),
                });
                if (i + 1) % per_line == 0 || i + 1 == vals.len() {
                    line.push('\n');
                    out.extend_from_slice(line.as_bytes());
                    line.clear();
                }
            }
        }
        Encoding::Binary => {
            for &v in &vals {
                match r.precision {
                    Precision::Single => out.extend_from_slice(&(v as f32).to_le_bytes()),
                    Precision::Double => out.extend_from_slice(&v.to_le_bytes()),
                }
            }
        }
    }
    out.extend_from_slice(b"    -1\n");
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::fortran_e;

    #[test]
    fn fortran_e_fields() {
        assert_eq!(fortran_e(-0.0147553, 13, 5), " -1.47553E-02");
        assert_eq!(fortran_e(0.0, 13, 5), "  0.00000E+00");
        assert_eq!(fortran_e(1.5e-5, 20, 12), "  1.500000000000E-05");
        assert_eq!(fortran_e(-1e-300, 13, 5), " -1.00000E-300");
    }
}
